// The replay page in a real headless Chromium: it loads without console errors, draws, plays,
// shows the recorded positions of the step the slider is moved to, opens a robot's panel on a
// click, and leaves a screenshot. Run by run.sh, which makes the replay with the forage CLI.
//
// Environment: REPLAY_DIR (a folder with recording.json and replay.html), ARTEFACT_DIR (where
// the screenshot goes).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";
import { CHROMIUM_ARGS } from "./chromium.mjs";

const replayDir = process.env.REPLAY_DIR;
const artefactDir = process.env.ARTEFACT_DIR ?? os.tmpdir();
assert.ok(replayDir, "set REPLAY_DIR to a folder made by `forage run --record --view`");
const recording = JSON.parse(fs.readFileSync(path.join(replayDir, "recording.json"), "utf8"));


/// Robot `r` of frame `f`, decoded here independently of the page.
function recordedRobot(f, r) {
  const bytes = Buffer.from(recording.frames, "base64");
  const o = (f * recording.robots + r) * 6;
  return {
    x: bytes.readInt16LE(o) * recording.position_scale_m,
    y: bytes.readInt16LE(o + 2) * recording.position_scale_m,
    task: bytes[o + 5] & 1,
  };
}

let context, page, profile;
const problems = [];

before(async () => {
  profile = fs.mkdtempSync(path.join(os.tmpdir(), "forage-chromium-"));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    args: CHROMIUM_ARGS,
    viewport: { width: 1120, height: 720 },
  });
  page = context.pages()[0] ?? (await context.newPage());
  page.on("console", (msg) => { if (msg.type() === "error" || msg.type() === "warning") problems.push(`${msg.type()}: ${msg.text()}`); });
  page.on("pageerror", (err) => problems.push(`page error: ${err.message}`));
  page.on("request", (req) => { if (!req.url().startsWith("file:")) problems.push(`network request: ${req.url()}`); });
  const started = Date.now();
  await page.goto(pathToFileURL(path.join(replayDir, "replay.html")).href);
  await page.waitForFunction(() => window.forageReplay?.state.ready === true);
  const inPage = await page.evaluate(() => window.forageReplay.state.loadMs);
  console.log(`replay loaded in ${Date.now() - started} ms (ready ${inPage.toFixed(0)} ms after navigation start)`);
});

after(async () => {
  await context?.close();
  if (profile) fs.rmSync(profile, { recursive: true, force: true });
});

test("the page loads with no console errors and no network request", async () => {
  assert.deepEqual(problems, []);
  assert.match(await page.title(), /forage replay/);
  assert.equal(await page.evaluate(() => window.forageReplay.data.frame_steps.length), recording.frame_steps.length);
});

test("the arena canvas is not blank: floor, wall, red and green robots", async () => {
  const counts = await page.evaluate(() => {
    const c = document.getElementById("arena");
    const px = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let red = 0, green = 0, dark = 0, painted = 0;
    for (let i = 0; i < px.length; i += 4) {
      const [r, g, b, a] = [px[i], px[i + 1], px[i + 2], px[i + 3]];
      if (a === 0) continue;
      painted++;
      if (r > 180 && g < 80 && b < 80) red++;
      if (g > 130 && r < 80 && b < 80) green++;
      if (r < 90 && g < 90 && b < 90) dark++;
    }
    return { red, green, dark, painted };
  });
  assert.ok(counts.painted > 100000, `painted ${counts.painted}`);
  assert.ok(counts.red > 20 && counts.green > 20, `red ${counts.red}, green ${counts.green}`);
  assert.ok(counts.dark > 500, `the wall: ${counts.dark}`);
});

test("pressing play advances the step counter, and space pauses", async () => {
  const label = page.locator("#stepLabel");
  assert.equal(await label.textContent(), `step 0 / ${recording.total_steps}`);
  await page.click("#play");
  await page.waitForFunction(() => window.forageReplay.step > 0);
  await page.keyboard.press("Space");
  const paused = await page.evaluate(() => window.forageReplay.state.playing);
  assert.equal(paused, false);
  const step = await page.evaluate(() => window.forageReplay.step);
  assert.ok(step > 0);
  assert.equal(await label.textContent(), `step ${step} / ${recording.total_steps}`);
  await page.keyboard.press("ArrowRight");
  assert.equal(await page.evaluate(() => window.forageReplay.step), recording.frame_steps[recording.frame_steps.indexOf(step) + 1]);
});

test("moving the slider to a step draws the recorded positions of that step", async () => {
  for (const f of [Math.floor(recording.frame_steps.length / 3), recording.frame_steps.length - 1]) {
    await page.locator("#slider").fill(String(f));
    const step = recording.frame_steps[f];
    assert.equal(await page.locator("#stepLabel").textContent(), `step ${step} / ${recording.total_steps}`);
    const drawn = await page.evaluate(() => window.forageReplay.state.drawn.map((q) => ({ x: q.x, y: q.y, task: q.task })));
    assert.equal(drawn.length, recording.robots);
    drawn.forEach((q, r) => {
      const want = recordedRobot(f, r);
      assert.ok(Math.abs(q.x - want.x) < 1e-9 && Math.abs(q.y - want.y) < 1e-9, `robot ${r} at step ${step}`);
      assert.equal(q.task, want.task);
    });
    const redShown = Number(await page.locator("#cRobotsRed").textContent());
    assert.equal(redShown, recording.measures.red_robots[step]);
  }
});

test("clicking a robot opens its panel with its threshold and history", async () => {
  const f = Math.floor(recording.frame_steps.length / 2);
  await page.locator("#slider").fill(String(f));
  assert.equal(await page.locator("#robotPanel").isVisible(), false);
  const r = 3;
  const at = await page.evaluate((r) => window.forageReplay.screenOf(r), r);
  await page.mouse.click(at.x, at.y);
  await page.locator("#robotPanel").waitFor({ state: "visible" });
  assert.equal(await page.locator("#rTitle").textContent(), `robot ${r}`);
  const theta = recording.thresholds_red[r];
  assert.equal(await page.locator("#rTheta").textContent(), `${theta.toFixed(3)} / ${(1 - theta).toFixed(3)}`);
  const entries = await page.locator("#rHistory .hist").count();
  assert.ok(entries > 0 && entries <= recording.history_length, `${entries} history entries`);
  assert.match(await page.locator("#rEstimate").textContent(), /^\d\.\d{3}$/);
});

test("a screenshot is saved", async () => {
  await page.check("#optCamera");
  await page.check("#optTrails");
  fs.mkdirSync(artefactDir, { recursive: true });
  const file = path.join(artefactDir, "replay.png");
  await page.screenshot({ path: file, fullPage: true });
  assert.ok(fs.statSync(file).size > 10000);
  console.log(`screenshot: ${file}`);
  assert.deepEqual(problems, []);
});
