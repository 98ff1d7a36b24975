// The controller parameters as a form: the glands (α and β of each), the fixed
// action patterns' numbers (success probabilities, reach, timeouts) and the
// wander settings, as labelled number inputs generated from the parameter
// document the server serves (GET /api/params/default). Every change writes the
// RFC 7386 merge patch of the changed values into the raw JSON box (which stays
// editable): the glands array is sent whole, as a merge patch replaces arrays.
import { api } from "./api";
import { element } from "./dom";

type Json = null | boolean | number | string | Json[] | { [key: string]: Json };
type JsonObject = { [key: string]: Json };

const glandWords: Record<string, string> = {
  alpha: "α (stimulation gain)",
  beta: "β (decay, per tick)",
};

/** Builds the form into `holder`; `raw` is the params JSON box it writes to. */
export async function buildParamsForm(holder: HTMLElement, raw: HTMLTextAreaElement): Promise<void> {
  const defaults = (await api.paramsDefault()) as JsonObject;
  const inputs: { path: (string | number)[]; input: HTMLInputElement; initial: number }[] = [];
  const numberInput = (path: (string | number)[], value: number, label: string) => {
    const id = `param-${path.join("-")}`;
    const input = element("input", { id, type: "number", step: "any", value: String(value), "data-path": path.join("/") }) as HTMLInputElement;
    inputs.push({ path, input, initial: value });
    return element("div", { class: "param" }, element("label", { for: id }, label), input);
  };

  const glands = Array.isArray(defaults.glands) ? (defaults.glands as JsonObject[]) : [];
  const glandSet = element("fieldset", { class: "params-group" }, element("legend", {}, "Glands"));
  glands.forEach((gland, index) => {
    const row = element("div", { class: "param-row" }, element("span", { class: "param-name" }, String(gland.name)));
    for (const key of ["alpha", "beta"]) {
      if (typeof gland[key] === "number") row.append(numberInput(["glands", index, key], gland[key] as number, `${gland.name} ${glandWords[key]}`));
    }
    glandSet.append(row);
  });

  const objectSet = (title: string, root: string, object: Json | undefined) => {
    const set = element("fieldset", { class: "params-group" }, element("legend", {}, title));
    if (!object || typeof object !== "object" || Array.isArray(object)) return set;
    for (const [name, value] of Object.entries(object)) {
      if (typeof value === "number") {
        set.append(numberInput([root, name], value, `${name.replaceAll("_", " ")}`));
      } else if (value && typeof value === "object" && !Array.isArray(value)) {
        const row = element("div", { class: "param-row" }, element("span", { class: "param-name" }, name));
        for (const [key, inner] of Object.entries(value)) {
          if (typeof inner === "number") row.append(numberInput([root, name, key], inner, `${name} ${key.replaceAll("_", " ")}`));
        }
        set.append(row);
      }
    }
    return set;
  };

  const reset = element("button", { type: "button", id: "params-reset" }, "Reset to the defaults");
  holder.replaceChildren(
    element("p", { class: "hint" }, "The default parameters (GET /api/params/default). Changed values are sent as overrides; the JSON box below shows them and can be edited directly."),
    glandSet,
    objectSet("Fixed action patterns", "faps", defaults.faps),
    objectSet("Wander", "wander", defaults.wander),
    reset,
  );

  const write = () => {
    const patch: JsonObject = {};
    let glandsChanged = false;
    const edited = structuredClone(glands) as JsonObject[];
    for (const { path, input, initial } of inputs) {
      const value = input.value.trim() === "" ? initial : Number(input.value);
      input.toggleAttribute("data-changed", value !== initial);
      if (value === initial) continue;
      if (path[0] === "glands") {
        glandsChanged = true;
        edited[path[1] as number][path[2] as string] = Number.isFinite(value) ? value : input.value;
        continue;
      }
      let node = patch;
      for (const key of path.slice(0, -1)) node = (node[key as string] ??= {}) as JsonObject;
      node[path[path.length - 1] as string] = Number.isFinite(value) ? value : input.value;
    }
    if (glandsChanged) patch.glands = edited;
    raw.value = Object.keys(patch).length ? JSON.stringify(patch, null, 1) : "";
    raw.dispatchEvent(new Event("input"));
  };
  for (const { input } of inputs) input.addEventListener("input", write);
  reset.addEventListener("click", () => {
    for (const { input, initial } of inputs) input.value = String(initial);
    write();
  });
  holder.dataset.inputs = String(inputs.length);
}
