// Test harness: a real `endoswarm serve` on a loopback port with a fresh SQLite
// file, and Debian's Chromium (headless, fresh profile) driven by playwright-core.
import { spawn } from "node:child_process";
import { mkdtempSync, mkdirSync, rmSync, createWriteStream } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { after, before } from "node:test";
import { chromium } from "playwright-core";

const webDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
export const screenshotDir = path.resolve(webDir, "../build/web-screenshots");

/**
 * Starts the server; resolves once its log names the port it listens on.
 * `token` starts it with ENDOSWARM_TOKEN set; `name` names its log file;
 * `scratch` is the directory of its database (one a crashed server left, to
 * start again on it; a fresh one when not given), removed by `stop()`; `args`
 * are more `serve` flags. `crash()` kills it (SIGKILL) and leaves `scratch`.
 */
export async function startServer({ token, name = "server", scratch: given, args = [] } = {}) {
  const binary = process.env.ENDOSWARM_BIN;
  if (!binary) throw new Error("set ENDOSWARM_BIN to the endoswarm executable");
  const scratch = given ?? mkdtempSync(path.join(tmpdir(), "endoswarm-web-"));
  mkdirSync(screenshotDir, { recursive: true });
  const child = spawn(
    binary,
    ["serve", "--bind", "127.0.0.1", "--port", "0", "--db", path.join(scratch, "test.sqlite"),
     "--web-root", path.join(webDir, "dist"), "--workers", "2", "--grace-s", "1", ...args],
    { stdio: ["ignore", "pipe", "pipe"], env: token ? { ...process.env, ENDOSWARM_TOKEN: token } : process.env },
  );
  const log = createWriteStream(path.join(screenshotDir, `${name}.log`));
  const port = await new Promise((resolve, reject) => {
    let seen = "";
    const timer = setTimeout(() => reject(new Error(`no port in the server log:\n${seen}`)), 20000);
    const onData = (chunk) => {
      log.write(chunk);
      seen += chunk.toString();
      const match = /event=listening\b.*?\bport=(\d+)/.exec(seen);
      if (match) {
        clearTimeout(timer);
        resolve(Number(match[1]));
      }
    };
    child.stdout.on("data", onData);
    child.stderr.on("data", onData);
    child.on("exit", (code) => reject(new Error(`endoswarm serve exited with ${code}:\n${seen}`)));
  });
  return {
    url: `http://127.0.0.1:${port}/`,
    scratch,
    async crash() {
      const exited = new Promise((resolve) => child.once("exit", resolve));
      child.kill("SIGKILL");
      await exited;
      log.end();
    },
    async stop() {
      const exited = new Promise((resolve) => child.once("exit", resolve));
      child.kill("SIGTERM");
      const timeout = setTimeout(() => child.kill("SIGKILL"), 10000);
      await exited;
      clearTimeout(timeout);
      log.end();
      rmSync(scratch, { recursive: true, force: true });
    },
  };
}

/** Launches headless Chromium with a fresh profile; returns the context. */
export async function launchBrowser() {
  const profile = mkdtempSync(path.join(tmpdir(), "endoswarm-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM_BIN ?? "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1360, height: 1000 },
    args: [
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
    ],
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(profile, { recursive: true, force: true });
    },
  };
}

export function screenshotPath(name) {
  return path.join(screenshotDir, `${name}.png`);
}

/**
 * What a browser test file shares: registers node:test hooks that start a
 * server (`name` names its log), launch Chromium and open a page that records
 * console errors; `onPage(page)` may add listeners; `onReady(session)` is
 * called once all is up (Node 20 does not wait for one root hook before
 * running the next, so a test file takes its variables from there). Returns the
 * session, whose `server`, `browser` and `page` are set by then.
 */
export function browserSession({ name = "server", token, onPage, onReady } = {}) {
  const session = { server: null, browser: null, page: null, consoleErrors: [] };
  before(async () => {
    session.server = await startServer({ name, token });
    session.browser = await launchBrowser();
    const page = session.browser.context.pages()[0] ?? (await session.browser.context.newPage());
    page.setDefaultTimeout(30000);
    page.on("console", (message) => {
      if (message.type() === "error") session.consoleErrors.push(message.text());
    });
    page.on("pageerror", (error) => session.consoleErrors.push(String(error)));
    onPage?.(page);
    session.page = page;
    onReady?.(session);
  });
  after(async () => {
    await session.browser?.close();
    await session.server?.stop();
  });
  return session;
}

/** A JSON request to the session's server: { status, body }. */
export async function apiCall(server, method, target, body) {
  const init = { method };
  if (body !== undefined) Object.assign(init, { headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const response = await fetch(new URL(target, server.url), init);
  const text = await response.text();
  return { status: response.status, body: text ? JSON.parse(text) : null };
}

/** A hash of the #arena canvas's pixels (to tell that the drawing changed). */
export function canvasSignature(page) {
  return page.evaluate(() => {
    const canvas = document.querySelector("#arena");
    const data = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data;
    let hash = 0;
    for (let i = 0; i < data.length; i += 7) hash = (hash * 31 + data[i]) | 0;
    return hash;
  });
}

// Animation frames and canvas draws per second while `act(i)` runs in a loop
// for `ms` milliseconds (real input: wheel, drag): what the zoom/pan figures of
// docs/dashboard.md are, measured and reported, never asserted.
export async function measureInteraction(page, act, ms) {
  await page.evaluate(() => {
    const meter = (window.__meter = { frames: 0, longest: 0, draws0: window.endoswarm.liveStats.draws, ms0: window.endoswarm.liveStats.draw_ms, start: performance.now(), running: true });
    let last = meter.start;
    const step = (now) => {
      ++meter.frames;
      meter.longest = Math.max(meter.longest, now - last);
      last = now;
      if (meter.running) requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  });
  const start = Date.now();
  for (let i = 0; Date.now() - start < ms; ++i) await act(i);
  return page.evaluate(() => {
    const meter = window.__meter, stats = window.endoswarm.liveStats;
    meter.running = false;
    const seconds = (performance.now() - meter.start) / 1000;
    const draws = stats.draws - meter.draws0;
    return { seconds, animation_frames_per_s: meter.frames / seconds, draws_per_s: draws / seconds, mean_draw_ms: (stats.draw_ms - meter.ms0) / Math.max(1, draws), longest_frame_ms: meter.longest };
  });
}
