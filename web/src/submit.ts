// The submit form: every experiment field with a hint, the scenario list from the
// API, the server's problem+json errors shown next to their fields, and "watch",
// which submits a one-run paced experiment and opens it live.
import { api, ProblemError, type ExperimentConfig, type FieldProblem } from "./api";
import { element } from "./dom";
import { buildParamsForm } from "./params_form";

interface FieldSpec {
  name: keyof ExperimentConfig;
  label: string;
  hint: string;
  value: string;
  kind: "text" | "number" | "list" | "json" | "scenario";
}

const fields: FieldSpec[] = [
  { name: "name", label: "Name", hint: "optional, at most 200 characters", value: "", kind: "text" },
  { name: "scenario", label: "Scenario", hint: "the arena, obstacles, bin, chargers and rubbish", value: "world1", kind: "scenario" },
  { name: "robot_counts", label: "Robot counts", hint: "comma-separated, each 1–1000 (the paper: 1, 3, 5, 10, 15, 20)", value: "1, 3, 5, 10", kind: "list" },
  { name: "runs_per_count", label: "Runs per count", hint: "repetitions of each robot count, 1–1000", value: "5", kind: "number" },
  { name: "duration_s", label: "Duration (s)", hint: "simulated seconds per run, 1–86400", value: "1200", kind: "number" },
  { name: "checkpoints_s", label: "Checkpoints (s)", hint: "comma-separated times within the duration (the paper: 300, 1200)", value: "300, 1200", kind: "list" },
  { name: "seed", label: "Seed", hint: "optional; each run's seed derives from it", value: "1", kind: "number" },
  { name: "trace_interval_s", label: "Trace interval (s)", hint: "0 = no trace; ≥ 0.1; bounds how smooth a replay is", value: "1", kind: "number" },
  { name: "speed", label: "Speed", hint: "0 = as fast as possible; otherwise simulated s per wall s (1 = real time)", value: "0", kind: "number" },
  { name: "params", label: "Parameter overrides", hint: 'optional JSON merge patch over the default parameters (GET /api/params/default), e.g. {"faps": {"pickup": {"success_probability": 0.8}}}; an array such as "glands" is replaced whole', value: "", kind: "json" },
];

/** Renders the form into `root`. `onSubmitted` gets the new experiment's id. */
export async function showSubmit(
  root: HTMLElement,
  onSubmitted: (experimentId: number) => void,
  onWatch: (runId: number) => void,
): Promise<void> {
  root.replaceChildren();
  const form = element("form", { id: "submit-form", novalidate: "" }) as HTMLFormElement;
  const general = element("div", { id: "error-general", class: "error", role: "alert" });
  form.append(element("h2", {}, "New experiment"));

  for (const spec of fields) {
    const id = `field-${spec.name}`;
    let input: HTMLElement;
    if (spec.kind === "scenario") {
      input = element("select", { id, name: spec.name });
    } else if (spec.kind === "json") {
      input = element("textarea", { id, name: spec.name, rows: "3", placeholder: "{}" });
      (input as HTMLTextAreaElement).value = spec.value;
    } else {
      input = element("input", { id, name: spec.name, type: "text", value: spec.value });
    }
    input.setAttribute("aria-describedby", `hint-${spec.name} error-${spec.name}`);
    form.append(
      element(
        "div",
        { class: "field", "data-field": spec.name },
        element("label", { for: id }, spec.label),
        input,
        element("small", { class: "hint", id: `hint-${spec.name}` }, spec.hint),
        element("div", { id: `error-${spec.name}`, class: "error field-error", role: "alert" }),
      ),
    );
  }
  // The parameters as a form, built from the server's defaults when first opened.
  const paramsBox = element("div", { id: "params-form" });
  const paramsDetails = element("details", { id: "params-details", class: "params" }, element("summary", {}, "Parameters as a form (glands, fixed action patterns, wander)"), paramsBox);
  form.querySelector('[data-field="params"]')!.after(paramsDetails);
  paramsDetails.addEventListener("toggle", () => {
    if (!(paramsDetails as HTMLDetailsElement).open || paramsBox.dataset.inputs) return;
    paramsBox.textContent = "loading the default parameters…";
    buildParamsForm(paramsBox, form.querySelector<HTMLTextAreaElement>("#field-params")!).catch(
      (error) => (paramsBox.textContent = `Could not load the default parameters: ${error instanceof Error ? error.message : error}`),
    );
  });
  const submitButton = element("button", { id: "submit", type: "submit" }, "Submit");
  const watchSpeed = element("input", { id: "watch-speed", type: "text", value: "4", size: "4", title: "speed of the watched run", "aria-label": "speed of the watched run (× real time)" }) as HTMLInputElement;
  const watchButton = element("button", { id: "watch", type: "button", title: "Submit one paced run of the first robot count and watch it live" }, "Watch live");
  form.append(
    general,
    element("div", { class: "actions" }, submitButton, element("span", { class: "or" }, "or"), watchButton, element("label", {}, " at ", watchSpeed, "×")),
  );
  root.append(form);

  // Scenarios from the API.
  const scenarioSelect = form.querySelector<HTMLSelectElement>("#field-scenario")!;
  try {
    const { scenarios } = await api.scenarios();
    for (const scenario of scenarios) {
      scenarioSelect.append(element("option", { value: scenario.name, title: scenario.description ?? "" }, scenario.name));
    }
    scenarioSelect.value = scenarios.some((s) => s.name === "world1") ? "world1" : (scenarios[0]?.name ?? "");
    const describe = () => {
      const chosen = scenarios.find((s) => s.name === scenarioSelect.value);
      form.querySelector('[data-field="scenario"] .hint')!.textContent = chosen?.description ?? "";
    };
    scenarioSelect.addEventListener("change", describe);
    describe();
  } catch (error) {
    general.textContent = `Could not load the scenarios: ${error}`;
  }

  const clearErrors = () => {
    for (const node of form.querySelectorAll(".error")) node.textContent = "";
    for (const node of form.querySelectorAll(".field.invalid")) node.classList.remove("invalid");
    for (const node of form.querySelectorAll("[aria-invalid]")) node.removeAttribute("aria-invalid");
  };

  const showProblems = (error: unknown) => {
    if (!(error instanceof ProblemError)) {
      general.textContent = String(error);
      return;
    }
    if (error.errors.length === 0) general.textContent = `${error.title}: ${error.detail}`;
    for (const problem of error.errors) showProblem(form, general, problem);
  };

  const read = (): { config: ExperimentConfig; problems: FieldProblem[] } => {
    const problems: FieldProblem[] = [];
    const config: Record<string, unknown> = {};
    for (const spec of fields) {
      const raw = (form.querySelector(`#field-${spec.name}`) as HTMLInputElement).value.trim();
      if (raw === "") continue;
      if (spec.kind === "list") {
        // Non-numbers are sent as they are: the server names them.
        config[spec.name] = raw.split(/[\s,;]+/).filter(Boolean).map((item) => (Number.isFinite(Number(item)) ? Number(item) : item));
      } else if (spec.kind === "number") {
        config[spec.name] = Number.isFinite(Number(raw)) ? Number(raw) : raw;
      } else if (spec.kind === "json") {
        try {
          config[spec.name] = JSON.parse(raw);
        } catch (parseError) {
          problems.push({ path: `/${spec.name}`, message: `is not valid JSON (${(parseError as Error).message})` });
        }
      } else {
        config[spec.name] = raw;
      }
    }
    return { config: config as unknown as ExperimentConfig, problems };
  };

  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    clearErrors();
    const { config, problems } = read();
    if (problems.length) return problems.forEach((p) => showProblem(form, general, p));
    submitButton.setAttribute("disabled", "");
    try {
      const experiment = await api.submit(config);
      onSubmitted(experiment.id);
    } catch (error) {
      showProblems(error);
    } finally {
      submitButton.removeAttribute("disabled");
    }
  });

  watchButton.addEventListener("click", async () => {
    clearErrors();
    const { config, problems } = read();
    if (problems.length) return problems.forEach((p) => showProblem(form, general, p));
    const speed = Number(watchSpeed.value);
    const robots = Array.isArray(config.robot_counts) ? config.robot_counts.slice(0, 1) : config.robot_counts;
    const watched: ExperimentConfig = {
      ...config,
      // Named after what is watched, e.g. "world1, 6 robots (live)".
      name: config.name ?? `${config.scenario}, ${Array.isArray(robots) ? robots[0] : robots} robots (live)`,
      robot_counts: robots,
      runs_per_count: 1,
      speed: Number.isFinite(speed) && speed > 0 ? speed : 4,
    };
    try {
      const experiment = await api.submit(watched);
      const { runs } = await api.runs(experiment.id);
      onWatch(runs[0].id);
    } catch (error) {
      showProblems(error);
    }
  });
}

// Puts a problem beside its field (by the first segment of its JSON pointer).
function showProblem(form: HTMLFormElement, general: HTMLElement, problem: FieldProblem): void {
  const field = problem.path.split("/")[1] ?? "";
  const target = field ? form.querySelector<HTMLElement>(`#error-${CSS.escape(field)}`) : null;
  const text = `${problem.path.split("/").slice(2).length ? problem.path + " " : ""}${problem.message}`;
  if (target) {
    target.textContent = target.textContent ? `${target.textContent}; ${text}` : text;
    target.closest(".field")?.classList.add("invalid");
    target.closest(".field")?.querySelector("input, select, textarea")?.setAttribute("aria-invalid", "true");
  } else {
    general.textContent = `${general.textContent ? general.textContent + "; " : ""}${problem.path || "request"}: ${problem.message}`;
  }
}
