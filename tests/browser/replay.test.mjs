// The replay page in a real headless Chromium: it loads without console errors, draws, plays,
// shows the recorded positions of the step the slider is moved to, opens a robot's panel on a
// click, and leaves a screenshot; a 3-task replay loads too, with a column per task and the
// robot panel's thresholds and stimuli per task. Run by run.sh, which makes the two-task replay
// with the forage CLI and the 3-task one with forage's own encoder.
//
// Environment: REPLAY_DIR (a folder with recording.json and replay.html), REPLAY_N_DIR (the
// same for a 3-task run; its tests are skipped without it), ARTEFACT_DIR (where the
// screenshots go).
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
const nReplayDir = process.env.REPLAY_N_DIR;

/// Robot `r` of frame `f` of `rec`, decoded here independently of the page.
function recordedRobot(f, r, rec = recording) {
  const bytes = Buffer.from(rec.frames, "base64");
  const o = (f * rec.robots + r) * 6;
  return {
    x: bytes.readInt16LE(o) * rec.position_scale_m,
    y: bytes.readInt16LE(o + 2) * rec.position_scale_m,
    task: bytes[o + 5] & 7,
  };
}

/// `values` as the robot panel writes them, three decimals each.
const fixed3 = (values) => values.map((v) => v.toFixed(3));

/// The texts of the cells of a per-task row of the robot panel.
const rowCells = (p, id) => p.locator(`#${id} td`).allTextContents();

let context, page, profile;
const problems = [];

/// Opens `dir`'s replay.html in a new page that reports console errors, warnings, page errors and
/// network requests into `into`.
async function openReplay(dir, into) {
  const p = await context.newPage();
  p.on("console", (msg) => { if (msg.type() === "error" || msg.type() === "warning") into.push(`${msg.type()}: ${msg.text()}`); });
  p.on("pageerror", (err) => into.push(`page error: ${err.message}`));
  p.on("request", (req) => { if (!req.url().startsWith("file:")) into.push(`network request: ${req.url()}`); });
  await p.goto(pathToFileURL(path.join(dir, "replay.html")).href);
  await p.waitForFunction(() => window.forageReplay?.state.ready === true);
  return p;
}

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
    for (const [t, task] of recording.tasks.entries()) {
      const shown = Number(await page.locator(`#cRobots${t}`).textContent());
      assert.equal(shown, recording.measures[`${task.name}_robots`][step], `${task.name} robots at step ${step}`);
    }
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
  assert.deepEqual(await rowCells(page, "rTheta"), fixed3(recording.thresholds[r]));
  assert.deepEqual(await page.locator("#rTaskNames th").allTextContents(), ["", " red", " green"]);
  const entries = await page.locator("#rHistory .hist").count();
  assert.ok(entries > 0 && entries <= recording.history_length, `${entries} history entries`);
  const estimate = await rowCells(page, "rEstimate");
  assert.equal(estimate.length, 2);
  for (const e of estimate) assert.match(e, /^\d\.\d{3}$/);
  assert.equal(await page.locator("#rStimuli").isVisible(), false, "fig3 keeps no stimuli");
});

test("two tasks keep the viewer's red and green and the counters' columns", async () => {
  assert.deepEqual(recording.tasks, [{ name: "red", colour: "#c83232" }, { name: "green", colour: "#28963c" }]);
  const colours = await page.evaluate(() => window.forageReplay.colours);
  assert.deepEqual(colours, { robots: ["#d62728", "#2ca02c"], pucks: ["#f08080", "#7fd07f"] });
  assert.deepEqual(await page.locator("#counters tr:first-child th").allTextContents(), ["", "red", "green"]);
});

test("a 3-task replay: no errors, a column and a colour per task, thresholds and stimuli per task", { skip: !nReplayDir && "REPLAY_N_DIR is not set" }, async () => {
  const rec = JSON.parse(fs.readFileSync(path.join(nReplayDir, "recording.json"), "utf8"));
  assert.equal(rec.version, 2);
  const names = rec.tasks.map((t) => t.name);
  assert.deepEqual(names, ["red", "green", "blue"]);
  const nProblems = [];
  const p = await openReplay(nReplayDir, nProblems);
  try {
    assert.deepEqual(await p.locator("#counters tr:first-child th").allTextContents(), ["", ...names]);
    assert.equal(await p.locator("#counters td").count(), 4 * 3);
    const f = Math.floor(rec.frame_steps.length / 2), step = rec.frame_steps[f];
    await p.locator("#slider").fill(String(f));
    for (const [t, name] of names.entries()) {
      assert.equal(Number(await p.locator(`#cRobots${t}`).textContent()), rec.measures[`${name}_robots`][step]);
    }
    // Blue is drawn in its own colour, its pucks lighter: both show on the arena.
    const colours = await p.evaluate(() => window.forageReplay.colours);
    assert.equal(colours.robots[2], rec.tasks[2].colour);
    const shown = await p.evaluate(([robot, puck]) => {
      const c = document.getElementById("arena"), px = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      const rgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
      const count = (want) => { let n = 0; for (let i = 0; i < px.length; i += 4) if (px[i] === want[0] && px[i + 1] === want[1] && px[i + 2] === want[2]) n++; return n; };
      return { robot: count(rgb(robot)), puck: count(rgb(puck)) };
    }, [colours.robots[2], colours.pucks[2]]);
    assert.ok(shown.robot > 0 && shown.puck > 0, `blue pixels: ${JSON.stringify(shown)}`);

    // The panel of a robot that has decided: its thresholds now and at step 0, and its stimuli.
    const thresholds = Buffer.from(rec.threshold_data, "base64"), stimuli = Buffer.from(rec.stimulus_data, "base64");
    const perTask = (buf, r) => [0, 1, 2].map((t) => buf.readUInt16LE(((f * rec.robots + r) * 3 + t) * 2));
    const r = [...Array(rec.robots).keys()].find((r) => perTask(stimuli, r)[0] !== 65535);
    assert.ok(r !== undefined, "some robot has stimuli by the middle of the run");
    const at = await p.evaluate((r) => window.forageReplay.screenOf(r), r);
    await p.mouse.click(at.x, at.y);
    await p.locator("#robotPanel").waitFor({ state: "visible" });
    assert.equal(await p.locator("#rTitle").textContent(), `robot ${r}`);
    assert.deepEqual(await p.locator("#rTaskNames th").allTextContents(), ["", ...names.map((n) => ` ${n}`)]);
    assert.deepEqual(await rowCells(p, "rTheta"), fixed3(perTask(thresholds, r).map((v) => v / 65535)));
    assert.deepEqual(await rowCells(p, "rThetaStart"), fixed3(rec.thresholds[r]));
    assert.deepEqual(await rowCells(p, "rStimuli"), fixed3(perTask(stimuli, r).map((v) => v * rec.stimulus_scale)));
    const task = recordedRobot(f, r, rec).task;
    assert.equal(await p.locator("#rTask").textContent(), ` ${names[task]}`);
    fs.mkdirSync(artefactDir, { recursive: true });
    await p.screenshot({ path: path.join(artefactDir, "replay-3-tasks.png"), fullPage: true });
  } finally {
    await p.close();
  }
  assert.deepEqual(nProblems, []);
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
