// The live lab page (`forage lab`) in a real headless Chromium: it loads without console errors
// or network requests, draws, plays, takes a demand change while it runs from the next step,
// runs two arms side by side, changes its run when a rule key changes, exports a scenario that
// `forage run` runs to the same numbers (with and without live changes), shows a bad file's
// message as the command line prints it, answers `forageLab.measures` with the command line's
// rows, opens a robot's panel on a click, draws a run with robot events by each robot's status
// (a removed robot not at all, a failed one grey), and leaves docs/lab.png. Run by run.sh.
//
// Environment: LAB_HTML (the page, fig3), FORAGE_BIN (the command line), ARTEFACT_DIR (where
// the scratch files and the screenshot go), LAB_SCREENSHOT (the screenshot's path).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync, spawnSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { pathToFileURL, fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { CHROMIUM_ARGS } from "./chromium.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const labHtml = process.env.LAB_HTML;
const forage = process.env.FORAGE_BIN;
assert.ok(labHtml && forage, "set LAB_HTML (a page written by `forage lab`) and FORAGE_BIN");
const work = fs.mkdtempSync(path.join(os.tmpdir(), "forage-lab-test-"));

/// `forage run FILE` into a fresh folder; the timeseries.csv lines.
function cliRun(scenarioFile, extra = []) {
  const out = fs.mkdtempSync(path.join(work, "run-"));
  execFileSync(forage, ["run", scenarioFile, "--out", out, "--quiet", ...extra]);
  return { out, lines: fs.readFileSync(path.join(out, "timeseries.csv"), "utf8").split("\n") };
}

/// The rows of `lines` (a timeseries.csv) for variant `name` and run `run`, header first.
function rowsOf(lines, name, run) {
  return [lines[0], ...lines.slice(1).filter((l) => l.startsWith(`${name},${run},`))].join("\n") + "\n";
}

let context, page, profile;
const problems = [];

before(async () => {
  profile = fs.mkdtempSync(path.join(os.tmpdir(), "forage-chromium-"));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", headless: true, args: CHROMIUM_ARGS,
    viewport: { width: 1400, height: 900 },
  });
  page = context.pages()[0] ?? (await context.newPage());
  page.on("console", (msg) => { if (msg.type() === "error" || msg.type() === "warning") problems.push(`${msg.type()}: ${msg.text()}`); });
  page.on("pageerror", (err) => problems.push(`page error: ${err.message}`));
  page.on("request", (req) => { if (!req.url().startsWith("file:")) problems.push(`network request: ${req.url()}`); });
  await page.goto(pathToFileURL(labHtml).href);
  await page.waitForFunction(() => window.forageLab?.state.ready === true);
  const t = await page.evaluate(() => window.forageLab.state);
  console.log(`lab ready ${t.readyMs.toFixed(0)} ms and first frame drawn ${t.firstFrameMs.toFixed(0)} ms after navigation start`);
});

after(async () => {
  await context?.close();
  if (profile) fs.rmSync(profile, { recursive: true, force: true });
  fs.rmSync(work, { recursive: true, force: true });
});

/// Pauses, resets the lab to step 0 and waits for it.
async function freshStart() {
  await page.evaluate(() => { window.forageLab.setPlaying(false); window.forageLab.reset(); });
  assert.equal(await page.evaluate(() => window.forageLab.state.step), 0);
}

test("the page loads with no console errors and no network request, and is under 3 MB", async () => {
  assert.deepEqual(problems, []);
  assert.match(await page.title(), /forage lab/);
  assert.ok(fs.statSync(labHtml).size < 3e6, `${fs.statSync(labHtml).size} bytes`);
});

test("the arenas draw: floor, wall, red and green robots and pucks, one arena per arm", async () => {
  assert.equal(await page.evaluate(() => window.forageLab.arms), 2, "fig3 opens with two arms");
  for (const id of ["arena0", "arena1"]) {
    const counts = await page.evaluate((id) => {
      const c = document.getElementById(id);
      const px = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let red = 0, green = 0, dark = 0, floor = 0;
      for (let i = 0; i < px.length; i += 4) {
        const [r, g, b] = [px[i], px[i + 1], px[i + 2]];
        if (r > 180 && g < 80 && b < 80) red++;
        if (g > 130 && r < 80 && b < 80) green++;
        if (r < 90 && g < 90 && b < 90) dark++;
        if (r === 0xee && g === 0xee && b === 0xea) floor++;
      }
      return { red, green, dark, floor };
    }, id);
    assert.ok(counts.floor > 20000, `${id}: floor ${counts.floor}`);
    assert.ok(counts.red > 20 && counts.green > 20, `${id}: red ${counts.red}, green ${counts.green}`);
    assert.ok(counts.dark > 500, `${id}: the wall ${counts.dark}`);
  }
});

test("play advances the step, and the step button steps once", async () => {
  await freshStart();
  await page.click("#play");
  await page.waitForFunction(() => window.forageLab.state.step > 0);
  await page.click("#play");
  const step = await page.evaluate(() => window.forageLab.state.step);
  assert.equal(await page.locator("#stepLabel").textContent(), `step ${step} / 3000`);
  await page.click("#step");
  assert.equal(await page.evaluate(() => window.forageLab.state.step), step + 1);
});

test("two arms run side by side on the same world: the same pucks at set-up, different rules", async () => {
  await freshStart();
  const setup = await page.evaluate(() => [0, 1].map((a) => window.forageLab.counters(a)));
  assert.deepEqual(setup[0], setup[1], "both arms set up the same world");
  await page.evaluate(() => window.forageLab.stepAll(300));
  const names = await page.locator(".arm b").allTextContents();
  assert.deepEqual(names, ["arm 1: History1", "arm 2: History2"]);
  const at300 = await page.evaluate(() => [0, 1].map((a) => window.forageLab.counters(a)));
  assert.notDeepEqual(at300[0], at300[1], "History1 and History2 run differently");
  // Each arm is its own line in the chart and its own rows in the counters.
  assert.equal(await page.locator("#cRobots1_0").count(), 1);
});

test("a demand, a noise and a vision period moved while it runs take effect from the next step, and Export reproduces them", async () => {
  await freshStart();
  await page.click("#play");
  await page.waitForFunction(() => window.forageLab.state.step > 100);
  // One synchronous block of the page: no frame steps between the change and the reads.
  const seen = await page.evaluate(() => {
    const lab = window.forageLab;
    const slider = document.getElementById("demand0");
    const step = lab.state.step;
    const before = [lab.taskCounter(0, 0, 4), lab.taskCounter(0, 0, 3)];
    slider.value = "90";
    slider.dispatchEvent(new Event("change"));
    const after = [lab.taskCounter(0, 0, 4), lab.taskCounter(0, 0, 5), lab.taskCounter(0, 0, 3)];
    lab.setPlaying(false);
    lab.stepAll(1);
    const next = [lab.taskCounter(0, 0, 4), lab.taskCounter(1, 0, 3), lab.taskCounter(0, 0, 3)];
    return { step, before, after, next };
  });
  assert.equal(seen.before[0], 0.3, "fig3's first phase");
  assert.deepEqual(seen.after, [0.3, 0.9, seen.before[1]], "the demand in force changes only at the next step");
  assert.deepEqual(seen.next, [0.9, 0.9, 0.9], "after the next step both arms' pucks are 90 % red (45 of 50)");
  // Noise and the observation period, moved while it runs, are phases too.
  const robotStep = await page.evaluate(() => {
    const lab = window.forageLab;
    lab.stepAll(100);
    const input = document.querySelector('#robot input[data-key="vision_period_steps"]');
    input.value = "3";
    input.dispatchEvent(new Event("change"));
    lab.setRobot("turn_noise_sd_deg", 30);
    return { step: lab.state.step, period: lab.counters(0)[7], turn: lab.counters(1)[8] };
  });
  assert.deepEqual([robotStep.period, robotStep.turn], [3, 30]);
  await page.evaluate(() => window.forageLab.stepAll(100));
  const end = await page.evaluate(() => ({ step: window.forageLab.state.step, c: [0, 1].map((a) => window.forageLab.csvCounters(a)) }));
  const text = await page.evaluate(() => window.forageLab.exportText());
  const phases = [
    `[[phase]]\nsteps = ${seen.step}\nshares = [0.3, 0.7]\n`,
    `[[phase]]\nsteps = ${robotStep.step - seen.step}\nshares = [0.9, 0.1]\n`,
    `[[phase]]\nsteps = ${3000 - robotStep.step}\nshares = [0.9, 0.1]\nturn_noise_sd_deg = 30\nvision_period_steps = 3\n`,
  ].join("\n");
  assert.ok(text.includes(phases), text);
  const file = path.join(work, "live.toml");
  fs.writeFileSync(file, text);
  const { lines } = cliRun(file);
  // The live run's counters at its last step against the command line's row for that step.
  for (const [a, name] of ["History1", "History2"].entries()) {
    const row = lines.find((l) => l.startsWith(`${name},0,${end.step},`)).split(",");
    assert.deepEqual(row.slice(3, 12).map(Number), end.c[a], `${name} at step ${end.step}`);
  }
});

test("changing the history length and resetting changes the run", async () => {
  await freshStart();
  await page.evaluate(() => window.forageLab.stepAll(400));
  const before = await page.evaluate(() => window.forageLab.counters(0));
  const input = page.locator('#arm0 input[data-key="history_length"]');
  assert.equal(await input.inputValue(), "20");
  await input.fill("3");
  await input.dispatchEvent("change");
  assert.equal(await page.evaluate(() => window.forageLab.state.step), 0, "a rule key acts at reset");
  assert.equal(await page.evaluate(() => window.forageLab.doc.variant[0].history_length), 3);
  await page.evaluate(() => window.forageLab.stepAll(400));
  const after = await page.evaluate(() => window.forageLab.counters(0));
  assert.notDeepEqual(after, before);
  assert.match(await page.evaluate(() => window.forageLab.exportText()), /name = "History1"\npolicy = "history1"\nhistory_length = 3\n/);
  await input.fill("20");
  await input.dispatchEvent("change");
});

test("Export round-trips through forage run: the same timeseries.csv for a run with no live changes", async () => {
  await freshStart();
  const text = await page.evaluate(() => window.forageLab.exportText());
  const file = path.join(work, "export.toml");
  fs.writeFileSync(file, text);
  const { lines } = cliRun(file);
  // The page's own rows of the exported file, variant by variant, are the command line's file.
  let all = lines[0] + "\n";
  for (const [v, name] of ["History1", "History2"].entries()) {
    const rows = await page.evaluate(([t, v]) => window.forageLab.measures(t, v, 0), [text, v]);
    assert.equal(rows, rowsOf(lines, name, 0), name);
    all += rows.slice(rows.indexOf("\n") + 1);
  }
  assert.equal(all, lines.join("\n"));
  // And the live session steps to the same state: the counters at step 250.
  await page.evaluate(() => window.forageLab.stepAll(250));
  const c = await page.evaluate(() => window.forageLab.csvCounters(0));
  const row = lines.find((l) => l.startsWith("History1,0,250,")).split(",").map(Number);
  assert.deepEqual(c, row.slice(3, 12));
});

test("Open shows a bad file's message exactly as the command line prints it", async () => {
  const bad = path.join(work, "bad.toml");
  fs.writeFileSync(bad, "[world]\nrobots = 20\npucks = \"many\"\n");
  const cli = spawnSync(forage, ["run", "bad.toml", "--quiet"], { cwd: work, encoding: "utf8" });
  assert.equal(cli.status, 2);
  await page.locator("#open").setInputFiles(bad);
  await page.locator("#message").waitFor({ state: "visible" });
  const shown = await page.locator("#message").textContent();
  assert.equal(shown + "\n", cli.stderr);
  assert.match(shown, /^error: bad\.toml:3:9: `world\.pucks`/);
  // A good file opens: the three-task scenario, with one arm and three demand controls.
  await page.locator("#open").setInputFiles(path.join(here, "three-tasks.toml"));
  await page.waitForFunction(() => window.forageLab.doc.name === "three-tasks");
  assert.equal(await page.locator("#message").isVisible(), false);
  assert.equal(await page.locator("#demand input[type=range]").count(), 3);
  assert.equal(await page.evaluate(() => window.forageLab.arms), 1);
});

test("forageLab.measures equals forage run's rows: fig3 History1 run 0 and a three-task scenario", async () => {
  const fig3 = cliRun("fig3", ["--runs", "1"]);
  const fig3Text = fs.readFileSync(path.join(fig3.out, "scenario.toml"), "utf8");
  const got = await page.evaluate((t) => window.forageLab.measures(t, 0, 0), fig3Text);
  assert.equal(got, rowsOf(fig3.lines, "History1", 0));
  assert.equal(got.split("\n").length, 3003, "header, steps 0 to 3000, and the last newline");
  const three = cliRun(path.join(here, "three-tasks.toml"));
  const threeText = fs.readFileSync(path.join(three.out, "scenario.toml"), "utf8");
  assert.equal(await page.evaluate((t) => window.forageLab.measures(t, 0, 0), threeText), rowsOf(three.lines, "deficit", 0));
});

test("clicking a robot opens its panel with its thresholds, stimuli and history", async () => {
  // three-tasks is open: adaptive thresholds and the deficit stimulus.
  await page.evaluate(() => window.forageLab.stepAll(120));
  const at = await page.evaluate(() => window.forageLab.screenOf(0, 4));
  await page.mouse.click(at.x, at.y);
  await page.locator("#robotPanel").waitFor({ state: "visible" });
  const info = await page.evaluate(() => window.forageLab.robotInfo(0, 4));
  assert.equal(info.robot, 4);
  assert.equal(await page.locator("#rTitle").textContent(), "robot 4 (arm 1)");
  assert.deepEqual(await page.locator("#rTheta td").allTextContents(), info.thresholds.map((v) => v.toFixed(3)));
  assert.equal(info.stimuli.length, 3);
  assert.ok(info.history.length > 0 && info.history.length <= 20);
  await page.click("#rClose");
});

test("a scenario with robot events: a removed robot is not drawn, a failed one is grey, added ones come in at their step", async () => {
  // events.toml: remove 4 at step 60, fail 3 at 120, add 5 at 180, restore at 240.
  await page.locator("#open").setInputFiles(path.join(here, "events.toml"));
  await page.waitForFunction(() => window.forageLab.doc.name === "events");
  await freshStart();
  /// The statuses, and each robot's and present puck's place and the pixel at each robot's centre on arena 0.
  const look = () => page.evaluate(() => {
    const lab = window.forageLab, c = document.getElementById("arena0"), box = c.getBoundingClientRect();
    const copy = Object.assign(document.createElement("canvas"), { width: c.width, height: c.height });
    const cc = copy.getContext("2d", { willReadFrequently: true });
    cc.drawImage(c, 0, 0);
    const px = cc.getImageData(0, 0, c.width, c.height).data;
    const statuses = lab.statuses(0);
    const robots = statuses.map((status, r) => {
      const at = lab.screenOf(0, r);
      const x = Math.round((at.x - box.left) * c.width / box.width), y = Math.round((at.y - box.top) * c.height / box.height);
      const i = 4 * (y * c.width + x);
      return { status, x, y, pixel: "#" + [px[i], px[i + 1], px[i + 2]].map((v) => v.toString(16).padStart(2, "0")).join("") };
    });
    const radius = Math.sqrt(lab.doc.world.arena_area_m2 / Math.PI), rr = (c.width / 2 - 4) / radius * lab.doc.robot.diameter_m / 2;
    return { robots, rr, step: lab.state.step, active: document.getElementById("cActive0")?.textContent };
  });
  const before = await look();
  assert.equal(before.robots.length, 21, "16 robots and 5 slots for the robots added");
  assert.deepEqual(before.robots.map((q) => q.status), [...Array(16).fill(0), ...Array(5).fill(3)]);
  await page.evaluate(() => { window.forageLab.stepAll(130); window.forageLab.draw(); });
  const after = await look();
  assert.equal(after.step, 130);
  const removed = after.robots.flatMap((q, r) => (q.status === 2 ? [r] : []));
  const failed = after.robots.flatMap((q, r) => (q.status === 1 ? [r] : []));
  assert.equal(removed.length, 4);
  assert.equal(failed.length, 3);
  assert.equal(after.active, String(16 - 4 - 3), "the counters show the active robots");
  // A slot no body in the arena comes near shows the floor: nothing is drawn at its place.
  const rr = after.rr;
  assert.ok(rr > 2, `robots ${rr} px wide`);
  const clear = (r) => after.robots.every((q, o) => o === r || q.status > 1 || Math.hypot(q.x - after.robots[r].x, q.y - after.robots[r].y) > 4 * rr);
  const lone = [...removed, 16, 17, 18, 19, 20].filter(clear);
  assert.ok(lone.length >= 1, "a removed or pending robot's place is clear of the others");
  for (const r of lone) assert.equal(after.robots[r].pixel, "#eeeeea", `robot ${r} (status ${after.robots[r].status}) is not drawn`);
  for (const r of failed) assert.equal(after.robots[r].pixel, "#888888", `failed robot ${r} is grey`);
  await page.evaluate(() => { window.forageLab.stepAll(51); window.forageLab.draw(); });
  const added = await look();
  assert.equal(added.robots.slice(16).filter((q) => q.status === 0).length, 5, "the 5 robots came in after step 180");
  for (const q of added.robots.slice(16)) assert.notEqual(q.pixel, "#eeeeea", "an added robot is drawn");
});

test("the screenshot: fig3 with two arms after a demand change", async () => {
  await page.goto(pathToFileURL(labHtml).href);
  await page.waitForFunction(() => window.forageLab?.state.ready === true);
  await page.evaluate(() => {
    const lab = window.forageLab;
    for (let i = 0; i < 70; i++) lab.stepAll(10);
    lab.setDemand([0.8, 0.2]);
    for (let i = 0; i < 50; i++) lab.stepAll(10);
    lab.draw();
  });
  const at = await page.evaluate(() => window.forageLab.screenOf(0, 3));
  await page.mouse.click(at.x, at.y);
  const shot = process.env.LAB_SCREENSHOT ?? path.join(process.env.ARTEFACT_DIR ?? work, "lab.png");
  fs.mkdirSync(path.dirname(shot), { recursive: true });
  await page.screenshot({ path: shot });
  assert.ok(fs.statSync(shot).size > 10000);
  assert.deepEqual(problems, [], "no console error or network request in the whole session");
});
