// Browser tests of the run view and the states of runs and experiments (issue
// 25), in real Chromium against a real endoswarm serve: every state of a run gets
// a message with its controls disabled and no polling; a replay agrees with the
// stored run (collected, rubbish, events up to the slider, charts broken at a
// seek); the view is controlled by wheel, drag, buttons and keys, and a live run's
// speed really changes; a failed run (its server killed under it) says why; the
// run view backs off on network errors and stops when left; Delete asks first;
// no page is wider than a 390 px phone and axe-core finds no violation on any
// view, dialogs open and runs in every state included.
import { before, describe, it } from "node:test";
import assert from "node:assert/strict";
import { rmSync, writeFileSync } from "node:fs";
import path from "node:path";
import AxeBuilder from "@axe-core/playwright";
import { apiCall, browserSession, canvasSignature as pageCanvasSignature, screenshotDir, screenshotPath, startServer } from "./harness.mjs";

let server;
let page;
const apiRequests = [];
const session = browserSession({
  name: "server-views",
  onReady: (ready) => ({ server, page } = ready),
  onPage: (page) =>
    page.on("request", (request) => {
      if (request.url().includes("/api/")) apiRequests.push({ url: request.url(), at: Date.now() });
    }),
});
const consoleErrors = session.consoleErrors;

const api = (method, target, body) => apiCall(server, method, target, body);

async function waitFor(check, what, deadline_ms = 120000) {
  const start = Date.now();
  for (;;) {
    const value = await check();
    if (value) return value;
    if (Date.now() - start > deadline_ms) throw new Error(`timed out waiting for ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 200));
  }
}

async function runsOf(experimentId) {
  return (await api("GET", `api/experiments/${experimentId}/runs`)).body.runs;
}

// Every axe-core rule that applies (WCAG 2 A/AA and best practices): none may fail.
async function assertAccessible(name) {
  const results = await new AxeBuilder({ page }).analyze();
  const found = results.violations.map((v) => `${v.id} (${v.impact}, ${v.nodes.length}): ${v.nodes.map((n) => n.target.join(" ")).slice(0, 3).join("; ")}`);
  assert.deepEqual(found, [], `axe-core violations on ${name}`);
}

// The page is no wider than the screen and axe-core finds nothing; returns its width.
async function assertFitsAndAccessible(name, width) {
  const pageWidth = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(pageWidth <= width, `${name} is ${pageWidth} px wide on a ${width} px screen`);
  await assertAccessible(`${name} at ${width} px`);
  return pageWidth;
}

const runControls = ["#play", "#speed", "#time-slider", "#step", "#step-back", "#fit", "#zoom-in", "#zoom-out", "#follow", "#follow-robot"];

async function seek(t) {
  const drawn = Number(await page.locator("#arena").getAttribute("data-frames"));
  await page.locator("#time-slider").evaluate((input, value) => {
    input.value = String(value);
    input.dispatchEvent(new Event("input"));
  }, t);
  await page.waitForFunction((n) => Number(document.querySelector("#arena").dataset.frames) > n, drawn);
}

const attribute = (selector, name) => page.locator(selector).getAttribute(name);
const numberAttribute = async (selector, name) => Number(await attribute(selector, name));

const canvasSignature = () => pageCanvasSignature(page);

describe("run view and states", () => {
  let replayRun; // a finished, traced world1 run
  let liveExperiment; // paced runs: two running, one queued
  let liveRuns;

  before(async () => {
    const replay = await api("POST", "api/experiments", {
      name: "replay check", scenario: "world1", robot_counts: [5], runs_per_count: 1,
      duration_s: 300, checkpoints_s: [150, 300], seed: 4, trace_interval_s: 0.5,
    });
    assert.equal(replay.status, 201, JSON.stringify(replay.body));
    await waitFor(async () => (await api("GET", `api/experiments/${replay.body.id}`)).body.status === "succeeded", "the replayed run");
    replayRun = (await runsOf(replay.body.id))[0].id;
    // Two workers: two of these three paced runs run, the third waits.
    const live = await api("POST", "api/experiments", {
      name: "live states", scenario: "world1", robot_counts: [3], runs_per_count: 3,
      duration_s: 1200, checkpoints_s: [1200], seed: 5, speed: 2, trace_interval_s: 1,
    });
    assert.equal(live.status, 201, JSON.stringify(live.body));
    liveExperiment = live.body.id;
    liveRuns = await waitFor(async () => {
      const runs = await runsOf(liveExperiment);
      return runs.filter((r) => r.status === "running").length === 2 ? runs : null;
    }, "two running runs");
  });

  it("an unknown run: a clear message, controls disabled, one request and no polling", async () => {
    await page.goto(`${server.url}#/run/999999`);
    await page.locator("#run-message").filter({ hasText: /no run 999999/ }).waitFor();
    for (const control of ["#play", "#speed", "#time-slider", "#step", "#fit", "#follow"]) {
      assert.equal(await page.locator(control).isDisabled(), true, `${control} is disabled`);
    }
    assert.equal(await page.evaluate(() => window.endoswarm.liveStats.requests), 1);
    // Nothing is asked again: a bounded look at the next two seconds.
    const count = apiRequests.filter((r) => r.url.includes("/api/runs/999999")).length;
    await page.waitForTimeout(2000);
    assert.equal(apiRequests.filter((r) => r.url.includes("/api/runs/999999")).length, count, "no retry of a 404");
    assert.equal(count, 1);
    await page.screenshot({ path: screenshotPath("v01-unknown-run"), fullPage: true });
  });

  it("a queued run says it waits for a worker, with play disabled", async () => {
    const queued = liveRuns.find((r) => r.status === "queued");
    assert.ok(queued, "one run is queued");
    await page.goto(`${server.url}#/run/${queued.id}`);
    await page.locator("#run-message").filter({ hasText: /Queued: waiting for a worker/ }).waitFor();
    assert.equal(await page.locator("#play").isDisabled(), true);
    assert.equal(await page.locator("#speed").isDisabled(), true);
  });

  it("controls a live run: its speed changes the run's pacing, pause and step, zoom, pan, fit, follow, help", async () => {
    const running = liveRuns.find((r) => r.status === "running");
    await page.goto(`${server.url}#/run/${running.id}`);
    await page.waitForFunction(() => Number(document.querySelector("#frame-time")?.dataset.t ?? 0) > 0);
    assert.equal(await page.locator("#speed").inputValue(), "2", "the selector shows the speed the run was submitted with");
    assert.match(await page.locator("h2").textContent(), /live states, 3 robots/);

    // Simulated seconds per wall second from the frames, timed in the page: the
    // least-squares slope of simulated time over wall time across every frame of
    // `span_s` simulated seconds, so that one frame drawn late (a busy page or
    // machine) does not stand for the whole window as its first or last would.
    const rate = (span_s) =>
      page.evaluate(
        (span) =>
          new Promise((resolve) => {
            const time = document.querySelector("#frame-time");
            const points = [];
            const observer = new MutationObserver(() => {
              const t = Number(time.dataset.t), wall = performance.now() / 1000;
              points.push([wall, t]);
              if (t < points[0][1] + span) return;
              observer.disconnect();
              const n = points.length;
              const mean = (k) => points.reduce((sum, p) => sum + p[k], 0) / n;
              const [w, s] = [mean(0), mean(1)];
              let covariance = 0, variance = 0;
              for (const [wall_i, t_i] of points) {
                covariance += (wall_i - w) * (t_i - s);
                variance += (wall_i - w) ** 2;
              }
              resolve(covariance / variance);
            });
            observer.observe(time, { attributes: true, attributeFilter: ["data-t"] });
          }),
        span_s,
      );
    const before = await rate(3);
    await page.selectOption("#speed", "16");
    await page.waitForSelector('#speed[data-applied="16"]');
    await page.waitForFunction((t) => Number(document.querySelector("#frame-time").dataset.t) > t + 2, await numberAttribute("#frame-time", "data-t"));
    const after = await rate(48);
    console.log(`live speed: ${before.toFixed(2)} simulated s per wall s at 2x, ${after.toFixed(2)} after set_speed 16`);
    assert.ok(before <= 2 * 1.25, `at 2x: ${before.toFixed(2)}`);
    assert.ok(after >= 0.75 * 16 && after <= 1.25 * 16, `at 16x: ${after.toFixed(2)}`);
    assert.equal((await api("GET", `api/runs/${running.id}`)).body.status, "running");

    // Pause (space): the server holds the run and says at which time, the view
    // shows that moment; each step (→, the button) is one tick (world1: 0.1 s)
    // that the server simulates, and nothing else moves meanwhile.
    await page.locator("#arena").focus();
    await page.keyboard.press(" ");
    assert.equal(await page.locator("#play").textContent(), "Play");
    await page.waitForSelector("[data-held]");
    const held = Number(await page.locator("[data-held]").getAttribute("data-held"));
    await page.waitForFunction((t) => Math.abs(Number(document.querySelector("#frame-time").dataset.t) - t) < 1e-6, held);
    await page.waitForFunction(() => !document.querySelector("#step").disabled);
    const tick = 0.1;
    await page.keyboard.press("ArrowRight");
    await page.waitForFunction((t) => Number(document.querySelector("#frame-time").dataset.t) > t + 1e-6, held);
    const stepped = await numberAttribute("#frame-time", "data-t");
    assert.ok(Math.abs(stepped - (held + tick)) < 1e-6, `one step is one tick: ${held} → ${stepped}`);
    await page.click("#step");
    await page.waitForFunction((t) => Number(document.querySelector("#frame-time").dataset.t) > t + 1e-6, stepped);
    const twice = await numberAttribute("#frame-time", "data-t");
    assert.ok(Math.abs(twice - (held + 2 * tick)) < 1e-6, `a second step, a second tick: ${stepped} → ${twice}`);
    // Back one sample is the frame before, from the page's own buffer.
    await page.click("#step-back");
    await page.waitForFunction((t) => Number(document.querySelector("#frame-time").dataset.t) < t - 1e-6, twice);
    assert.ok(Math.abs((await numberAttribute("#frame-time", "data-t")) - stepped) < 1e-6, "step back shows the previous tick");
    const run = (await api("GET", `api/runs/${running.id}`)).body;
    assert.equal(run.status, "running");
    await page.locator("#arena").focus(); // space on a focused button is that button's click
    await page.keyboard.press(" ");
    assert.equal(await page.locator("#play").textContent(), "Pause");
    await page.waitForFunction(() => !document.querySelector("[data-held]"));
    await page.waitForFunction((t) => Number(document.querySelector("#frame-time").dataset.t) > t + 1, twice);

    // Wheel zoom at a point, drag pan, fit, follow.
    const box = await page.locator("#arena").boundingBox();
    const scale0 = await numberAttribute("#arena", "data-scale");
    await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.3);
    await page.mouse.wheel(0, -600);
    await page.waitForFunction(() => Number(document.querySelector("#arena").dataset.zoom) > 1.5);
    const zoomed = await numberAttribute("#arena", "data-scale");
    assert.ok(zoomed > scale0 * 1.5, `wheel zooms: ${scale0} → ${zoomed} px/m`);
    await page.keyboard.press(" "); // pause, so that only the pan moves the picture
    const beforePan = await canvasSignature();
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.7, box.y + box.height * 0.6, { steps: 5 });
    await page.mouse.up();
    await page.waitForFunction((s) => {
      const canvas = document.querySelector("#arena");
      const data = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data;
      let hash = 0;
      for (let i = 0; i < data.length; i += 7) hash = (hash * 31 + data[i]) | 0;
      return hash !== s;
    }, beforePan);
    assert.equal(await numberAttribute("#arena", "data-scale"), zoomed, "a drag pans without zooming");
    await page.screenshot({ path: screenshotPath("v02-live-zoomed"), fullPage: true });
    await page.keyboard.press("0");
    await page.waitForFunction(() => document.querySelector("#arena").dataset.zoom === "1");
    assert.equal(await numberAttribute("#arena", "data-scale"), scale0, "fit shows the whole arena again");
    await page.keyboard.press("+");
    await page.waitForFunction(() => Number(document.querySelector("#arena").dataset.zoom) > 1.2);
    await page.keyboard.press("-");
    await page.waitForFunction(() => Math.abs(Number(document.querySelector("#arena").dataset.zoom) - 1) < 1e-9);
    await page.keyboard.press("f");
    assert.equal(await page.locator("#follow").isChecked(), true);
    await page.waitForFunction(() => Number(document.querySelector("#arena").dataset.zoom) === 3);
    await page.keyboard.press("f");
    assert.equal(await page.locator("#follow").isChecked(), false);
    await page.keyboard.press(" ");

    // The legend names every glyph; the inspector says what the robot does.
    assert.ok((await page.locator("#legend li").count()) >= 9);
    await page.keyboard.press("n");
    await page.waitForSelector('#inspector[data-robot="1"]');
    assert.match(await page.locator("#inspector-behaviour").textContent(), /networks|fixed action pattern/);
    assert.equal(await page.locator("#inspector meter").count(), 1 + 6, "battery and six glands");
    // The help overlay lists the shortcuts and closes with Escape.
    await page.keyboard.press("?");
    await page.waitForSelector("#help-dialog[open]");
    assert.ok((await page.locator("#help-dialog tr").count()) >= 9);
    await page.keyboard.press("Escape");
    await page.waitForSelector("#help-dialog:not([open])", { state: "attached" });
  });

  it("a replay agrees with the run: collected, rubbish, events to the slider's time, charts broken at a seek", async () => {
    const [{ body: run }, { body: world }, { body: stored }] = await Promise.all([
      api("GET", `api/runs/${replayRun}`),
      api("GET", `api/runs/${replayRun}/world`),
      api("GET", `api/runs/${replayRun}/events`),
    ]);
    const collectedAt = (t) => run.checkpoints.find((c) => c.t_s === t).collected;
    assert.ok(collectedAt(300) > 0, "the run collects rubbish (else choose another seed)");
    await page.goto(`${server.url}#/run/${replayRun}`);
    await page.waitForSelector('main[data-mode="replay"]');
    // Opened directly, the events list already holds the stored events.
    await page.click("#play");
    await seek(150);
    assert.ok((await page.locator("#events li").count()) > 0, "events listed");
    for (const t of [150, 300]) {
      if (t !== 150) await seek(t);
      assert.equal(await numberAttribute("#frame-time", "data-t"), t);
      assert.equal(await numberAttribute("#collected", "data-collected"), collectedAt(t), `collected at ${t} s as the run's checkpoint`);
      const floor = await numberAttribute("#arena", "data-rubbish");
      const carrying = await numberAttribute("#arena", "data-carrying");
      assert.equal(floor, world.rubbish.length - collectedAt(t) - carrying, `rubbish on the floor at ${t} s: all but the collected and the carried`);
      const upTo = stored.events.filter((e) => e.t_s <= t);
      assert.equal(await numberAttribute("#events", "data-count"), upTo.length, `the events up to ${t} s`);
      assert.ok(Number(await attribute("#events", "data-last_t")) <= t);
    }
    await page.screenshot({ path: screenshotPath("v04-replay-end"), fullPage: true });
    // Back to 20 s, then a jump: the hormone lines break there.
    await seek(20);
    assert.equal(await numberAttribute("#collected", "data-collected"), 0);
    assert.equal(await numberAttribute("#arena", "data-rubbish"), world.rubbish.length - (await numberAttribute("#arena", "data-carrying")));
    const gaps = Number((await attribute("#hormones-mean", "data-gaps")) ?? 0);
    await seek(200);
    assert.equal(Number(await attribute("#hormones-mean", "data-gaps")), gaps + 1, "a break in the mean chart at the seek");
    // Stepping back and forth while paused moves one 0.5 s sample.
    await page.click("#step");
    await page.waitForFunction(() => Number(document.querySelector("#frame-time").dataset.t) === 200.5);
    await page.click("#step-back");
    await page.waitForFunction(() => Number(document.querySelector("#frame-time").dataset.t) === 200);
  });

  it("a single-run experiment's results draw a dot per robot count, not a box", async () => {
    const experimentId = (await api("GET", `api/runs/${replayRun}`)).body.experiment_id;
    await page.goto(`${server.url}#/results/${experimentId}`);
    await page.waitForSelector('section[data-figure="collected_per_robot"] .boxplot svg');
    const plots = page.locator(".boxplot");
    assert.equal(await plots.count(), 4, "two figures at two checkpoints");
    for (let i = 0; i < 4; ++i) {
      const svg = plots.nth(i).locator("svg[role=img]");
      assert.equal(await svg.locator('g[data-mark="dot"] circle').count(), 1, "one run of one robot count: one dot");
      assert.equal(await svg.locator('g[data-mark="bar"] rect').count(), 0, "and no box");
    }
  });

  it("the run view backs off 0.5, 1, 2, 4 s while the server cannot be reached, gives up after 5 tries, and stops when the page is left", async () => {
    // The run's GET refused by the browser (the schedule is live.ts's fetchWithBackoff).
    const target = `**/api/runs/${replayRun}`;
    let tries = [];
    await page.route(target, (route) => {
      tries.push(Date.now());
      return route.abort("connectionrefused");
    });
    try {
      await page.goto(`${server.url}#/experiments`);
      await page.waitForSelector("tr[data-experiment]");
      await page.goto(`${server.url}#/run/${replayRun}`);
      const message = page.locator("#run-message");
      await message.filter({ hasText: `Could not load run ${replayRun}` }).waitFor({ timeout: 20000 });
      assert.equal(tries.length, 5, "five tries, then the view gives up");
      assert.equal(await page.evaluate(() => window.endoswarm.liveStats.requests), 5);
      assert.match(await message.getAttribute("class"), /\berror\b/);
      assert.equal(await page.locator("#run-state").textContent(), "error");
      for (const control of runControls) assert.equal(await page.locator(control).isDisabled(), true, `${control} is disabled`);
      const gaps = tries.slice(1).map((t, i) => t - tries[i]);
      console.log(`run view back-off: tries ${gaps.map((g) => `${g} ms`).join(", ")} apart`);
      [500, 1000, 2000, 4000].forEach((expected, i) => {
        assert.ok(gaps[i] >= expected * 0.9 && gaps[i] <= expected * 1.25 + 150, `try ${i + 2} came ${gaps[i]} ms after the one before, not about ${expected} ms`);
      });
      // Given up: nothing more (a bounded look; a sixth try would have come 8 s later,
      // and the message would not have been shown at five).
      await page.waitForTimeout(2000);
      assert.equal(tries.length, 5, "no try after giving up");

      // Left while it waits to try again: nothing more is asked (the third try was due 1 s later).
      await page.goto(`${server.url}#/experiments`);
      await page.waitForSelector("tr[data-experiment]");
      tries = [];
      await page.goto(`${server.url}#/run/${replayRun}`);
      await page.locator("#run-state").filter({ hasText: "retrying in 1 s" }).waitFor();
      assert.equal(tries.length, 2);
      await page.goto(`${server.url}#/experiments`);
      await page.waitForSelector("tr[data-experiment]");
      await page.waitForTimeout(3000);
      assert.equal(tries.length, 2, "no try once the page is left");
    } finally {
      await page.unroute(target);
    }
  });

  it("a failed run says why it failed, with every control disabled (a real failure: its server killed while it ran, started again with --max-crashes 1)", async () => {
    // A run fails for real when the server dies under it --max-crashes times
    // (docs/api.md); the API rejects any configuration a run could fail on.
    const crashed = await startServer({ name: "server-views-crashed" });
    let restarted = null, killed = false;
    try {
      const submitted = await apiCall(crashed, "POST", "api/experiments", {
        name: "killed under it", scenario: "world1", robot_counts: [2], runs_per_count: 1,
        duration_s: 600, checkpoints_s: [600], speed: 1, trace_interval_s: 1,
      });
      assert.equal(submitted.status, 201, JSON.stringify(submitted.body));
      const runId = await waitFor(async () => {
        const [run] = (await apiCall(crashed, "GET", `api/experiments/${submitted.body.id}/runs`)).body.runs;
        return run.status === "running" ? run.id : null;
      }, "the run to start");
      await crashed.crash();
      killed = true;
      restarted = await startServer({ name: "server-views-restarted", scratch: crashed.scratch, args: ["--max-crashes", "1"] });
      const { body: run } = await apiCall(restarted, "GET", `api/runs/${runId}`);
      assert.equal(run.status, "failed");
      assert.match(run.error, /crashed the server 1 time/);

      await page.goto(`${restarted.url}#/run/${runId}`);
      const message = page.locator("#run-message");
      await message.filter({ hasText: /failed/ }).waitFor();
      assert.equal(await message.textContent(), `Run ${runId} failed (${run.error}): a failed run keeps no world or trace to replay.`);
      assert.match(await message.getAttribute("class"), /\berror\b/);
      assert.equal(await page.locator("#run-state").textContent(), "failed");
      assert.equal(await page.locator("main").getAttribute("data-mode"), "none");
      for (const control of runControls) assert.equal(await page.locator(control).isDisabled(), true, `${control} is disabled`);
      assert.equal(await page.evaluate(() => window.endoswarm.liveStats.requests), 2, "the run and its world, once each");
      await page.screenshot({ path: screenshotPath("v10-failed-run"), fullPage: true });
      await assertFitsAndAccessible("a failed run", 1360);
      await page.setViewportSize({ width: 390, height: 844 });
      try {
        await assertFitsAndAccessible("a failed run", 390);
        await page.screenshot({ path: screenshotPath("v07-phone-failed-run"), fullPage: true });
      } finally {
        await page.setViewportSize({ width: 1360, height: 1000 });
      }
      await page.goto(`${restarted.url}#/results/${submitted.body.id}`);
      await page.locator("#results-empty").filter({ hasText: "Every run failed (1 of 1)" }).waitFor();
    } finally {
      await page.goto("about:blank");
      if (restarted) await restarted.stop();
      else if (!killed) await crashed.stop();
      else rmSync(crashed.scratch, { recursive: true, force: true });
    }
  });

  it("a cancelled run says so and polls nothing; the experiment's results say why there are none", async () => {
    await api("POST", `api/experiments/${liveExperiment}/cancel`);
    await waitFor(async () => (await api("GET", `api/experiments/${liveExperiment}`)).body.status === "cancelled", "the cancel");
    for (const run of liveRuns) {
      await page.goto(`${server.url}#/run/${run.id}`);
      await page.locator("#run-message").filter({ hasText: /cancelled/ }).waitFor();
      assert.match(await page.locator("#run-state").textContent(), /cancelled/);
      assert.equal(await page.locator("#play").isDisabled(), true);
      assert.equal(await page.locator("#time-slider").isDisabled(), true);
      assert.ok((await page.evaluate(() => window.endoswarm.liveStats.requests)) <= 2, "the run and its world, once each");
    }
    await page.screenshot({ path: screenshotPath("v05-cancelled-run"), fullPage: true });
    await page.goto(`${server.url}#/results/${liveExperiment}`);
    await page.locator("#results-empty").filter({ hasText: /Cancelled before any run finished/ }).waitFor();
  });

  it("the list backs off while the server cannot be reached, and stops when the page is left", async () => {
    await page.goto(`${server.url}#/experiments`);
    await page.waitForSelector("tr[data-experiment]");
    const failed = [];
    await page.route("**/api/experiments?*", (route) => {
      failed.push(Date.now());
      return route.abort("connectionrefused");
    });
    await page.locator('[role="alert"]').filter({ hasText: /trying again in 4 s/ }).waitFor({ timeout: 20000 });
    assert.ok(failed.length >= 2);
    assert.ok(failed[1] - failed[0] >= 1900, `the second try waited ${failed[1] - failed[0]} ms`);
    await page.unroute("**/api/experiments?*");
    await page.waitForFunction(() => document.querySelector('main [role="alert"]').textContent === "", null, { timeout: 20000 });
    // Left for the submit form: the list asks nothing more (a bounded look).
    await page.goto(`${server.url}#/submit`);
    await page.waitForSelector("#field-scenario option[value=world1]", { state: "attached" });
    const count = apiRequests.filter((r) => r.url.includes("/api/experiments?")).length;
    await page.waitForTimeout(2500);
    assert.equal(apiRequests.filter((r) => r.url.includes("/api/experiments?")).length, count);
  });

  it("asks before deleting; a deleted experiment's results and runs say it is gone", async () => {
    await page.goto(`${server.url}#/experiments`);
    const row = page.locator(`tr[data-experiment="${liveExperiment}"]`);
    await row.waitFor();
    await row.locator("button.action-delete").click();
    await page.waitForSelector("#confirm-delete[open]");
    await page.screenshot({ path: screenshotPath("v06-confirm-delete"), fullPage: true });
    await page.click("#confirm-cancel");
    await page.waitForSelector("#confirm-delete:not([open])", { state: "attached" });
    assert.equal((await api("GET", `api/experiments/${liveExperiment}`)).status, 200, "kept");
    await row.locator("button.action-delete").click();
    await page.click("#confirm-ok");
    await row.waitFor({ state: "detached" });
    assert.equal((await api("GET", `api/experiments/${liveExperiment}`)).status, 404);
    await page.goto(`${server.url}#/results/${liveExperiment}`);
    await page.locator("#results-error").filter({ hasText: /no experiment .* deleted/ }).waitFor();
    await page.goto(`${server.url}#/run/${liveRuns[0].id}`);
    await page.locator("#run-message").filter({ hasText: /deleted/ }).waitFor();
  });


  it("the parameters form writes the overrides the server stores", async () => {
    await page.goto(`${server.url}#/submit`);
    await page.waitForSelector("#field-scenario option[value=world1]", { state: "attached" });
    await page.click("#params-details summary");
    await page.waitForSelector("#param-faps-pickup-success_probability");
    const { body: defaults } = await api("GET", "api/params/default");
    const { body: schema } = await api("GET", "api/params/schema");
    // The inputs are the schema's: one per number field of faps and wander
    // (optional ones too), and α and β of each gland.
    const numberFields = (node) => Object.values(node.properties ?? {}).reduce((n, f) => n + (f.type === "number" ? 1 : f.type === "object" ? numberFields(f) : 0), 0);
    const expected = defaults.glands.length * 2 + numberFields(schema.properties.faps) + numberFields(schema.properties.wander);
    assert.equal(Number(await attribute("#params-form", "data-inputs")), expected);
    assert.ok(expected >= 12 + 19 + 10, `${expected} inputs`);
    const glandSchema = schema.properties.glands.items.properties;
    for (const [selector, field] of [
      ["#param-glands-0-beta", glandSchema.beta],
      ["#param-glands-0-alpha", glandSchema.alpha],
      ["#param-faps-drop-success_probability", schema.properties.faps.properties.drop.properties.success_probability],
      ["#param-faps-drop-turn_after_s", schema.properties.faps.properties.drop.properties.turn_after_s],
      ["#param-wander-look_around_every_s", schema.properties.wander.properties.look_around_every_s],
    ]) {
      assert.equal(await attribute(selector, "min"), field.minimum === undefined ? null : String(field.minimum), `${selector} min`);
      assert.equal(await attribute(selector, "max"), field.maximum === undefined ? null : String(field.maximum), `${selector} max`);
      assert.equal(await page.locator(`label[for="${selector.slice(1)}"]`).innerText().then((t) => t.endsWith(field.title)), true, `${selector} labelled with the schema's title`);
    }
    assert.equal(await attribute("#param-glands-0-alpha", "max"), null, "alpha is unbounded");
    // A field the defaults leave out shows the schema's default, and sends nothing until set.
    const still = schema.properties.wander.properties.still_fraction;
    assert.equal(await page.locator("#param-wander-still_fraction").inputValue(), "");
    assert.equal(await attribute("#param-wander-still_fraction", "placeholder"), `${still.default} (default)`);
    // Outside the schema's range: marked invalid before the server is asked.
    await page.fill("#param-glands-0-beta", String(glandSchema.beta.maximum + 0.5));
    assert.equal(await attribute("#param-glands-0-beta", "aria-invalid"), "true");
    await page.fill("#param-glands-0-beta", String(defaults.glands[0].beta));
    assert.equal(await attribute("#param-glands-0-beta", "aria-invalid"), null);
    const hunger = defaults.glands.findIndex((g) => g.name === "hunger");
    await page.fill("#param-faps-pickup-success_probability", "0.5");
    await page.fill(`#param-glands-${hunger}-alpha`, "0.7");
    const patch = JSON.parse(await page.locator("#field-params").inputValue());
    assert.deepEqual(patch.faps, { pickup: { success_probability: 0.5 } });
    assert.equal(patch.glands.length, defaults.glands.length, "the glands array is sent whole");
    assert.equal(patch.glands[hunger].alpha, 0.7);
    assert.deepEqual(patch.glands.filter((_, i) => i !== hunger), defaults.glands.filter((_, i) => i !== hunger));
    await page.fill("#field-name", "form params");
    await page.fill("#field-robot_counts", "2");
    await page.fill("#field-runs_per_count", "1");
    await page.fill("#field-duration_s", "10");
    await page.fill("#field-checkpoints_s", "10");
    await page.screenshot({ path: screenshotPath("v09-params-form"), fullPage: true });
    await page.click("#submit");
    await page.waitForURL(/#\/experiments$/);
    const { body: list } = await api("GET", "api/experiments");
    const stored = list.experiments.find((e) => e.name === "form params");
    assert.ok(stored, "submitted");
    assert.deepEqual(stored.config.params, patch);
  });

  let compareHash;
  it("compares two experiments: boxes side by side and overlaid, differences in medians with a bootstrap interval, collected over time", async () => {
    const common = { scenario: "world1", robot_counts: [2, 4], runs_per_count: 3, duration_s: 120, checkpoints_s: [60, 120], seed: 11 };
    const ids = [];
    for (const [name, params] of [["default", undefined], ["picky", { faps: { pickup: { success_probability: 0.3 } } }]]) {
      const submitted = await api("POST", "api/experiments", { ...common, name, ...(params ? { params } : {}) });
      assert.equal(submitted.status, 201, JSON.stringify(submitted.body));
      ids.push(submitted.body.id);
    }
    for (const id of ids) await waitFor(async () => (await api("GET", `api/experiments/${id}`)).body.status === "succeeded", `experiment ${id}`);
    // Chosen in the list, opened by the Compare button: a shareable URL.
    await page.goto(`${server.url}#/experiments`);
    for (const id of ids) await page.locator(`tr[data-experiment="${id}"] input.compare-pick`).check();
    await page.click("#compare");
    await page.waitForURL(new RegExp(`#/compare/${ids.join(",")}$`));
    compareHash = `#/compare/${ids.join(",")}`;
    await page.waitForSelector("#compare-over-time svg");
    for (const figure of ["collected", "collected_per_robot"]) {
      const plots = page.locator(`section[data-figure="${figure}"] .compare-plot`);
      assert.equal(await plots.count(), 2, "one per checkpoint");
      for (let i = 0; i < 2; ++i) {
        const svgs = plots.nth(i).locator("svg[role=img]");
        // Overlaid and side by side: a box per experiment and robot count in each.
        assert.equal(await svgs.nth(0).locator('g[data-mark="bar"] rect').count(), 4);
        assert.equal(await svgs.nth(1).locator('g[data-mark="bar"] rect').count(), 4);
      }
    }
    // The differences: medians from results.csv, the interval around the difference.
    const csv = async (id) => (await (await fetch(new URL(`api/experiments/${id}/results.csv`, server.url))).text()).trim().split("\n").slice(1).map((l) => l.split(","));
    const [base, other] = await Promise.all(ids.map(csv));
    const median = (values) => {
      const s = values.slice().sort((a, b) => a - b), h = (s.length - 1) / 2;
      return s[Math.floor(h)] + (h - Math.floor(h)) * (s[Math.ceil(h)] - s[Math.floor(h)]);
    };
    const collected = (rows, robots, t) => rows.filter((r) => Number(r[2]) === robots && Number(r[5]) === t).map((r) => Number(r[6]));
    const rows = page.locator("#compare-differences tr[data-robots]");
    assert.equal(await rows.count(), 4, "two robot counts at two checkpoints");
    for (let i = 0; i < 4; ++i) {
      const row = rows.nth(i);
      const robots = Number(await row.getAttribute("data-robots")), t = Number(await row.getAttribute("data-t"));
      const expected = median(collected(other, robots, t)) - median(collected(base, robots, t));
      const [difference, low, high] = await Promise.all(["data-difference", "data-low", "data-high"].map((a) => row.getAttribute(a).then(Number)));
      assert.ok(Math.abs(difference - expected) < 1e-9, `robots ${robots} at ${t} s: ${difference} vs ${expected}`);
      assert.ok(low <= difference && difference <= high, `interval ${low}..${high} holds ${difference}`);
    }
    assert.equal(Number(await page.locator("#compare-over-time .boxplot").getAttribute("data-points")), 2 * 3, "0 s and both checkpoints, per experiment");
    await page.screenshot({ path: screenshotPath("v08-compare"), fullPage: true });
    // A bad link says what it needs.
    await page.goto(`${server.url}#/compare/${ids[0]}`);
    await page.locator("#compare-error").filter({ hasText: /2 to 8 experiment ids/ }).waitFor();

    // The cost of the view at 4 experiments x 7 robot counts x 30 runs (measured, not asserted).
    // Three times (the first includes compiling the code), each reported.
    const results = [];
    for (let i = 0; i < 3; ++i) results.push(await page.evaluate(() => window.endoswarm.benchmarkCompare(4, 7, 30)));
    console.log(
      `compare view, 4 experiments x 7 counts x 30 runs (${results[0].rows} result rows): ` +
        results.map((r) => `${r.ms.toFixed(0)} ms (boxplots ${r.boxplots_ms.toFixed(0)}, differences ${r.differences_ms.toFixed(0)})`).join(", "),
    );
    writeFileSync(path.join(screenshotDir, "compare-4x7x30.json"), JSON.stringify(results, null, 2));
  });

  it("fits a 390 px phone and has no axe-core violation on any view", async () => {
    // A run in every state: paced runs holding both workers (two running, one
    // queued), then two experiments queued behind them and cancelled, one of
    // them deleted.
    const paced = await api("POST", "api/experiments", {
      name: "views running", scenario: "world1", robot_counts: [3], runs_per_count: 3,
      duration_s: 1200, checkpoints_s: [1200], seed: 6, speed: 1, trace_interval_s: 1,
    });
    assert.equal(paced.status, 201, JSON.stringify(paced.body));
    try {
      const pacedRuns = await waitFor(async () => {
        const runs = await runsOf(paced.body.id);
        return runs.filter((r) => r.status === "running").length === 2 ? runs : null;
      }, "two running runs");
      const running = pacedRuns.find((r) => r.status === "running").id;
      const queued = pacedRuns.find((r) => r.status === "queued").id;
      const stopped = [];
      for (const name of ["views cancelled", "views deleted"]) {
        const submitted = await api("POST", "api/experiments", { name, scenario: "world1", robot_counts: [2], runs_per_count: 1, duration_s: 60, checkpoints_s: [60] });
        assert.equal(submitted.status, 201, JSON.stringify(submitted.body));
        assert.equal((await api("POST", `api/experiments/${submitted.body.id}/cancel`)).status, 202);
        await waitFor(async () => (await api("GET", `api/experiments/${submitted.body.id}`)).body.status === "cancelled", `${name}: the cancel`);
        stopped.push({ experiment: submitted.body.id, run: (await runsOf(submitted.body.id))[0].id });
      }
      const [cancelled, deleted] = stopped;
      assert.equal((await api("GET", `api/runs/${cancelled.run}`)).body.status, "cancelled");
      assert.equal((await api("DELETE", `api/experiments/${deleted.experiment}`)).status, 204);

      const liveReady = () => page.waitForFunction(() => Number(document.querySelector("#frame-time")?.dataset.t ?? 0) > 0 && document.querySelector("#hormones-mean .u-legend"));
      const messageReady = (text) => () => page.locator("#run-message").filter({ hasText: text }).waitFor();
      const selector = (css) => () => page.waitForSelector(css, { state: "attached" });
      const views = [
        ["submit", "#/submit", selector("#field-scenario option[value=world1]")],
        ["parameter form", "#/submit", async () => {
          await page.waitForSelector("#field-scenario option[value=world1]", { state: "attached" });
          await page.click("#params-details summary");
          await page.waitForSelector("#param-faps-pickup-success_probability");
        }],
        ["experiments", "#/experiments", selector("tr[data-experiment]")],
        ["delete dialog", "#/experiments", async () => {
          await page.locator(`tr[data-experiment="${cancelled.experiment}"] button.action-delete`).click();
          await page.waitForSelector("#confirm-delete[open]");
          assert.match(await page.locator("#confirm-text").textContent(), /^Experiment \d+ \(views cancelled\): its run, its results, events and trace are removed for good\.$/);
        }],
        ["replay", `#/run/${replayRun}`, async () => {
          await page.waitForSelector('main[data-mode="replay"]');
          await page.click("#play");
        }],
        ["live run", `#/run/${running}`, liveReady],
        ["help overlay", `#/run/${running}`, async () => {
          await liveReady();
          await page.click("#help");
          await page.waitForSelector("#help-dialog[open]");
        }],
        ["queued run", `#/run/${queued}`, messageReady("Queued: waiting for a worker")],
        ["cancelled run", `#/run/${cancelled.run}`, messageReady("was cancelled")],
        ["deleted run", `#/run/${deleted.run}`, messageReady("its experiment was deleted")],
        ["results", `#/results/${(await api("GET", `api/runs/${replayRun}`)).body.experiment_id}`, selector(".boxplot svg")],
        ["unknown run", "#/run/999999", selector("#run-message:not([hidden])")],
        ...(compareHash ? [["compare", compareHash, selector("#compare-over-time svg")]] : []),
      ];
      const widths = {};
      for (const [width, height] of [[390, 844], [1360, 1000]]) {
        await page.setViewportSize({ width, height });
        for (const [name, hash, ready] of views) {
          // From another page, so that each view starts afresh (and a dialog is closed).
          await page.goto(`${server.url}#/compare`);
          await page.goto(`${server.url}${hash}`);
          await ready();
          widths[`${name} at ${width}`] = await assertFitsAndAccessible(name, width);
          const file = name.replaceAll(" ", "-");
          if (width === 390) await page.screenshot({ path: screenshotPath(`v07-phone-${file}`), fullPage: true });
          else if (name === "help overlay") await page.screenshot({ path: screenshotPath("v11-help-overlay"), fullPage: true });
          if (name === "delete dialog") await page.click("#confirm-cancel");
        }
      }
      writeFileSync(path.join(screenshotDir, "page-widths.json"), JSON.stringify(widths, null, 2));
      assert.equal((await api("GET", `api/experiments/${cancelled.experiment}`)).status, 200, "the dialog deleted nothing");
    } finally {
      await api("POST", `api/experiments/${paced.body.id}/cancel`);
    }
  });

  it("logged no errors in the page", () => {
    assert.deepEqual(consoleErrors.filter((e) => !/favicon|closed before the connection is established|status of 404|ERR_CONNECTION_REFUSED|status of 422/.test(e)), []);
  });
});
