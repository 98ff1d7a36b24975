// Streaming line charts (uPlot) of every gland's hormone concentration: one for
// the selected robot, one for the swarm mean. Keeps a bounded window of points.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { FrameMessage } from "./api";

const palette = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];
const maxPoints = 3000;

class StreamChart {
  private readonly plot: uPlot;
  private readonly columns: (number | null)[][];

  constructor(
    readonly container: HTMLElement,
    title: string,
    glands: string[],
  ) {
    container.replaceChildren();
    this.columns = [[], ...glands.map(() => [])];
    this.plot = new uPlot(
      {
        title,
        width: Math.max(300, container.clientWidth || 480),
        height: 200,
        scales: { x: { time: false } },
        axes: [{ label: "t (s)" }, { label: "concentration" }],
        series: [
          { label: "t_s" },
          ...glands.map((name, i) => ({ label: name, stroke: palette[i % palette.length], width: 1.5 })),
        ],
      },
      this.columns as uPlot.AlignedData,
      container,
    );
    container.dataset.points = "0";
  }

  /** A point at `t_s`; `gap` breaks the line before it (a replay that jumped). */
  push(t_s: number, values: number[], gap = false): void {
    const x = this.columns[0] as number[];
    // Going back in time (replay seek or step): drop what lies from there on.
    if (x.length > 0 && t_s <= x[x.length - 1]) {
      let keep = x.length;
      while (keep > 0 && x[keep - 1] >= t_s) --keep;
      for (const column of this.columns) column.length = keep;
    } else if (gap && x.length > 0) {
      // uPlot leaves a gap at a null (spanGaps is off).
      x.push((x[x.length - 1] + t_s) / 2);
      for (let i = 1; i < this.columns.length; ++i) (this.columns[i] as (number | null)[]).push(null);
      this.container.dataset.gaps = String(Number(this.container.dataset.gaps ?? 0) + 1);
    }
    x.push(t_s);
    values.forEach((value, i) => this.columns[i + 1].push(value));
    if (x.length > maxPoints) for (const column of this.columns) column.splice(0, x.length - maxPoints);
    this.plot.setData(this.columns as uPlot.AlignedData);
    this.updateLegend();
    this.container.dataset.points = String(x.length);
  }

  // The legend shows the newest values unless the pointer is over the chart; at
  // most 4 times a second (a live stream pushes up to 20 points a second), the
  // last push always shown.
  private legendAt = 0;
  private legendTimer = 0;
  private updateLegend(): void {
    const now = performance.now();
    if (now - this.legendAt < 250) {
      if (!this.legendTimer) this.legendTimer = window.setTimeout(() => ((this.legendTimer = 0), this.updateLegend()), 250);
      return;
    }
    this.legendAt = now;
    const last = this.columns[0].length - 1;
    if (last >= 0 && (this.plot.cursor.left ?? -1) < 0) this.plot.setLegend({ idx: last });
  }

  clear(): void {
    for (const column of this.columns) column.length = 0;
    this.plot.setData(this.columns as uPlot.AlignedData);
    this.container.dataset.points = "0";
  }

  destroy(): void {
    window.clearTimeout(this.legendTimer);
    this.plot.destroy();
  }
}

export class HormoneCharts {
  private robotChart: StreamChart | null = null;
  private meanChart: StreamChart | null = null;
  private glands: string[] = [];
  private robot: number | null = null;

  constructor(
    private readonly robotContainer: HTMLElement,
    private readonly meanContainer: HTMLElement,
  ) {}

  /** Starts over for a run with these glands, charting `robot`. */
  reset(glands: string[], robot: number | null): void {
    this.robotChart?.destroy();
    this.meanChart?.destroy();
    this.glands = glands;
    this.robot = robot;
    this.robotChart = new StreamChart(this.robotContainer, this.robotTitle(), glands);
    this.meanChart = new StreamChart(this.meanContainer, "Swarm mean", glands);
  }

  selectRobot(robot: number | null): void {
    if (robot === this.robot) return;
    this.robot = robot;
    this.robotChart?.destroy();
    this.robotChart = new StreamChart(this.robotContainer, this.robotTitle(), this.glands);
  }

  push(frame: FrameMessage, gap = false): void {
    if (!this.meanChart || frame.robots.length === 0) return;
    const sums = this.glands.map(() => 0);
    for (const robot of frame.robots) {
      this.glands.forEach((gland, i) => (sums[i] += robot.hormones[gland] ?? 0));
    }
    this.meanChart.push(
      frame.t_s,
      sums.map((sum) => sum / frame.robots.length),
      gap,
    );
    const robot = frame.robots.find((r) => r.id === this.robot);
    if (robot) this.robotChart?.push(frame.t_s, this.glands.map((gland) => robot.hormones[gland] ?? 0), gap);
  }

  private robotTitle(): string {
    return this.robot === null ? "Robot (none selected)" : `Robot ${this.robot}`;
  }
}
