//! `forage run --record` and `forage view` run for real: the recording changes no other
//! output, holds the run it names, and turns into a self-contained page, a GIF and PNG frames.
//! (The page itself is tested in a real browser by `tests/browser/run.sh`.)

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
