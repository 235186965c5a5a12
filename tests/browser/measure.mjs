// Measures how long replay pages take to load in headless Chromium: from navigation to the
// viewer's first drawing (window.forageReplay.state.ready). Usage: node measure.mjs FILE.html...
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";
import { CHROMIUM_ARGS } from "./chromium.mjs";

const profile = fs.mkdtempSync(path.join(os.tmpdir(), "forage-chromium-"));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", headless: true, args: CHROMIUM_ARGS,
  viewport: { width: 1120, height: 720 },
});
try {
  for (const file of process.argv.slice(2)) {
    const page = await context.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    const started = Date.now();
    await page.goto(pathToFileURL(path.resolve(file)).href, { timeout: 120000 });
    await page.waitForFunction(() => window.forageReplay?.state.ready === true, null, { timeout: 120000 });
    const wall = Date.now() - started;
    const ready = await page.evaluate(() => window.forageReplay.state.loadMs);
    // The mean of ten frame changes after load: the cost of playing and scrubbing.
    const frameMs = await page.evaluate(() => {
      const t = performance.now();
      for (let i = 1; i <= 10; i++) window.forageReplay.setFrame(i);
      return (performance.now() - t) / 10;
    });
    const mb = fs.statSync(file).size / 1e6;
    console.log(`${file}: ${mb.toFixed(2)} MB, loaded in ${wall} ms (ready ${ready.toFixed(0)} ms after navigation start), next frame drawn in ${frameMs.toFixed(0)} ms${errors.length ? ", errors: " + errors.join("; ") : ""}`);
    await page.close();
  }
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
