// Measures the two performance targets of issue 25 in headless Chromium against
// a real endoswarm serve, and prints them (measured, not asserted):
//  - the compare view of 4 experiments × 7 robot counts × 30 runs (synthetic
//    results through the same rendering code, window.endoswarm.benchmarkCompare):
//    milliseconds to render and lay out, over several repetitions;
//  - wheel zoom and drag pan by real input on a live large1000 run (1000 robots,
//    3000 pieces of rubbish, paced at 1×): animation frames and canvas draws per
//    second in the page, 3 s each.
// With --profile, Chromium's CPU profile of each (CDP Profiler) is summarised as
// the functions with the most self time.
//
//   cd web && npm run build && ENDOSWARM_BIN=$PWD/../build/ci/endoswarm npm run bench [-- --profile]
import { writeFileSync } from "node:fs";
import path from "node:path";
import { apiCall, launchBrowser, measureInteraction, screenshotDir, startServer } from "./harness.mjs";

const profile = process.argv.includes("--profile");
const repetitions = Number(process.env.BENCH_REPETITIONS ?? 7);

const stats = (values) => {
  const sorted = values.slice().sort((a, b) => a - b);
  return { min: sorted[0], median: sorted[Math.floor(sorted.length / 2)], max: sorted[sorted.length - 1] };
};

// The functions with the most self time in a CDP Profiler profile.
function topFunctions(cpuProfile, count = 12) {
  const byId = new Map(cpuProfile.nodes.map((n) => [n.id, n]));
  const self = new Map();
  const deltas = cpuProfile.timeDeltas;
  for (let i = 0; i < cpuProfile.samples.length; ++i) {
    const node = byId.get(cpuProfile.samples[i]);
    const { functionName, url, lineNumber } = node.callFrame;
    const key = `${functionName || "(anonymous)"} ${url ? path.basename(url) : ""}:${lineNumber + 1}`;
    self.set(key, (self.get(key) ?? 0) + (deltas[i] ?? 0) / 1000);
  }
  const total = [...self.values()].reduce((a, b) => a + b, 0);
  return [...self.entries()]
    .sort((a, b) => b[1] - a[1])
    .slice(0, count)
    .map(([name, ms]) => `${ms.toFixed(1).padStart(8)} ms ${((100 * ms) / total).toFixed(1).padStart(5)} %  ${name}`);
}

async function profiled(page, work) {
  if (!profile) return { value: await work(), top: [] };
  const cdp = await page.context().newCDPSession(page);
  await cdp.send("Profiler.enable");
  await cdp.send("Profiler.setSamplingInterval", { interval: 200 });
  await cdp.send("Profiler.start");
  const value = await work();
  const { profile: cpuProfile } = await cdp.send("Profiler.stop");
  await cdp.detach();
  return { value, top: topFunctions(cpuProfile) };
}

const server = await startServer({ name: "server-bench" });
const browser = await launchBrowser();
const results = { load_average: (await import("node:os")).loadavg()[0] };
try {
  const page = browser.context.pages()[0] ?? (await browser.context.newPage());
  page.setDefaultTimeout(120000);
  await page.goto(server.url);
  await page.waitForFunction(() => window.endoswarm?.benchmarkCompare);

  // ---- Compare view ----
  await page.evaluate(() => window.endoswarm.benchmarkCompare(4, 7, 30)); // warm up (JIT)
  const compare = await profiled(page, async () => {
    const runs = [];
    for (let i = 0; i < repetitions; ++i) runs.push(await page.evaluate(() => window.endoswarm.benchmarkCompare(4, 7, 30)));
    return runs;
  });
  results.compare = {
    rows: compare.value[0].rows,
    ms: stats(compare.value.map((r) => r.ms)),
    boxplots_ms: stats(compare.value.map((r) => r.boxplots_ms)),
    differences_ms: stats(compare.value.map((r) => r.differences_ms)),
  };
  const c = results.compare;
  console.log(
    `compare 4 experiments x 7 robot counts x 30 runs (${c.rows} rows), ${repetitions} times: ` +
      `median ${c.ms.median.toFixed(0)} ms (min ${c.ms.min.toFixed(0)}, max ${c.ms.max.toFixed(0)}); ` +
      `boxplots median ${c.boxplots_ms.median.toFixed(0)} ms, differences median ${c.differences_ms.median.toFixed(0)} ms`,
  );
  for (const line of compare.top) console.log(`  ${line}`);

  // ---- Zoom and pan on live large1000 ----
  const submitted = await apiCall(server, "POST", "api/experiments", {
    name: "bench large1000", scenario: "large1000", robot_counts: [1000], runs_per_count: 1,
    duration_s: 600, checkpoints_s: [600], speed: 1,
  });
  if (submitted.status !== 201) throw new Error(JSON.stringify(submitted.body));
  const experiment = submitted.body.id;
  let runId;
  for (;;) {
    const runs = (await apiCall(server, "GET", `api/experiments/${experiment}/runs`)).body.runs;
    if (runs[0]?.status === "running") {
      runId = runs[0].id;
      break;
    }
    await new Promise((resolve) => setTimeout(resolve, 200));
  }
  await page.goto(`${server.url}#/run/${runId}`);
  await page.waitForFunction(() => Number(document.querySelector("#frame-time")?.dataset.t ?? 0) > 3);
  const box = await page.locator("#arena").boundingBox();
  const interaction = (act) => measureInteraction(page, act, 3000);
  await page.mouse.move(box.x + box.width * 0.45, box.y + box.height * 0.5);
  const zoom = await profiled(page, () => interaction((i) => page.mouse.wheel(0, i % 40 < 20 ? -60 : 60)));
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
  await page.mouse.down();
  const pan = await profiled(page, () =>
    interaction((i) => page.mouse.move(box.x + box.width * (0.5 + 0.2 * Math.sin(i / 10)), box.y + box.height * (0.5 + 0.2 * Math.cos(i / 10)))),
  );
  await page.mouse.up();
  results.zoom = zoom.value;
  results.pan = pan.value;
  for (const [name, r, top] of [["zoom", zoom.value, zoom.top], ["pan", pan.value, pan.top]]) {
    console.log(
      `large1000 live ${name}: ${r.animation_frames_per_s.toFixed(1)} animation frames/s, ${r.draws_per_s.toFixed(1)} draws/s ` +
        `(${r.mean_draw_ms.toFixed(2)} ms each, longest frame ${r.longest_frame_ms.toFixed(0)} ms)`,
    );
    for (const line of top) console.log(`  ${line}`);
  }
  await apiCall(server, "POST", `api/experiments/${experiment}/cancel`);
  results.load_average_after = (await import("node:os")).loadavg()[0];
  console.log(`load average ${results.load_average.toFixed(1)} before, ${results.load_average_after.toFixed(1)} after`);
  writeFileSync(path.join(screenshotDir, "bench.json"), JSON.stringify(results, null, 2));
} finally {
  await browser.close();
  await server.stop();
}
