// Results of an experiment, as the paper's figures 4 and 5: boxplots (Observable
// Plot, Tukey outliers shown) of rubbish collected against robot count at each
// checkpoint, in total and per robot, with the server's statistics in a table
// under each.
import * as Plot from "@observablehq/plot";
import { api, type BoxStats, type Statistic } from "./api";
import { element, formatNumber } from "./dom";

interface Sample {
  robots: number;
  t_s: number;
  collected: number;
  collected_per_robot: number;
}

export async function showResults(root: HTMLElement, experimentId: number): Promise<void> {
  root.replaceChildren(element("h2", {}, `Results of experiment ${experimentId}`), element("p", {}, "loading…"));
  const [experiment, csv] = await Promise.all([
    api.experiment(experimentId),
    fetch(api.resultsCsvUrl(experimentId)).then((r) => r.text()),
  ]);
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
    root.append(element("p", {}, "No run has finished yet."));
    return;
  }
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
      const chart = Plot.plot({
        title: `at ${formatNumber(t_s)} s`,
        width: 420,
        height: 300,
        marginLeft: 50,
        x: { label: "robots", type: "band" },
        y: { label: column === "collected" ? "rubbish collected" : "collected per robot", grid: true, domain: [0, top * 1.05] },
        marks: [Plot.boxY(data, { x: "robots", y: column, fill: "#9bb7e0", stroke: "#2561b8" })],
      });
      const stats = statistics
        .filter((s) => s.t_s === t_s)
        .sort((a, b) => a.robots - b.robots)
        .map((s) => [s.robots, s[statistic] as BoxStats] as const);
      row.append(
        element("div", { class: "boxplot", "data-checkpoint": String(t_s) }, chart, statisticsTable(stats)),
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
    ...["robots", "n", "min", "q1", "median", "q3", "max", "outliers"].map((h) => element("th", {}, h)),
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
  const columns = lines[0].split(",");
  const at = (name: string) => columns.indexOf(name);
  const robots = at("robots"), t = at("t_s"), collected = at("collected"), perRobot = at("collected_per_robot");
  return lines.slice(1).filter(Boolean).map((line) => {
    const cells = line.split(",");
    return {
      robots: Number(cells[robots]),
      t_s: Number(cells[t]),
      collected: Number(cells[collected]),
      collected_per_robot: Number(cells[perRobot]),
    };
  });
}
