// Browser test of the token field against a real endoswarm serve started with a
// bearer token (ENDOSWARM_TOKEN): submitting without it shows the server's 401
// problem; with the token typed into the field the experiment is accepted.
import { describe, it } from "node:test";
import assert from "node:assert/strict";
import { browserSession, screenshotPath } from "./harness.mjs";

const token = "s3cret-lab-token";
let server;
let page;
browserSession({ token, name: "server-token", onReady: (ready) => ({ server, page } = ready) });

async function submitSmallExperiment(name) {
  await page.goto(`${server.url}#/submit`);
  await page.waitForSelector("#field-scenario option[value=world1]", { state: "attached" });
  await page.fill("#field-name", name);
  await page.fill("#field-robot_counts", "1");
  await page.fill("#field-runs_per_count", "1");
  await page.fill("#field-duration_s", "5");
  await page.fill("#field-checkpoints_s", "5");
  await page.click("#submit");
}

async function experimentNames() {
  const response = await fetch(new URL("api/experiments", server.url));
  assert.equal(response.status, 200, "reads need no token");
  return (await response.json()).experiments.map((e) => e.name);
}

describe("token field", () => {
  it("without the token the submission is refused with the server's 401 problem", async () => {
    await page.goto(server.url);
    await page.evaluate(() => localStorage.removeItem("endoswarm.token"));
    await submitSmallExperiment("without token");
    const general = page.locator("#error-general");
    await general.filter({ hasText: /\S/ }).waitFor();
    assert.match(await general.textContent(), /^Unauthorized: .*Authorization: Bearer/);
    assert.match(page.url(), /#\/submit$/, "stays on the form");
    assert.deepEqual(await experimentNames(), [], "nothing was stored");
    await page.screenshot({ path: screenshotPath("20-token-missing"), fullPage: true });
  });

  it("a wrong token is refused with 403, the right one is accepted", async () => {
    await page.fill("#token", "not-the-token");
    await page.dispatchEvent("#token", "change");
    await submitSmallExperiment("wrong token");
    const general = page.locator("#error-general");
    await general.filter({ hasText: /\S/ }).waitFor();
    assert.match(await general.textContent(), /^Forbidden: the bearer token is not valid/);
    assert.deepEqual(await experimentNames(), []);

    await page.fill("#token", token);
    await page.dispatchEvent("#token", "change");
    await submitSmallExperiment("with token");
    await page.waitForURL(/#\/experiments$/);
    await page.locator("tr[data-experiment]", { hasText: "with token" }).waitFor();
    assert.deepEqual(await experimentNames(), ["with token"]);
    await page.screenshot({ path: screenshotPath("21-token-accepted"), fullPage: true });
  });
});
