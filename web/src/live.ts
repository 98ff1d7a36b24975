// The run view: live over the WebSocket (docs/live.md) while a run is queued or
// running, replay from its stored trace and events once finished. A view you
// control (wheel zoom, drag pan, fit, follow), play/pause, step, speed (live: the
// run's own pacing; replay: × the recorded time), a time slider (replay),
// keyboard shortcuts with a help overlay, a legend, the selected robot's
// inspector, the hormone charts and the events up to the time shown. Every state
// of a run (queued, running, succeeded, failed, cancelled, deleted or unknown)
// gets a message, and nothing polls once the page is left.
import { api, ProblemError, token, type FrameMessage, type RunDetail, type WorldMessage } from "./api";
import { ArenaRenderer, legendEntries, type View } from "./arena";
import { HormoneCharts } from "./hormones";
import { MotionSmoother } from "./motion";
import { applyEvents, describeEvent, eventsUpTo, framesFromTrace, type RunEvent } from "./replay";
import { element } from "./dom";

export interface LiveHandle {
  close(): void;
}

/**
 * What the open run view has cost since it opened (for the browser tests, which
 * report it): frame messages received and their bytes, the time spent parsing
 * them and handling them (charts, labels), and the canvas draws and their time;
 * the requests the view made (to show that a missing run is not polled).
 */
export const liveStats = {
  frames_received: 0,
  frame_bytes: 0,
  parse_ms: 0,
  handle_ms: 0,
  draws: 0,
  draw_ms: 0,
  requests: 0,
};

/** Live speeds the server accepts (docs/live.md, `set_speed`). */
export const liveSpeeds = [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64];
const replaySpeeds = [0.5, 1, 2, 4, 8, 16, 32, 64];
const maxZoom = 40;
const minZoom = 0.5;
/** Frames kept while a live view is paused, to step back through. */
const maxBufferedFrames = 1200;
/** Frames kept while a live view plays, so that a pause can step back a little. */
const maxHistoryFrames = 60;

/** Opens a WebSocket to /ws next to the page, with the token when one is set. */
export function openLiveSocket(): WebSocket {
  const url = new URL("ws", window.location.href);
  url.protocol = window.location.protocol === "https:" ? "wss:" : "ws:";
  url.hash = "";
  if (token()) url.searchParams.set("token", token());
  return new WebSocket(url);
}

const behaviourWords: Record<string, string> = {
  networks: "steered by its networks (wander, taxes and the bin reflex, weighted by hormones)",
  pickup: "picking up rubbish (fixed action pattern)",
  drop: "dropping rubbish in the bin (fixed action pattern)",
  recharge: "recharging at a charger (fixed action pattern)",
};

const shortcuts: [string, string][] = [
  ["Space", "play / pause"],
  ["→ / ←", "step forward one tick (live: the server simulates it) or one sample (replay) / back (paused)"],
  ["+ / −", "zoom in / out"],
  ["0", "fit the arena"],
  ["f", "follow the selected robot"],
  ["[ / ]", "slower / faster"],
  ["n / p", "select the next / previous robot"],
  ["?", "this help"],
  ["Esc", "close this help"],
];

/** Renders run `runId` into `root`; returns a handle that stops it. */
export function showRun(root: HTMLElement, runId: number): LiveHandle {
  root.replaceChildren();
  for (const key of Object.keys(liveStats) as (keyof typeof liveStats)[]) liveStats[key] = 0;
  const valid = Number.isSafeInteger(runId) && runId > 0;
  const title = element("h2", {}, `Run ${valid ? runId : "?"}`);
  const state = element("span", { id: "run-state", class: "badge", role: "status" }, "loading");
  const message = element("p", { id: "run-message", class: "notice", hidden: "" });
  const button = (id: string, label: string, text: string) =>
    element("button", { id, type: "button", "aria-label": label, title: label, disabled: "" }, text) as HTMLButtonElement;
  const playButton = button("play", "Pause (space)", "Pause");
  const stepBack = button("step-back", "Step back one sample (←)", "◀|");
  const stepForward = button("step", "Step forward one tick (→)", "|▶");
  const zoomIn = button("zoom-in", "Zoom in (+)", "+");
  const zoomOut = button("zoom-out", "Zoom out (−)", "−");
  const fitButton = button("fit", "Fit the arena (0)", "Fit");
  const helpButton = element("button", { id: "help", type: "button", "aria-haspopup": "dialog", title: "Keyboard shortcuts (?)" }, "?") as HTMLButtonElement;
  const speedSelect = element("select", { id: "speed", disabled: "" }) as HTMLSelectElement;
  const followInput = element("input", {
    id: "follow-robot",
    type: "number",
    min: "0",
    placeholder: "robot",
    disabled: "",
  }) as HTMLInputElement;
  const followCheck = element("input", { id: "follow", type: "checkbox", disabled: "" }) as HTMLInputElement;
  const slider = element("input", {
    id: "time-slider",
    type: "range",
    min: "0",
    max: "0",
    step: "0.1",
    value: "0",
    disabled: "",
    "aria-label": "Time of the replay (s)",
  }) as HTMLInputElement;
  const timeLabel = element("span", { id: "frame-time", class: "mono" }, "t = –");
  const collectedLabel = element("span", { id: "collected", class: "mono" }, "");
  const canvas = element("canvas", {
    id: "arena",
    width: "720",
    height: "720",
    role: "img",
    tabindex: "0",
    "aria-label": `Arena of run ${runId}: robots, rubbish, bin and chargers (the summary under it says what it shows)`,
    "aria-describedby": "arena-summary",
  }) as HTMLCanvasElement;
  const summary = element("p", { id: "arena-summary", class: "summary", "aria-live": "polite" }, "");
  const robotChart = element("div", { id: "hormones-robot", class: "chart" });
  const meanChart = element("div", { id: "hormones-mean", class: "chart" });
  const eventsList = element("ol", { id: "events", class: "events", "aria-label": "Events up to the time shown, newest first" });
  const inspector = element("section", { id: "inspector", class: "inspector", "aria-label": "Selected robot" });
  const legend = element(
    "details",
    { id: "legend", class: "legend" },
    element("summary", {}, "Legend"),
    element(
      "ul",
      {},
      ...legendEntries().map(([swatch, text]) =>
        element("li", {}, element("span", { class: "swatch", style: swatch, "aria-hidden": "true" }), text),
      ),
    ),
  );
  const helpDialog = element(
    "dialog",
    { id: "help-dialog", "aria-labelledby": "help-title" },
    element("h3", { id: "help-title" }, "Keyboard shortcuts"),
    element(
      "table",
      { class: "shortcuts" },
      element("tr", {}, element("th", { scope: "col" }, "key"), element("th", { scope: "col" }, "does")),
      ...shortcuts.map(([key, what]) => element("tr", {}, element("td", {}, element("kbd", {}, key)), element("td", {}, what))),
    ),
    element("p", {}, "Wheel: zoom at the pointer. Drag: pan. Click a robot: select it."),
    element("form", { method: "dialog" }, element("button", { id: "help-close", type: "submit" }, "Close")),
  ) as HTMLDialogElement;

  root.append(
    element("div", { class: "run-header" }, title, state),
    message,
    element(
      "div",
      { class: "controls", role: "toolbar", "aria-label": "Run controls" },
      playButton,
      stepBack,
      stepForward,
      element("label", {}, "speed ", speedSelect),
      element("label", {}, "robot ", followInput),
      element("label", {}, followCheck, " follow"),
      zoomOut,
      zoomIn,
      fitButton,
      helpButton,
    ),
    element("div", { class: "controls" }, slider, timeLabel, collectedLabel),
    element(
      "div",
      { class: "run-body" },
      element("div", { class: "arena-box" }, canvas, summary, legend),
      element("div", { class: "side" }, inspector, robotChart, meanChart, element("h3", {}, "Events"), eventsList),
    ),
    helpDialog,
  );

  const renderer = new ArenaRenderer(canvas);
  const charts = new HormoneCharts(robotChart, meanChart);
  const view: View = { followRobot: null, selectedRobot: 0, zoom: 1, centre: null };
  let world: WorldMessage | null = null;
  let frame: FrameMessage | null = null;
  let paused = false;
  let closed = false;
  let drawPending = false;
  let replay: Replay | null = null;
  let socket: WebSocket | null = null;
  let events: RunEvent[] = [];
  let eventsShown = -1;
  let summaryAt = 0;
  let inspectorAt = 0;
  const aborter = new AbortController();
  canvas.dataset.frames = "0";

  // Live frames glide (motion.ts); replayed ones are drawn as they are.
  const motion = new MotionSmoother();
  let live = false;
  let liveBuffer: FrameMessage[] = [];
  let liveIndex = -1;
  let drawn: FrameMessage | null = null;

  const setMessage = (text: string, kind: "info" | "error" = "info") => {
    message.textContent = text;
    message.className = `notice ${kind}`;
    message.hidden = text === "";
  };

  const requestDraw = () => {
    if (drawPending || closed) return;
    drawPending = true;
    requestAnimationFrame((now) => {
      drawPending = false;
      if (!world || closed) return;
      let moving = false;
      drawn = frame;
      if (live && frame && !paused) ({ frame: drawn, moving } = motion.at(now));
      const drawStart = performance.now();
      renderer.draw(world, drawn, view);
      liveStats.draw_ms += performance.now() - drawStart;
      ++liveStats.draws;
      // What the drawn frame marks, for the browser tests.
      let beacons = 0, crashed = 0, carrying = 0;
      for (const r of drawn?.robots ?? []) beacons += Number(r.beacon), crashed += Number(r.crashed), carrying += Number(r.carrying);
      canvas.dataset.beacons = String(beacons);
      canvas.dataset.crashed = String(crashed);
      canvas.dataset.carrying = String(carrying);
      canvas.dataset.rubbish = String((drawn?.rubbish ?? world.rubbish).length);
      canvas.dataset.zoom = String(view.zoom);
      canvas.dataset.scale = String(renderer.scale);
      canvas.dataset.frames = String(Number(canvas.dataset.frames) + 1);
      if (moving && !paused) requestDraw();
    });
  };

  const describeSummary = (shown: FrameMessage) => {
    let carrying = 0, beacons = 0, crashed = 0;
    for (const r of shown.robots) carrying += Number(r.carrying), beacons += Number(r.beacon), crashed += Number(r.crashed);
    const floor = (shown.rubbish ?? world?.rubbish ?? []).length;
    return (
      `At ${shown.t_s.toFixed(1)} s: ${shown.collected} rubbish collected, ${floor} on the floor; ` +
      `${shown.robots.length} robots, ${carrying} carrying, ${beacons} with the beacon on, ${crashed} stopped.`
    );
  };

  const showEvents = (t_s: number) => {
    // A replay lists the stored events up to the time shown; live appends them as they come.
    if (live) return;
    const count = eventsUpTo(events, t_s);
    if (count === eventsShown) return;
    eventsShown = count;
    const items: HTMLElement[] = [];
    for (let i = count - 1; i >= 0 && items.length < 30; --i) items.push(element("li", {}, describeEvent(events[i])));
    eventsList.replaceChildren(...items);
    eventsList.dataset.count = String(count);
    eventsList.dataset.last_t = count ? String(events[count - 1].t_s) : "";
  };

  const showInspector = (shown: FrameMessage | null) => {
    const robot = shown?.robots.find((r) => r.id === view.selectedRobot);
    if (!robot) {
      inspector.replaceChildren(element("h3", {}, "Selected robot"), element("p", {}, view.selectedRobot === null ? "Click a robot to inspect it." : `Robot ${view.selectedRobot} is not in this frame.`));
      return;
    }
    inspector.dataset.robot = String(robot.id);
    const bar = (label: string, value: number, max = 1) =>
      element(
        "div",
        { class: "bar-row" },
        element("span", { class: "bar-label" }, label),
        element("meter", { min: "0", max: String(max), value: String(Math.max(0, Math.min(max, value))), "aria-label": label }),
        element("span", { class: "mono" }, value.toFixed(2)),
      );
    const own = live ? [] : events.slice(0, eventsUpTo(events, shown!.t_s)).filter((e) => e.robot === robot.id).slice(-5).reverse();
    inspector.replaceChildren(
      element("h3", {}, `Robot ${robot.id}`),
      element("p", { id: "inspector-behaviour" }, behaviourWords[robot.behaviour] ?? robot.behaviour),
      element(
        "p",
        { id: "inspector-flags" },
        `${robot.carrying ? "carrying rubbish" : "not carrying"}; beacon ${robot.beacon ? "on" : "off"}` +
          `${robot.docked ? "; docked" : ""}${robot.crashed ? "; STOPPED (crashed or battery empty)" : ""}; at (${robot.x.toFixed(2)}, ${robot.y.toFixed(2)}) m`,
      ),
      bar("battery", robot.battery),
      ...Object.entries(robot.hormones).map(([gland, value]) => bar(gland, value)),
      element("ul", { class: "robot-events", "aria-label": `last events of robot ${robot.id}` }, ...own.map((e) => element("li", {}, describeEvent(e)))),
    );
  };

  const showFrame = (next: FrameMessage, options: { gap?: boolean } = {}) => {
    frame = next;
    if (live) motion.push(next, performance.now());
    timeLabel.textContent = `t = ${next.t_s.toFixed(1)} s`;
    timeLabel.dataset.t = String(next.t_s);
    collectedLabel.textContent = `collected ${next.collected}`;
    collectedLabel.dataset.collected = String(next.collected);
    charts.push(next, options.gap ?? false);
    showEvents(next.t_s);
    const now = performance.now();
    // Live, the inspector's DOM is rebuilt at most once a second.
    if (!live || paused || now - inspectorAt > 1000) {
      showInspector(next);
      inspectorAt = now;
    }
    if (!live || paused || now - summaryAt > 2000) {
      summary.textContent = describeSummary(next);
      summaryAt = now;
    }
    requestDraw();
  };

  const setWorld = (next: WorldMessage) => {
    world = next;
    followInput.max = String(Math.max(0, next.robots - 1));
    followInput.value = String(view.selectedRobot ?? 0);
    charts.reset(next.glands ?? [], view.selectedRobot);
    for (const control of [followInput, followCheck, zoomIn, zoomOut, fitButton]) control.disabled = false;
    requestDraw();
  };

  const addLiveEvent = (event: RunEvent) => {
    eventsList.prepend(element("li", {}, describeEvent(event)));
    while (eventsList.children.length > 30) eventsList.lastElementChild?.remove();
  };

  // Live, pausing pauses the run on the server (docs/live.md: its worker waits;
  // each step lets one tick through); `fromServer` is the server's own word
  // (another viewer, or the pause's time limit), which needs no answer.
  const setPaused = (value: boolean, fromServer = false) => {
    const changed = value !== paused;
    paused = value;
    if (live && changed && !fromServer && socket?.readyState === WebSocket.OPEN) {
      socket.send(JSON.stringify({ type: value ? "pause" : "resume", run: runId }));
    }
    if (live && paused && changed) liveIndex = liveBuffer.length - 1;
    playButton.textContent = paused ? "Play" : "Pause";
    playButton.setAttribute("aria-label", paused ? "Play (space)" : "Pause (space)");
    playButton.setAttribute("aria-pressed", String(paused));
    stepBack.disabled = stepForward.disabled = !paused;
    replay?.setPaused(paused);
    if (live && !paused) {
      delete root.dataset.held;
      if (liveBuffer.length && liveIndex !== liveBuffer.length - 1) {
        // Back to the newest frame.
        motion.reset();
        showFrame(liveBuffer[liveBuffer.length - 1]);
      }
      liveIndex = -1;
    }
    requestDraw();
  };

  const step = (direction: 1 | -1) => {
    if (!paused) return;
    if (replay) return replay.step(direction);
    if (!live) return;
    if (direction === 1 && liveIndex >= liveBuffer.length - 1) {
      // At the newest frame: the server simulates one tick and sends its frame.
      if (socket?.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: "step", run: runId }));
      return;
    }
    if (liveBuffer.length === 0) return;
    liveIndex = Math.max(0, Math.min(liveBuffer.length - 1, liveIndex + direction));
    motion.reset();
    showFrame(liveBuffer[liveIndex]);
  };

  const select = (robot: number | null) => {
    view.selectedRobot = robot;
    if (view.followRobot !== null || followCheck.checked) view.followRobot = robot;
    if (robot !== null) followInput.value = String(robot);
    charts.selectRobot(robot);
    showInspector(drawn ?? frame);
    requestDraw();
  };

  const setFollow = (on: boolean) => {
    followCheck.checked = on;
    view.followRobot = on ? view.selectedRobot : null;
    if (on && view.zoom < 3) view.zoom = 3;
    requestDraw();
  };

  // Zooming and panning draw a scaled copy of the background; once they pause
  // for 200 ms the view is drawn sharp again.
  let sharpenTimer = 0;
  const interacting = () => {
    renderer.interactingUntil = performance.now() + 200;
    window.clearTimeout(sharpenTimer);
    sharpenTimer = window.setTimeout(requestDraw, 220);
  };
  const zoomBy = (factor: number, pixelX = canvas.width / 2, pixelY = canvas.height / 2) => {
    if (!world) return;
    interacting();
    renderer.zoomAbout(world, drawn ?? frame, view, pixelX, pixelY, Math.max(minZoom, Math.min(maxZoom, view.zoom * factor)));
    requestDraw();
  };

  const fit = () => {
    view.zoom = 1;
    view.centre = null;
    setFollow(false);
  };

  const setSpeed = (speed: number) => {
    if (replay) return replay.setSpeed(speed);
    if (live && socket?.readyState === WebSocket.OPEN) {
      socket.send(JSON.stringify({ type: "set_speed", run: runId, speed }));
    }
  };

  const fillSpeeds = (speeds: number[], chosen: number) => {
    const all = speeds.includes(chosen) || !(chosen > 0) ? speeds : [...speeds, chosen].sort((a, b) => a - b);
    speedSelect.replaceChildren(...all.map((s) => element("option", { value: String(s) }, `${s}×`)));
    speedSelect.value = String(chosen > 0 ? chosen : 1);
  };

  playButton.addEventListener("click", () => setPaused(!paused));
  stepBack.addEventListener("click", () => step(-1));
  stepForward.addEventListener("click", () => step(1));
  zoomIn.addEventListener("click", () => zoomBy(1.25));
  zoomOut.addEventListener("click", () => zoomBy(0.8));
  fitButton.addEventListener("click", fit);
  helpButton.addEventListener("click", () => helpDialog.showModal());
  speedSelect.addEventListener("change", () => setSpeed(Number(speedSelect.value)));
  followInput.addEventListener("change", () => {
    const value = Number(followInput.value);
    select(followInput.value === "" || !Number.isInteger(value) ? null : value);
  });
  followCheck.addEventListener("change", () => setFollow(followCheck.checked));
  slider.addEventListener("input", () => replay?.seek(Number(slider.value)));

  // Canvas pixels from a pointer event. The canvas's box is measured when an
  // interaction starts (a press, or a wheel turn after a pause) and reused while
  // it lasts: measuring on every event forced a layout of the whole page each time.
  let bounds: DOMRect | null = null;
  let boundsAt = 0;
  const canvasPoint = (event: MouseEvent, fresh = false): [number, number] => {
    const now = performance.now();
    if (fresh || !bounds || now - boundsAt > 250) bounds = canvas.getBoundingClientRect();
    boundsAt = now;
    return [((event.clientX - bounds.left) * canvas.width) / bounds.width, ((event.clientY - bounds.top) * canvas.height) / bounds.height];
  };
  canvas.addEventListener(
    "wheel",
    (event) => {
      if (!world) return;
      event.preventDefault();
      const [x, y] = canvasPoint(event);
      zoomBy(Math.exp(-event.deltaY * 0.0015), x, y);
    },
    { passive: false },
  );
  let drag: { x: number; y: number; moved: boolean; pointer: number } | null = null;
  canvas.addEventListener("pointerdown", (event) => {
    if (!world || event.button !== 0) return;
    const [x, y] = canvasPoint(event, true);
    drag = { x, y, moved: false, pointer: event.pointerId };
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!drag || !world || event.pointerId !== drag.pointer) return;
    const [x, y] = canvasPoint(event);
    if (!drag.moved && Math.hypot(x - drag.x, y - drag.y) < 4) return;
    if (!drag.moved && view.followRobot !== null) setFollow(false);
    drag.moved = true;
    interacting();
    renderer.panBy(world, drawn ?? frame, view, x - drag.x, y - drag.y);
    drag.x = x;
    drag.y = y;
    requestDraw();
  });
  canvas.addEventListener("pointerup", (event) => {
    if (!drag || event.pointerId !== drag.pointer) return;
    const wasDrag = drag.moved;
    drag = null;
    if (wasDrag) return;
    const [x, y] = canvasPoint(event);
    const picked = renderer.pick(drawn, x, y);
    if (picked !== null) select(picked);
  });

  const onKey = (event: KeyboardEvent) => {
    if (closed || event.ctrlKey || event.metaKey || event.altKey) return;
    const target = event.target as HTMLElement | null;
    if (target && (target.tagName === "INPUT" || target.tagName === "SELECT" || target.tagName === "TEXTAREA")) return;
    if (helpDialog.open && event.key !== "Escape") return;
    const robots = world?.robots ?? 0;
    const actions: Record<string, () => void> = {
      " ": () => !playButton.disabled && setPaused(!paused),
      ArrowRight: () => step(1),
      ArrowLeft: () => step(-1),
      "+": () => zoomBy(1.25),
      "=": () => zoomBy(1.25),
      "-": () => zoomBy(0.8),
      "0": fit,
      f: () => world && setFollow(!followCheck.checked),
      "[": () => shiftSpeed(-1),
      "]": () => shiftSpeed(1),
      n: () => robots && select(((view.selectedRobot ?? -1) + 1) % robots),
      p: () => robots && select(((view.selectedRobot ?? 0) - 1 + robots) % robots),
      "?": () => helpDialog.showModal(),
    };
    const action = actions[event.key];
    if (!action) return;
    // Space on a focused button is that button's own click.
    if (event.key === " " && target?.tagName === "BUTTON") return;
    event.preventDefault();
    action();
  };
  const shiftSpeed = (direction: 1 | -1) => {
    if (speedSelect.disabled) return;
    const index = speedSelect.selectedIndex + direction;
    if (index < 0 || index >= speedSelect.options.length) return;
    speedSelect.selectedIndex = index;
    setSpeed(Number(speedSelect.value));
  };
  document.addEventListener("keydown", onKey);

  // Waits `ms`, or less when the view is closed.
  const pause = (ms: number) =>
    new Promise<void>((resolve) => {
      const timer = window.setTimeout(resolve, ms);
      aborter.signal.addEventListener("abort", () => (window.clearTimeout(timer), resolve()), { once: true });
    });

  // GETs with bounded back-off: `retry404` for a run that has just ended (its
  // results may still be committing), always for network errors and 5xx. At most
  // 5 tries (0.5, 1, 2, 4 s apart); stops at once when the view is closed.
  const fetchWithBackoff = async <T>(attempt: () => Promise<T>, retry404: boolean): Promise<T> => {
    for (let tries = 1, delay = 500; ; ++tries, delay *= 2) {
      ++liveStats.requests;
      try {
        return await attempt();
      } catch (error) {
        const transient = !(error instanceof ProblemError) || error.status >= 500 || (retry404 && error.status === 404);
        if (closed || tries >= 5 || !transient) throw error;
        state.textContent = `retrying in ${delay / 1000} s`;
        await pause(delay);
        if (closed) throw new Error("closed");
      }
    }
  };

  const explainStopped = (run: RunDetail) => {
    if (run.status === "cancelled") return `Run ${runId} was cancelled: a cancelled run keeps no world or trace, so there is nothing to replay.`;
    if (run.status === "failed") return `Run ${runId} failed${run.error ? ` (${run.error})` : ""}: a failed run keeps no world or trace to replay.`;
    return `Run ${runId} has no stored world to replay.`;
  };

  const startReplay = async (justEnded: boolean, known?: RunDetail) => {
    live = false;
    root.dataset.mode = "loading";
    state.textContent = "loading trace";
    speedSelect.disabled = playButton.disabled = true;
    socket?.close();
    socket = null;
    const run = known ?? (await fetchWithBackoff(() => api.run(runId), false));
    if (closed) return;
    state.textContent = run.status;
    state.className = `badge status-${run.status}`;
    let storedWorld: WorldMessage;
    try {
      storedWorld = await fetchWithBackoff(() => api.world(runId), justEnded);
    } catch (error) {
      if (closed) return;
      if (error instanceof ProblemError && error.status === 404) {
        setMessage(explainStopped(run), run.status === "failed" ? "error" : "info");
        root.dataset.mode = "none";
        return;
      }
      throw error;
    }
    const [trace, stored] = await Promise.all([
      fetchWithBackoff(() => api.trace(runId), justEnded),
      fetchWithBackoff(() => api.events(runId), justEnded),
    ]);
    if (closed) return;
    storedWorld.glands = storedWorld.glands ?? trace.gland_names;
    events = stored.events.slice().sort((a, b) => a.t_s - b.t_s);
    setWorld(storedWorld);
    const frames = framesFromTrace(trace);
    if (frames.length === 0) {
      setMessage(
        run.status === "succeeded"
          ? "No trace was recorded for this run (submit with trace_interval_s > 0 to replay it)."
          : `Run ${runId} ${run.status === "cancelled" ? "was cancelled" : "stopped"} before its first trace sample: there is nothing to replay.`,
      );
      root.dataset.mode = "none";
      return;
    }
    applyEvents(storedWorld, frames, events);
    if (run.status === "cancelled") setMessage(`Run ${runId} was cancelled at ${frames[frames.length - 1].t_s.toFixed(1)} s: the replay ends there.`);
    root.dataset.mode = "replay";
    slider.disabled = false;
    slider.max = String(frames[frames.length - 1].t_s);
    slider.min = String(frames[0].t_s);
    fillSpeeds(replaySpeeds, 4);
    speedSelect.disabled = playButton.disabled = false;
    speedSelect.setAttribute("aria-label", "Replay speed (× the recorded time)");
    replay = new Replay(frames, Number(speedSelect.value), (next, gap) => {
      slider.value = String(next.t_s);
      showFrame(next, { gap });
    });
    setPaused(paused);
  };

  const fail = (error: unknown) => {
    if (closed) return;
    root.dataset.mode = "none";
    state.textContent = "error";
    setMessage(
      error instanceof ProblemError && error.status === 404
        ? `There is no run ${runId}: it does not exist or its experiment was deleted.`
        : `Could not load run ${runId}: ${error instanceof Error ? error.message : String(error)}`,
      "error",
    );
  };

  const startLive = (speed: number) => {
    live = true;
    root.dataset.mode = "live";
    fillSpeeds(liveSpeeds, speed);
    speedSelect.setAttribute("aria-label", "Live speed: simulated s per wall s of this run");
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
          setMessage("");
          playButton.disabled = false;
          speedSelect.disabled = false;
          break;
        case "frame": {
          // Kept for stepping back; while paused, the frames that come are the
          // held moment's and the steps', shown when the view is at the newest.
          const atNewest = liveIndex >= liveBuffer.length - 1;
          liveBuffer.push(message as FrameMessage);
          const keep = paused ? maxBufferedFrames : maxHistoryFrames;
          if (liveBuffer.length > keep) {
            const drop = liveBuffer.length - keep;
            liveBuffer.splice(0, drop);
            liveIndex = Math.max(0, liveIndex - drop);
          }
          if (!paused) showFrame(message as FrameMessage);
          else if (atNewest) {
            liveIndex = liveBuffer.length - 1;
            motion.reset();
            showFrame(message as FrameMessage);
          }
          liveStats.handle_ms += performance.now() - parsed;
          break;
        }
        case "paused":
          root.dataset.held = String(message.t_s);
          if (!paused) setPaused(true, true);
          break;
        case "resumed":
          delete root.dataset.held;
          if (message.reason === "time limit") {
            setMessage(`The pause ended by itself: a paused run holds a worker for at most ${Math.round(Number(message.max_pause_s ?? 600) / 60)} minutes.`);
          }
          if (paused) setPaused(false, true);
          break;
        case "event":
          addLiveEvent(message as RunEvent);
          break;
        case "speed":
          fillSpeeds(liveSpeeds, Number(message.speed));
          speedSelect.dataset.applied = String(message.speed);
          break;
        case "status":
          if (message.finished) {
            state.textContent = message.status;
            root.dataset.finished = "true";
            socket?.close();
            // Once stored, the run can be replayed from its trace.
            void startReplay(true).catch(fail);
          } else if (message.status === "queued") {
            state.textContent = "queued";
            setMessage("Queued: waiting for a worker. The view starts when the run does.");
          } else if (!world) {
            state.textContent = message.status;
          }
          break;
        case "error":
          setMessage(`The server said: ${message.message}`, "error");
          break;
      }
    });
    socket.addEventListener("close", () => {
      if (!root.dataset.finished && !closed && live) {
        state.textContent = "disconnected";
        setMessage("The live connection closed. Reload the page to reconnect.", "error");
        playButton.disabled = speedSelect.disabled = true;
      }
    });
  };

  if (!valid) {
    fail(new ProblemError(404, "Not Found", "", []));
  } else {
    fetchWithBackoff(() => api.run(runId), false)
      .then(async (run) => {
        if (closed) return;
        if (["succeeded", "failed", "cancelled"].includes(run.status)) return startReplay(false, run);
        const experiment = await fetchWithBackoff(() => api.experiment(run.experiment_id), false);
        if (closed) return;
        title.textContent = `Run ${runId} — ${experiment.name ?? experiment.config.scenario}, ${run.robots} robots`;
        startLive(experiment.config.speed ?? 0);
      })
      .catch(fail);
  }

  return {
    close() {
      closed = true;
      aborter.abort();
      document.removeEventListener("keydown", onKey);
      socket?.close();
      replay?.stop();
      window.clearTimeout(sharpenTimer);
      if (helpDialog.open) helpDialog.close();
    },
  };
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
    private readonly show: (frame: FrameMessage, gap: boolean) => void,
  ) {
    this.cursor_s = frames[0].t_s;
    this.timer = window.setInterval(() => this.tick(), 40);
    this.emit(false);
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
    this.emit(true);
  }

  step(direction: 1 | -1): void {
    const index = Math.max(0, Math.min(this.frames.length - 1, this.shown + direction));
    this.cursor_s = this.frames[index].t_s;
    this.emit(direction < 0);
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
    this.emit(false);
  }

  // Shows the last frame at or before the cursor; `jumped` when it came by a
  // seek (the charts break their lines there).
  private emit(jumped: boolean): void {
    let low = 0, high = this.frames.length - 1;
    while (low < high) {
      const mid = (low + high + 1) >> 1;
      if (this.frames[mid].t_s <= this.cursor_s) low = mid;
      else high = mid - 1;
    }
    if (low === this.shown) return;
    const gap = jumped && Math.abs(low - this.shown) > 1;
    this.shown = low;
    this.show(this.frames[low], gap);
  }
}

