// The OpenAPI document, fetched from a real endoswarm serve, checked by a standard
// OpenAPI 3.1 validator (@seriousme/openapi-schema-validator, which validates
// against the specification's own JSON schema), and its every $ref resolved.
import { after, before, describe, it } from "node:test";
import assert from "node:assert/strict";
import { Validator } from "@seriousme/openapi-schema-validator";
import { startServer } from "./harness.mjs";

let server;

before(async () => {
  server = await startServer({ name: "server-openapi" });
});

after(async () => {
  await server?.stop();
});

describe("openapi.json", () => {
  it("is a valid OpenAPI 3.1 document", async () => {
    const response = await fetch(new URL("api/openapi.json", server.url));
    assert.equal(response.status, 200);
    assert.match(response.headers.get("content-type"), /^application\/json/);
    const document = await response.json();
    assert.match(document.openapi, /^3\.1\./);

    const validator = new Validator();
    const result = await validator.validate(document);
    assert.equal(result.valid, true, `validation errors: ${JSON.stringify(result.errors, null, 2)}`);
    assert.equal(validator.version, "3.1");
    // Every $ref points at something (resolveRefs throws on a dangling one).
    const resolved = validator.resolveRefs();
    assert.deepEqual(Object.keys(resolved.paths), Object.keys(document.paths));
    assert.ok(Object.keys(document.paths).length >= 14, "documents every endpoint");
  });

  it("names only paths the server answers", async () => {
    const document = await (await fetch(new URL("api/openapi.json", server.url))).json();
    for (const [template, item] of Object.entries(document.paths)) {
      for (const method of ["get", "post", "delete"]) {
        if (!item[method]) continue;
        // Fill path parameters with an id no experiment or run has (or a known scenario),
        // so that no request changes anything: the answer is a 404 of the resource,
        // never "no such endpoint" (404 naming the endpoint) or 405, and always one
        // of the statuses the document lists for the operation, never a server error.
        const concrete = template.replace("{name}", "world1").replace(/\{[^}]+\}/g, "987654");
        const init = { method: method.toUpperCase() };
        if (method === "post") Object.assign(init, { headers: { "Content-Type": "application/json" }, body: "{}" });
        if (template === "/api/experiments" && method === "post") continue; // would create one
        const response = await fetch(new URL(concrete.slice(1), server.url), init);
        assert.notEqual(response.status, 405, `${method.toUpperCase()} ${template}`);
        const text = await response.text();
        const answered = `${method.toUpperCase()} ${template} answered ${response.status}: ${text}`;
        assert.doesNotMatch(text, /the endpoint '/, answered);
        assert.ok(response.status < 500, answered);
        assert.ok(String(response.status) in item[method].responses, `${answered} (documented: ${Object.keys(item[method].responses)})`);
      }
    }
  });
});
