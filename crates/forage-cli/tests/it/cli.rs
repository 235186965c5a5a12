//! The `forage` command run for real, in a temporary folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A short scenario: two variants, two phases, a few steps.
pub(crate) const SHORT: &str = r#"
name = "short"
runs = 3
seed = 11
[[phase]]
steps = 40
red_fraction = 0.3
[[phase]]
steps = 40
red_fraction = 0.8
[[variant]]
name = "History1"
policy = "history1"
[[variant]]
name = "Ratio, always"
policy = "ratio"
ratio_switch = "always"
"#;

pub(crate) struct Run {
    output: Output,
}

impl Run {
    pub(crate) fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.output.stdout).into_owned()
    }

    pub(crate) fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }

    pub(crate) fn code(&self) -> i32 {
        self.output.status.code().expect("forage was not killed by a signal")
    }
}

pub(crate) fn forage(dir: &Path, args: &[&str]) -> Run {
    let output = Command::new(env!("CARGO_BIN_EXE_forage")).args(args).current_dir(dir).output().expect("forage runs");
    Run { output }
}

pub(crate) fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

pub(crate) fn read(path: impl AsRef<Path>) -> String {
    std::fs::read_to_string(path.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", path.as_ref().display()))
}

/// Checks that a failing command exits with `code` and that its stderr holds every word.
pub(crate) fn check_error(run: &Run, code: i32, words: &[&str]) {
    let stderr = run.stderr();
    assert_eq!(run.code(), code, "stderr: {stderr}");
    for word in words {
        assert!(stderr.contains(word), "stderr lacks {word:?}: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_short_scenario_writes_all_four_files() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--threads", "2"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let out = tmp.path().join("forage-out/short");
    for file in ["scenario.toml", "timeseries.csv", "robots.csv", "summary.json"] {
        assert!(out.join(file).is_file(), "{file} missing");
        assert!(run.stdout().contains(file), "the paths written are printed");
    }
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());

    let timeseries = read(out.join("timeseries.csv"));
    let mut lines = timeseries.lines();
    assert_eq!(
        lines.next().unwrap(),
        "variant,run,step,red_robots,foraged_red,foraged_green,switches_to_red,switches_to_green,red_puck_fraction,wandering_steps,blocked,decisions,moving_steps,green_robots,green_puck_fraction,active_robots"
    );
    // 2 variants × 3 runs × (80 steps + step 0).
    assert_eq!(lines.count(), 2 * 3 * 81);
    assert!(timeseries.contains("\"Ratio, always\",2,80,"), "names with commas are quoted");

    let robots = read(out.join("robots.csv"));
    assert!(
        robots.starts_with(
            "variant,run,robot,theta_red,foraged_red,foraged_green,switches_to_red,switches_to_green,theta_green,theta_red_end,theta_green_end,steps_on_red,steps_on_green,removed_at,failed_at,added_at,restored_at,decisions\n"
        )
    );
    assert_eq!(robots.lines().count(), 1 + 2 * 3 * 20);

    let summary: serde_json::Value = serde_json::from_str(&read(out.join("summary.json"))).unwrap();
    assert_eq!(summary["scenario"], "short");
    assert_eq!(summary["runs"], 3);
    assert_eq!(summary["steps"], 80);
    assert_eq!(summary["seed"], 11);
    let phase = &summary["variants"][0]["phases"][1];
    assert_eq!(phase["start"], 40);
    assert_eq!(phase["end"], 80);
    for key in [
        "red_puck_fraction",
        "red_robot_fraction",
        "foraged_red",
        "foraged_green",
        "switches_to_red",
        "switches_to_green",
    ] {
        assert!(phase[key]["mean"].is_number() && phase[key]["sd"].is_number(), "phase lacks {key}");
    }
    for key in
        ["foraged_red", "foraged_green", "switches_to_red", "switches_to_green", "wandering_steps", "blocked", "energy"]
    {
        assert!(summary["variants"][1]["total"][key]["mean"].is_number(), "total lacks {key}");
    }
    assert!(run.stdout().contains("History1") && run.stdout().contains("±"), "a table is printed:\n{}", run.stdout());
}

#[test]
fn the_resolved_scenario_repeats_the_run_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let first = forage(tmp.path(), &["run", "short.toml", "--out", "a", "--quiet", "--runs", "2", "--seed", "5"]);
    assert_eq!(first.code(), 0, "{}", first.stderr());
    assert_eq!(first.stdout(), "", "--quiet prints nothing");
    let again = forage(tmp.path(), &["run", "a/scenario.toml", "--out", "b", "--quiet"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
    for file in ["timeseries.csv", "robots.csv", "summary.json", "scenario.toml"] {
        assert_eq!(read(tmp.path().join("a").join(file)), read(tmp.path().join("b").join(file)), "{file} differs");
    }
}

#[test]
fn one_thread_and_two_threads_write_identical_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    for (dir, threads) in [("t1", "1"), ("t2", "2")] {
        let run = forage(tmp.path(), &["run", "short.toml", "--out", dir, "--threads", threads, "--quiet"]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
    }
    for file in ["timeseries.csv", "robots.csv", "summary.json", "scenario.toml"] {
        let one = std::fs::read(tmp.path().join("t1").join(file)).unwrap();
        let two = std::fs::read(tmp.path().join("t2").join(file)).unwrap();
        assert!(one == two, "{file} differs between 1 and 2 threads");
    }
}

#[test]
fn a_misspelt_key_exits_2_and_names_the_key_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "bad.toml", "runs = 2\n[world]\nrobots = 20\npukcs = 50\n");
    let run = forage(tmp.path(), &["run", "bad.toml"]);
    check_error(&run, 2, &["bad.toml:4", "pukcs", "world.pukcs", "unknown field", "expected one of"]);
}

#[test]
fn an_unknown_scenario_name_lists_the_builtins() {
    let tmp = tempfile::tempdir().unwrap();
    let run = forage(tmp.path(), &["run", "fig99"]);
    check_error(&run, 2, &["fig99", "fig3"]);
}

#[test]
fn bad_values_and_files_are_refused_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &[&str])] = &[
        ("neg.toml", "[world]\nrobots = -3\n", &["neg.toml:2", "world.robots", "from 1"]),
        ("frac.toml", "[[phase]]\nsteps = 5\nred_fraction = 2.0\n", &["frac.toml:3", "phase[0].red_fraction"]),
        ("crowd.toml", "[world]\narena_area_m2 = 2.0\nrobots = 50\n", &["crowd.toml:3", "do not fit"]),
        ("syntax.toml", "runs = [\n", &["syntax.toml:", "invalid TOML"]),
        ("policy.toml", "[[variant]]\npolicy = \"greedy\"\n", &["policy.toml:2", "greedy", "history1"]),
    ];
    for (name, text, words) in cases {
        write(tmp.path(), name, text);
        check_error(&forage(tmp.path(), &["run", name]), 2, words);
    }
    check_error(&forage(tmp.path(), &["run", "missing.toml"]), 2, &["missing.toml"]);
    std::fs::create_dir(tmp.path().join("dir.toml")).unwrap();
    check_error(&forage(tmp.path(), &["run", "dir.toml"]), 2, &["directory"]);
    std::fs::write(tmp.path().join("latin1.toml"), b"name = \"caf\xe9\"\n").unwrap();
    check_error(&forage(tmp.path(), &["run", "latin1.toml"]), 2, &["UTF-8"]);
    check_error(&forage(tmp.path(), &["run", "--threads", "0"]), 2, &["threads"]);
}

#[test]
fn scenarios_lists_and_show_prints_a_runnable_file() {
    let tmp = tempfile::tempdir().unwrap();
    let list = forage(tmp.path(), &["scenarios"]);
    assert_eq!(list.code(), 0);
    assert!(list.stdout().starts_with("fig3 "), "{}", list.stdout());
    let show = forage(tmp.path(), &["show", "fig3"]);
    assert_eq!(show.code(), 0);
    let text = show.stdout();
    for key in
        ["vision_clock", "puck_wall_margin_m", "ir_noise_sd_m", "switch_cost", "ratio_switch", "[[phase]]", "History2"]
    {
        assert!(text.contains(key), "show lacks {key}");
    }
    write(tmp.path(), "copy.toml", &text);
    let run = forage(tmp.path(), &["run", "copy.toml", "--runs", "1", "--quiet", "--out", "copy"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
}

#[test]
fn a_closed_stdout_pipe_is_not_a_panic() {
    use std::process::Stdio;
    let tmp = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(["show", "fig3"])
        .current_dir(tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before forage writes, as with `forage show fig3 | head -0`.
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `forage show` of every built-in writes every key that applies to each variant and only
/// those, so that the file it prints shows the same file again; and a copy runs the built-in's
/// results byte for byte.
#[test]
fn show_spells_out_every_key_that_applies_and_its_file_shows_the_same() {
    let tmp = tempfile::tempdir().unwrap();
    let list = forage(tmp.path(), &["scenarios"]).stdout();
    let names: Vec<&str> = list.lines().filter_map(|line| line.split_whitespace().next()).collect();
    assert!(names.len() >= 20 && names.contains(&"specialisation"), "{list}");
    for name in &names {
        let shown = forage(tmp.path(), &["show", name]);
        assert_eq!(shown.code(), 0, "{name}: {}", shown.stderr());
        let text = shown.stdout();
        write(tmp.path(), &format!("{name}.toml"), &text);
        let again = forage(tmp.path(), &["show", &format!("{name}.toml")]);
        assert_eq!(again.code(), 0, "{name}: {}", again.stderr());
        assert_eq!(again.stdout(), text, "{name}: the shown file shows the same file");
        for key in ["first_run = ", "[[task]]", "vision_clock = ", "switch_cost = "] {
            assert!(text.contains(key), "{name} lacks {key}:\n{text}");
        }
        // A key a sweep sets is written in the sweep alone.
        let swept = |key: &str| text.contains(&format!("key = \"{key}\""));
        for variant in text.split("[[variant]]\n").skip(1) {
            let table = variant.split("\n\n").next().unwrap();
            let has = |key: &str| !swept(key) && table.lines().any(|line| line.starts_with(&format!("{key} = ")));
            let policy = table.lines().find_map(|l| l.strip_prefix("policy = ")).unwrap_or_default();
            let threshold_policy = matches!(policy, "\"history1\"" | "\"history2\"");
            for key in ["thresholds", "weights", "choice", "response", "adapt", "stimulus"] {
                assert_eq!(has(key), threshold_policy && !swept(key), "{name}: `{key}` for {policy}:\n{table}");
            }
            let keeps_a_history = !matches!(policy, "\"stochastic\"" | "\"fixed\"");
            assert_eq!(has("history_length"), keeps_a_history && !swept("history_length"), "{name}:\n{table}");
            assert_eq!(has("ratio_switch") && has("ratio_history"), policy == "\"ratio\"", "{name}:\n{table}");
            // A parameter only with the setting it belongs to.
            for (key, setting) in [
                ("steepness", "response = \"sigmoid\""),
                ("learn", "adapt = true"),
                ("forget", "adapt = true"),
                ("stimulus_gain", "stimulus = \"deficit\""),
                ("stimulus_max", "stimulus = \"deficit\""),
                ("task_order", "choice = \"cumulative\""),
            ] {
                assert_eq!(has(key), table.contains(setting), "{name}: `{key}`:\n{table}");
            }
        }
    }
    // The copies run as the built-ins do, for the scenarios with rules beyond the paper's.
    for name in ["response", "specialisation", "tasks3"] {
        for (source, out) in
            [(name.to_string(), format!("{name}-builtin")), (format!("{name}.toml"), format!("{name}-copy"))]
        {
            let run = forage(tmp.path(), &["run", &source, "--runs", "1", "--quiet", "--out", &out]);
            assert_eq!(run.code(), 0, "{source}: {}", run.stderr());
        }
        for file in ["timeseries.csv", "robots.csv", "summary.json", "scenario.toml"] {
            let builtin = read(tmp.path().join(format!("{name}-builtin")).join(file));
            assert!(builtin == read(tmp.path().join(format!("{name}-copy")).join(file)), "{name}: {file} differs");
        }
    }
}
