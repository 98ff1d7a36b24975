// Test harness: a real `endoswarm serve` on a loopback port with a fresh SQLite
// file, and Debian's Chromium (headless, fresh profile) driven by playwright-core.
import { spawn } from "node:child_process";
import { mkdtempSync, mkdirSync, rmSync, createWriteStream } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const webDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");
export const screenshotDir = path.resolve(webDir, "../build/web-screenshots");

/**
 * Starts the server; resolves once its log names the port it listens on.
 * `token` starts it with ENDOSWARM_TOKEN set; `name` names its log file.
 */
export async function startServer({ token, name = "server" } = {}) {
  const binary = process.env.ENDOSWARM_BIN;
  if (!binary) throw new Error("set ENDOSWARM_BIN to the endoswarm executable");
  const scratch = mkdtempSync(path.join(tmpdir(), "endoswarm-web-"));
  mkdirSync(screenshotDir, { recursive: true });
  const child = spawn(
    binary,
    ["serve", "--bind", "127.0.0.1", "--port", "0", "--db", path.join(scratch, "test.sqlite"),
     "--web-root", path.join(webDir, "dist"), "--workers", "2", "--grace-s", "1"],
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
