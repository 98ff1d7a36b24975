// The run view: live over the WebSocket (docs/live.md) while a run is queued or
// running, replay from its stored trace once finished. Play, pause, speed, a time
// slider (replay), follow-a-robot, and the hormone charts.
import { api, ProblemError, token, type FrameMessage, type RobotFrame, type Trace, type WorldMessage } from "./api";
import { ArenaRenderer, type View } from "./arena";
import { HormoneCharts } from "./hormones";
import { MotionSmoother } from "./motion";
import { element, formatSeconds } from "./dom";

export interface LiveHandle {
  close(): void;
}

/**
 * What the open run view has cost since it opened (for the browser tests, which
 * report it): frame messages received and their bytes, the time spent parsing
 * them and handling them (charts, labels), and the canvas draws and their time.
 */
export const liveStats = {
  frames_received: 0,
  frame_bytes: 0,
  parse_ms: 0,
  handle_ms: 0,
  draws: 0,
  draw_ms: 0,
};

/** Opens a WebSocket to /ws next to the page, with the token when one is set. */
export function openLiveSocket(): WebSocket {
  const url = new URL("ws", window.location.href);
  url.protocol = window.location.protocol === "https:" ? "wss:" : "ws:";
  url.hash = "";
  if (token()) url.searchParams.set("token", token());
  return new WebSocket(url);
}

/** Renders run `runId` into `root`; returns a handle that stops it. */
export function showRun(root: HTMLElement, runId: number): LiveHandle {
  root.replaceChildren();
  const title = element("h2", {}, `Run ${runId}`);
  const state = element("span", { id: "run-state", class: "badge" }, "loading");
  const playButton = element("button", { id: "play", type: "button" }, "Pause") as HTMLButtonElement;
  const speedSelect = element("select", { id: "replay-speed", title: "Replay speed (× the recorded time)" }) as HTMLSelectElement;
  for (const speed of [0.5, 1, 2, 4, 8, 16, 32, 64]) {
    speedSelect.append(element("option", { value: String(speed) }, `${speed}×`));
  }
  speedSelect.value = "4";
  const followInput = element("input", {
    id: "follow-robot",
    type: "number",
    min: "0",
    placeholder: "robot",
    title: "Robot to select (click one on the arena too)",
  }) as HTMLInputElement;
  const followCheck = element("input", { id: "follow", type: "checkbox" }) as HTMLInputElement;
  const slider = element("input", { id: "time-slider", type: "range", min: "0", max: "0", step: "0.1", value: "0", disabled: "" }) as HTMLInputElement;
  const timeLabel = element("span", { id: "frame-time", class: "mono" }, "t = –");
  const collectedLabel = element("span", { id: "collected", class: "mono" }, "");
  const canvas = element("canvas", { id: "arena", width: "720", height: "720" }) as HTMLCanvasElement;
  const robotChart = element("div", { id: "hormones-robot", class: "chart" });
  const meanChart = element("div", { id: "hormones-mean", class: "chart" });
  const eventsList = element("ol", { id: "events", class: "events" });
  const robotInfo = element("div", { id: "robot-info", class: "mono" });

  root.append(
    element("div", { class: "run-header" }, title, state),
    element(
      "div",
      { class: "controls" },
      playButton,
      element("label", {}, "speed ", speedSelect),
      element("label", {}, "robot ", followInput),
      element("label", {}, followCheck, " follow"),
      slider,
      timeLabel,
      collectedLabel,
    ),
    element(
      "div",
      { class: "run-body" },
      element("div", { class: "arena-box" }, canvas),
      element("div", { class: "side" }, robotInfo, robotChart, meanChart, element("h3", {}, "Events"), eventsList),
    ),
  );

  const renderer = new ArenaRenderer(canvas);
  const charts = new HormoneCharts(robotChart, meanChart);
  const view: View = { followRobot: null, selectedRobot: 0, zoom: 3 };
  let world: WorldMessage | null = null;
  let frame: FrameMessage | null = null;
  let paused = false;
  let closed = false;
  let drawPending = false;
  let replay: Replay | null = null;
  let socket: WebSocket | null = null;
  canvas.dataset.frames = "0";
  for (const key of Object.keys(liveStats) as (keyof typeof liveStats)[]) liveStats[key] = 0;

  // Live frames glide (motion.ts); replayed ones are drawn as they are.
  const motion = new MotionSmoother();
  let live = false;
  let drawn: FrameMessage | null = null;

  const requestDraw = () => {
    if (drawPending || closed) return;
    drawPending = true;
    requestAnimationFrame((now) => {
      drawPending = false;
      if (!world) return;
      let moving = false;
      drawn = frame;
      if (live && frame) ({ frame: drawn, moving } = motion.at(now));
      const drawStart = performance.now();
      renderer.draw(world, drawn, view);
      liveStats.draw_ms += performance.now() - drawStart;
      ++liveStats.draws;
      // What the drawn frame marks, for the browser tests.
      let beacons = 0, crashed = 0;
      for (const r of drawn?.robots ?? []) beacons += Number(r.beacon), crashed += Number(r.crashed);
      canvas.dataset.beacons = String(beacons);
      canvas.dataset.crashed = String(crashed);
      canvas.dataset.frames = String(Number(canvas.dataset.frames) + 1);
      if (moving && !paused) requestDraw();
    });
  };

  const showFrame = (next: FrameMessage) => {
    frame = next;
    if (live) motion.push(next, performance.now());
    timeLabel.textContent = `t = ${next.t_s.toFixed(1)} s`;
    timeLabel.dataset.t = String(next.t_s);
    collectedLabel.textContent = `collected ${next.collected}`;
    charts.push(next);
    const selected = next.robots.find((r) => r.id === view.selectedRobot);
    robotInfo.textContent = selected ? describeRobot(selected) : "";
    requestDraw();
  };

  const setWorld = (next: WorldMessage) => {
    world = next;
    followInput.max = String(Math.max(0, next.robots - 1));
    followInput.value = String(view.selectedRobot ?? 0);
    charts.reset(next.glands ?? [], view.selectedRobot);
    requestDraw();
  };

  const addEvent = (text: string) => {
    eventsList.prepend(element("li", {}, text));
    while (eventsList.children.length > 30) eventsList.lastElementChild?.remove();
  };

  playButton.addEventListener("click", () => {
    paused = !paused;
    playButton.textContent = paused ? "Play" : "Pause";
    replay?.setPaused(paused);
  });
  speedSelect.addEventListener("change", () => replay?.setSpeed(Number(speedSelect.value)));
  const select = (robot: number | null) => {
    view.selectedRobot = robot;
    if (view.followRobot !== null || followCheck.checked) view.followRobot = robot;
    if (robot !== null) followInput.value = String(robot);
    charts.selectRobot(robot);
    requestDraw();
  };
  followInput.addEventListener("change", () => select(followInput.value === "" ? null : Number(followInput.value)));
  followCheck.addEventListener("change", () => {
    view.followRobot = followCheck.checked ? view.selectedRobot : null;
    requestDraw();
  });
  canvas.addEventListener("click", (event) => {
    const bounds = canvas.getBoundingClientRect();
    const picked = renderer.pick(
      drawn,
      ((event.clientX - bounds.left) * canvas.width) / bounds.width,
      ((event.clientY - bounds.top) * canvas.height) / bounds.height,
    );
    if (picked !== null) select(picked);
  });
  slider.addEventListener("input", () => replay?.seek(Number(slider.value)));

  const startReplay = async () => {
    live = false;
    state.textContent = "loading trace";
    // A run that just ended may still be committing its results: retry briefly.
    const [storedWorld, trace] = await retry(() => Promise.all([api.world(runId), api.trace(runId)]));
    if (closed) return;
    storedWorld.glands = storedWorld.glands ?? trace.gland_names;
    setWorld(storedWorld);
    const frames = framesFromTrace(trace);
    if (frames.length === 0) {
      state.textContent = "finished (no trace recorded: submit with trace_interval_s > 0 to replay)";
      return;
    }
    state.textContent = "replay";
    root.dataset.mode = "replay";
    slider.disabled = false;
    slider.max = String(frames[frames.length - 1].t_s);
    replay = new Replay(frames, Number(speedSelect.value), (next) => {
      slider.value = String(next.t_s);
      showFrame(next);
    });
    replay.setPaused(paused);
  };

  const startLive = () => {
    live = true;
    root.dataset.mode = "live";
    socket = openLiveSocket();
    socket.addEventListener("open", () => socket?.send(JSON.stringify({ type: "subscribe", run: runId })));
    socket.addEventListener("message", (event) => {
      const text = String(event.data);
      const parseStart = performance.now();
      const message = JSON.parse(text);
      const parsed = performance.now();
      if (message.type === "frame") {
        ++liveStats.frames_received;
        liveStats.frame_bytes += text.length;
        liveStats.parse_ms += parsed - parseStart;
      }
      switch (message.type) {
        case "world":
          setWorld(message as WorldMessage);
          state.textContent = "live";
          break;
        case "frame":
          if (!paused) showFrame(message as FrameMessage);
          liveStats.handle_ms += performance.now() - parsed;
          break;
        case "event":
          addEvent(`${formatSeconds(message.t_s)} robot ${message.robot} ${message.kind}${message.success ? "" : " (failed)"}`);
          break;
        case "status":
          if (message.finished) {
            state.textContent = message.status;
            root.dataset.finished = "true";
            socket?.close();
            // Once stored, the run can be replayed from its trace.
            void startReplay().catch((error) => (state.textContent = String(error)));
          } else if (message.status === "queued") {
            state.textContent = "queued: waiting for a worker";
          } else if (!world) {
            state.textContent = message.status;
          }
          break;
        case "error":
          state.textContent = `error: ${message.message}`;
          break;
      }
    });
    socket.addEventListener("close", () => {
      if (!root.dataset.finished && !closed) state.textContent = "disconnected";
    });
  };

  api
    .run(runId)
    .then((run) => {
      if (closed) return;
      if (["succeeded", "failed", "cancelled"].includes(run.status)) return startReplay();
      startLive();
    })
    .catch((error) => (state.textContent = String(error)));

  return {
    close() {
      closed = true;
      socket?.close();
      replay?.stop();
    },
  };
}

async function retry<T>(attempt: () => Promise<T>, tries = 40, delay_ms = 250): Promise<T> {
  for (let i = 1; ; ++i) {
    try {
      return await attempt();
    } catch (error) {
      if (i >= tries || !(error instanceof ProblemError) || error.status !== 404) throw error;
      await new Promise((resolve) => setTimeout(resolve, delay_ms));
    }
  }
}

function describeRobot(robot: RobotFrame): string {
  const hormones = Object.entries(robot.hormones)
    .map(([gland, value]) => `${gland} ${value.toFixed(2)}`)
    .join(", ");
  return (
    `robot ${robot.id}: ${robot.behaviour}, battery ${(robot.battery * 100).toFixed(0)}%` +
    `${robot.carrying ? ", carrying" : ""}${robot.beacon ? ", beacon" : ""}${robot.crashed ? ", CRASHED" : ""}` +
    (hormones ? ` — ${hormones}` : "")
  );
}

/** Groups trace rows (one per robot per sample) into frames. */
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

/** Plays frames at `speed` × their recorded time; seek jumps anywhere. */
class Replay {
  private cursor_s = 0;
  private shown = -1;
  private paused = false;
  private lastWall = performance.now();
  private timer: number;

  constructor(
    private readonly frames: FrameMessage[],
    private speed: number,
    private readonly show: (frame: FrameMessage) => void,
  ) {
    this.cursor_s = frames[0].t_s;
    this.timer = window.setInterval(() => this.tick(), 40);
    this.emit();
  }

  setSpeed(speed: number): void {
    this.speed = speed;
  }

  setPaused(paused: boolean): void {
    this.paused = paused;
    this.lastWall = performance.now();
  }

  seek(t_s: number): void {
    this.cursor_s = t_s;
    this.emit();
  }

  stop(): void {
    window.clearInterval(this.timer);
  }

  private tick(): void {
    const now = performance.now();
    const dt = (now - this.lastWall) / 1000;
    this.lastWall = now;
    if (this.paused) return;
    const end = this.frames[this.frames.length - 1].t_s;
    if (this.cursor_s >= end) return;
    this.cursor_s = Math.min(end, this.cursor_s + dt * this.speed);
    this.emit();
  }

  // Shows the last frame at or before the cursor.
  private emit(): void {
    let low = 0, high = this.frames.length - 1;
    while (low < high) {
      const mid = (low + high + 1) >> 1;
      if (this.frames[mid].t_s <= this.cursor_s) low = mid;
      else high = mid - 1;
    }
    if (low === this.shown) return;
    this.shown = low;
    this.show(this.frames[low]);
  }
}
