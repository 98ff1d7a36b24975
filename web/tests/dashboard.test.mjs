// Browser tests of the dashboard in real Chromium against a real endoswarm serve:
// a validation error beside its field; a small experiment submitted through the
// form and watched to completion; its boxplots (one box per robot count); a live
// run whose robots move and whose hormone chart gains points, then its replay;
// a replay that marks crashed robots; the drawing speed with 1000 robots, on a
// synthetic swarm and on a live paced run of large1000, which is then cancelled
// and deleted from the list.
import { before, describe, it } from "node:test";
import assert from "node:assert/strict";
import { writeFileSync } from "node:fs";
import path from "node:path";
import { apiCall, browserSession, canvasSignature as pageCanvasSignature, measureInteraction, screenshotDir, screenshotPath } from "./harness.mjs";

let server;
let page;
const session = browserSession({ onReady: (ready) => ({ server, page } = ready) });
const consoleErrors = session.consoleErrors;

async function openSubmitForm() {
  await page.goto(`${server.url}#/submit`);
  await page.waitForSelector("#field-scenario option[value=world1]", { state: "attached" });
}

async function fill(fields) {
  for (const [name, value] of Object.entries(fields)) {
    const selector = `#field-${name}`;
    if (name === "scenario") await page.selectOption(selector, value);
    else await page.fill(selector, value);
  }
}

const api = (method, target, body) => apiCall(server, method, target, body);

async function waitForExperiment(id, statuses, deadline_ms = 120000) {
  const start = Date.now();
  for (;;) {
    const { body } = await api("GET", `api/experiments/${id}`);
    if (statuses.includes(body.status)) return body;
    if (Date.now() - start > deadline_ms) throw new Error(`experiment ${id} still ${body.status}`);
    await new Promise((resolve) => setTimeout(resolve, 200));
  }
}

// Pixels of the canvas drawn in the crashed-mark red (#d11).
async function crashRedPixels() {
  return page.evaluate(() => {
    const canvas = document.querySelector("#arena");
    const data = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data;
    let red = 0;
    for (let i = 0; i < data.length; i += 4)
      if (data[i] > 180 && data[i + 1] < 60 && data[i + 2] < 60 && data[i + 3] > 200) ++red;
    return red;
  });
}

const canvasSignature = () => pageCanvasSignature(page);

describe("dashboard", () => {
  it("shows the server's validation errors beside their fields", async () => {
    await openSubmitForm();
    await fill({ robot_counts: "0, 2000", duration_s: "100", checkpoints_s: "50, 300" });
    await page.click("#submit");
    const robotError = page.locator('[data-field="robot_counts"] .field-error');
    await robotError.filter({ hasText: /\S/ }).waitFor();
    assert.match(await robotError.textContent(), /1.*1000/);
    const checkpointError = await page.locator('[data-field="checkpoints_s"] .field-error').textContent();
    assert.match(checkpointError, /within the duration/);
    assert.equal(await page.locator('[data-field="runs_per_count"] .field-error').textContent(), "");
    assert.ok(await page.locator('[data-field="robot_counts"]').evaluate((n) => n.classList.contains("invalid")));
    // For assistive technology: the rejected fields are marked invalid and
    // described by their error (and their hint); the accepted ones are not marked.
    for (const field of ["robot_counts", "checkpoints_s"]) {
      const input = page.locator(`#field-${field}`);
      assert.equal(await input.getAttribute("aria-invalid"), "true", `${field} is aria-invalid`);
      const describedBy = (await input.getAttribute("aria-describedby")).split(/\s+/);
      assert.ok(describedBy.includes(`error-${field}`) && describedBy.includes(`hint-${field}`), `${field} described by ${describedBy}`);
      assert.match(await page.locator(`#error-${field}`).textContent(), /\S/, `#error-${field} holds the server's message`);
    }
    for (const field of ["runs_per_count", "duration_s"]) {
      assert.equal(await page.locator(`#field-${field}`).getAttribute("aria-invalid"), null, `${field} is not aria-invalid`);
    }
    await page.screenshot({ path: screenshotPath("01-validation-error"), fullPage: true });
  });

  let experimentId;
  it("submits a small experiment through the form and watches it complete", async () => {
    await openSubmitForm();
    await fill({
      name: "browser test sweep",
      scenario: "world1",
      robot_counts: "3, 5",
      runs_per_count: "4",
      duration_s: "300",
      checkpoints_s: "150, 300",
      trace_interval_s: "0",
      speed: "0",
    });
    await page.click("#submit");
    await page.waitForURL(/#\/experiments$/);
    const row = page.locator("tr[data-experiment]", { hasText: "browser test sweep" });
    await row.waitFor();
    experimentId = Number(await row.getAttribute("data-experiment"));
    await page.waitForSelector(`tr[data-experiment="${experimentId}"][data-status="succeeded"]`, { timeout: 90000 });
    assert.equal(await row.locator("progress").getAttribute("value"), "1");
    assert.match(await row.textContent(), /8\/8/);
    await page.screenshot({ path: screenshotPath("02-experiments"), fullPage: true });
  });

  it("shows one box per robot count at every checkpoint, with a table under each", async () => {
    assert.ok(experimentId, "needs the experiment of the previous test");
    await page.click(`tr[data-experiment="${experimentId}"] a.action-results`);
    await page.waitForSelector('section[data-figure="collected_per_robot"] .boxplot svg');
    for (const figure of ["collected", "collected_per_robot"]) {
      const plots = page.locator(`section[data-figure="${figure}"] .boxplot`);
      assert.equal(await plots.count(), 2, "one boxplot per checkpoint");
      for (let i = 0; i < 2; ++i) {
        const plot = plots.nth(i);
        // Observable Plot's box mark draws the interquartile bar as one rect per box.
        assert.equal(await plot.locator('g[data-mark="bar"] rect').count(), 2, `${figure}: one box per robot count`);
        assert.equal(await plot.locator("table.stats tr[data-robots]").count(), 2);
      }
    }
    await page.screenshot({ path: screenshotPath("03-results"), fullPage: true });
  });

  it("watches a live run: robots move and the hormone chart gains points, then replays it", async () => {
    await openSubmitForm();
    await fill({ scenario: "world1", robot_counts: "6", duration_s: "60", checkpoints_s: "60", trace_interval_s: "0.5" });
    await page.fill("#watch-speed", "6");
    await page.click("#watch");
    await page.waitForURL(/#\/run\/\d+$/);
    await page.waitForFunction(() => Number(document.querySelector("#frame-time")?.dataset.t ?? 0) > 0);
    assert.equal(await page.locator("main").getAttribute("data-mode"), "live");
    // A watched experiment is named after what it shows.
    const watchedRun = Number(/#\/run\/(\d+)$/.exec(page.url())[1]);
    const watchedExperiment = (await api("GET", `api/runs/${watchedRun}`)).body.experiment_id;
    assert.equal((await api("GET", `api/experiments/${watchedExperiment}`)).body.name, "world1, 6 robots (live)");
    assert.equal(await page.locator("#speed").inputValue(), "6", "the live speed selector shows the run's speed");
    const firstTime = Number(await page.locator("#frame-time").getAttribute("data-t"));
    const firstPixels = await canvasSignature();
    const firstPoints = Number(await page.locator("#hormones-mean").getAttribute("data-points"));
    await page.waitForFunction((t) => Number(document.querySelector("#frame-time").dataset.t) > t + 3, firstTime);
    const laterTime = Number(await page.locator("#frame-time").getAttribute("data-t"));
    assert.ok(laterTime > firstTime, "frame time advances");
    assert.notEqual(await canvasSignature(), firstPixels, "canvas pixels change as robots move");
    const laterPoints = Number(await page.locator("#hormones-mean").getAttribute("data-points"));
    assert.ok(laterPoints > firstPoints, `hormone chart gains points (${firstPoints} → ${laterPoints})`);
    assert.ok(Number(await page.locator("#hormones-robot").getAttribute("data-points")) > 0);
    // Each chart's legend shows the newest values (uPlot shows "--" until it is told an index).
    for (const chart of ["#hormones-mean", "#hormones-robot"]) {
      const values = await page.locator(`${chart} .u-legend .u-series .u-value`).allTextContents();
      assert.equal(values.length, 1 + 6, `${chart}: t and six glands in the legend`);
      for (const value of values) assert.match(value, /^-?\d+(\.\d+)?(e-?\d+)?$/, `${chart}'s legend shows "${value}"`);
    }
    await page.screenshot({ path: screenshotPath("04-live"), fullPage: true });

    // Paced at 6x, the run's frames advance six simulated seconds per wall second:
    // timed in the page from one frame to the first one 12 simulated s later (2 s
    // of wall time, frames 0.3 simulated s apart at the 20/s cap). Six robots need
    // a few percent of a core, so only a broken pacing moves this far.
    const paced = await page.evaluate(
      () =>
        new Promise((resolve) => {
          const time = document.querySelector("#frame-time");
          let t0, wall0;
          const observer = new MutationObserver(() => {
            const t = Number(time.dataset.t), now = performance.now();
            if (t0 === undefined) [t0, wall0] = [t, now];
            else if (t >= t0 + 12) {
              observer.disconnect();
              resolve({ simulated_s: t - t0, wall_s: (now - wall0) / 1000 });
            }
          });
          observer.observe(time, { attributes: true, attributeFilter: ["data-t"] });
        }),
    );
    const rate = paced.simulated_s / paced.wall_s;
    console.log(`world1 live at speed 6: ${rate.toFixed(2)} simulated s per wall s`);
    assert.ok(rate >= 0.75 * 6 && rate <= 1.25 * 6, `${paced.simulated_s.toFixed(1)} simulated s in ${paced.wall_s.toFixed(2)} s at speed 6`);

    // When it finishes the view switches to the stored trace, with a time slider.
    await page.waitForSelector('main[data-mode="replay"]', { timeout: 60000 });
    const slider = page.locator("#time-slider");
    assert.equal(Number(await slider.getAttribute("max")), 60);
    await page.click("#play"); // pause the replay so seeking decides the frame shown
    const framesDrawn = () => page.locator("#arena").getAttribute("data-frames").then(Number);
    const waitForDraw = (count) =>
      page.waitForFunction((n) => Number(document.querySelector("#arena").dataset.frames) > n, count);
    let drawn = await framesDrawn();
    await slider.evaluate((input) => {
      input.value = "20";
      input.dispatchEvent(new Event("input"));
    });
    assert.equal(Number(await page.locator("#frame-time").getAttribute("data-t")), 20);
    await waitForDraw(drawn);
    const at20 = await canvasSignature();
    drawn = await framesDrawn();
    await slider.evaluate((input) => {
      input.value = "45";
      input.dispatchEvent(new Event("input"));
    });
    await page.waitForFunction(() => Number(document.querySelector("#frame-time").dataset.t) === 45);
    await waitForDraw(drawn);
    assert.notEqual(await canvasSignature(), at20, "seeking shows another moment of the run");
    await page.screenshot({ path: screenshotPath("05-replay"), fullPage: true });
  });

  it("lists each experiment's runs with a link to watch or replay them", async () => {
    await page.goto(`${server.url}#/experiments`);
    const row = page.locator(`tr[data-experiment="${experimentId}"]`);
    await row.locator("button.action-runs").click();
    await page.waitForSelector("tr.runs-row ul.runs li");
    assert.equal(await page.locator("tr.runs-row ul.runs li").count(), 8);
    assert.match(await page.locator("tr.runs-row").textContent(), /replay/);
    assert.equal(await page.locator("tr[data-experiment]").count(), 2);
    await page.screenshot({ path: screenshotPath("06-experiments-runs"), fullPage: true });
  });

  it("draws 1000 robots smoothly", async () => {
    // A short run left on the page to look at, then the measured one.
    await page.evaluate(() => window.endoswarm.benchmarkArena(1000, 200, true));
    await page.locator("#bench-arena").screenshot({ path: screenshotPath("07-1000-robots") });
    const result = await page.evaluate(() => window.endoswarm.benchmarkArena(1000, 3000));
    writeFileSync(path.join(screenshotDir, "fps-1000-robots.json"), JSON.stringify(result, null, 2));
    console.log(
      `1000 robots: ${result.fps.toFixed(1)} frames/s, ${result.mean_draw_ms.toFixed(2)} ms per draw, ` +
        `${result.mean_parse_ms.toFixed(2)} ms to parse a ${(result.message_bytes / 1024).toFixed(0)} KiB frame message`,
    );
    // The renderer must keep up with a live stream at 1x: 10 frames a second, one
    // per simulated tick (docs/live.md), each a new position of every robot, as
    // here. Measured on the shared 2-core machine: 31-52 frames/s at a load of
    // about 7 (docs/dashboard.md), 12 with two sanitizer builds beside it.
    assert.ok(result.seconds >= 3, `drew for ${result.seconds} s`);
    assert.ok(result.fps >= 10, `drew ${result.frames} frames in ${result.seconds.toFixed(2)} s: ${result.fps.toFixed(1)}/s, under a 1x stream's 10/s`);
  });

  it("replays a run with a crash and marks the crashed robots as live does", async () => {
    // Seven robots in world1 for 300 s with experiment seed 2: two of them get
    // stuck against each other at 262.5 s (found with `endoswarm sweep
    // --scenario world1 --robots 7 --runs 1 --duration 300 --seed 2 --json`; the
    // scenario's crash policy disables a robot for good). Crashes are rare:
    // seeds 1-40 give one or two in 11 of the 40 runs. A change of the
    // controller's behaviour can move them; the assertion below says so.
    const submitted = await api("POST", "api/experiments", {
      name: "crash replay", scenario: "world1", robot_counts: [7], runs_per_count: 1,
      duration_s: 300, checkpoints_s: [300], seed: 2, trace_interval_s: 0.5,
    });
    assert.equal(submitted.status, 201, JSON.stringify(submitted.body));
    await waitForExperiment(submitted.body.id, ["succeeded"]);
    const { body: runs } = await api("GET", `api/experiments/${submitted.body.id}/runs`);
    const runId = runs.runs[0].id;
    const { body: events } = await api("GET", `api/runs/${runId}/events`);
    const crashes = events.events.filter((e) => e.kind === "crash");
    assert.ok(crashes.length > 0, "the run has a crash to replay (if the controller changed, find a seed that crashes again)");
    // What the trace says at its last sample: the robots marked crashed (or out of battery).
    const { body: trace } = await api("GET", `api/runs/${runId}/trace?from_s=300&fields=battery,beacon,crashed`);
    const [battery, beacon, crashed] = ["battery", "beacon", "crashed"].map((c) => trace.columns.indexOf(c));
    const expectCrashed = trace.rows.filter((r) => r[crashed] === true || r[battery] <= 0).length;
    const expectBeacons = trace.rows.filter((r) => r[beacon] === true).length;
    assert.equal(trace.rows.length, 7);
    assert.ok(expectCrashed > 0, "the trace records the crash");
    assert.ok(trace.rows.some((r) => r[crashed] === true), "the crashed flag is set");

    await page.goto(`${server.url}#/run/${runId}`);
    await page.waitForSelector('main[data-mode="replay"]');
    await page.click("#play"); // pause, so that seeking decides the frame shown
    const slider = page.locator("#time-slider");
    const seek = async (t) => {
      const drawn = Number(await page.locator("#arena").getAttribute("data-frames"));
      await slider.evaluate((input, value) => {
        input.value = String(value);
        input.dispatchEvent(new Event("input"));
      }, t);
      await page.waitForFunction((n) => Number(document.querySelector("#arena").dataset.frames) > n, drawn);
    };
    // The last sample first (the replay has just started near t = 0), then t = 0.
    await seek(300);
    assert.equal(Number(await page.locator("#frame-time").getAttribute("data-t")), 300);
    assert.equal(Number(await page.locator("#arena").getAttribute("data-crashed")), expectCrashed);
    assert.equal(Number(await page.locator("#arena").getAttribute("data-beacons")), expectBeacons);
    assert.ok((await crashRedPixels()) > 20, "the crashed robots carry red crosses");
    await page.screenshot({ path: screenshotPath("08-replay-crashed"), fullPage: true });
    await seek(0);
    assert.equal(Number(await page.locator("#arena").getAttribute("data-crashed")), 0, "nobody has crashed at t = 0");
    assert.equal(await crashRedPixels(), 0, "no red crosses at t = 0");
  });

  let largeExperimentId;
  it("draws a live paced run of large1000 (1000 robots) and reports its frame rate", async () => {
    const speed = 1;
    await openSubmitForm();
    await fill({ name: "large live", scenario: "large1000", robot_counts: "1000", duration_s: "600", checkpoints_s: "600", trace_interval_s: "0" });
    await page.fill("#watch-speed", String(speed));
    await page.click("#watch");
    await page.waitForURL(/#\/run\/\d+$/);
    const runId = Number(/#\/run\/(\d+)$/.exec(page.url())[1]);
    largeExperimentId = (await api("GET", `api/runs/${runId}`)).body.experiment_id;
    // Past the start (a run that began late catches up flat out), then measure.
    await page.waitForFunction(() => Number(document.querySelector("#frame-time")?.dataset.t ?? 0) > 5, null, { timeout: 120000 });
    // Over 6 s of wall time: frames received from the stream (at most one per
    // simulated tick, so 10/s at 1×), canvas draws (robots gliding between frames:
    // up to one per animation frame), the animation frames the page managed, the
    // simulated time covered, and the cost of each step in the page.
    // The page's main-thread time by kind (Chromium's own counters) over the same window.
    const cdp = await page.context().newCDPSession(page);
    await cdp.send("Performance.enable");
    const metrics = async () =>
      Object.fromEntries((await cdp.send("Performance.getMetrics")).metrics.map((m) => [m.name, m.value]));
    const metrics0 = await metrics();
    const result = await page.evaluate(async () => {
      const canvas = document.querySelector("#arena");
      const time = document.querySelector("#frame-time");
      const frames0 = Number(canvas.dataset.frames), t0 = Number(time.dataset.t);
      const stats = window.endoswarm.liveStats, stats0 = { ...stats };
      let animationFrames = 0, longest = 0, last = performance.now();
      const start = last;
      await new Promise((resolve) => {
        const step = (now) => {
          ++animationFrames;
          longest = Math.max(longest, now - last);
          last = now;
          if (now - start < 6000) requestAnimationFrame(step);
          else resolve();
        };
        requestAnimationFrame(step);
      });
      const wall_s = (performance.now() - start) / 1000;
      const received = stats.frames_received - stats0.frames_received;
      const draws = stats.draws - stats0.draws;
      return {
        wall_s,
        frames_received: received,
        frames_received_per_s: received / wall_s,
        frames_drawn_per_s: (Number(canvas.dataset.frames) - frames0) / wall_s,
        mean_frame_kB: (stats.frame_bytes - stats0.frame_bytes) / Math.max(1, received) / 1000,
        mean_parse_ms: (stats.parse_ms - stats0.parse_ms) / Math.max(1, received),
        mean_handle_ms: (stats.handle_ms - stats0.handle_ms) / Math.max(1, received),
        mean_draw_ms: (stats.draw_ms - stats0.draw_ms) / Math.max(1, draws),
        animation_frames_per_s: animationFrames / wall_s,
        longest_animation_frame_ms: longest,
        simulated_s_per_wall_s: (Number(time.dataset.t) - t0) / wall_s,
        crashed_marked: Number(canvas.dataset.crashed),
      };
    });
    const metrics1 = await metrics();
    const busy = (name) => (metrics1[name] - metrics0[name]) / result.wall_s;
    // Seconds of main-thread time per wall second: all tasks, scripts, layout, style.
    result.main_thread = {
      task_s_per_s: busy("TaskDuration"),
      script_s_per_s: busy("ScriptDuration"),
      layout_s_per_s: busy("LayoutDuration"),
      style_s_per_s: busy("RecalcStyleDuration"),
    };
    await cdp.detach();
    writeFileSync(path.join(screenshotDir, "fps-large1000-live.json"), JSON.stringify(result, null, 2));
    console.log(
      `large1000 live (1000 robots, speed 1): ${result.frames_received_per_s.toFixed(1)} frames received/s ` +
        `(${result.mean_frame_kB.toFixed(0)} kB, parsed in ${result.mean_parse_ms.toFixed(2)} ms, handled in ${result.mean_handle_ms.toFixed(2)} ms), ` +
        `${result.frames_drawn_per_s.toFixed(1)} frames drawn/s (${result.mean_draw_ms.toFixed(2)} ms each), ` +
        `${result.animation_frames_per_s.toFixed(1)} animation frames/s (longest ${result.longest_animation_frame_ms.toFixed(0)} ms), ` +
        `${result.simulated_s_per_wall_s.toFixed(2)} simulated s per wall s; main thread busy ` +
        `${(100 * result.main_thread.task_s_per_s).toFixed(0)} % (script ${(100 * result.main_thread.script_s_per_s).toFixed(0)} %, ` +
        `layout ${(100 * result.main_thread.layout_s_per_s).toFixed(0)} %, style ${(100 * result.main_thread.style_s_per_s).toFixed(0)} %)`,
    );
    await page.screenshot({ path: screenshotPath("09-large1000-live"), fullPage: true });

    // Zoom and pan on the live large1000 view with real input (wheel, then a
    // drag), 2 s each: animation frames and canvas draws per second in the page
    // (measured and reported, not asserted: the target is 50 frames/s).
    const box = await page.locator("#arena").boundingBox();
    const interaction = (act) => measureInteraction(page, act, 2000);
    await page.mouse.move(box.x + box.width * 0.45, box.y + box.height * 0.5);
    const zoom = await interaction((i) => page.mouse.wheel(0, i % 40 < 20 ? -60 : 60));
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
    await page.mouse.down();
    const pan = await interaction((i) => page.mouse.move(box.x + box.width * (0.5 + 0.2 * Math.sin(i / 10)), box.y + box.height * (0.5 + 0.2 * Math.cos(i / 10))));
    await page.mouse.up();
    result.zoom = zoom;
    result.pan = pan;
    writeFileSync(path.join(screenshotDir, "fps-large1000-live.json"), JSON.stringify(result, null, 2));
    console.log(
      `large1000 live zoom: ${zoom.animation_frames_per_s.toFixed(1)} animation frames/s, ${zoom.draws_per_s.toFixed(1)} draws/s (${zoom.mean_draw_ms.toFixed(2)} ms each, longest frame ${zoom.longest_frame_ms.toFixed(0)} ms); ` +
        `pan: ${pan.animation_frames_per_s.toFixed(1)} animation frames/s, ${pan.draws_per_s.toFixed(1)} draws/s (${pan.mean_draw_ms.toFixed(2)} ms each, longest ${pan.longest_frame_ms.toFixed(0)} ms)`,
    );
    await page.screenshot({ path: screenshotPath("09b-large1000-zoomed"), fullPage: true });
    await page.keyboard.press("0");
    // Paced at 1x, the run simulates one second per wall second: never more (the
    // pacing; a run that was late catches up, so a little more over this window).
    // It may do less: a 1000-robot tick needs a quarter of a core, which the shared
    // machine does not always give (0.83 at a load of 8, docs/dashboard.md; 0.40
    // with two sanitizer builds beside it), so the floor is only that it advances.
    assert.ok(
      result.simulated_s_per_wall_s <= 1.25 * speed && result.simulated_s_per_wall_s > 0.1 * speed,
      `${result.simulated_s_per_wall_s.toFixed(2)} simulated s per wall s at speed ${speed}`,
    );
    // One frame per simulated 0.1 s tick (the hub's 20/s cap is above that at 1x):
    // the page must receive at least half of the run's new states.
    const states_per_s = 10 * result.simulated_s_per_wall_s;
    assert.ok(result.frames_received > 0, "frames of the live run were received");
    assert.ok(
      result.frames_received_per_s >= 0.5 * states_per_s,
      `${result.frames_received_per_s.toFixed(1)} frames received/s of the run's ${states_per_s.toFixed(1)} new states/s`,
    );
    assert.ok(result.frames_drawn_per_s > 0, "frames of the live run were drawn");
  });

  it("cancels a running experiment from the list, then deletes it", async () => {
    assert.ok(largeExperimentId, "needs the running experiment of the previous test");
    await page.goto(`${server.url}#/experiments`);
    const row = page.locator(`tr[data-experiment="${largeExperimentId}"]`);
    await page.waitForSelector(`tr[data-experiment="${largeExperimentId}"][data-status="running"]`);
    assert.equal(await row.locator("button.action-delete").isDisabled(), true, "no delete while running");
    await row.locator("button.action-cancel").click();
    await page.waitForSelector(`tr[data-experiment="${largeExperimentId}"][data-status="cancelled"]`, { timeout: 60000 });
    assert.equal((await api("GET", `api/experiments/${largeExperimentId}`)).body.status, "cancelled");
    assert.equal(await row.locator("button.action-cancel").isDisabled(), true, "nothing left to cancel");
    await page.screenshot({ path: screenshotPath("10-cancelled"), fullPage: true });

    const before = await page.locator("tr[data-experiment]").count();
    await row.locator("button.action-delete").click();
    await page.click("#confirm-ok");
    await row.waitFor({ state: "detached" });
    assert.equal(await page.locator("tr[data-experiment]").count(), before - 1);
    assert.equal((await api("GET", `api/experiments/${largeExperimentId}`)).status, 404);
    assert.equal((await api("GET", `api/experiments/${experimentId}`)).status, 200, "the others stay");
    await page.screenshot({ path: screenshotPath("11-deleted"), fullPage: true });
  });

  it("logged no errors in the page", () => {
    assert.deepEqual(consoleErrors.filter((e) => !/favicon|closed before the connection is established|status of 422/.test(e)), []);
  });
});
