// A stored run as frames that agree with the run: the trace gives poses and
// flags at its sample times; the stored events (pickup, drop, crash, ...) give
// what happened between them. Walking both in time order rebuilds, for each
// sample, the rubbish still on the floor and the rubbish collected, as the
// simulator had them (sim/src/world.cpp: a pickup takes the free piece nearest
// the gripper; a drop inside a bin zone collects the carried piece, anywhere
// else it falls to the floor where the robot is).
import type { FrameMessage, Point, RobotFrame, Trace, WorldMessage } from "./api";

export interface RunEvent {
  t_s: number;
  robot: number;
  kind: string;
  success: boolean;
}

/** Groups trace rows (one per robot per sample) into frames, sorted by time. */
export function framesFromTrace(trace: Trace): FrameMessage[] {
  const column = (name: string) => trace.columns.indexOf(name);
  const t = column("t_s"), id = column("robot"), x = column("x_m"), y = column("y_m");
  const theta = column("theta_rad"), battery = column("battery"), carrying = column("carrying");
  const beacon = column("beacon"), crashed = column("crashed"), behaviour = column("behaviour");
  const flag = (row: Trace["rows"][number], index: number) => index >= 0 && (row[index] === true || row[index] === 1);
  const glands = trace.gland_names.map((name) => [name, column(`c_${name}`)] as const);
  const frames: FrameMessage[] = [];
  let current: FrameMessage | null = null;
  for (const row of trace.rows) {
    const t_s = Number(row[t]);
    if (!current || current.t_s !== t_s) {
      current = { t_s, collected: 0, robots: [] };
      frames.push(current);
    }
    const hormones: Record<string, number> = {};
    for (const [name, index] of glands) hormones[name] = Number(row[index]);
    current.robots.push({
      id: Number(row[id]),
      x: Number(row[x]),
      y: Number(row[y]),
      theta: Number(row[theta]),
      battery: Number(row[battery]),
      carrying: flag(row, carrying),
      behaviour: String(row[behaviour] ?? ""),
      beacon: flag(row, beacon),
      // As live: marked when a crash stopped it or its battery is empty.
      crashed: flag(row, crashed) || Number(row[battery]) <= 0,
      hormones,
    });
  }
  frames.sort((a, b) => a.t_s - b.t_s);
  return frames;
}

/**
 * Sets each frame's `collected` and `rubbish` (on the floor) from the events up
 * to its time. `events` must be sorted by time. Frames share one rubbish array
 * while nothing moved in between.
 */
export function applyEvents(world: WorldMessage, frames: FrameMessage[], events: RunEvent[]): void {
  const floor: Point[] = world.rubbish.map((p) => [p[0], p[1]]);
  const carrying = new Set<number>();
  let collected = 0;
  let snapshot: Point[] = floor.slice();
  let changed = false;
  let next = 0;
  for (let f = 0; f < frames.length; ++f) {
    const frame = frames[f];
    for (; next < events.length && events[next].t_s <= frame.t_s; ++next) {
      const event = events[next];
      if (event.kind === "pickup" && event.success) {
        const [x, y] = poseAt(frames, f, event.robot, event.t_s);
        let best = -1, bestDistance = Infinity;
        for (let i = 0; i < floor.length; ++i) {
          const distance = (floor[i][0] - x) ** 2 + (floor[i][1] - y) ** 2;
          if (distance < bestDistance) [best, bestDistance] = [i, distance];
        }
        if (best >= 0) {
          carrying.add(event.robot);
          floor.splice(best, 1);
          changed = true;
        }
      } else if (event.kind === "drop" && carrying.has(event.robot)) {
        carrying.delete(event.robot);
        if (event.success) {
          ++collected;
        } else {
          const [x, y] = poseAt(frames, f, event.robot, event.t_s);
          floor.push([x, y]);
          changed = true;
        }
      }
    }
    if (changed) {
      snapshot = floor.slice();
      changed = false;
    }
    frame.collected = collected;
    frame.rubbish = snapshot;
  }
}

// A robot's position at `t_s`, between the samples frames[f-1] and frames[f].
function poseAt(frames: FrameMessage[], f: number, robot: number, t_s: number): Point {
  const after = findRobot(frames[f], robot);
  const before = f > 0 ? findRobot(frames[f - 1], robot) : undefined;
  if (!after) return before ? [before.x, before.y] : [NaN, NaN];
  if (!before) return [after.x, after.y];
  const t0 = frames[f - 1].t_s, t1 = frames[f].t_s;
  const w = t1 > t0 ? Math.min(1, Math.max(0, (t_s - t0) / (t1 - t0))) : 1;
  return [before.x + (after.x - before.x) * w, before.y + (after.y - before.y) * w];
}

function findRobot(frame: FrameMessage, robot: number): RobotFrame | undefined {
  const byIndex = frame.robots[robot];
  return byIndex && byIndex.id === robot ? byIndex : frame.robots.find((r) => r.id === robot);
}

/** How many of the sorted `events` happened at or before `t_s`. */
export function eventsUpTo(events: RunEvent[], t_s: number): number {
  let low = 0, high = events.length;
  while (low < high) {
    const mid = (low + high) >> 1;
    if (events[mid].t_s <= t_s) low = mid + 1;
    else high = mid;
  }
  return low;
}

export function describeEvent(event: RunEvent): string {
  const failed = event.success ? "" : " (failed)";
  const words: Record<string, string> = {
    pickup: "picked up rubbish",
    drop: event.success ? "dropped rubbish in the bin" : "dropped",
    dock: "docked at a charger",
    undock: "left the charger",
    crash: "crashed",
    battery_empty: "ran out of battery",
  };
  return `${event.t_s.toFixed(1)} s robot ${event.robot} ${words[event.kind] ?? event.kind}${failed}`;
}
