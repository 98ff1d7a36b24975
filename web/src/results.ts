// Results of an experiment, as the paper's figures 4 and 5: boxplots (Observable
// Plot, Tukey outliers shown) of rubbish collected against robot count at each
// checkpoint, in total and per robot, with the server's statistics in a table
// under each.
import * as Plot from "@observablehq/plot";
import { api, ProblemError, type BoxStats, type Experiment, type Statistic } from "./api";
import { element, formatNumber } from "./dom";

export interface Sample {
  run_id: number;
  robots: number;
  t_s: number;
  collected: number;
  collected_per_robot: number;
}

/** Renders the results of `experimentId`; the handle stops it writing once the page is left. */
export function showResults(root: HTMLElement, experimentId: number): { close(): void } {
  let closed = false;
  root.replaceChildren(element("h2", {}, `Results of experiment ${experimentId}`), element("p", { role: "status" }, "loading…"));
  render(root, experimentId, () => closed).catch((error) => {
    if (closed) return;
    const text =
      error instanceof ProblemError && error.status === 404
        ? `There is no experiment ${experimentId}: it does not exist or was deleted.`
        : `Could not load the results of experiment ${experimentId}: ${error instanceof Error ? error.message : error}`;
    root.replaceChildren(element("h2", {}, `Results of experiment ${experimentId}`), element("p", { id: "results-error", class: "notice error", role: "alert" }, text));
  });
  return { close: () => (closed = true) };
}

/** Why an experiment has no results yet, in words. */
export function noResultsReason(experiment: Experiment): string {
  const p = experiment.progress;
  switch (experiment.status) {
    case "queued":
      return "Queued: no run has started yet.";
    case "running":
      return `Running: no run has finished yet (${p.runs_running} running, ${p.runs_queued} queued).`;
    case "cancelled":
      return "Cancelled before any run finished: there are no results.";
    case "failed":
      return `Every run failed (${p.runs_failed} of ${p.runs_total}): there are no results.`;
    default:
      return "No run has results.";
  }
}

/**
 * Plot's chart as one image with a name (for axe and screen readers): the plot's
 * SVG gets role img and `name`, its groups lose their (prohibited) aria-labels,
 * kept as data-mark; a legend's swatch SVGs are hidden (its text stays).
 */
export function nameChart(chart: Element, name: string): void {
  const svgs = chart.tagName.toLowerCase() === "svg" ? [chart] : [...chart.querySelectorAll("svg")];
  if (svgs.length === 0) return;
  const main = svgs.reduce((a, b) => (Number(b.getAttribute("width")) > Number(a.getAttribute("width")) ? b : a));
  for (const svg of svgs) {
    if (svg !== main) {
      svg.setAttribute("aria-hidden", "true");
      continue;
    }
    svg.setAttribute("role", "img");
    svg.setAttribute("aria-label", name);
    for (const g of svg.querySelectorAll("[aria-label]")) {
      if (g === svg) continue;
      g.setAttribute("data-mark", g.getAttribute("aria-label")!);
      g.removeAttribute("aria-label");
    }
    for (const g of svg.querySelectorAll("[aria-description]")) g.removeAttribute("aria-description");
  }
}

/** Width for `count` plots side by side in `root` (one per row on a phone). */
export function plotWidth(root: HTMLElement, count: number, most = 520): number {
  const available = Math.max(260, (root.clientWidth || 800) - 40);
  const perPlot = (available - (count - 1) * 32) / count;
  return Math.round(Math.min(most, perPlot >= 300 ? perPlot : available));
}

async function render(root: HTMLElement, experimentId: number, closed: () => boolean): Promise<void> {
  const [experiment, csv] = await Promise.all([
    api.experiment(experimentId),
    fetch(api.resultsCsvUrl(experimentId)).then((r) => {
      if (!r.ok) throw new ProblemError(r.status, r.statusText, "", []);
      return r.text();
    }),
  ]);
  if (closed()) return;
  const samples = parseResults(csv);
  const statistics = experiment.statistics ?? [];
  const checkpoints = [...new Set(samples.map((s) => s.t_s))].sort((a, b) => a - b);
  const p = experiment.progress;

  root.replaceChildren(
    element("h2", {}, `Results of experiment ${experimentId}${experiment.name ? ` — ${experiment.name}` : ""}`),
    element(
      "p",
      { id: "results-summary" },
      `${experiment.config.scenario}, ${experiment.status}: ${p.runs_succeeded} of ${p.runs_total} runs succeeded. `,
      element("a", { href: api.resultsCsvUrl(experimentId), download: "" }, "Download CSV"),
    ),
  );
  if (samples.length === 0) {
    root.append(element("p", { id: "results-empty", class: "notice" }, noResultsReason(experiment)));
    return;
  }
  const width = plotWidth(root, checkpoints.length);
  const figures: [string, keyof Sample, keyof Statistic][] = [
    ["Figure 4: rubbish collected in total", "collected", "collected"],
    ["Figure 5: rubbish collected per robot", "collected_per_robot", "collected_per_robot"],
  ];
  for (const [title, column, statistic] of figures) {
    const section = element("section", { class: "figure", "data-figure": column });
    section.append(element("h3", {}, title));
    const row = element("div", { class: "figure-row" });
    for (const t_s of checkpoints) {
      const data = samples.filter((s) => s.t_s === t_s);
      // A domain from 0 that stays readable when every value is 0.
      const top = Math.max(1, ...data.map((s) => Number(s[column])));
      // A robot count with a single run is a dot, not a box.
      const counts = new Map<number, number>();
      for (const sample of data) counts.set(sample.robots, (counts.get(sample.robots) ?? 0) + 1);
      const single = data.filter((s) => counts.get(s.robots) === 1);
      const boxed = data.filter((s) => (counts.get(s.robots) ?? 0) > 1);
      const yLabel = column === "collected" ? "rubbish collected" : "collected per robot";
      const chart = Plot.plot({
        width,
        height: 300,
        marginLeft: 50,
        style: { fontSize: "13px" },
        x: { label: "robots", type: "band", domain: [...counts.keys()].sort((a, b) => a - b) },
        y: { label: yLabel, grid: true, domain: [0, top * 1.05] },
        marks: [
          Plot.boxY(boxed, { x: "robots", y: column, fill: "#9bb7e0", stroke: "#2561b8" }),
          Plot.dot(single, { x: "robots", y: column, fill: "#2561b8", r: 4 }),
        ],
      });
      nameChart(chart, `${title} at ${formatNumber(t_s)} s: boxplots of ${yLabel} per robot count (the table under it has the numbers)`);
      const stats = statistics
        .filter((s) => s.t_s === t_s)
        .sort((a, b) => a.robots - b.robots)
        .map((s) => [s.robots, s[statistic] as BoxStats] as const);
      row.append(
        element(
          "div",
          { class: "boxplot", "data-checkpoint": String(t_s) },
          element("h4", {}, `at ${formatNumber(t_s)} s`),
          chart,
          element("div", { class: "table-box", tabindex: "0", role: "region", "aria-label": `${title} at ${formatNumber(t_s)} s: statistics` }, statisticsTable(stats)),
        ),
      );
    }
    section.append(row);
    root.append(section);
  }
}

function statisticsTable(stats: (readonly [number, BoxStats])[]): HTMLElement {
  const header = element(
    "tr",
    {},
    ...["robots", "n", "min", "q1", "median", "q3", "max", "outliers"].map((h) => element("th", { scope: "col" }, h)),
  );
  const rows = stats.map(([robots, s]) =>
    element(
      "tr",
      { "data-robots": String(robots) },
      element("td", {}, String(robots)),
      ...[s.n, s.min, s.q1, s.median, s.q3, s.max].map((v) => element("td", {}, formatNumber(v))),
      element("td", {}, s.outliers.map((v) => formatNumber(v)).join(", ")),
    ),
  );
  return element("table", { class: "stats" }, header, ...rows);
}

/** Rows of results.csv (one per run and checkpoint). */
export function parseResults(csv: string): Sample[] {
  const lines = csv.trim().split("\n");
  if (lines.length < 2) return [];
  const columns = lines[0].split(",");
  const at = (name: string) => columns.indexOf(name);
  const robots = at("robots"), t = at("t_s"), collected = at("collected"), perRobot = at("collected_per_robot"), run = at("run_id");
  return lines.slice(1).filter(Boolean).map((line) => {
    const cells = line.split(",");
    return {
      run_id: Number(cells[run]),
      robots: Number(cells[robots]),
      t_s: Number(cells[t]),
      collected: Number(cells[collected]),
      collected_per_robot: Number(cells[perRobot]),
    };
  });
}
