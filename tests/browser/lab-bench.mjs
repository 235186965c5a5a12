// Measures the live lab in headless Chromium: how soon the page draws its first frame, fig3's
// steps per second with one arm (stepping without drawing), the frames per second while it
// plays and draws, and the frames per second of a 10,000-robot swarm at one step a frame.
// Wall-clock figures of this machine, printed, never asserted.
// Usage: node tests/browser/lab-bench.mjs FIG3_LAB.html SWARM10K_LAB.html
// (pages written by `forage lab` and `forage lab tests/browser/swarm10k.toml`).
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";
import { CHROMIUM_ARGS } from "./chromium.mjs";

const [fig3Page, swarmPage] = process.argv.slice(2);
const profile = fs.mkdtempSync(path.join(os.tmpdir(), "forage-chromium-"));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", headless: true, args: CHROMIUM_ARGS,
  viewport: { width: 1400, height: 900 },
});

async function open(file, arms) {
  const page = await context.newPage();
  await page.goto(pathToFileURL(path.resolve(file)).href);
  await page.waitForFunction(() => window.forageLab?.state.ready === true, null, { timeout: 120000 });
  const s = await page.evaluate(() => window.forageLab.state);
  await page.selectOption("#arms", String(arms));
  return { page, readyMs: s.readyMs, firstFrameMs: s.firstFrameMs };
}

/// Frames drawn per second while playing at `speed` steps a frame, over `seconds`.
async function fps(page, speed, seconds) {
  await page.selectOption("#speed", String(speed));
  return page.evaluate(async (seconds) => {
    const lab = window.forageLab;
    lab.reset();
    lab.setPlaying(true);
    await new Promise((r) => setTimeout(r, 300));
    const [f0, s0, t0] = [lab.state.frames, lab.state.step, performance.now()];
    await new Promise((r) => setTimeout(r, seconds * 1000));
    const [f1, s1, t1] = [lab.state.frames, lab.state.step, performance.now()];
    lab.setPlaying(false);
    return { fps: ((f1 - f0) * 1000) / (t1 - t0), stepsPerS: ((s1 - s0) * 1000) / (t1 - t0) };
  }, seconds);
}

try {
  for (let i = 0; i < 3; i++) {
    const { page, readyMs, firstFrameMs } = await open(fig3Page, 1);
    console.log(`fig3 page (${(fs.statSync(fig3Page).size / 1e6).toFixed(2)} MB): module ready ${readyMs.toFixed(0)} ms, first frame ${firstFrameMs.toFixed(0)} ms after navigation start`);
    if (i < 2) { await page.close(); continue; }
    // A whole fig3 run (3000 steps, 20 robots), stepped in blocks of 100 without drawing; best of 5.
    const best = await page.evaluate(() => {
      const lab = window.forageLab;
      let best = Infinity;
      for (let r = 0; r < 5; r++) {
        lab.reset();
        const t = performance.now();
        while (lab.state.step < lab.state.total) lab.stepAll(100);
        best = Math.min(best, performance.now() - t);
      }
      return best;
    });
    const sps = 3000 / (best / 1000);
    console.log(`fig3, one arm, 20 robots, no drawing: ${sps.toFixed(0)} steps/s (${(sps * 20).toFixed(0)} robot-steps/s; 3000 steps in ${best.toFixed(0)} ms)`);
    const max = await page.evaluate(async () => {
      const lab = window.forageLab;
      lab.reset();
      document.getElementById("speed").value = "max";
      const [f0, t0] = [lab.state.frames, performance.now()];
      lab.setPlaying(true);
      while (lab.state.playing) await new Promise((r) => setTimeout(r, 5));
      const t = performance.now() - t0;
      return { t, fps: ((lab.state.frames - f0) * 1000) / t };
    });
    console.log(`fig3, one arm, playing as fast as it goes, drawing every frame: the 3000 steps in ${max.t.toFixed(0)} ms (${(3000 / max.t * 1000).toFixed(0)} steps/s, ${max.fps.toFixed(1)} frames/s)`);
    for (const speed of [1, 10]) {
      const r = await fps(page, speed, 3);
      console.log(`fig3, one arm, playing at ${speed} step(s)/frame, drawing every frame: ${r.fps.toFixed(1)} frames/s, ${r.stepsPerS.toFixed(0)} steps/s`);
    }
    await page.selectOption("#arms", "2");
    const two = await fps(page, 10, 3);
    console.log(`fig3, two arms, playing at 10 steps/frame: ${two.fps.toFixed(1)} frames/s`);
    await page.close();
  }
  if (swarmPage) {
    const { page, firstFrameMs } = await open(swarmPage, 1);
    const r = await fps(page, 1, 3);
    console.log(`10,000 robots, one arm, one step a frame: ${r.fps.toFixed(1)} frames/s (first frame ${firstFrameMs.toFixed(0)} ms; ${(r.stepsPerS * 10000).toFixed(0)} robot-steps/s)`);
    const stepMs = await page.evaluate(() => {
      const lab = window.forageLab;
      lab.reset();
      const t = performance.now();
      lab.stepAll(50);
      return (performance.now() - t) / 50;
    });
    console.log(`10,000 robots, stepping without drawing: ${stepMs.toFixed(2)} ms a step (${(10000 / stepMs * 1000).toFixed(0)} robot-steps/s)`);
    await page.close();
  }
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
