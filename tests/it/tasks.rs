//! More than two tasks through the command: the README's scenario files run as shown, and the
//! outputs carry one column per task, named after it.

use crate::cli::{forage, read, write};

/// The ```toml block of README.md that sets `name = "{name}"`.
fn readme_scenario(name: &str) -> String {
    let readme = read(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"));
    let marker = format!("name = \"{name}\"");
    readme
        .split("```toml\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .find(|block| block.contains(&marker))
        .unwrap_or_else(|| panic!("README.md has no scenario named {name}"))
        .to_string()
}

#[test]
fn the_readme_scenarios_with_three_and_five_tasks_run() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, tasks) in [("three-tasks", &["red", "green", "blue"][..]), ("five-tasks", &["a", "b", "c", "d", "e"])] {
        write(tmp.path(), &format!("{name}.toml"), &readme_scenario(name));
        let run = forage(tmp.path(), &["run", &format!("{name}.toml"), "--runs", "2"]);
        assert_eq!(run.code(), 0, "{name}: {}", run.stderr());
        for task in tasks {
            assert!(run.stdout().contains(&format!("{task} robots (demand)")), "{name}: the table lacks {task}");
        }
        let out = tmp.path().join("forage-out").join(name);
        let header = read(out.join("timeseries.csv")).lines().next().unwrap().to_string();
        for task in tasks {
            for column in [
                format!("{task}_robots"),
                format!("foraged_{task}"),
                format!("switches_to_{task}"),
                format!("{task}_puck_fraction"),
            ] {
                assert!(header.split(',').any(|c| c == column), "{name}: no column {column} in {header}");
            }
        }
        let robots = read(out.join("robots.csv"));
        assert!(robots.lines().next().unwrap().contains(&format!("theta_{}_end", tasks[tasks.len() - 1])));
        assert!(out.join("fig-tasks.png").exists() && out.join("fig-tasks.svg").exists());
        let summary: serde_json::Value = serde_json::from_str(&read(out.join("summary.json"))).unwrap();
        let phase = &summary["variants"][0]["phases"][0];
        for task in tasks {
            assert!(phase[format!("{task}_robot_fraction")]["mean"].is_number(), "{name}: {phase}");
        }
        // The robot shares of a phase add up to the whole swarm.
        let total: f64 = tasks.iter().map(|t| phase[format!("{t}_robot_fraction")]["mean"].as_f64().unwrap()).sum();
        assert!((total - 1.0).abs() < 1e-9, "{name}: robot shares sum to {total}");
    }
    // Adaptive thresholds draw fig-specialisation.
    assert!(tmp.path().join("forage-out/five-tasks/fig-specialisation.png").exists());
}
