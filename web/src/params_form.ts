// The controller parameters as a form: the glands (α and β of each), the fixed
// action patterns' numbers (success probabilities, reach, timeouts) and the
// wander settings, as labelled number inputs generated from the JSON Schema the
// server serves (GET /api/params/schema: titles, descriptions, minimum and
// maximum as the server validates them), filled with GET /api/params/default.
// Every change writes the RFC 7386 merge patch of the changed values into the
// raw JSON box (which stays editable): the glands array is sent whole, as a
// merge patch replaces arrays. A value outside the schema's range is marked
// aria-invalid with its range as the message, before the server is asked.
import { api } from "./api";
import { element } from "./dom";

type Json = null | boolean | number | string | Json[] | { [key: string]: Json };
type JsonObject = { [key: string]: Json };

/** The part of a JSON Schema the form reads. */
export interface SchemaNode {
  type?: string | string[];
  title?: string;
  description?: string;
  minimum?: number;
  maximum?: number;
  default?: number;
  properties?: Record<string, SchemaNode>;
  items?: SchemaNode;
  required?: string[];
}

type Path = (string | number)[];
interface FieldInput {
  path: Path;
  input: HTMLInputElement;
  /** The default value, or null for an optional field the defaults leave out. */
  initial: number | null;
  schema: SchemaNode;
}

const isObject = (value: Json | undefined): value is JsonObject => !!value && typeof value === "object" && !Array.isArray(value);
const isNumberSchema = (node: SchemaNode) => node.type === "number" || node.type === "integer";

/** An object's properties in the order its `required` lists them (the server's own order), then the optional ones. */
function ordered(node: SchemaNode): [string, SchemaNode][] {
  const rank = (name: string) => {
    const at = node.required?.indexOf(name) ?? -1;
    return at < 0 ? Number.MAX_SAFE_INTEGER : at;
  };
  return Object.entries(node.properties ?? {}).sort(([a], [b]) => rank(a) - rank(b) || a.localeCompare(b));
}

function rangeText(schema: SchemaNode): string {
  const low = schema.minimum, high = schema.maximum;
  if (low !== undefined && high !== undefined) return `from ${low} to ${high}`;
  if (low !== undefined) return `at least ${low}`;
  if (high !== undefined) return `at most ${high}`;
  return "any number";
}

/** Builds the form into `holder`; `raw` is the params JSON box it writes to. */
export async function buildParamsForm(holder: HTMLElement, raw: HTMLTextAreaElement): Promise<void> {
  const [defaults, schema] = (await Promise.all([api.paramsDefault(), api.paramsSchema()])) as [JsonObject, SchemaNode];
  const top = schema.properties ?? {};
  const inputs: FieldInput[] = [];

  const numberInput = (path: Path, value: Json | undefined, field: SchemaNode, labelPrefix = "") => {
    const id = `param-${path.join("-")}`;
    const initial = typeof value === "number" ? value : null;
    const attributes: Record<string, string> = {
      id,
      type: "number",
      step: "any",
      "data-path": path.join("/"),
      "aria-describedby": `${id}-hint`,
      value: initial === null ? "" : String(initial),
    };
    if (initial === null && field.default !== undefined) attributes.placeholder = `${field.default} (default)`;
    if (field.minimum !== undefined) attributes.min = String(field.minimum);
    if (field.maximum !== undefined) attributes.max = String(field.maximum);
    const input = element("input", attributes) as HTMLInputElement;
    inputs.push({ path, input, initial, schema: field });
    const name = String(path[path.length - 1]);
    const label = `${labelPrefix}${field.title ?? name.replaceAll("_", " ")}`;
    return element(
      "div",
      { class: "param", title: field.description ?? "" },
      element("label", { for: id }, label),
      input,
      element("small", { class: "hint", id: `${id}-hint` }, rangeText(field)),
    );
  };

  // Glands: α and β of each, from the schema of one array item.
  const glands = Array.isArray(defaults.glands) ? (defaults.glands as JsonObject[]) : [];
  const glandSchema = top.glands?.items?.properties ?? {};
  const glandSet = element("fieldset", { class: "params-group" }, element("legend", {}, top.glands?.title ?? "Glands"));
  glands.forEach((gland, index) => {
    const row = element("div", { class: "param-row" }, element("span", { class: "param-name" }, String(gland.name)));
    for (const key of ["alpha", "beta"]) {
      const field = glandSchema[key];
      if (field && isNumberSchema(field)) row.append(numberInput(["glands", index, key], gland[key], field, `${gland.name} `));
    }
    glandSet.append(row);
  });

  // An object of the schema: its number fields, and one row per object field
  // (the fixed action patterns) holding theirs.
  const objectSet = (root: string) => {
    const node = top[root] ?? {};
    const set = element("fieldset", { class: "params-group" }, element("legend", {}, node.title ?? root));
    const values = isObject(defaults[root]) ? (defaults[root] as JsonObject) : {};
    for (const [name, field] of ordered(node)) {
      if (isNumberSchema(field)) {
        set.append(numberInput([root, name], values[name], field));
      } else if (field.type === "object" && field.properties) {
        const inner = isObject(values[name]) ? (values[name] as JsonObject) : {};
        const row = element("div", { class: "param-row" }, element("span", { class: "param-name" }, field.title ?? name));
        for (const [key, innerField] of ordered(field)) {
          if (isNumberSchema(innerField)) row.append(numberInput([root, name, key], inner[key], innerField, `${field.title ?? name}: `));
        }
        set.append(row);
      }
    }
    return set;
  };

  const reset = element("button", { type: "button", id: "params-reset" }, "Reset to the defaults");
  holder.replaceChildren(
    element(
      "p",
      { class: "hint" },
      "Generated from the parameter schema (GET /api/params/schema) with the default values (GET /api/params/default). Changed values are sent as overrides; the JSON box below shows them and can be edited directly.",
    ),
    glandSet,
    objectSet("faps"),
    objectSet("wander"),
    reset,
  );

  const valueOf = (field: FieldInput): number | string | null => {
    const text = field.input.value.trim();
    if (text === "") return field.initial;
    const number = Number(text);
    return Number.isFinite(number) ? number : text;
  };
  const write = () => {
    const patch: JsonObject = {};
    let glandsChanged = false;
    const edited = structuredClone(glands) as JsonObject[];
    for (const field of inputs) {
      const { path, input, initial, schema: range } = field;
      const value = valueOf(field);
      const outside =
        typeof value === "string" || (typeof value === "number" && ((range.minimum !== undefined && value < range.minimum) || (range.maximum !== undefined && value > range.maximum)));
      if (outside) input.setAttribute("aria-invalid", "true");
      else input.removeAttribute("aria-invalid");
      input.toggleAttribute("data-changed", value !== initial);
      if (value === initial || value === null) continue;
      if (path[0] === "glands") {
        glandsChanged = true;
        edited[path[1] as number][path[2] as string] = value;
        continue;
      }
      let node = patch;
      for (const key of path.slice(0, -1)) node = (node[key as string] ??= {}) as JsonObject;
      node[path[path.length - 1] as string] = value;
    }
    if (glandsChanged) patch.glands = edited;
    raw.value = Object.keys(patch).length ? JSON.stringify(patch, null, 1) : "";
    raw.dispatchEvent(new Event("input"));
  };
  for (const { input } of inputs) input.addEventListener("input", write);
  reset.addEventListener("click", () => {
    for (const { input, initial } of inputs) input.value = initial === null ? "" : String(initial);
    write();
  });
  holder.dataset.inputs = String(inputs.length);
}
