// Smooth motion between live frames. The stream carries at most one frame per
// simulator tick (10 Hz of simulated time: 10 frames/s at 1×, fewer when the run
// falls behind), so drawing only what arrives moves 1000 robots in visible steps.
// Each new frame instead becomes a target: robots glide from where they were drawn
// to its poses over the time frames have been arriving apart, and the canvas is
// redrawn every animation frame until they get there. What a robot is (carrying,
// beacon, battery, behaviour, crashed) switches at once; only x, y and theta glide.
import type { FrameMessage, RobotFrame } from "./api";

/** Longest glide (ms): beyond it a late frame is reached at once, not crept to. */
const maxGlideMs = 250;

export class MotionSmoother {
  private target: FrameMessage | null = null;
  private shown: FrameMessage | null = null;
  private fromX = new Float64Array(0);
  private fromY = new Float64Array(0);
  private fromTheta = new Float64Array(0);
  private start = 0;
  private glideMs = 0;
  private lastArrival = -1;
  private gapMs = 100;

  /** A frame from the stream, received at `now` (performance.now()). */
  push(frame: FrameMessage, now: number): void {
    const robots = frame.robots;
    const n = robots.length;
    this.at(now); // where the robots are drawn now is where they glide from
    const previous = this.shown;
    const glides = previous !== null && previous.robots.length === n && robots.every((r, i) => r.id === previous.robots[i].id);
    if (this.fromX.length !== n) {
      this.fromX = new Float64Array(n);
      this.fromY = new Float64Array(n);
      this.fromTheta = new Float64Array(n);
    }
    for (let i = 0; i < n; ++i) {
      const from = glides ? previous.robots[i] : robots[i];
      this.fromX[i] = from.x;
      this.fromY[i] = from.y;
      this.fromTheta[i] = from.theta;
    }
    // The glide lasts as long as frames have been arriving apart (smoothed).
    if (this.lastArrival >= 0) this.gapMs = 0.7 * this.gapMs + 0.3 * (now - this.lastArrival);
    this.lastArrival = now;
    this.glideMs = glides ? Math.min(maxGlideMs, this.gapMs) : 0;
    this.start = now;
    this.target = frame;
    // The drawn robots are copies (x, y, theta glide); the same robots as
    // before reuse their copies, so a 1000-robot stream allocates none per frame.
    const copies = glides ? previous.robots : robots.map((r): RobotFrame => ({ ...r }));
    if (glides) for (let i = 0; i < n; ++i) Object.assign(copies[i], robots[i]);
    this.shown = { ...frame, robots: copies };
    this.place(glides ? 0 : 1);
  }

  /** Forgets what was drawn: the next frame is placed at once (after a pause or a step). */
  reset(): void {
    this.target = null;
    this.shown = null;
    this.lastArrival = -1;
  }

  /** The frame to draw at `now` and whether the robots are still gliding. */
  at(now: number): { frame: FrameMessage | null; moving: boolean } {
    if (!this.shown) return { frame: null, moving: false };
    // (An animation frame's time can be a little before the frame's arrival.)
    const progress = this.glideMs > 0 ? Math.min(1, Math.max(0, (now - this.start) / this.glideMs)) : 1;
    this.place(progress);
    return { frame: this.shown, moving: progress < 1 };
  }

  private place(progress: number): void {
    if (!this.target || !this.shown) return;
    const to = this.target.robots;
    const drawn = this.shown.robots;
    for (let i = 0; i < to.length; ++i) {
      const x0 = this.fromX[i], y0 = this.fromY[i], theta0 = this.fromTheta[i];
      // The shorter way round.
      let turn = to[i].theta - theta0;
      turn -= 2 * Math.PI * Math.round(turn / (2 * Math.PI));
      drawn[i].x = x0 + (to[i].x - x0) * progress;
      drawn[i].y = y0 + (to[i].y - y0) * progress;
      drawn[i].theta = theta0 + turn * progress;
    }
  }
}
