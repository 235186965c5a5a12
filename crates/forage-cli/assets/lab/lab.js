// The live lab's script: instantiates the inlined WebAssembly module (asynchronously: Chromium
// refuses to compile a large module synchronously on the main thread), keeps the set-up as a
// scenario document (the library's resolved TOML, read and written by the small TOML reader and
// writer below), runs one session of the module per arm, draws the arenas and the charts, and
// exposes `window.forageLab` for scripts and tests.
"use strict";
(() => {
  const encoder = new TextEncoder();
  const decoder = new TextDecoder();
  const $ = (id) => document.getElementById(id);
  const TASK_COLOURS = ["#c83232", "#28963c", "#1f6fc8", "#d08c00", "#8a3ccf", "#1a9a9a", "#c8328c", "#6b6b6b"];
  const TASK_NAMES = ["red", "green", "blue", "amber", "violet", "teal", "pink", "grey"];
  const DASHES = [[], [6, 3], [2, 3], [8, 3, 2, 3]];
  // Where the counters' per-task slots start and how many a task has (crates/forage-wasm lab.rs).
  const PER_TASK = 10, TASK_SLOTS = 6;
  // The variant keys the page offers and their values; the library's resolved file says which
  // apply to a variant (a key that does not apply is not written, so no control is shown).
  const CHOICES = {
    policy: ["history1", "history2", "ratio", "stochastic", "fixed"],
    thresholds: ["even", "random", "equal"], weights: ["uniform", "newest", "oldest"],
    estimate_weights: ["uniform", "newest", "oldest"], ratio_switch: ["proportional", "always"],
    ratio_history: ["shared", "separate"], choice: ["argmax", "cumulative"],
    response: ["deterministic", "sigmoid"], stimulus: ["demand", "deficit"], vision_clock: ["moving", "steps"],
  };
  // The rule keys a change of which makes others apply or not (a new set of controls).
  const SHAPING = ["policy", "response", "adapt", "stimulus", "choice"];
  // Per-arm robot keys (written as the variant's [variant.robot] table).
  const ARM_ROBOT_KEYS = ["vision_period_steps", "vision_clock", "camera_half_angle_deg", "camera_range_m", "switch_pause_steps"];
  const WORLD_KEYS = ["robots", "pucks", "regenerate", "pucks_are_obstacles"];
  const ROBOT_KEYS = ["speed_noise_sd", "ir_noise_sd_m", "vision_clock"];
  // The robot keys a phase may set: changed while it runs, they act from the next step.
  const LIVE_ROBOT_KEYS = ["turn_noise_sd_deg", "heading_noise_sd_deg", "vision_period_steps"];
  // Their counters' slots (crates/forage-wasm lab.rs `Counter`): the values the next step runs with.
  const LIVE_ROBOT_SLOTS = { vision_period_steps: 7, turn_noise_sd_deg: 8, heading_noise_sd_deg: 9 };
  // A robot's status in the status view (robot events): a failed robot is a grey body, a removed
  // one and one not added yet are not drawn.
  const ACTIVE = 0, FAILED = 1, FAILED_COLOUR = "#888888";
  const STATUS_NAMES = ["active", "failed", "removed", "not added yet"];
  /// Whether robot `r` of view `v` has a body in the arena (active or failed).
  const inArena = (v, r) => v.statuses[r] <= FAILED;

  // ---------------------------------------------------------------------------------------
  // TOML: the subset the library's resolved file uses (tables, arrays of tables, strings,
  // numbers, booleans, arrays, inline tables), read into plain objects and written back.

  function stripComment(line) {
    let inString = false;
    for (let i = 0; i < line.length; i++) {
      const c = line[i];
      if (c === "\\" && inString) i++;
      else if (c === '"') inString = !inString;
      else if (c === "#" && !inString) return line.slice(0, i);
    }
    return line;
  }

  function tableAt(doc, path) {
    let t = doc;
    for (const k of path) {
      let next = t[k] ??= {};
      if (Array.isArray(next)) next = next[next.length - 1];
      t = next;
    }
    return t;
  }

  function parseValue(text) {
    // Inline tables ({ red = 0.5 }) become JSON objects; the rest is JSON already.
    const json = text.replace(/([{,]\s*)([A-Za-z0-9_-]+)\s*=/g, '$1"$2":');
    return JSON.parse(json);
  }

  function parseToml(text) {
    const doc = {};
    let current = doc;
    for (const raw of text.split("\n")) {
      const line = stripComment(raw).trim();
      if (!line) continue;
      let m;
      if ((m = line.match(/^\[\[([\w.]+)\]\]$/))) {
        const path = m[1].split(".");
        const parent = tableAt(doc, path.slice(0, -1));
        (parent[path[path.length - 1]] ??= []).push((current = {}));
      } else if ((m = line.match(/^\[([\w.]+)\]$/))) {
        current = tableAt(doc, m[1].split("."));
      } else {
        const eq = line.indexOf("=");
        current[line.slice(0, eq).trim()] = parseValue(line.slice(eq + 1).trim());
      }
    }
    return doc;
  }

  function tomlValue(v) {
    if (typeof v === "string") return JSON.stringify(v);
    if (typeof v === "number" || typeof v === "boolean") return String(v);
    if (Array.isArray(v)) return `[${v.map(tomlValue).join(", ")}]`;
    return `{ ${Object.entries(v).map(([k, x]) => `${k} = ${tomlValue(x)}`).join(", ")} }`;
  }

  const isTable = (v) => v !== null && typeof v === "object" && !Array.isArray(v);
  const isTables = (v) => Array.isArray(v) && v.length > 0 && isTable(v[0]);

  function writeTable(obj, prefix, out) {
    for (const [k, v] of Object.entries(obj)) if (!isTable(v) && !isTables(v)) out.push(`${k} = ${tomlValue(v)}`);
    for (const [k, v] of Object.entries(obj)) {
      const name = prefix ? `${prefix}.${k}` : k;
      if (isTable(v) && !(prefix && k === "shares")) {
        out.push("", `[${name}]`);
        writeTable(v, name, out);
      } else if (isTables(v)) {
        for (const t of v) {
          out.push("", `[[${name}]]`);
          writeTable(t, name, out);
        }
      }
    }
  }

  function writeToml(doc) {
    const out = [];
    writeTable(doc, "", out);
    return out.join("\n") + "\n";
  }

  // ---------------------------------------------------------------------------------------
  // The module.

  let w = null;

  function withBytes(bytes, f) {
    const ptr = w.forage_alloc(bytes.length);
    new Uint8Array(w.memory.buffer, ptr, bytes.length).set(bytes);
    try { return f(ptr, bytes.length); } finally { w.forage_dealloc(ptr, bytes.length); }
  }

  const lastAnswer = () => decoder.decode(new Uint8Array(w.memory.buffer, w.forage_result_ptr(), w.forage_result_len()));

  /// The file `bytes` checked by the library as `forage run NAME` checks it: { ok, text }.
  function check(bytes, name) {
    const nameBytes = encoder.encode(name);
    const code = withBytes(bytes, (p, n) => withBytes(nameBytes, (q, m) => w.forage_check(p, n, q, m)));
    return { ok: code === 0, text: lastAnswer() };
  }

  function measures(text, variant, run) {
    const code = withBytes(encoder.encode(text), (p, n) => w.forage_measures(p, n, variant, run));
    const answer = lastAnswer();
    if (code !== 0) throw new Error(answer);
    return answer;
  }

  // ---------------------------------------------------------------------------------------
  // The lab's state.

  const state = { ready: false, playing: false, step: 0, total: 0, firstFrameMs: null, frames: 0, error: null };
  let doc = null; // the set-up: the scenario document, every arm a variant
  let arms = []; // { handle, canvas, series: [] }
  let demandSeries = []; // [step, shares...]
  let nTasks = 2;
  let inspected = null; // { arm, robot }

  const variants = () => doc.variant;
  const taskNames = () => doc.task ? doc.task.map((t) => t.name) : ["red", "green"];
  const taskColours = () => doc.task ? doc.task.map((t, i) => t.colour ?? TASK_COLOURS[i]) : TASK_COLOURS.slice(0, 2);

  function showMessage(text) {
    const m = $("message");
    m.textContent = text ?? "";
    m.hidden = !text;
    state.error = text ?? null;
  }

  /// The document with the arms' variants only, the seed and the run of the header, one run.
  function runDoc() {
    const d = structuredClone(doc);
    d.seed = Number($("seed").value);
    d.first_run = Number($("run").value);
    d.runs = 1;
    d.variant = d.variant.slice(0, Number($("arms").value));
    delete d.sweep;
    return d;
  }

  /// Takes the library's resolved file as the set-up (after checking what the page made of it).
  function adopt(resolvedText) {
    const parsed = parseToml(resolvedText);
    if (parsed.sweep) {
      delete parsed.sweep;
      showMessage("the lab runs each variant once: this file's sweeps are left out (run them with forage run)");
    }
    doc = parsed;
    nTasks = taskNames().length;
    $("seed").value = doc.seed ?? 1;
  }

  /// Applies `edit` to a copy of the set-up; keeps it if the library accepts the result.
  function tryEdit(edit) {
    const next = structuredClone(doc);
    edit(next);
    const checked = check(encoder.encode(writeToml(next)), "lab.toml");
    if (!checked.ok) {
      showMessage(`error: ${checked.text}`);
      render();
      return false;
    }
    showMessage(null);
    adopt(checked.text);
    reset();
    render();
    return true;
  }

  function reset() {
    for (const a of arms) w.forage_lab_free(a.handle);
    const text = writeToml(runDoc());
    const run = Number($("run").value);
    arms = [];
    for (let i = 0; i < Number($("arms").value); i++) {
      const handle = withBytes(encoder.encode(text), (p, n) => w.forage_lab_new(p, n, i, run));
      if (handle === 0) {
        showMessage(`error: ${lastAnswer()}`);
        break;
      }
      arms.push({ handle, canvas: null, series: [], view: null });
    }
    state.step = 0;
    demandSeries = [];
    renderArms();
    refresh();
    draw();
  }

  /// Reads every arm's views out of the module's memory.
  function refresh() {
    for (const a of arms) {
      const n = w.forage_lab_view(a.handle);
      const buffer = w.memory.buffer;
      const ptr = (k) => w.forage_lab_view_ptr(a.handle, k);
      const pucks = w.forage_lab_pucks_present();
      a.view = {
        n,
        positions: new Float32Array(buffer, ptr(0), 2 * n),
        headings: new Float32Array(buffer, ptr(1), n),
        tasks: new Uint8Array(buffer, ptr(2), n),
        // 0 active, 1 failed, 2 removed, 3 not added yet (robot events; all 0 without them).
        statuses: new Uint8Array(buffer, ptr(6), n),
        pucks: new Float32Array(buffer, ptr(4), 3 * pucks),
        counters: Float64Array.from(new Float64Array(buffer, ptr(5), PER_TASK + 8 * TASK_SLOTS)),
      };
      const c = a.view.counters;
      state.step = c[0];
      state.total = c[1];
      // A robot share is a share of the active robots (all of them in a run without events).
      a.view.active = a.view.statuses.reduce((sum, s) => sum + (s === ACTIVE), 0);
      const shares = [], errs = [];
      for (let t = 0; t < nTasks; t++) {
        const share = a.view.active ? c[PER_TASK + t * TASK_SLOTS] / a.view.active : 0;
        shares.push(share);
        errs.push(Math.abs(share - c[PER_TASK + t * TASK_SLOTS + 3]));
      }
      const last = a.series[a.series.length - 1];
      if (!last || last[0] !== state.step) a.series.push([state.step, errs.reduce((x, y) => x + y, 0) / nTasks, ...shares]);
    }
    if (arms.length) {
      const c = arms[0].view.counters;
      const d = [];
      for (let t = 0; t < nTasks; t++) d.push(c[PER_TASK + t * TASK_SLOTS + 4]);
      const last = demandSeries[demandSeries.length - 1];
      if (!last || last[0] !== state.step) demandSeries.push([state.step, ...d]);
    }
  }

  /// Counter `k` of task `t` of arm `a` (0 robots, 1 foraged, 2 switches to it, 3 puck share,
  /// 4 demand of the last step, 5 demand of the next).
  const taskCounter = (a, t, k) => arms[a].view.counters[PER_TASK + t * TASK_SLOTS + k];

  function stepAll(n) {
    for (const a of arms) w.forage_lab_step(a.handle, n);
    refresh();
  }

  /// The demand from the next step, in every arm; before the first step, the first phase's.
  function setDemand(shares) {
    if (state.step === 0) {
      return tryEdit((d) => {
        delete d.phase[0].red_fraction;
        d.phase[0].shares = shares;
      });
    }
    for (const a of arms) {
      const code = withBytes(new Uint8Array(Float64Array.from(shares).buffer), (p) => w.forage_lab_set_demand(a.handle, p, shares.length));
      if (code !== 0) {
        showMessage(`error: ${lastAnswer()}`);
        return false;
      }
    }
    refresh();
    renderDemand();
    return true;
  }

  /// Robot key `key` (one a phase may set) at `value` from the next step, in every arm; before
  /// the first step, the scenario's.
  function setRobot(key, value) {
    if (state.step === 0) return tryEdit((d) => { d.robot[key] = value; });
    const v = (k) => (k === key ? value : k === "vision_period_steps" ? -1 : NaN);
    for (const a of arms) {
      if (w.forage_lab_set_robot(a.handle, v("turn_noise_sd_deg"), v("heading_noise_sd_deg"), v("vision_period_steps")) !== 0) {
        showMessage(`error: ${lastAnswer()}`);
        refresh();
        renderSide();
        return false;
      }
    }
    showMessage(null);
    refresh();
    return true;
  }

  /// The set-up as a scenario file: the arms, the seed and run, and the demand schedule in
  /// force (the live changes as the phases they made).
  function exportText() {
    const d = runDoc();
    if (arms.length && state.step > 0) {
      const code = w.forage_lab_phases(arms[0].handle);
      if (code === 0) d.phase = parseToml(lastAnswer()).phase;
    }
    return "# forage lab: the set-up and its live demand changes; `forage run FILE` runs it to the same numbers.\n" + writeToml(d);
  }

  // ---------------------------------------------------------------------------------------
  // Controls.

  function control(label, value, when, onChange, choices) {
    const row = document.createElement("div");
    row.className = "row";
    const name = document.createElement("span");
    name.textContent = label;
    let input;
    if (choices) {
      input = document.createElement("select");
      for (const c of choices) input.append(new Option(c, c, false, c === value));
      input.onchange = () => onChange(input.value);
    } else if (typeof value === "boolean") {
      input = document.createElement("input");
      input.type = "checkbox";
      input.checked = value;
      input.onchange = () => onChange(input.checked);
    } else if (typeof value === "number") {
      input = document.createElement("input");
      input.type = "number";
      input.step = "any";
      input.value = String(value);
      input.onchange = () => onChange(Number(input.value));
    } else {
      input = document.createElement("input");
      input.value = Array.isArray(value) ? value.join(",") : String(value);
      input.onchange = () => onChange(Array.isArray(value) ? input.value.split(",").map((s) => s.trim()) : input.value);
    }
    input.dataset.key = label;
    const tag = document.createElement("span");
    tag.className = `when ${when}`;
    tag.textContent = when === "now" ? "now" : "at reset";
    row.append(name, input, tag);
    return row;
  }

  /// Each task's share of the demand: moving one rescales the others so that they stay a
  /// distribution (in hundredths).
  function renderDemand() {
    const box = $("demand");
    box.textContent = "";
    const names = taskNames();
    const current = arms.length ? names.map((_, t) => taskCounter(0, t, 5)) : names.map(() => 1 / names.length);
    const pct = apportion(current.map((s) => s * 100), 100);
    names.forEach((name, t) => {
      const row = document.createElement("div");
      row.className = "row";
      const label = document.createElement("span");
      label.innerHTML = `<span class="swatch" style="background:${taskColours()[t]}"></span>${name}`;
      const input = document.createElement("input");
      input.type = "range";
      input.min = "0"; input.max = "100"; input.step = "1";
      input.value = String(pct[t]);
      input.id = `demand${t}`;
      const out = document.createElement("span");
      out.textContent = `${pct[t]} %`;
      input.onchange = () => setDemand(redistribute(pct, t, Number(input.value)).map((p) => p / 100));
      input.oninput = () => { out.textContent = `${input.value} %`; };
      const tag = document.createElement("span");
      tag.className = "when now";
      tag.textContent = "now";
      row.append(label, input, out, tag);
      box.append(row);
    });
  }

  /// Whole numbers near `values` that sum to `total` (largest remainders).
  function apportion(values, total) {
    const floors = values.map(Math.floor);
    let left = total - floors.reduce((a, b) => a + b, 0);
    const order = values.map((v, i) => [v - Math.floor(v), i]).sort((a, b) => b[0] - a[0] || a[1] - b[1]);
    for (const [, i] of order) if (left-- > 0) floors[i]++;
    return floors;
  }

  /// Task `t` at `value` hundredths, the others scaled to the rest.
  function redistribute(pct, t, value) {
    const others = pct.reduce((a, b, i) => a + (i === t ? 0 : b), 0);
    const rest = 100 - value;
    const scaled = pct.map((p, i) => (i === t ? 0 : others > 0 ? (p * rest) / others : rest / (pct.length - 1)));
    const whole = apportion(scaled, rest);
    whole[t] = value;
    return whole;
  }

  function setTasks(n) {
    tryEdit((d) => {
      const steps = d.phase.reduce((s, p) => s + p.steps, 0);
      d.task = Array.from({ length: n }, (_, i) => ({ name: TASK_NAMES[i], colour: TASK_COLOURS[i] }));
      const even = apportion(Array(n).fill(100 / n), 100).map((p) => p / 100);
      d.phase = [{ steps, shares: even }];
      for (const v of d.variant) delete v.task_order;
    });
  }

  function renderSide() {
    const world = $("world");
    world.textContent = "";
    world.append(control("tasks", String(nTasks), "reset", (v) => setTasks(Number(v)), ["2", "3", "4", "5", "6", "7", "8"]));
    for (const k of WORLD_KEYS) world.append(control(k, doc.world[k], "reset", (v) => tryEdit((d) => { d.world[k] = v; })));
    const robot = $("robot");
    robot.textContent = "";
    for (const k of LIVE_ROBOT_KEYS) {
      const value = arms.length ? arms[0].view.counters[LIVE_ROBOT_SLOTS[k]] : doc.robot[k];
      robot.append(control(k, value, "now", (v) => setRobot(k, v)));
    }
    for (const k of ROBOT_KEYS) robot.append(control(k, doc.robot[k], "reset", (v) => tryEdit((d) => { d.robot[k] = v; }), CHOICES[k]));
  }

  function renderArms() {
    const box = $("armsBox");
    box.textContent = "";
    arms.forEach((a, i) => {
      const v = variants()[i];
      const div = document.createElement("div");
      div.className = "arm";
      div.id = `arm${i}`;
      const title = document.createElement("b");
      title.textContent = `arm ${i + 1}: ${v.name}`;
      const canvas = document.createElement("canvas");
      canvas.width = 262; canvas.height = 262;
      canvas.id = `arena${i}`;
      canvas.onclick = (e) => pick(i, e);
      a.canvas = canvas;
      const details = document.createElement("details");
      details.open = arms.length <= 2;
      const summary = document.createElement("summary");
      summary.textContent = "rule (at reset)";
      details.append(summary);
      for (const [k, value] of Object.entries(v)) {
        if (k === "name" || isTable(value) || isTables(value)) continue;
        details.append(control(k, value, "reset", (x) => tryEdit((d) => {
          if (SHAPING.includes(k)) d.variant[i] = { name: d.variant[i].name, [k]: x, ...(k === "policy" ? {} : { policy: d.variant[i].policy }), ...(d.variant[i].robot ? { robot: d.variant[i].robot } : {}) };
          else d.variant[i][k] = x;
        }), CHOICES[k]));
      }
      for (const k of ARM_ROBOT_KEYS) {
        const value = v.robot?.[k] ?? doc.robot[k];
        details.append(control(k, value, "reset", (x) => tryEdit((d) => { (d.variant[i].robot ??= {})[k] = x; }), CHOICES[k]));
      }
      div.append(title, canvas, details);
      box.append(div);
    });
  }

  function render() {
    renderSide();
    renderDemand();
    renderArms();
    draw();
  }

  /// Grows the scenario's variants to `n` arms (a new arm copies the last one).
  function setArms(n) {
    const have = doc.variant.length;
    for (let i = have; i < n; i++) {
      const copy = structuredClone(doc.variant[have - 1]);
      copy.name = `${copy.name}_${i + 1}`;
      doc.variant.push(copy);
    }
    reset();
    render();
  }

  // ---------------------------------------------------------------------------------------
  // Drawing.

  function arenaScale(a) {
    const radius = Math.sqrt((doc.world.arena_area_m2 ?? 315) / Math.PI);
    const size = a.canvas.width;
    return { radius, k: (size / 2 - 4) / radius, c: size / 2 };
  }

  function drawArena(a) {
    const ctx = a.canvas.getContext("2d");
    const { radius, k, c } = arenaScale(a);
    const colours = taskColours();
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, a.canvas.width, a.canvas.height);
    ctx.beginPath();
    ctx.arc(c, c, radius * k, 0, 2 * Math.PI);
    ctx.fillStyle = "#eeeeea";
    ctx.fill();
    ctx.lineWidth = 3;
    ctx.strokeStyle = "#333";
    ctx.stroke();
    const v = a.view;
    if (!v) return;
    const rr = Math.max(1.2, ((doc.robot.diameter_m ?? 0.3) / 2) * k);
    const many = v.n > 2000 || v.pucks.length > 6000;
    if (many) {
      drawPixels(ctx, a, v, k, c, colours);
    } else {
      const pr = Math.max(1, (doc.world.puck_radius_m ?? 0.05) * k * 1.5);
      for (let i = 0; i < v.pucks.length; i += 3) {
        ctx.fillStyle = colours[v.pucks[i + 2]];
        ctx.fillRect(c + v.pucks[i] * k - pr, c - v.pucks[i + 1] * k - pr, 2 * pr, 2 * pr);
      }
      // Removed robots and robots not added yet are not drawn; failed ones are grey bodies.
      for (let t = -1; t < nTasks; t++) {
        ctx.fillStyle = t < 0 ? FAILED_COLOUR : colours[t];
        ctx.beginPath();
        for (let r = 0; r < v.n; r++) {
          if (t < 0 ? v.statuses[r] !== FAILED : v.statuses[r] !== ACTIVE || v.tasks[r] !== t) continue;
          const x = c + v.positions[2 * r] * k, y = c - v.positions[2 * r + 1] * k;
          ctx.moveTo(x + rr, y);
          ctx.arc(x, y, rr, 0, 2 * Math.PI);
        }
        ctx.fill();
      }
    }
    if (!many) {
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (let r = 0; r < v.n; r++) {
        if (v.statuses[r] !== ACTIVE) continue;
        const x = c + v.positions[2 * r] * k, y = c - v.positions[2 * r + 1] * k, h = v.headings[r];
        ctx.moveTo(x, y);
        ctx.lineTo(x + Math.cos(h) * rr * 1.6, y - Math.sin(h) * rr * 1.6);
      }
      ctx.stroke();
    }
    if (inspected && inspected.arm === arms.indexOf(a) && inArena(v, inspected.robot)) {
      const r = inspected.robot;
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(c + v.positions[2 * r] * k, c - v.positions[2 * r + 1] * k, rr + 4, 0, 2 * Math.PI);
      ctx.stroke();
    }
  }

  /// A large swarm drawn into the canvas's pixels: a puck a pixel, a robot two by two, in
  /// its task's colour (thousands of path calls a frame would cost more than the step).
  function drawPixels(ctx, a, v, k, c, colours) {
    const W = a.canvas.width, H = a.canvas.height;
    const image = ctx.getImageData(0, 0, W, H);
    const px = new Uint32Array(image.data.buffer);
    const rgba = colours.map((hex) => {
      const n = parseInt(hex.slice(1), 16);
      return (0xff << 24) | ((n & 0xff) << 16) | (n & 0xff00) | (n >> 16);
    });
    const put = (x, y, colour) => {
      if (x >= 0 && y >= 0 && x < W && y < H) px[y * W + x] = colour;
    };
    for (let i = 0; i < v.pucks.length; i += 3) put(Math.round(c + v.pucks[i] * k), Math.round(c - v.pucks[i + 1] * k), rgba[v.pucks[i + 2]] & 0x99ffffff);
    const failed = (0xff << 24) | 0x888888;
    for (let r = 0; r < v.n; r++) {
      if (!inArena(v, r)) continue;
      const colour = v.statuses[r] === FAILED ? failed : rgba[v.tasks[r]];
      const x = Math.round(c + v.positions[2 * r] * k), y = Math.round(c - v.positions[2 * r + 1] * k);
      put(x, y, colour); put(x + 1, y, colour); put(x, y + 1, colour); put(x + 1, y + 1, colour);
    }
    ctx.putImageData(image, 0, 0);
  }

  function drawChart(canvas, series, column, max, withDemand) {
    const ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height, pad = 4;
    ctx.clearRect(0, 0, W, H);
    const total = Math.max(state.total, 1);
    const x = (s) => pad + ((W - 2 * pad) * s) / total;
    const y = (v) => H - pad - ((H - 2 * pad) * v) / max;
    const colours = taskColours();
    const line = (points, col, colour, dash, width) => {
      ctx.strokeStyle = colour;
      ctx.setLineDash(dash);
      ctx.lineWidth = width;
      ctx.beginPath();
      const stride = Math.max(1, Math.floor(points.length / 1500));
      for (let i = 0; i < points.length; i += stride) {
        const p = points[i];
        if (i === 0) ctx.moveTo(x(p[0]), y(p[col])); else ctx.lineTo(x(p[0]), y(p[col]));
      }
      ctx.stroke();
    };
    if (withDemand) for (let t = 0; t < nTasks; t++) line(demandSeries, 1 + t, "#0000003a", [], 5);
    arms.forEach((a, i) => {
      if (withDemand) for (let t = 0; t < nTasks; t++) line(a.series, 2 + t, colours[t], DASHES[i], 1.5);
      else line(a.series, column, "#333", DASHES[i], 1.5);
    });
    ctx.setLineDash([]);
  }

  function drawCounters() {
    const names = taskNames();
    const rows = [`<tr><th>arm</th><th>task</th><th>robots</th><th>demand</th><th>puck share</th><th>foraged</th><th>switches to</th></tr>`];
    arms.forEach((a, i) => {
      names.forEach((name, t) => {
        rows.push(`<tr><td>${t === 0 ? `${i + 1} ${variants()[i].name}` : ""}</td><td>${name}</td><td id="cRobots${i}_${t}">${taskCounter(i, t, 0)}</td>` +
          `<td>${taskCounter(i, t, 4).toFixed(2)}</td><td>${taskCounter(i, t, 3).toFixed(3)}</td><td id="cForaged${i}_${t}">${taskCounter(i, t, 1)}</td><td id="cSwitches${i}_${t}">${taskCounter(i, t, 2)}</td></tr>`);
      });
      const c = a.view.counters;
      const err = a.series.length ? a.series[a.series.length - 1][1] : 0;
      const v = a.view, away = v.n - v.active;
      const active = away ? `active robots <span id="cActive${i}">${v.active}</span> of ${v.n}, ` : "";
      rows.push(`<tr><td></td><td colspan="6" style="text-align:left">${active}allocation error <span id="cError${i}">${err.toFixed(3)}</span>, wandering ${c[3]}, blocked ${c[4]}, decisions ${c[5]}</td></tr>`);
    });
    $("counters").innerHTML = rows.join("");
    $("legend").innerHTML = arms.map((a, i) => `<span>arm ${i + 1} ${["solid", "dashed", "dotted", "dash-dot"][i]}: ${variants()[i].name}</span>`).join(" · ");
  }

  function draw() {
    if (!arms.length || !arms[0].view) return;
    for (const a of arms) drawArena(a);
    drawChart($("chartShare"), null, 0, 1, true);
    drawChart($("chartError"), null, 1, 0.5, false);
    drawCounters();
    if (inspected) drawRobotPanel();
    $("stepLabel").textContent = `step ${state.step} / ${state.total}`;
    state.frames++;
    if (state.firstFrameMs === null) state.firstFrameMs = performance.now();
  }

  // ---------------------------------------------------------------------------------------
  // The robot inspector.

  function pick(armIdx, event) {
    const a = arms[armIdx];
    const rect = a.canvas.getBoundingClientRect();
    const { k, c } = arenaScale(a);
    const px = event.clientX - rect.left, py = event.clientY - rect.top;
    let best = -1, bestD = Infinity;
    for (let r = 0; r < a.view.n; r++) {
      if (!inArena(a.view, r)) continue;
      const d = Math.hypot(c + a.view.positions[2 * r] * k - px, c - a.view.positions[2 * r + 1] * k - py);
      if (d < bestD) { bestD = d; best = r; }
    }
    inspected = bestD < 12 ? { arm: armIdx, robot: best } : null;
    $("robotPanel").hidden = !inspected;
    draw();
  }

  function robotInfo(armIdx, robot) {
    const code = w.forage_lab_robot(arms[armIdx].handle, robot);
    if (code !== 0) throw new Error(lastAnswer());
    return JSON.parse(lastAnswer());
  }

  function drawRobotPanel() {
    const info = robotInfo(inspected.arm, inspected.robot);
    const names = taskNames(), colours = taskColours();
    const cells = (values) => values.map((v) => `<td>${v.toFixed(3)}</td>`).join("");
    const history = info.history.map((t) => `<span class="swatch" style="background:${colours[t]}"></span>`).join("");
    $("rTitle").textContent = `robot ${info.robot} (arm ${inspected.arm + 1})`;
    $("rTable").innerHTML = (info.status ? `<tr><th>status</th><td colspan="8" id="rStatus">${STATUS_NAMES[info.status]}</td></tr>` : "") +
      `<tr><th>task</th><td colspan="8" id="rTask">${names[info.task]}</td></tr>` +
      `<tr><th></th>${names.map((n) => `<td>${n}</td>`).join("")}</tr>` +
      `<tr id="rTheta"><th>θ</th>${cells(info.thresholds)}</tr>` +
      (info.stimuli ? `<tr id="rStimuli"><th>stimulus</th>${cells(info.stimuli)}</tr>` : "") +
      `<tr><th>history</th><td colspan="8" id="rHistory" style="text-align:left">${history} (${info.history.length} / ${info.history_length})</td></tr>`;
  }

  // ---------------------------------------------------------------------------------------
  // Running.

  function frame() {
    if (state.playing) {
      const speed = $("speed").value;
      if (speed === "max") {
        const until = performance.now() + 14;
        do { for (const a of arms) w.forage_lab_step(a.handle, 50); } while (performance.now() < until && !finished());
        refresh();
      } else stepAll(Number(speed));
      if (finished()) setPlaying(false);
      draw();
    }
    requestAnimationFrame(frame);
  }

  const finished = () => {
    if (!arms.length) return true;
    return w.forage_lab_step(arms[0].handle, 0) >= state.total;
  };

  function setPlaying(on) {
    state.playing = on && arms.length > 0;
    $("play").textContent = state.playing ? "❚❚ pause" : "▶ play";
  }

  function openFile(file) {
    file.arrayBuffer().then((buffer) => {
      const checked = check(new Uint8Array(buffer), file.name);
      if (!checked.ok) {
        showMessage(`error: ${checked.text}`);
        return;
      }
      showMessage(null);
      adopt(checked.text);
      $("arms").value = String(Math.min(4, doc.variant.length));
      setPlaying(false);
      reset();
      render();
    });
  }

  function wire() {
    $("play").onclick = () => setPlaying(!state.playing);
    $("step").onclick = () => { setPlaying(false); stepAll(1); draw(); };
    $("reset").onclick = () => { setPlaying(false); reset(); render(); };
    $("arms").onchange = () => setArms(Number($("arms").value));
    $("export").onclick = () => { $("exportText").value = exportText(); $("exportPanel").hidden = false; };
    $("exportClose").onclick = () => { $("exportPanel").hidden = true; };
    $("copy").onclick = () => navigator.clipboard?.writeText($("exportText").value);
    $("download").onclick = () => {
      const a = document.createElement("a");
      a.href = URL.createObjectURL(new Blob([$("exportText").value], { type: "text/plain" }));
      a.download = `${doc.name ?? "lab"}.toml`;
      a.click();
      URL.revokeObjectURL(a.href);
    };
    $("open").onchange = () => { if ($("open").files[0]) openFile($("open").files[0]); };
    $("rClose").onclick = () => { inspected = null; $("robotPanel").hidden = true; draw(); };
    document.addEventListener("dragover", (e) => e.preventDefault());
    document.addEventListener("drop", (e) => {
      e.preventDefault();
      if (e.dataTransfer.files[0]) openFile(e.dataTransfer.files[0]);
    });
    document.addEventListener("keydown", (e) => {
      if (e.target.tagName === "INPUT" || e.target.tagName === "TEXTAREA") return;
      if (e.key === " ") { e.preventDefault(); setPlaying(!state.playing); }
      if (e.key === "Escape") { inspected = null; $("robotPanel").hidden = true; $("exportPanel").hidden = true; }
    });
  }

  async function start() {
    state.startMs = performance.now();
    const text = atob(document.getElementById("forageModule").textContent);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    state.decodedMs = performance.now();
    const { instance } = await WebAssembly.instantiate(bytes);
    w = instance.exports;
    state.instantiatedMs = performance.now();
    const checked = check(encoder.encode(FORAGE_LAB_SCENARIO), "scenario.toml");
    if (!checked.ok) { showMessage(`error: ${checked.text}`); return; }
    adopt(checked.text);
    state.checkedMs = performance.now();
    $("arms").value = String(Math.min(2, doc.variant.length));
    wire();
    reset();
    state.resetMs = performance.now();
    render();
    state.ready = true;
    state.readyMs = performance.now();
    requestAnimationFrame(frame);
  }

  window.forageLab = {
    state,
    /// The rows of timeseries.csv that `forage run` writes for variant `variant` and run `run`
    /// of the scenario `text` (header first), run in the page.
    measures: async (text, variant, run) => measures(text, variant, run),
    check: (text, name) => check(encoder.encode(text), name),
    exportText, stepAll, setDemand, draw, reset: () => { reset(); render(); }, setPlaying,
    counters: (a) => Array.from(arms[a].view.counters),
    /// Arm `a`'s robots' statuses: 0 active, 1 failed, 2 removed, 3 not added yet.
    statuses: (a) => Array.from(arms[a].view.statuses),
    failedColour: FAILED_COLOUR,
    /// Arm `a`'s counters in the order of timeseries.csv's columns for two tasks from
    /// red_robots to decisions.
    csvCounters: (a) => {
      const c = arms[a].view.counters, t = (task, k) => c[PER_TASK + task * TASK_SLOTS + k];
      return [t(0, 0), t(0, 1), t(1, 1), t(0, 2), t(1, 2), t(0, 3), c[3], c[4], c[5]];
    },
    setRobot,
    taskCounter, robotInfo,
    screenOf: (armIdx, robot) => {
      const a = arms[armIdx];
      const rect = a.canvas.getBoundingClientRect();
      const { k, c } = arenaScale(a);
      return { x: rect.left + c + a.view.positions[2 * robot] * k, y: rect.top + c - a.view.positions[2 * robot + 1] * k };
    },
    get arms() { return arms.length; },
    get doc() { return doc; },
    parseToml, writeToml,
  };
  start().catch((e) => { showMessage(`the lab failed to start: ${e.message}`); throw e; });
})();
