// Compare experiments (#/compare/3,7): the paper's figures 4 and 5 for each
// experiment side by side on the same axes and overlaid (one colour per
// experiment, boxes grouped per robot count), the difference in medians against
// the first experiment with a 95 % percentile-bootstrap confidence interval per
// robot count and checkpoint, and rubbish collected over time (median and
// interquartile band across runs at every checkpoint) per experiment.
import * as Plot from "@observablehq/plot";
import { api, ProblemError, type Experiment } from "./api";
import { element, formatNumber } from "./dom";
import { nameChart, parseResults, plotWidth, type Sample } from "./results";

export interface Compared {
  id: number;
  label: string;
  samples: Sample[];
}

/** Resamples of the bootstrap (percentile interval, 95 %). */
export const bootstrapResamples = 1000;
/** At most this many experiments are compared at once. */
export const maxCompared = 8;
const palette = ["#2561b8", "#d1495b", "#2a9d3a", "#e09f00", "#7a2fb8", "#00798c", "#8c564b", "#555"];

/** Parses "3,7" into ids; null when any is not a positive integer or there are too many or too few. */
export function parseCompareIds(text: string | undefined): number[] | null {
  if (!text) return null;
  const ids = text.split(",").map((part) => Number(part.trim()));
  if (ids.length < 2 || ids.length > maxCompared || ids.some((id) => !Number.isSafeInteger(id) || id <= 0)) return null;
  return [...new Set(ids)];
}

export function showCompare(root: HTMLElement, idText: string | undefined): { close(): void } {
  let closed = false;
  root.replaceChildren(element("h2", {}, "Compare experiments"));
  const ids = parseCompareIds(idText);
  if (!idText) {
    root.append(element("p", { id: "compare-help", class: "notice" }, "Tick two or more experiments in the Experiments list and press Compare, or open a link such as #/compare/3,7."));
    return { close: () => (closed = true) };
  }
  if (!ids || ids.length < 2) {
    root.append(
      element(
        "p",
        { id: "compare-error", class: "notice error", role: "alert" },
        `Give 2 to ${maxCompared} experiment ids, e.g. #/compare/3,7 (got "${idText ?? ""}"). Tick experiments in the list and press Compare.`,
      ),
    );
    return { close: () => (closed = true) };
  }
  root.append(element("p", { role: "status" }, "loading…"));
  Promise.all(
    ids.map(async (id) => {
      const [experiment, csv] = await Promise.all([
        api.experiment(id).catch((error) => {
          if (error instanceof ProblemError && error.status === 404) throw new Error(`There is no experiment ${id}: it does not exist or was deleted.`);
          throw error;
        }),
        fetch(api.resultsCsvUrl(id)).then((r) => (r.ok ? r.text() : "")),
      ]);
      return { experiment, samples: parseResults(csv) };
    }),
  )
    .then((loaded) => {
      if (closed) return;
      const compared = loaded.map(({ experiment, samples }) => ({ id: experiment.id, label: label(experiment), samples }));
      const empty = loaded.filter((l) => l.samples.length === 0).map((l) => l.experiment.id);
      root.replaceChildren(element("h2", {}, "Compare experiments"));
      if (empty.length) {
        root.append(element("p", { class: "notice", id: "compare-missing" }, `No results yet for experiment ${empty.join(", ")}: left out below.`));
      }
      const usable = compared.filter((c) => c.samples.length > 0);
      if (usable.length < 2) {
        root.append(element("p", { class: "notice" }, "At least two of these experiments need results to compare."));
        return;
      }
      const ms = renderCompare(root, usable);
      root.dataset.renderMs = String(ms);
    })
    .catch((error) => {
      if (closed) return;
      root.replaceChildren(
        element("h2", {}, "Compare experiments"),
        element("p", { id: "compare-error", class: "notice error", role: "alert" }, error instanceof Error ? error.message : String(error)),
      );
    });
  return { close: () => (closed = true) };
}

function label(experiment: Experiment): string {
  const name = experiment.name && experiment.name !== "experiment" ? experiment.name : experiment.config.scenario;
  return `#${experiment.id} ${name.length > 40 ? name.slice(0, 39) + "…" : name}`;
}

/** Draws the comparison into `root` (appended); returns the time it took in ms. */
export const timing = { boxplots_ms: 0, differences_ms: 0 };

export function renderCompare(root: HTMLElement, experiments: Compared[]): number {
  const start = performance.now();
  const labels = experiments.map((e) => e.label);
  const color = { domain: labels, range: palette.slice(0, labels.length), legend: true };
  const rows = experiments.flatMap((e) => e.samples.map((s) => ({ ...s, experiment: e.label })));
  const checkpoints = [...new Set(rows.map((r) => r.t_s))].sort((a, b) => a - b);
  const counts = [...new Set(rows.map((r) => r.robots))].sort((a, b) => a - b);
  const width = plotWidth(root, 1, 1100);
  root.append(
    element(
      "p",
      { id: "compare-summary" },
      `${experiments.length} experiments: ${experiments.map((e) => `${e.label} (${new Set(e.samples.map((s) => s.run_id)).size} runs)`).join(", ")}. ` +
        `Differences are against ${experiments[0].label}.`,
    ),
  );

  const figures: [string, "collected" | "collected_per_robot", string][] = [
    ["Figure 4: rubbish collected in total", "collected", "rubbish collected"],
    ["Figure 5: rubbish collected per robot", "collected_per_robot", "collected per robot"],
  ];
  // The groups' values, gathered in one pass: (checkpoint, experiment, robots) → values.
  const groups = new Map<string, { collected: number[]; collected_per_robot: number[] }>();
  for (const r of rows) {
    const key = `${r.t_s} ${r.experiment} ${r.robots}`;
    let group = groups.get(key);
    if (!group) groups.set(key, (group = { collected: [], collected_per_robot: [] }));
    group.collected.push(r.collected);
    group.collected_per_robot.push(r.collected_per_robot);
  }
  for (const [title, column, yLabel] of figures) {
    const section = element("section", { class: "figure", "data-figure": column }, element("h3", {}, title));
    for (const t_s of checkpoints) {
      // Each box's statistics once (Plot's boxY would group and sort them again
      // for each of its four marks in each of the two plots).
      const boxes = experiments.flatMap((e) =>
        counts.map((robots) => groups.get(`${t_s} ${e.label} ${robots}`)?.[column]).map((v, i) => (v ? boxStatistics(v, e.label, counts[i]) : null)),
      ).filter((b): b is BoxStatistics => b !== null);
      const outliers = boxes.flatMap((b) => b.outliers.map((value) => ({ experiment: b.experiment, robots: b.robots, value })));
      const top = Math.max(1, ...boxes.map((b) => b.max)) * 1.05;
      const y = { label: yLabel, grid: true, domain: [0, top] };
      const boxMarks = (fx: "robots" | "experiment", x: "robots" | "experiment") => [
        Plot.ruleX(boxes, { fx, x, y1: "low", y2: "high", stroke: "#333" }),
        Plot.barY(boxes, { fx, x, y1: "q1", y2: "q3", fill: "experiment", stroke: "#333", fillOpacity: 0.75 }),
        Plot.tickY(boxes, { fx, x, y: "median", strokeWidth: 2 }),
        Plot.dot(outliers, { fx, x, y: "value", r: 2, stroke: "#333" }),
      ];
      // Overlaid: one group per robot count, one box per experiment in it.
      const overlaid = Plot.plot({
        width,
        height: 320,
        marginLeft: 50,
        style: { fontSize: "13px" },
        color,
        fx: { label: "robots", domain: counts },
        x: { axis: null, domain: labels },
        y,
        marks: boxMarks("robots", "experiment"),
      });
      nameChart(overlaid, `${title} at ${formatNumber(t_s)} s, overlaid: one box per experiment in each robot count`);
      // Side by side: one panel per experiment, the same y axis.
      const sideBySide = Plot.plot({
        width,
        height: 260,
        marginLeft: 50,
        style: { fontSize: "13px" },
        fx: { label: null, domain: labels },
        x: { label: "robots", type: "band", domain: counts },
        y,
        color: { domain: labels, range: palette.slice(0, labels.length) },
        marks: boxMarks("experiment", "robots"),
      });
      nameChart(sideBySide, `${title} at ${formatNumber(t_s)} s, side by side: one panel per experiment on the same axis`);
      section.append(
        element(
          "div",
          { class: "boxplot compare-plot", "data-checkpoint": String(t_s) },
          element("h4", {}, `at ${formatNumber(t_s)} s: overlaid`),
          overlaid,
          element("h4", {}, `at ${formatNumber(t_s)} s: side by side`),
          sideBySide,
        ),
      );
    }
    root.append(section);
  }

  timing.boxplots_ms = performance.now() - start;
  const differencesStart = performance.now();
  // The differences in median against the first experiment.
  const differences = element("section", { class: "figure", id: "compare-differences" }, element("h3", {}, "Difference in medians"));
  differences.append(
    element(
      "p",
      { class: "hint" },
      `Median of each experiment minus the median of ${experiments[0].label}, per robot count and checkpoint, with a 95 % ` +
        `percentile bootstrap confidence interval (${bootstrapResamples} resamples of each experiment's runs, a fixed seed: ` +
        `the same numbers on every load). Per robot it is the total divided by the robot count. "≠" marks an interval without 0.`,
    ),
  );
  const header = element(
    "tr",
    {},
    ...["experiment", "t (s)", "robots", "n", "median", `median of ${experiments[0].label}`, "difference", "95 % CI", "per robot", "CI excludes 0"].map((h) =>
      element("th", { scope: "col" }, h),
    ),
  );
  const tableRows: HTMLElement[] = [header];
  const random = mulberry32(20250101);
  const base = experiments[0];
  // Each group's resampled medians once (the first experiment's serve every pair).
  const resampled = new Map<string, Float64Array>();
  const mediansOf = (experiment: Compared, t_s: number, robots: number, v: number[]) => {
    const key = `${experiment.id} ${t_s} ${robots}`;
    let medians = resampled.get(key);
    if (!medians) resampled.set(key, (medians = bootstrapMedians(v, random)));
    return medians;
  };
  for (const other of experiments.slice(1)) {
    for (const t_s of checkpoints) {
      for (const robots of counts) {
        const a = values(base, t_s, robots), b = values(other, t_s, robots);
        if (a.length === 0 || b.length === 0) continue;
        const d = medianDifference(a, b, mediansOf(base, t_s, robots, a), mediansOf(other, t_s, robots, b));
        const excludesZero = d.low > 0 || d.high < 0;
        tableRows.push(
          element(
            "tr",
            { "data-experiment": String(other.id), "data-robots": String(robots), "data-t": String(t_s), "data-difference": String(d.difference), "data-low": String(d.low), "data-high": String(d.high) },
            element("td", {}, other.label),
            element("td", {}, formatNumber(t_s)),
            element("td", {}, String(robots)),
            element("td", {}, `${b.length} / ${a.length}`),
            element("td", {}, formatNumber(median(b))),
            element("td", {}, formatNumber(median(a))),
            element("td", {}, formatNumber(d.difference)),
            element("td", {}, `${formatNumber(d.low)} to ${formatNumber(d.high)}`),
            element("td", {}, `${formatNumber(d.difference / robots, 3)} (${formatNumber(d.low / robots, 3)} to ${formatNumber(d.high / robots, 3)})`),
            element("td", {}, excludesZero ? "≠" : ""),
          ),
        );
      }
    }
  }
  differences.append(element("div", { class: "table-box", tabindex: "0", role: "region", "aria-label": "Differences in medians" }, element("table", { class: "stats" }, ...tableRows)));
  root.append(differences);
  timing.differences_ms = performance.now() - differencesStart;

  // Collected over time: median and interquartile band across runs, per experiment.
  const overTime = element("section", { class: "figure", id: "compare-over-time" }, element("h3", {}, "Rubbish collected over time"));
  const chosen = element("select", { id: "compare-robots", "aria-label": "Robot count shown over time" }) as HTMLSelectElement;
  for (const robots of counts) chosen.append(element("option", { value: String(robots) }, `${robots} robots`));
  chosen.value = String(counts[counts.length - 1]);
  const holder = element("div", { class: "boxplot" });
  const drawOverTime = () => {
    const robots = Number(chosen.value);
    const band = experiments.flatMap((e) =>
      [0, ...checkpoints].map((t_s) => {
        const v = t_s === 0 ? [0] : values(e, t_s, robots);
        return v.length ? { experiment: e.label, t_s, q1: quantile(v, 0.25), median: median(v), q3: quantile(v, 0.75) } : null;
      }).filter((p) => p !== null),
    );
    const chart = Plot.plot({
      width,
      height: 300,
      marginLeft: 50,
      style: { fontSize: "13px" },
      color,
      x: { label: "simulated time (s)" },
      y: { label: "rubbish collected", grid: true },
      marks: [
        Plot.areaY(band, { x: "t_s", y1: "q1", y2: "q3", fill: "experiment", fillOpacity: 0.18 }),
        Plot.lineY(band, { x: "t_s", y: "median", stroke: "experiment", strokeWidth: 2, marker: "circle" }),
      ],
    });
    nameChart(chart, `Rubbish collected over time with ${robots} robots: median line and interquartile band per experiment`);
    holder.replaceChildren(chart);
    holder.dataset.points = String(band.length);
  };
  chosen.addEventListener("change", drawOverTime);
  drawOverTime();
  overTime.append(
    element("p", { class: "hint" }, "At every checkpoint the experiments recorded (submit with more checkpoints_s for a denser line); 0 at t = 0."),
    element("label", {}, "robots ", chosen),
    holder,
  );
  root.append(overTime);
  return performance.now() - start;
}

interface BoxStatistics {
  experiment: string;
  robots: number;
  q1: number;
  median: number;
  q3: number;
  /** The whiskers: the most extreme values within 1.5 IQR of the box (as Plot's boxY). */
  low: number;
  high: number;
  max: number;
  outliers: number[];
}

function boxStatistics(values: number[], experiment: string, robots: number): BoxStatistics {
  const sorted = Float64Array.from(values).sort();
  const q1 = sortedQuantile(sorted, 0.25), q3 = sortedQuantile(sorted, 0.75), iqr = q3 - q1;
  const lowFence = q1 - 1.5 * iqr, highFence = q3 + 1.5 * iqr;
  let low = Infinity, high = -Infinity;
  const outliers: number[] = [];
  for (const v of sorted) {
    if (v < lowFence || v > highFence) outliers.push(v);
    else (low = Math.min(low, v)), (high = Math.max(high, v));
  }
  return { experiment, robots, q1, median: sortedQuantile(sorted, 0.5), q3, low, high, max: sorted[sorted.length - 1], outliers };
}

function values(experiment: Compared, t_s: number, robots: number): number[] {
  const out: number[] = [];
  for (const s of experiment.samples) if (s.t_s === t_s && s.robots === robots) out.push(s.collected);
  return out;
}

/** R-7 quantile (as the server's statistics and Observable Plot use). */
export function quantile(values: ArrayLike<number>, p: number): number {
  const sorted = Array.from(values).sort((a, b) => a - b);
  return sortedQuantile(sorted, p);
}

function sortedQuantile(sorted: ArrayLike<number>, p: number): number {
  const h = (sorted.length - 1) * p;
  const low = Math.floor(h);
  const high = Math.min(sorted.length - 1, low + 1);
  return sorted[low] + (h - low) * (sorted[high] - sorted[low]);
}

export function median(values: ArrayLike<number>): number {
  return quantile(values, 0.5);
}

/** The medians of `resamples` bootstrap resamples (with replacement) of `values`. */
export function bootstrapMedians(values: number[], random: () => number, resamples = bootstrapResamples): Float64Array {
  const sorted = Float64Array.from(values).sort();
  const counts = new Uint32Array(values.length);
  const medians = new Float64Array(resamples);
  for (let i = 0; i < resamples; ++i) medians[i] = resampledMedian(sorted, counts, random);
  return medians;
}

/**
 * median(b) − median(a) and its 95 % percentile bootstrap interval, from the
 * resampled medians of each (independent resamples of the two experiments).
 */
export function medianDifference(a: number[], b: number[], mediansA: Float64Array, mediansB: Float64Array): { difference: number; low: number; high: number } {
  const diffs = new Float64Array(Math.min(mediansA.length, mediansB.length));
  for (let i = 0; i < diffs.length; ++i) diffs[i] = mediansB[i] - mediansA[i];
  diffs.sort();
  return { difference: median(b) - median(a), low: sortedQuantile(diffs, 0.025), high: sortedQuantile(diffs, 0.975) };
}

// The median of one resample (with replacement) of `sorted`, without sorting it:
// how often each value is drawn, then the middle order statistics by walking the counts.
function resampledMedian(sorted: Float64Array, counts: Uint32Array, random: () => number): number {
  const n = sorted.length;
  counts.fill(0);
  // Two draws from each random number (16 bits each: for n runs the bias is
  // under n / 65536 of a draw).
  for (let j = 0; j < n; j += 2) {
    const bits = (random() * 4294967296) >>> 0;
    ++counts[((bits & 0xffff) * n) >>> 16];
    if (j + 1 < n) ++counts[((bits >>> 16) * n) >>> 16];
  }
  const h = (n - 1) * 0.5, lowRank = Math.floor(h), highRank = Math.min(n - 1, lowRank + 1);
  let seen = 0, low = NaN;
  for (let k = 0; k < n; ++k) {
    seen += counts[k];
    if (Number.isNaN(low) && seen > lowRank) low = sorted[k];
    if (seen > highRank) return low + (h - lowRank) * (sorted[k] - low);
  }
  return low;
}

/** A small seeded generator (mulberry32): the intervals are the same on every load. */
export function mulberry32(seed: number): () => number {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/**
 * The compare view's cost with synthetic results (for the browser tests):
 * `experiments` × `counts` robot counts × `runs` runs at two checkpoints.
 */
export function benchmarkCompare(experiments = 4, counts = 7, runs = 30, keep = false): { ms: number; rows: number; boxplots_ms: number; differences_ms: number } {
  document.getElementById("bench-compare")?.remove();
  const holder = element("div", { id: "bench-compare" });
  document.body.append(holder);
  const random = mulberry32(7);
  const compared: Compared[] = Array.from({ length: experiments }, (_, e) => ({
    id: e + 1,
    label: `#${e + 1} synthetic`,
    samples: Array.from({ length: counts }, (_, c) => c + 1).flatMap((robots) =>
      Array.from({ length: runs }, (_, run) =>
        [300, 1200].map((t_s) => {
          const collected = Math.round(Math.min(20, (robots * t_s) / 400 + e + random() * 4));
          return { run_id: e * 10000 + robots * 100 + run, robots, t_s, collected, collected_per_robot: collected / robots };
        }),
      ).flat(),
    ),
  }));
  const start = performance.now();
  renderCompare(holder, compared);
  void holder.getBoundingClientRect().height; // and its layout
  const ms = performance.now() - start;
  const rows = compared.reduce((n, c) => n + c.samples.length, 0);
  if (!keep) holder.remove();
  return { ms, rows, ...timing };
}
