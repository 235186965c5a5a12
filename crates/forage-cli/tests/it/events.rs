//! Events through the real command: a scenario with every kind of event runs to the same bytes
//! on one and two threads, its tables carry the counts each event leaves, the resolved
//! scenario.toml writes the events back, and the division-of-labour indices of summary.json
//! (of the whole run and of each phase, with phases.csv) are those an independent computation
//! gets from robots.csv.

use std::collections::BTreeMap;
use std::path::Path;

use super::cli::{forage, read, write};

/// Thirty robots at the paper's density; every kind of event, on the scenario and on a variant
/// of its own.
const EVENTS: &str = r#"
name = "events"
runs = 2
seed = 3
[world]
robots = 30
pucks = 75
arena_area_m2 = 472.5
[[phase]]
steps = 150
red_fraction = 0.3
[[phase]]
steps = 150
red_fraction = 0.6
[[event]]
step = 60
remove = 6
select = "task:red"
[[event]]
step = 90
fail = 4
[[event]]
step = 120
add = 5
[[event]]
step = 200
restore = true
[[event]]
step = 240
remove = 3
select = "specialists:green"
[[variant]]
name = "History1"
policy = "history1"
[[variant]]
name = "Ratio"
policy = "ratio"
[[variant]]
name = "Stochastic, own events"
policy = "stochastic"
[[variant.event]]
step = 100
fail = 10
select = "random"
"#;

fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    (header, reader.records().map(|r| r.unwrap().iter().map(String::from).collect()).collect())
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn every_event_kind_runs_to_the_same_bytes_on_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "events.toml", EVENTS);
    for threads in ["1", "2"] {
        let run = forage(tmp.path(), &["run", "events.toml", "--threads", threads, "--out", threads, "--quiet"]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
    }
    for file in ["timeseries.csv", "robots.csv", "summary.json"] {
        let one = std::fs::read(tmp.path().join("1").join(file)).unwrap();
        let two = std::fs::read(tmp.path().join("2").join(file)).unwrap();
        assert!(one == two, "{file} differs between --threads 1 and --threads 2");
    }

    // The active robots after each event, row by row: 30 until step 60; 30 − (those on red, at
    // most 6) after it; 4 fewer from step 90; 5 more from 120; the removed back at 200; 3 fewer
    // at 240. The stochastic variant fails 10 robots at step 100 and nothing else.
    let (header, rows) = table(&tmp.path().join("1/timeseries.csv"));
    let (variant, step, active) =
        (column(&header, "variant"), column(&header, "step"), column(&header, "active_robots"));
    assert_eq!(active, header.len() - 1, "active_robots is the last column");
    let (r_header, robots) = table(&tmp.path().join("1/robots.csv"));
    // The robots removed at step 60 are those restored at 200 (a robot's `removed_at` is its
    // last removal, which a second one at 240 would overwrite).
    let restored_at = column(&r_header, "restored_at");
    for row in &rows {
        let (s, a): (u64, usize) = (row[step].parse().unwrap(), row[active].parse().unwrap());
        let run = &row[column(&header, "run")];
        let removed_first =
            robots.iter().filter(|r| r[0] == row[variant] && &r[1] == run && r[restored_at] == "200").count();
        let expected = if row[variant].starts_with("Stochastic") {
            if s <= 100 { 30 } else { 20 }
        } else {
            match s {
                0..=60 => 30,
                61..=90 => 30 - removed_first,
                91..=120 => 26 - removed_first,
                121..=200 => 31 - removed_first,
                201..=240 => 31,
                _ => 28,
            }
        };
        assert!(removed_first <= 6);
        assert_eq!(a, expected, "{} run {run} step {s}", row[variant]);
    }
    let per_run = |name: &str| robots.iter().filter(|r| r[0] == name && r[1] == "0").count();
    assert_eq!(per_run("History1"), 35, "a row for every robot, the 5 added too");
    assert_eq!(per_run("Stochastic, own events"), 30);

    // The resolved scenario writes the events back and runs to the same rows.
    let again = forage(tmp.path(), &["run", "1/scenario.toml", "--out", "again", "--quiet"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
    assert_eq!(read(tmp.path().join("again/timeseries.csv")), read(tmp.path().join("1/timeseries.csv")));
}

/// Each robot's counts in robots.csv of the job in `dir`, by (variant, run): its robot-steps on
/// red and on green, its decisions and its switches.
fn robot_counts(dir: &Path) -> BTreeMap<(String, String), Vec<[f64; 4]>> {
    let (header, robots) = table(&dir.join("robots.csv"));
    let columns = ["steps_on_red", "steps_on_green", "decisions", "switches_to_red", "switches_to_green"]
        .map(|name| column(&header, name));
    let mut runs: BTreeMap<(String, String), Vec<[f64; 4]>> = BTreeMap::new();
    for r in &robots {
        let value = |k: usize| r[columns[k]].parse::<f64>().unwrap();
        runs.entry((r[0].clone(), r[1].clone())).or_default().push([value(0), value(1), value(2), value(3) + value(4)]);
    }
    runs
}

/// Gorelick et al.'s indices and Gautrais et al.'s F of robots with these counts (as
/// [`robot_counts`] gives them), by the formulas of docs/model.md, with the standard library's
/// logarithm.
fn indices_of_counts(robots: &[[f64; 4]]) -> [f64; 4] {
    let total: f64 = robots.iter().map(|c| c[0] + c[1]).sum();
    let p_robot: Vec<f64> = robots.iter().map(|c| (c[0] + c[1]) / total).collect();
    let p_task = [robots.iter().map(|c| c[0]).sum::<f64>() / total, robots.iter().map(|c| c[1]).sum::<f64>() / total];
    let h = |p: &mut dyn Iterator<Item = f64>| -> f64 { -p.filter(|&x| x > 0.0).map(|x| x * x.ln()).sum::<f64>() };
    let (h_robots, h_tasks) = (h(&mut p_robot.iter().copied()), h(&mut p_task.iter().copied()));
    let mut info = 0.0;
    for (c, pr) in robots.iter().zip(&p_robot) {
        for t in 0..2 {
            if c[t] > 0.0 {
                let p = c[t] / total;
                info += p * (p / (pr * p_task[t])).ln();
            }
        }
    }
    let f: Vec<f64> = robots.iter().filter(|c| c[2] > 0.0).map(|c| 1.0 - 2.0 * c[3] / c[2]).collect();
    [info / h_tasks, info / h_robots, info / (h_robots * h_tasks).sqrt(), f.iter().sum::<f64>() / f.len() as f64]
}

/// The indices of each run of the job in `dir`, computed here from its robots.csv alone.
fn indices_of_robots_csv(dir: &Path) -> BTreeMap<(String, String), [f64; 4]> {
    robot_counts(dir).into_iter().map(|(key, robots)| (key, indices_of_counts(&robots))).collect()
}

const INDEX_KEYS: [&str; 4] = ["dol_robots_to_tasks", "dol_tasks_to_robots", "dol_symmetric", "specialisation_f"];

/// The mean over a variant's runs of each index in `indices`.
fn variant_means(indices: &BTreeMap<(String, String), [f64; 4]>, name: &str) -> [f64; 4] {
    let runs: Vec<&[f64; 4]> = indices.iter().filter(|((v, _), _)| v == name).map(|(_, i)| i).collect();
    std::array::from_fn(|k| runs.iter().map(|i| i[k]).sum::<f64>() / runs.len() as f64)
}

/// The whole run's indices in summary.json are those of robots.csv, computed independently.
#[test]
fn the_indices_in_summary_json_are_those_of_robots_csv() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "events.toml", EVENTS);
    let run = forage(tmp.path(), &["run", "events.toml", "--out", "out", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let independent = indices_of_robots_csv(&tmp.path().join("out"));
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("out/summary.json"))).unwrap();
    for variant in summary["variants"].as_array().unwrap() {
        let name = variant["name"].as_str().unwrap();
        // Recovery per event: the events in order, each run counted once.
        let events = variant["events"].as_array().unwrap();
        let kinds: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
        let expected: &[&str] =
            if name.starts_with("Stochastic") { &["fail"] } else { &["remove", "fail", "add", "restore", "remove"] };
        assert_eq!(kinds, expected, "{name}");
        for event in events {
            assert!(event["not_recovered"].as_u64().unwrap() <= 2);
            assert!(event["allocation_error_before"]["mean"].as_f64().unwrap() >= 0.0);
        }
        for (key, want) in INDEX_KEYS.iter().zip(variant_means(&independent, name)) {
            let reported = variant["total"][key]["mean"].as_f64().unwrap();
            assert!((reported - want).abs() < 1e-9, "{name} {key}: summary {reported}, robots.csv {want}");
            if *key != "specialisation_f" {
                assert!((0.0..=1.0).contains(&reported), "{name} {key} = {reported}");
            }
        }
    }
}

/// phases.csv has a row per variant, run and phase with the indices of the steps within the
/// phase; summary.json's per-phase indices are their means over runs. Both phases' are checked
/// against robots.csv, computed independently: the first phase's are the whole-run indices of
/// the same job cut short at its end (the steps of a phase do not depend on what follows it),
/// the second's those of each robot's counts in the whole job's robots.csv less the cut job's.
#[test]
fn each_phase_has_its_indices_in_phases_csv_and_summary_json() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "events.toml", EVENTS);
    let cut = EVENTS
        .replace("[[phase]]\nsteps = 150\nred_fraction = 0.6\n", "")
        .replace("[[event]]\nstep = 200\nrestore = true\n", "")
        .replace("[[event]]\nstep = 240\nremove = 3\nselect = \"specialists:green\"\n", "");
    assert_ne!(cut, EVENTS);
    write(tmp.path(), "cut.toml", &cut);
    for (file, out) in [("events.toml", "out"), ("cut.toml", "cut")] {
        let run = forage(tmp.path(), &["run", file, "--out", out, "--quiet"]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
    }
    let (header, rows) = table(&tmp.path().join("out/phases.csv"));
    assert_eq!(
        header.join(","),
        "variant,run,phase,start,end,dol_robots_to_tasks,dol_tasks_to_robots,dol_symmetric,specialisation_f"
    );
    assert_eq!(rows.len(), 3 * 2 * 2, "a row per variant, run and phase");
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("out/summary.json"))).unwrap();
    let first_phase = indices_of_robots_csv(&tmp.path().join("cut"));
    let at_cut = robot_counts(&tmp.path().join("cut"));
    let second_phase: BTreeMap<(String, String), [f64; 4]> = robot_counts(&tmp.path().join("out"))
        .into_iter()
        .map(|(key, whole)| {
            let cut = &at_cut[&key];
            assert_eq!(whole.len(), cut.len(), "{key:?}: the same robot slots");
            let within: Vec<[f64; 4]> =
                whole.iter().zip(cut).map(|(w, c)| std::array::from_fn(|k| w[k] - c[k])).collect();
            (key, indices_of_counts(&within))
        })
        .collect();
    for variant in summary["variants"].as_array().unwrap() {
        let name = variant["name"].as_str().unwrap();
        for (phase_idx, phase) in variant["phases"].as_array().unwrap().iter().enumerate() {
            let mine: Vec<&Vec<String>> =
                rows.iter().filter(|r| r[0] == name && r[2] == phase_idx.to_string()).collect();
            assert_eq!(mine.len(), 2, "{name} phase {phase_idx}: a row per run");
            for r in &mine {
                assert_eq!([r[3].as_str(), r[4].as_str()], [["0", "150"], ["150", "300"]][phase_idx]);
            }
            for (k, key) in INDEX_KEYS.iter().enumerate() {
                let mean = mine.iter().map(|r| r[5 + k].parse::<f64>().unwrap()).sum::<f64>() / 2.0;
                let reported = phase[key]["mean"].as_f64().unwrap();
                assert!((reported - mean).abs() < 1e-12, "{name} phase {phase_idx} {key}: {reported} vs {mean}");
                let independent = if phase_idx == 0 { &first_phase } else { &second_phase };
                let want = variant_means(independent, name)[k];
                assert!(
                    (reported - want).abs() < 1e-9,
                    "{name} phase {phase_idx} {key}: {reported}, robots.csv {want}"
                );
            }
        }
    }
}

/// A job with events draws `fig-events`; the same job with its events taken out does not.
#[test]
fn a_job_with_events_draws_fig_events() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "events.toml", EVENTS);
    let run = forage(tmp.path(), &["run", "events.toml", "--runs", "1", "--out", "with", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    for file in ["fig-events.svg", "fig-events.png"] {
        assert!(tmp.path().join("with").join(file).is_file(), "no {file}");
    }
    let svg = read(tmp.path().join("with/fig-events.svg"));
    assert!(svg.contains("event: remove") && svg.contains("event: restore"), "the legend names the events' kinds");
    let without: String = EVENTS
        .split("[[")
        .filter(|table| !table.starts_with("event]]") && !table.starts_with("variant.event]]"))
        .collect::<Vec<_>>()
        .join("[[");
    write(tmp.path(), "plain.toml", &without);
    let run = forage(tmp.path(), &["run", "plain.toml", "--runs", "1", "--out", "plain", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    assert!(tmp.path().join("plain/fig-ratio.svg").is_file());
    assert!(!tmp.path().join("plain/fig-events.svg").exists(), "fig-events without events");
}

/// `forage reproduce removal` writes its section, beyond the paper and without a verdict, with a
/// row per variant, the non-spatial prediction where the rule has one, and its figures. The
/// prediction of History1 with `even` thresholds puts fewer of the robots left on red than
/// before (docs/model.md §10: those left are the ones whose thresholds kept them off red).
#[test]
fn reproduce_removal_writes_its_section_and_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let run = forage(tmp.path(), &["reproduce", "removal", "--runs", "1", "--out", "rep", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let report = read(tmp.path().join("rep/REPRODUCTION.md"));
    assert!(report.contains("## removal (beyond the paper)"), "{report}");
    assert!(report.contains("| [removal](#removal-beyond-the-paper) "), "{report}");
    let section = &report[report.find("## removal").unwrap()..];
    assert!(!section.contains("*Verdict:*"));
    for figure in ["removal/fig-events.png", "removal/fig-ratio.png"] {
        assert!(section.contains(&format!("({figure})")), "the section links {figure}");
        assert!(tmp.path().join("rep").join(figure).is_file(), "no {figure}");
    }
    let row = |name: &str| {
        section.lines().find(|l| l.starts_with(&format!("| {name} | "))).unwrap_or_else(|| panic!("no row {name}"))
    };
    for name in ["History1 random", "adaptive from even", "deficit from equal", "Ratio", "Stochastic, failed"] {
        row(name);
    }
    let prediction: Vec<f64> =
        row("History1 even").split(" | ").nth(2).unwrap().split(" / ").map(|v| v.parse().unwrap()).collect();
    assert_eq!(prediction.len(), 3, "{prediction:?}");
    assert!(prediction[1] < prediction[0] / 2.0 && prediction[2] == prediction[0], "{prediction:?}");
    assert!(row("Ratio").contains("| — |"), "Ratio has no prediction");
    assert!(row("Stochastic").contains("| 0.300 / 0.300 / 0.300 |"), "stochastic robots draw at the demand");
}
