//! `forage run --record` and `forage view` run for real: the recording changes no other
//! output, holds the run it names, reads back as docs/recording.md describes it, and turns into
//! a self-contained page, a GIF and PNG frames, for two tasks, for five (a recording written
//! here by the documented format, since scenario files cannot list tasks yet) and from a
//! version 1 file. (The page itself is tested in a real browser by `tests/browser/run.sh`.)

use forage::experiment::job::Unit;
use forage::model::scenario::{Adapt, MAX_TASKS, Rgb, Rule, Stimulus, Task};
use forage::policy::BuiltinPolicy;
use forage::record::Recording;
use forage::sim::{RunOptions, Sim, run};

use super::cli::{SHORT, check_error, forage, read, write};

const OUTPUTS: [&str; 4] = ["scenario.toml", "timeseries.csv", "robots.csv", "summary.json"];

#[test]
fn recording_changes_no_other_output_byte() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let plain = forage(tmp.path(), &["run", "short.toml", "--out", "plain", "--quiet"]);
    assert_eq!(plain.code(), 0, "{}", plain.stderr());
    let args = [
        "run",
        "short.toml",
        "--out",
        "rec",
        "--quiet",
        "--record",
        "Ratio, always:2",
        "--record-every",
        "3",
        "--view",
    ];
    let recorded = forage(tmp.path(), &args);
    assert_eq!(recorded.code(), 0, "{}", recorded.stderr());
    for file in OUTPUTS {
        let a = std::fs::read(tmp.path().join("plain").join(file)).unwrap();
        let b = std::fs::read(tmp.path().join("rec").join(file)).unwrap();
        assert!(a == b, "{file} differs with --record");
    }
    assert!(!tmp.path().join("plain/recording.json").exists());
    let replay = tmp.path().join("rec/replay.html");
    assert_eq!(recorded.stdout(), "", "--quiet prints nothing, not even the replay's path");
    assert!(replay.is_file(), "--view writes the replay");

    // The recording holds the run asked for, and its measures are that run's rows.
    let rec: serde_json::Value = serde_json::from_str(&read(tmp.path().join("rec/recording.json"))).unwrap();
    assert_eq!(rec["format"], "forage-recording");
    assert_eq!(rec["version"], 2);
    assert_eq!(
        rec["tasks"],
        serde_json::json!([{"name": "red", "colour": "#c83232"}, {"name": "green", "colour": "#28963c"}])
    );
    assert_eq!(rec["variant"], "Ratio, always");
    assert_eq!(rec["run"], 2);
    assert_eq!(rec["robots"], 20);
    let frame_steps: Vec<u64> = rec["frame_steps"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let mut want: Vec<u64> = (0..=80).step_by(3).collect();
    want.push(80);
    assert_eq!(frame_steps, want, "every third step and the last");
    let red_robots: Vec<String> =
        rec["measures"]["red_robots"].as_array().unwrap().iter().map(|v| v.to_string()).collect();
    let timeseries = read(tmp.path().join("rec/timeseries.csv"));
    let from_csv: Vec<String> = timeseries
        .lines()
        .filter(|line| line.starts_with("\"Ratio, always\",2,"))
        .map(|line| line.split(',').nth(4).unwrap().to_string())
        .collect();
    assert_eq!(red_robots, from_csv);
    // 20 robots × 28 frames × 6 bytes, in base64.
    assert_eq!(rec["frames"].as_str().unwrap().len(), (20 * 28 * 6usize).div_ceil(3) * 4);

    // The page is the template with the data inlined and nothing fetched from anywhere.
    let html = read(&replay);
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(!html.contains("__FORAGE_DATA__"));
    assert!(html.contains("\"variant\":\"Ratio, always\""));
    for fetch in ["http:", "https:", "src=", "<link", "import(", "fetch("] {
        assert!(!html.contains(fetch), "the replay must be self-contained, found {fetch}");
    }

    // Running again without --record removes the stale recording and replay.
    let again = forage(tmp.path(), &["run", "short.toml", "--out", "rec", "--quiet"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
    assert!(!tmp.path().join("rec/recording.json").exists());
    assert!(!tmp.path().join("rec/replay.html").exists());
}

#[test]
fn view_writes_the_page_a_gif_and_png_frames() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "out", "--quiet", "--runs", "1", "--record"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let rec: serde_json::Value = serde_json::from_str(&read(tmp.path().join("out/recording.json"))).unwrap();
    assert_eq!((rec["variant"].as_str(), rec["run"].as_u64()), (Some("History1"), Some(0)), "the default target");
    assert_eq!(rec["frame_steps"].as_array().unwrap().len(), 81);

    let view = forage(tmp.path(), &["view", "out", "--gif", "out.gif", "--frames", "frames", "--stride", "20"]);
    assert_eq!(view.code(), 0, "{}", view.stderr());
    assert!(tmp.path().join("out/replay.html").is_file());
    let gif = std::fs::read(tmp.path().join("out.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"), "an animated GIF");
    let mut pngs: Vec<String> = std::fs::read_dir(tmp.path().join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    pngs.sort();
    // Frames 0, 20, 40, 60, 80 of 81.
    assert_eq!(pngs, ["frame-00000.png", "frame-00001.png", "frame-00002.png", "frame-00003.png", "frame-00004.png"]);
    let png = std::fs::read(tmp.path().join("frames/frame-00004.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
}

/// `--size WxH` sets the GIF's and the PNG frames' size (default 800×480); a size out of its
/// bounds, or not WxH, or `--size` without `--gif` or `--frames`, exits 2 saying what is expected.
#[test]
fn view_size_sets_the_images_size_within_bounds() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "out", "--quiet", "--runs", "1", "--record"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    // The GIF's logical screen is 16-bit little-endian after its 6-byte signature; a PNG's
    // IHDR holds 32-bit big-endian sides from byte 16.
    let gif_size = |name: &str| {
        let b = std::fs::read(tmp.path().join(name)).unwrap();
        (u16::from_le_bytes([b[6], b[7]]) as u32, u16::from_le_bytes([b[8], b[9]]) as u32)
    };
    let png_size = |name: &str| {
        let b = std::fs::read(tmp.path().join(name)).unwrap();
        (u32::from_be_bytes([b[16], b[17], b[18], b[19]]), u32::from_be_bytes([b[20], b[21], b[22], b[23]]))
    };
    for (size, want) in [(None, (800, 480)), (Some("1600x960"), (1600, 960)), (Some("400X240"), (400, 240))] {
        let mut args = vec!["view", "out", "--gif", "r.gif", "--frames", "frames", "--stride", "40"];
        args.extend(size.iter().flat_map(|s| ["--size", s]));
        let view = forage(tmp.path(), &args);
        assert_eq!(view.code(), 0, "{}", view.stderr());
        assert_eq!(gif_size("r.gif"), want, "{size:?}");
        assert_eq!(png_size("frames/frame-00002.png"), want, "{size:?}");
    }
    for bad in ["399x240", "800x239", "4097x480", "800x5000", "800", "800x480x2", "wide", "-800x480", "0x0"] {
        let view = forage(tmp.path(), &["view", "out", "--gif", "bad.gif", "--size", bad]);
        check_error(&view, 2, &["--size", "expected WIDTHxHEIGHT in pixels, from 400x240 to 4096x4096", bad]);
    }
    check_error(&forage(tmp.path(), &["view", "out", "--size", "800x480"]), 2, &["--gif", "--frames"]);
    assert!(!tmp.path().join("bad.gif").exists());
}

#[test]
fn bad_recording_requests_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = |args: &[&str]| forage(tmp.path(), &[&["run", "short.toml", "--quiet"], args].concat());
    check_error(&run(&["--record", "History9"]), 2, &["History9", "`History1`", "`Ratio, always`"]);
    check_error(&run(&["--record", "History1:3"]), 2, &["run 3", "out of range", "0 to 2"]);
    check_error(&forage(tmp.path(), &["run", "--record", "short.toml"]), 2, &["put the scenario before --record"]);
    check_error(&run(&["--record", "History1:x"]), 2, &["`x`", "run number"]);
    check_error(&run(&["--view"]), 2, &["--record"]);
    check_error(&run(&["--record-every", "5"]), 2, &["--record"]);
    check_error(&run(&["--record", "--record-every", "0"]), 2, &["record-every"]);
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    check_error(&forage(tmp.path(), &["view", "empty"]), 2, &["empty", "recording.json", "--record"]);
    write(tmp.path(), "empty/recording.json", "{\"format\": \"something else\"}");
    check_error(&forage(tmp.path(), &["view", "empty"]), 2, &["not a forage recording"]);
}

/// A GIF and PNG frames that `forage view` writes into the output folder are forage's: the
/// manifest lists them, and the next job into the folder removes them instead of refusing the
/// folder as holding files forage did not write. A GIF written elsewhere is not listed.
#[test]
fn a_gif_and_frames_written_into_the_folder_are_forages() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let record = ["run", "short.toml", "--out", "out", "--quiet", "--runs", "1", "--record"];
    let run = forage(tmp.path(), &record);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let args = ["view", "out", "--gif", "out/r.gif", "--frames", "out/frames", "--stride", "40"];
    let view = forage(tmp.path(), &args);
    assert_eq!(view.code(), 0, "{}", view.stderr());
    let view = forage(tmp.path(), &["view", "out", "--gif", "elsewhere.gif", "--frames", "out", "--stride", "80"]);
    assert_eq!(view.code(), 0, "{}", view.stderr());
    let manifest = read(tmp.path().join("out/.forage"));
    let listed: Vec<&str> = manifest.lines().skip(1).collect();
    for name in ["replay.html", "r.gif", "frames/frame-00000.png", "frames/frame-00002.png", "frame-00001.png"] {
        assert!(listed.contains(&name), "{name} is not in the manifest:\n{manifest}");
    }
    assert!(!manifest.contains("elsewhere.gif"), "{manifest}");
    let again = forage(tmp.path(), &["run", "short.toml", "--out", "out", "--quiet", "--runs", "1"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
    for gone in ["r.gif", "frames", "frame-00000.png", "replay.html"] {
        assert!(!tmp.path().join("out").join(gone).exists(), "{gone} outlived the job that replaced it");
    }
    assert!(tmp.path().join("elsewhere.gif").is_file());
}

/// `forage view` on a finished folder without a recording names the folder's own scenario in
/// its hint, and the hint, followed as printed, records that job and changes none of its
/// outputs (it does not run fig3 over them).
#[test]
fn view_without_a_recording_hints_at_the_folders_own_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--out", "my run", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let before: Vec<Vec<u8>> =
        OUTPUTS.iter().map(|f| std::fs::read(tmp.path().join("my run").join(f)).unwrap()).collect();
    let view = forage(tmp.path(), &["view", "my run"]);
    let hint = "`forage run 'my run/scenario.toml' --record --out 'my run'`";
    check_error(&view, 2, &["my run has no recording.json", "its own scenario", hint]);
    // The hint as a shell reads it: the quoted words are one argument each.
    let words = ["run", "my run/scenario.toml", "--record", "--out", "my run", "--quiet"];
    let followed = forage(tmp.path(), &words);
    assert_eq!(followed.code(), 0, "{}", followed.stderr());
    for (file, before) in OUTPUTS.iter().zip(before) {
        assert!(std::fs::read(tmp.path().join("my run").join(file)).unwrap() == before, "{file} changed");
    }
    assert!(tmp.path().join("my run/recording.json").is_file());
    assert_eq!(forage(tmp.path(), &["view", "my run"]).code(), 0);
}

/// Standard padded base64, as docs/recording.md specifies the streams (written here apart
/// from forage's own).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = (0..3).fold(0u32, |n, i| n << 8 | u32::from(*chunk.get(i).unwrap_or(&0)));
        for i in 0..4 {
            out.push(if i <= chunk.len() { ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char } else { '=' });
        }
    }
    out
}

fn unbase64(text: &str) -> Vec<u8> {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let n = chunk.iter().fold(0u32, |n, &c| n << 6 | ALPHABET.iter().position(|&a| a == c).unwrap_or(0) as u32);
        out.extend(&[(n >> 16) as u8, (n >> 8) as u8, n as u8][..3 - pad]);
    }
    out
}

fn u16_at(bytes: &[u8], o: usize) -> u16 {
    u16::from_le_bytes([bytes[o], bytes[o + 1]])
}

fn u32_at(bytes: &[u8], o: usize) -> u32 {
    u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
}

/// `s`'s run `run_idx` of its first variant, recorded through the library as `forage run
/// --record` records it.
fn library_recording(s: &forage::Scenario, run_idx: u64, every: u64) -> Recording {
    let variant = &s.variants[0];
    let policy = BuiltinPolicy::for_variant(variant);
    let mut recording = Recording::new(every, variant.total_steps());
    let mut on_step = |sim: &Sim<'_, BuiltinPolicy>| recording.record(sim);
    let seed = Unit { variant_idx: 0, run_idx }.seed(s);
    run(s, variant, &policy, seed, RunOptions { on_step: Some(&mut on_step), ..RunOptions::default() }).unwrap();
    recording
}

/// What `forage run --record` writes, decoded by docs/recording.md alone, is the run the
/// library records: every robot's position, task and behaviour, the pucks, the histories
/// with their estimates, and the thresholds.
#[test]
fn the_recording_reads_back_as_documented() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let args =
        ["run", "short.toml", "--out", "out", "--quiet", "--runs", "1", "--record", "History1", "--record-every", "3"];
    let recorded = forage(tmp.path(), &args);
    assert_eq!(recorded.code(), 0, "{}", recorded.stderr());
    let rec: serde_json::Value = serde_json::from_str(&read(tmp.path().join("out/recording.json"))).unwrap();
    let s = forage::config::parse(SHORT, "short.toml").unwrap();
    let want = library_recording(&s, 0, 3);

    let n_tasks = rec["tasks"].as_array().unwrap().len();
    let n_robots = rec["robots"].as_u64().unwrap() as usize;
    assert_eq!((n_tasks, n_robots), (2, 20));
    assert_eq!((&rec["threshold_data"], &rec["stimulus_data"]), (&serde_json::Value::Null, &serde_json::Value::Null));
    for (theta, want) in rec["thresholds"].as_array().unwrap().iter().zip(&want.thresholds) {
        let theta: Vec<f64> = theta.as_array().unwrap().iter().map(|t| t.as_f64().unwrap()).collect();
        assert!(theta.len() == 2 && theta.iter().zip(want).all(|(t, w)| (t - w).abs() < 1e-15), "{theta:?}");
    }
    let scale = rec["position_scale_m"].as_f64().unwrap();
    let frames = unbase64(rec["frames"].as_str().unwrap());
    assert_eq!(frames.len(), want.frames.len() * n_robots * 6);
    for (f, frame) in want.frames.iter().enumerate() {
        for (r, pose) in frame.robots.iter().enumerate() {
            let o = (f * n_robots + r) * 6;
            let x = f64::from(i16::from_le_bytes([frames[o], frames[o + 1]])) * scale;
            assert!((x - pose.position.x).abs() <= scale, "frame {f}, robot {r}");
            // The state byte: the task in bits 0–2, the behaviour above.
            assert_eq!((frames[o + 5] & 7, frames[o + 5] >> 3), (pose.task.0, pose.behaviour as u8));
        }
    }
    let pucks = unbase64(rec["puck_data"].as_str().unwrap());
    assert_eq!(pucks.len(), want.puck_events.len() * 13);
    for (p, event) in pucks.chunks_exact(13).zip(&want.puck_events) {
        assert_eq!((u32_at(p, 0) as u64, u32_at(p, 4) as usize), (event.step, event.puck_idx));
        assert_eq!((p[12] & 7, p[12] >> 3 & 1 == 1), (event.puck.colour.0, event.puck.present));
    }
    let length = rec["history_length"].as_u64().unwrap() as usize;
    let width = 10 + 2 * n_tasks + length.div_ceil(2);
    let histories = unbase64(rec["history_data"].as_str().unwrap());
    assert_eq!(histories.len(), want.histories.len() * width);
    for (h, event) in histories.chunks_exact(width).zip(&want.histories) {
        assert_eq!((u32_at(h, 0) as u64, u32_at(h, 4) as usize), (event.step, event.robot_idx));
        let entries: Vec<u8> =
            (0..u16_at(h, 8) as usize).map(|i| h[10 + 2 * n_tasks + i / 2] >> (4 * (i % 2)) & 15).collect();
        assert_eq!(entries, event.history.iter().map(|t| t.0).collect::<Vec<_>>());
        for task in 0..n_tasks {
            let got = u16_at(h, 10 + 2 * task);
            let want = event.estimate.map_or(65535, |e| (e[task] * 10000.0).round() as u16);
            assert_eq!(got, want, "estimate of task {task}");
        }
    }
}

/// A five-task recording in the documented format (written here from the library's record of
/// a run with adaptive thresholds and the `deficit` stimulus) opens in `forage view`: the page,
/// and a GIF and PNG frames whose palette has each task's colour.
#[test]
fn a_five_task_recording_exports_to_a_gif() {
    let tasks = [
        ("red", Rgb(200, 50, 50)),
        ("green", Rgb(40, 150, 60)),
        ("blue", Rgb(40, 90, 200)),
        ("amber", Rgb(230, 160, 20)),
        ("violet", Rgb(140, 60, 170)),
    ];
    let mut s = forage::config::parse(SHORT, "short.toml").unwrap();
    s.tasks = tasks.iter().map(|&(name, colour)| Task { name: name.into(), colour }).collect();
    for phases in std::iter::once(&mut s.phases).chain(s.variants.iter_mut().map(|v| &mut v.phases)) {
        for (idx, phase) in phases.iter_mut().enumerate() {
            phase.shares = (0..5).map(|t| if t == idx { 0.6 } else { 0.1 }).collect();
        }
    }
    s.variants[0].rule = Rule {
        adapt: Some(Adapt { learn: 0.05, forget: 0.01 }),
        stimulus: Stimulus::Deficit { gain: 0.1, max: 2.0 },
        ..Rule::default()
    };
    let recording = library_recording(&s, 0, 2);
    let n = 5;
    let arena = recording.geometry.arena_radius_m;
    let scale = arena / 32000.0;
    let q = |v: f64| ((v / scale).round() as i16).to_le_bytes();
    let mut frames = Vec::new();
    let (mut thresholds, mut stimuli) = (Vec::new(), Vec::new());
    for frame in &recording.frames {
        for (r, pose) in frame.robots.iter().enumerate() {
            frames.extend(q(pose.position.x));
            frames.extend(q(pose.position.y));
            frames.push((pose.heading_rad.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * 256.0) as u8);
            frames.push(pose.task.0 | (pose.behaviour as u8) << 3);
            for &t in &frame.thresholds[r][..n] {
                thresholds.extend(((t * 65535.0).round() as u16).to_le_bytes());
            }
            let own: Option<[f64; MAX_TASKS]> = frame.stimuli.get(r).copied().flatten();
            for task in 0..n {
                stimuli.extend(own.map_or(65535, |s| (s[task] / 2.0 * 65534.0).round() as u16).to_le_bytes());
            }
        }
    }
    let mut pucks = Vec::new();
    for e in &recording.puck_events {
        pucks.extend((e.step as u32).to_le_bytes());
        pucks.extend((e.puck_idx as u32).to_le_bytes());
        pucks.extend(q(e.puck.position.x));
        pucks.extend(q(e.puck.position.y));
        pucks.push(e.puck.colour.0 | u8::from(e.puck.present) << 3);
    }
    let mut histories = Vec::new();
    for e in &recording.histories {
        histories.extend((e.step as u32).to_le_bytes());
        histories.extend((e.robot_idx as u32).to_le_bytes());
        histories.extend((e.history.len() as u16).to_le_bytes());
        for task in 0..n {
            histories.extend(e.estimate.map_or(65535, |est| (est[task] * 10000.0).round() as u16).to_le_bytes());
        }
        let mut entries = vec![0u8; recording.history_length.div_ceil(2)];
        for (i, t) in e.history.iter().enumerate() {
            entries[i / 2] |= t.0 << (4 * (i % 2));
        }
        histories.extend(entries);
    }
    let names: Vec<&str> = tasks.iter().map(|t| t.0).collect();
    let mut measures = serde_json::Map::new();
    for field in forage::model::measure::step_fields(&names) {
        let values: Vec<serde_json::Value> =
            recording.measures.iter().map(|m| field.kind.json(field.read(m))).collect();
        measures.insert(field.name.clone(), values.into());
    }
    let steps = recording.total_steps;
    let file = serde_json::json!({
        "format": "forage-recording", "version": 2, "scenario": "five", "variant": "History1", "policy": "history1",
        "run": 0, "seed": s.seed, "total_steps": steps, "record_every": 2, "robots": recording.thresholds.len(),
        "pucks": recording.n_pucks, "history_length": recording.history_length, "arena_radius_m": arena,
        "robot_radius_m": recording.geometry.robot_radius_m, "camera_half_angle_rad": 0.5, "camera_range_m": 5.0,
        "ir_range_m": 0.5, "ir_angles_rad": [-1.0, 1.0], "position_scale_m": scale,
        "tasks": tasks.iter().map(|(name, c)| serde_json::json!({"name": name, "colour": c.to_string()})).collect::<Vec<_>>(),
        "phases": [[0, 40, [0.6, 0.1, 0.1, 0.1, 0.1]], [40, 80, [0.1, 0.6, 0.1, 0.1, 0.1]]],
        "thresholds": recording.thresholds.iter().map(|t| t[..n].to_vec()).collect::<Vec<_>>(),
        "measures": measures,
        "frame_steps": recording.frames.iter().map(|f| f.step).collect::<Vec<_>>(), "frames": base64(&frames),
        "threshold_data": base64(&thresholds), "stimulus_scale": 2.0 / 65534.0, "stimulus_data": base64(&stimuli),
        "puck_events": recording.puck_events.len(), "puck_data": base64(&pucks),
        "history_events": recording.histories.len(), "history_data": base64(&histories),
    });
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("five")).unwrap();
    write(tmp.path(), "five/recording.json", &file.to_string());
    let view = forage(tmp.path(), &["view", "five", "--gif", "five.gif", "--frames", "frames", "--stride", "10"]);
    assert_eq!(view.code(), 0, "{}", view.stderr());
    let html = read(tmp.path().join("five/replay.html"));
    assert!(html.contains("{\"name\":\"violet\",\"colour\":\"#8c3caa\"}"));
    assert_eq!(std::fs::read_dir(tmp.path().join("frames")).unwrap().count(), 5, "frames 0, 10, 20, 30, 40 of 41");

    let gif = std::fs::read(tmp.path().join("five.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    // The global colour table follows the 13-byte header; its size is 2^(1 + bits 0–2 of byte 10).
    assert!(gif[10] & 0x80 != 0, "a global palette");
    let entries = 2usize << (gif[10] & 7);
    let palette: Vec<[u8; 3]> = gif[13..13 + 3 * entries].chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    for (name, Rgb(r, g, b)) in &tasks[2..] {
        assert!(palette.contains(&[*r, *g, *b]), "{name}'s robots in the palette");
        let puck = [*r, *g, *b].map(|c| (u16::from(c) + 255).div_ceil(2) as u8);
        assert!(palette.contains(&puck), "{name}'s lighter pucks in the palette");
    }
    // Red and green keep the replay's own colours.
    assert!(palette.contains(&[214, 39, 40]) && palette.contains(&[44, 160, 44]));
}

/// A version 1 recording (two tasks, written before forage had more) still opens: `forage view`
/// upgrades it, and the page it writes holds version 2.
#[test]
fn a_version_1_recording_opens() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("old")).unwrap();
    let fixture = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/recording-v1.json");
    write(tmp.path(), "old/recording.json", &read(fixture));
    let view = forage(tmp.path(), &["view", "old", "--gif", "old.gif"]);
    assert_eq!(view.code(), 0, "{}", view.stderr());
    let html = read(tmp.path().join("old/replay.html"));
    assert!(html.contains("\"version\":2") && html.contains("\"tasks\":[{\"name\":\"red\",\"colour\":\"#c83232\"}"));
    assert!(html.contains("\"thresholds\":[[") && !html.contains("thresholds_red"));
    assert!(std::fs::read(tmp.path().join("old.gif")).unwrap().starts_with(b"GIF89a"));
    // The recording itself is left as it was.
    assert_eq!(read(tmp.path().join("old/recording.json")), read(fixture));
    write(tmp.path(), "old/recording.json", &read(fixture).replace("\"version\":1", "\"version\":7"));
    check_error(&forage(tmp.path(), &["view", "old"]), 2, &["version 7", "versions 1 and 2"]);
}

/// FNV-1a, 64 bits: a digest, not a checksum against tampering.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// A run without robot events is recorded byte for byte as before events could be recorded:
/// the digest is of the recording that build wrote (`forage run short.toml --record
/// "Ratio, always:2" --record-every 3`), without its `measures` object, whose keys follow the
/// simulator's table of measures (a new measure adds a key there, as docs/recording.md says).
#[test]
fn a_recording_without_events_is_the_one_written_before_events() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let args = ["run", "short.toml", "--out", "rec", "--quiet", "--record", "Ratio, always:2", "--record-every", "3"];
    let run = forage(tmp.path(), &args);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let text = read(tmp.path().join("rec/recording.json"));
    for key in ["\"events\"", "\"status_changes\"", "\"status_data\""] {
        assert!(!text.contains(key), "{key} in a recording without events");
    }
    let start = text.find(",\"measures\":{").unwrap();
    let end = start + text[start..].find('}').unwrap();
    let rest = format!("{}{}", &text[..start], &text[end + 1..]);
    assert_eq!(fnv1a(rest.as_bytes()), 1055152882641134854, "recording.json without its measures");
}

/// The recording of a run with robot events lists each event with the robots robots.csv says
/// it touched, and its status changes (decoded by docs/recording.md alone) give at every step
/// the active robots of timeseries.csv; the page carries them.
#[test]
fn a_recording_with_events_has_the_events_and_the_statuses() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = "name = \"events\"\nruns = 1\n[world]\nrobots = 16\npucks = 40\narena_area_m2 = 252\n\
                    [[phase]]\nsteps = 150\nred_fraction = 0.3\n\
                    [[event]]\nstep = 30\nremove = 4\nselect = \"task:red\"\n[[event]]\nstep = 60\nfail = 3\n\
                    [[event]]\nstep = 90\nadd = 5\n[[event]]\nstep = 120\nrestore = true\n\
                    [[variant]]\nname = \"History1\"\npolicy = \"history1\"\n";
    write(tmp.path(), "events.toml", scenario);
    let run = forage(
        tmp.path(),
        &["run", "events.toml", "--out", "rec", "--quiet", "--record", "--record-every", "7", "--view"],
    );
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let rec: serde_json::Value = serde_json::from_str(&read(tmp.path().join("rec/recording.json"))).unwrap();
    assert_eq!(rec["version"], 2);
    assert_eq!(rec["robots"], 21, "16 robots and a slot for each robot added");
    let events: Vec<(u64, String, Vec<u64>)> = rec["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let robots = e["robots"].as_array().unwrap().iter().map(|r| r.as_u64().unwrap()).collect();
            (e["step"].as_u64().unwrap(), e["kind"].as_str().unwrap().to_string(), robots)
        })
        .collect();
    let kinds: Vec<(u64, &str, usize)> = events.iter().map(|(s, k, r)| (*s, k.as_str(), r.len())).collect();
    assert_eq!(kinds, [(30, "remove", 4), (60, "fail", 3), (90, "add", 5), (120, "restore", 4)]);
    assert_eq!(events[2].2, [16, 17, 18, 19, 20]);

    // robots.csv's event columns name the same robots.
    let robots_csv = read(tmp.path().join("rec/robots.csv"));
    let mut lines = robots_csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for ((step, _, robots), column) in events.iter().zip(["removed_at", "failed_at", "added_at", "restored_at"]) {
        let c = col(column);
        let from_csv: Vec<u64> =
            rows.iter().filter(|r| r[c] == step.to_string()).map(|r| r[col("robot")].parse().unwrap()).collect();
        assert_eq!(&from_csv, robots, "{column}");
    }

    // The status stream: 9-byte records (step u32, robot u32, status u8), every robot active
    // until a record says otherwise.
    let bytes = unbase64(rec["status_data"].as_str().unwrap());
    assert_eq!(bytes.len(), rec["status_changes"].as_u64().unwrap() as usize * 9);
    let changes: Vec<(u64, usize, u8)> =
        bytes.chunks_exact(9).map(|c| (u64::from(u32_at(c, 0)), u32_at(c, 4) as usize, c[8])).collect();
    assert_eq!(
        changes.iter().filter(|c| c.0 == 0).map(|c| (c.1, c.2)).collect::<Vec<_>>(),
        [(16, 3), (17, 3), (18, 3), (19, 3), (20, 3)]
    );
    let timeseries = read(tmp.path().join("rec/timeseries.csv"));
    let mut lines = timeseries.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let active_col = header.iter().position(|h| *h == "active_robots").unwrap();
    let mut status = [0u8; 21];
    let mut next = changes.iter().peekable();
    for (step, line) in lines.enumerate() {
        while let Some(c) = next.next_if(|c| c.0 <= step as u64) {
            status[c.1] = c.2;
        }
        let active = status.iter().filter(|&&s| s == 0).count();
        assert_eq!(line.split(',').nth(active_col).unwrap(), active.to_string(), "step {step}");
        if step == 100 {
            assert_eq!(status.iter().filter(|&&s| s == 1).count(), 3, "failed at step {step}");
            assert_eq!(status.iter().filter(|&&s| s == 2).count(), 4, "removed at step {step}");
        }
    }
    assert!(next.next().is_none());
    let html = read(tmp.path().join("rec/replay.html"));
    assert!(html.contains("\"status_data\":\"") && html.contains("\"kind\":\"restore\""));

    // The GIF export reads it too, and refuses a damaged status stream with exit 2.
    let view = forage(tmp.path(), &["view", "rec", "--gif", "rec.gif", "--stride", "10"]);
    assert_eq!(view.code(), 0, "{}", view.stderr());
    let mut damaged = rec.clone();
    damaged["status_changes"] = (bytes.len() / 9 + 1).into();
    write(tmp.path(), "rec/recording.json", &damaged.to_string());
    check_error(&forage(tmp.path(), &["view", "rec", "--gif", "rec.gif"]), 2, &["status changes are damaged"]);
}
