//! Interruptions and resume through the real command: Ctrl-C (SIGINT) stops a job with exit
//! code 130 and leaves no file that looks complete; `--resume` finishes it with outputs byte
//! for byte those of an uninterrupted job; `kill -9` leaves at most temporary files.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Long enough to be interrupted in its middle: 2 variants × 24 runs × 2000 steps.
const LONG: &str = r#"
name = "long"
runs = 24
seed = 5
[[phase]]
steps = 1000
red_fraction = 0.3
[[phase]]
steps = 1000
red_fraction = 0.8
[[variant]]
name = "History1"
[[variant]]
name = "Ratio"
policy = "ratio"
"#;

const OUTPUTS: [&str; 4] = ["scenario.toml", "timeseries.csv", "robots.csv", "summary.json"];

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("forage starts")
}

fn unit_files(units: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(units) else { return Vec::new() };
    entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".bin"))
        .collect()
}

/// Waits until the job has finished a run (a unit file exists), or has ended.
fn wait_for_a_unit(child: &mut Child, units: &Path) {
    // A safety net against a hang, not a timing assertion: the job normally has a unit in 0.1 s.
    let deadline = Instant::now() + Duration::from_secs(120);
    while unit_files(units).is_empty() && child.try_wait().unwrap().is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill").args([name, &child.id().to_string()]).status().expect("kill runs");
    assert!(status.success());
}

fn run(dir: &Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_forage")).args(args).current_dir(dir).output().unwrap();
    (out.status.code().unwrap(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Starts the long job in `out` and interrupts it once it has finished a run.
fn interrupted_job(dir: &Path, out: &str) -> (i32, String) {
    let mut child = spawn(dir, &["run", "long.toml", "--quiet", "--threads", "2", "--out", out]);
    wait_for_a_unit(&mut child, &dir.join(out).join("units"));
    signal(&child, "-INT");
    let output = child.wait_with_output().unwrap();
    (output.status.code().expect("exited, not killed"), String::from_utf8_lossy(&output.stderr).into_owned())
}

#[test]
fn ctrl_c_stops_a_job_and_resume_finishes_it_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("long.toml"), LONG).unwrap();
    let (code, stderr) = run(dir, &["run", "long.toml", "--quiet", "--out", "clean"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!dir.join("clean/units").exists(), "a finished job removes its unit store");

    let (code, stderr) = interrupted_job(dir, "cut");
    assert_eq!(code, 130, "{stderr}");
    assert!(stderr.contains("interrupted: ") && stderr.contains("of 48 runs"), "{stderr}");
    assert!(stderr.contains("cut/units") && stderr.contains("--resume"), "{stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("error:"), "{stderr}");
    let cut = dir.join("cut");
    for name in OUTPUTS {
        assert!(!cut.join(name).exists(), "an interrupted job must not leave {name}");
    }
    let kept = unit_files(&cut.join("units"));
    assert!(!kept.is_empty() && kept.len() < 48, "{kept:?}");

    // A changed scenario is not resumed.
    let (code, stderr) = run(dir, &["run", "long.toml", "--quiet", "--out", "cut", "--resume", "--seed", "6"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("cannot resume") && stderr.contains("another scenario"), "{stderr}");

    // A lost unit and a damaged one are simply run again.
    let mut kept = kept;
    kept.sort();
    std::fs::remove_file(cut.join("units").join(&kept[0])).unwrap();
    if let Some(second) = kept.get(1) {
        let path = cut.join("units").join(second);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    }
    let (code, stderr) = run(dir, &["run", "long.toml", "--out", "cut", "--resume", "--threads", "1"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("resuming: "), "{stderr}");
    for name in OUTPUTS {
        let clean = std::fs::read(dir.join("clean").join(name)).unwrap();
        let resumed = std::fs::read(cut.join(name)).unwrap();
        assert!(clean == resumed, "{name} differs after resume");
    }
    assert!(!cut.join("units").exists(), "the store is removed once summary.json is written");
}

#[test]
fn kill_9_leaves_at_most_temporary_files_and_the_job_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("long.toml"), LONG).unwrap();
    let mut child = spawn(dir, &["run", "long.toml", "--quiet", "--out", "killed"]);
    let units = dir.join("killed/units");
    wait_for_a_unit(&mut child, &units);
    signal(&child, "-KILL");
    let _ = child.wait();
    let out = dir.join("killed");
    for name in OUTPUTS {
        assert!(!out.join(name).exists(), "{name} after kill -9");
    }
    for entry in std::fs::read_dir(&units).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let allowed = name.ends_with(".bin") || name == "hash" || name == "scenario.toml" || name.ends_with(".tmp");
        assert!(allowed, "unexpected file {name} after kill -9");
    }
    let (code, stderr) = run(dir, &["run", "long.toml", "--quiet", "--out", "killed", "--resume"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(out.join("summary.json").is_file());
}

#[test]
fn resume_with_nothing_to_resume_runs_the_whole_job() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("s.toml"), "runs = 2\n[[phase]]\nsteps = 20\nred_fraction = 0.5\n").unwrap();
    let (code, stderr) = run(tmp.path(), &["run", "s.toml", "--out", "o", "--resume"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("nothing to resume"), "{stderr}");
    assert!(tmp.path().join("o/summary.json").is_file());
}

/// Starts `forage ARGS` in `dir`, interrupts it once a unit file exists in `units`, and
/// returns its exit code and stderr.
fn interrupted(dir: &Path, args: &[&str], units: &str) -> (i32, String) {
    let mut child = spawn(dir, args);
    wait_for_a_unit(&mut child, &dir.join(units));
    signal(&child, "-INT");
    let output = child.wait_with_output().unwrap();
    (output.status.code().expect("exited, not killed"), String::from_utf8_lossy(&output.stderr).into_owned())
}

/// Checks that an interrupted command said so as the runtime promises: exit 130, what was
/// kept, how to go on, no panic and no error.
fn check_interrupted(code: i32, stderr: &str, kept_in: &str) {
    assert_eq!(code, 130, "{stderr}");
    assert!(stderr.contains("interrupted") && stderr.contains(kept_in) && stderr.contains("--resume"), "{stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("error:"), "{stderr}");
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for name in names {
        let left = std::fs::read(a.join(name)).unwrap_or_else(|e| panic!("{}: {e}", a.join(name).display()));
        let right = std::fs::read(b.join(name)).unwrap_or_else(|e| panic!("{}: {e}", b.join(name).display()));
        assert!(left == right, "{name} differs between {} and {}", a.display(), b.display());
    }
}

#[test]
fn ctrl_c_stops_a_shard_and_resume_finishes_it_so_that_the_merge_is_the_whole_job() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("long.toml"), LONG).unwrap();
    let (code, stderr) = run(dir, &["run", "long.toml", "--quiet", "--out", "whole"]);
    assert_eq!(code, 0, "{stderr}");

    let args = ["run", "long.toml", "--shard", "1/2", "--quiet", "--threads", "2", "--out", "s1"];
    let (code, stderr) = interrupted(dir, &args, "s1");
    check_interrupted(code, &stderr, "s1");
    let kept = unit_files(&dir.join("s1"));
    assert!(!kept.is_empty() && kept.len() < 24, "a shard of half of 48 runs kept {kept:?}");
    assert!(!dir.join("s1/summary.json").exists());

    let resume = ["run", "long.toml", "--shard", "1/2", "--quiet", "--out", "s1", "--resume"];
    let (code, stderr) = run(dir, &resume);
    assert_eq!(code, 0, "{stderr}");
    let (code, stderr) = run(dir, &["run", "long.toml", "--shard", "2/2", "--quiet", "--out", "s2"]);
    assert_eq!(code, 0, "{stderr}");
    let (code, stderr) = run(dir, &["merge", "merged", "s1", "s2", "--quiet"]);
    assert_eq!(code, 0, "{stderr}");
    same_files(&dir.join("whole"), &dir.join("merged"), &OUTPUTS);
}

#[test]
fn ctrl_c_stops_reproduce_and_resume_finishes_it_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let job = ["reproduce", "fig9", "fig10", "--runs", "3", "--quiet", "--threads", "2"];
    let clean: Vec<&str> = job.iter().copied().chain(["--out", "clean"]).collect();
    let (code, stderr) = run(dir, &clean);
    assert_eq!(code, 0, "{stderr}");

    // Stopped inside the second experiment: the first is finished, the second is kept in part.
    let cut: Vec<&str> = job.iter().copied().chain(["--out", "cut"]).collect();
    let (code, stderr) = interrupted(dir, &cut, "cut/fig10/units");
    check_interrupted(code, &stderr, "fig10");
    assert!(!dir.join("cut/REPRODUCTION.md").exists(), "an interrupted reproduce must not leave a report");
    assert!(!dir.join("cut/fig10/summary.json").exists());
    assert!(dir.join("cut/fig9/summary.json").is_file(), "the finished experiment keeps its outputs");

    let resumed: Vec<&str> = cut.iter().copied().chain(["--resume"]).collect();
    let (code, stderr) = run(dir, &resumed);
    assert_eq!(code, 0, "{stderr}");
    same_files(&dir.join("clean"), &dir.join("cut"), &["REPRODUCTION.md"]);
    for id in ["fig9", "fig10"] {
        same_files(&dir.join("clean").join(id), &dir.join("cut").join(id), &OUTPUTS);
    }
}

/// fig4's runs are fig3's: after fig3, reproduce takes them instead of running them again, and
/// fig4's outputs are the bytes fig4 alone gives.
#[test]
fn reproduce_shares_runs_between_experiments_without_changing_them() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let (code, stderr) = run(dir, &["reproduce", "fig4", "--runs", "2", "--quiet", "--out", "alone"]);
    assert_eq!(code, 0, "{stderr}");
    let (code, stderr) = run(dir, &["reproduce", "fig3", "fig4", "--runs", "2", "--quiet", "--out", "both"]);
    assert_eq!(code, 0, "{stderr}");
    same_files(&dir.join("alone/fig4"), &dir.join("both/fig4"), &OUTPUTS);
}

#[test]
fn ctrl_c_stops_bench_inside_its_timed_job() {
    use std::io::{BufRead, BufReader};
    let tmp = tempfile::tempdir().unwrap();
    let args = ["bench", "--sizes", "20", "--steps", "10", "--policies", "history1", "--memory-robots", "100"];
    let mut child = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .current_dir(tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("forage starts");
    // The timed fig3 job takes seconds; its heading is printed just before it starts.
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    while stdout.read_line(&mut line).unwrap() > 0 && !line.contains("Whole job") {
        line.clear();
    }
    assert!(line.contains("Whole job"), "bench printed no fig3 heading");
    signal(&child, "-INT");
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted") && !stderr.contains("panicked"), "{stderr}");
}
