// The replay page in a real headless Chromium: it loads without console errors, draws, plays,
// shows the recorded positions of the step the slider is moved to, opens a robot's panel on a
// click, and leaves a screenshot; a 3-task replay loads too, with a column per task and the
// robot panel's thresholds and stimuli per task; a replay of a run with robot events draws
// each robot as its status says (removed and not-yet-added robots not at all, failed ones grey)
// and marks the events on the chart. Run by run.sh, which makes the replays with the forage CLI.
//
// Environment: REPLAY_DIR (a folder with recording.json and replay.html), REPLAY_N_DIR (the
// same for a 3-task run), REPLAY_EVENTS_DIR (for a run of events.toml; each of these two
// tests is skipped without its folder), ARTEFACT_DIR (where the screenshots go).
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
const eventsDir = process.env.REPLAY_EVENTS_DIR;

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

/// Every robot's status after `step` in `rec`, decoded here from its status changes.
function recordedStatuses(rec, step) {
  const bytes = Buffer.from(rec.status_data, "base64"), status = new Array(rec.robots).fill(0);
  assert.equal(bytes.length, rec.status_changes * 9);
  for (let o = 0; o < bytes.length; o += 9) if (bytes.readUInt32LE(o) <= step) status[bytes.readUInt32LE(o + 4)] = bytes[o + 8];
  return status;
}

test("a replay with robot events: removed and not-yet-added robots are not drawn, failed ones are grey, the chart marks each event", { skip: !eventsDir && "REPLAY_EVENTS_DIR is not set" }, async () => {
  const rec = JSON.parse(fs.readFileSync(path.join(eventsDir, "recording.json"), "utf8"));
  // events.toml: remove 4 at step 60, fail 3 at 120, add 5 at 180, restore at 240.
  assert.deepEqual(rec.events.map((e) => [e.step, e.kind, e.robots.length]), [[60, "remove", 4], [120, "fail", 3], [180, "add", 5], [240, "restore", 4]]);
  assert.equal(rec.robots, 21, "16 robots and 5 slots for the robots added");
  const eProblems = [];
  const p = await openReplay(eventsDir, eProblems);
  try {
    // One marker per event at its step, labelled with its kind and robot count, drawn in the
    // event colour on the chart's canvas.
    const markers = await p.evaluate(() => window.forageReplay.markers.map(({ step, label, colour, x, labelX, labelY }) => ({ step, label, colour, x, labelX, labelY })));
    assert.deepEqual(markers.map((m) => [m.step, m.label]), [[60, "remove 4"], [120, "fail 3"], [180, "add 5"], [240, "restore 4"]]);
    // In fig-events' colours: red a removal, purple a failure, blue an arrival.
    assert.deepEqual(markers.map((m) => m.colour), ["#c81e1e", "#783ca0", "#1e78c8", "#1e78c8"]);
    const marked = await p.evaluate((markers) => {
      const c = document.getElementById("chart");
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      return markers.map((m) => {
        const [r0, g0, b0] = [1, 3, 5].map((i) => parseInt(m.colour.slice(i, i + 2), 16));
        const near = (x, y) => { const i = 4 * (y * c.width + x); return Math.abs(d[i] - r0) < 40 && Math.abs(d[i + 1] - g0) < 40 && Math.abs(d[i + 2] - b0) < 40; };
        const count = (x0, y0, w, h) => { let n = 0; for (let y = y0; y < y0 + h; y++) for (let x = x0; x < x0 + w; x++) if (near(x, y)) n++; return n; };
        // The line's column above the chart's foot, and the label's box.
        return { onLine: count(Math.floor(m.x) - 1, 120, 3, 80), onLabel: count(Math.floor(m.labelX), m.labelY - 9, 30, 11) };
      });
    }, markers);
    for (const [i, m] of marked.entries()) assert.ok(m.onLine > 20 && m.onLabel > 10, `${markers[i].label}: ${JSON.stringify(m)}`);

    /// At frame `f`: each robot's status as the page has it, and the pixel at its centre on the arena.
    const look = (f) => p.evaluate((f) => {
      const lab = window.forageReplay;
      lab.setFrame(f);
      const c = document.getElementById("arena"), d = lab.data;
      // Read through a copy: repeated reads of the page's own canvas would draw a console warning.
      const copy = Object.assign(document.createElement("canvas"), { width: c.width, height: c.height });
      const cc = copy.getContext("2d", { willReadFrequently: true });
      cc.drawImage(c, 0, 0);
      const px = cc.getImageData(0, 0, c.width, c.height).data;
      const k = (c.width - 16) / (2 * d.arena_radius_m), rad = Math.max(1.5, d.robot_radius_m * k);
      return {
        rad,
        robots: lab.state.drawn.map((q) => {
          const sx = Math.round(c.width / 2 + q.x * k), sy = Math.round(c.height / 2 - q.y * k), i = 4 * (sy * c.width + sx);
          return { x: sx, y: sy, status: q.status, pixel: [px[i], px[i + 1], px[i + 2]] };
        }),
        active: document.getElementById("cActive").textContent,
      };
    }, f);
    const frameOf = (step) => rec.frame_steps.indexOf(step);
    const hex = (rgb) => "#" + rgb.map((v) => v.toString(16).padStart(2, "0")).join("");
    const robotColours = [...(await p.evaluate(() => window.forageReplay.colours.robots)), "#888888"];
    const [removed, failed, added] = [0, 1, 2].map((i) => rec.events[i].robots);
    // A slot whose centre no body in the arena comes near: what is drawn there is its own.
    const alone = (seen, r) => seen.robots.every((q, o) => o === r || q.status > 1 || Math.hypot(q.x - seen.robots[r].x, q.y - seen.robots[r].y) > 3 * seen.rad);
    let checkedGone = 0;
    for (const step of [100, 150, 180, 181, 241]) {
      const seen = await look(frameOf(step));
      assert.deepEqual(seen.robots.map((q) => q.status), recordedStatuses(rec, step), `statuses at step ${step}`);
      const active = seen.robots.filter((q) => q.status === 0).length;
      assert.equal(active, rec.measures.active_robots[step], `active robots at step ${step}`);
      assert.match(seen.active, new RegExp(`^${active}\\b`), `the counter at step ${step}`);
      for (const [r, q] of seen.robots.entries()) {
        const colour = hex(q.pixel);
        const gone = (removed.includes(r) && step > 60 && step <= 240) || (added.includes(r) && step <= 180);
        assert.equal(q.status >= 2, gone, `robot ${r}'s status at step ${step}`);
        if (gone) {
          if (alone(seen, r)) {
            checkedGone++;
            assert.ok(!robotColours.includes(colour), `robot ${r} (status ${q.status}) drawn at step ${step}: ${colour}`);
          }
        } else if (failed.includes(r) && step > 120) {
          assert.equal(colour, "#888888", `failed robot ${r} is grey at step ${step}`);
        } else {
          assert.notEqual(colour, "#888888", `robot ${r} is not grey at step ${step}`);
          assert.notEqual(colour, "#fcfcf7", `robot ${r} is drawn at step ${step}`);
        }
      }
    }
    assert.ok(checkedGone >= 5, `${checkedGone} absent robots checked on the arena`);
    // Clicking where a removed robot was left does not select it.
    const at100 = await look(frameOf(100));
    const lone = removed.find((r) => alone(at100, r));
    assert.ok(lone !== undefined, "a removed robot's place is clear at step 100");
    const at = await p.evaluate((r) => window.forageReplay.screenOf(r), lone);
    await p.mouse.click(at.x, at.y);
    assert.notEqual(await p.evaluate(() => window.forageReplay.state.selected), lone);
    fs.mkdirSync(artefactDir, { recursive: true });
    await p.evaluate((f) => window.forageReplay.setFrame(f), frameOf(200));
    await p.screenshot({ path: path.join(artefactDir, "replay-events.png"), fullPage: true });
  } finally {
    await p.close();
  }
  assert.deepEqual(eProblems, []);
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
