//! More than two tasks through the command: the guide's scenario files (docs/guide/src/tasks.md)
//! run as shown, the outputs carry one column per task, named after it, the table has a total
//! row and every count with its ±, and the figures two tasks get are drawn for N tasks too.

use crate::cli::{forage, read, write};

/// The ```toml block of the guide's page on tasks that sets `name = "{name}"`.
fn readme_scenario(name: &str) -> String {
    let readme = read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/guide/src/tasks.md"));
    let marker = format!("name = \"{name}\"");
    readme
        .split("```toml\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .find(|block| block.contains(&marker))
        .unwrap_or_else(|| panic!("docs/guide/src/tasks.md has no scenario named {name}"))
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
            assert!(run.stdout().contains(&format!("foraged {task}")), "{name}: the table lacks foraged {task}");
        }
        // three-tasks has two phases and three variants: a total row each, with every count's ±
        // (one per task and the switches); five-tasks has one phase, which is its total.
        let stdout = run.stdout();
        let totals: Vec<&str> = stdout.lines().filter(|l| l.contains(" total ")).collect();
        assert_eq!(totals.len(), if name == "three-tasks" { 3 } else { 0 }, "{name}: {stdout}");
        for line in totals {
            assert_eq!(line.matches(" ± ").count(), tasks.len() + 1, "{name}: {line}");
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
        for figure in ["fig-tasks", "fig-foraging", "fig-robots"] {
            for ext in ["png", "svg"] {
                assert!(out.join(format!("{figure}.{ext}")).exists(), "{name}: no {figure}.{ext}");
            }
        }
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

/// `forage run` of a three-task grid sweep, and `forage plot` of its folder: the N-task figures
/// and the grid's heatmaps, every one as SVG and PNG, and the same bytes when redrawn.
#[test]
fn a_three_task_grid_draws_every_figure_and_forage_plot_redraws_them() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = "runs = 2\n[world]\narena_area_m2 = 120.0\nrobots = 9\npucks = 24\n\
                [[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n\
                [[phase]]\nsteps = 30\nshares = [0.5, 0.3, 0.2]\n[[phase]]\nsteps = 30\nshares = [0.2, 0.2, 0.6]\n\
                [[variant]]\nname = \"H\"\nchoice = \"cumulative\"\n[[variant]]\nname = \"S\"\npolicy = \"stochastic\"\n\
                [[sweep]]\nkey = \"history_length\"\nlabel = \"L\"\nvalues = [5, 10]\n\
                [[sweep]]\nkey = \"robot.vision_period_steps\"\nlabel = \"period\"\nvalues = [4, 8]\n";
    write(tmp.path(), "grid.toml", grid);
    let run = forage(tmp.path(), &["run", "grid.toml", "--out", "g"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    // The table: one total row per variant (4 H points and 2 S points), every count with its ±.
    let stdout = run.stdout();
    let totals: Vec<&str> = stdout.lines().filter(|l| l.contains(" total ")).collect();
    assert_eq!(totals.len(), 6, "{stdout}");
    for line in &totals {
        assert_eq!(line.matches(" ± ").count(), 4, "foraged a, b, c and switches: {line}");
    }
    let out = tmp.path().join("g");
    let figures = ["fig-tasks", "fig-foraging", "fig-robots", "fig-sweep-grid"];
    let drawn: Vec<Vec<u8>> = figures
        .iter()
        .flat_map(|f| ["svg", "png"].map(|ext| out.join(format!("{f}.{ext}"))))
        .map(|path| std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        .collect();
    assert!(!out.join("fig-sweep.svg").exists(), "a grid has no single swept value to plot against");
    let plot = forage(tmp.path(), &["plot", "g"]);
    assert_eq!(plot.code(), 0, "{}", plot.stderr());
    let redrawn: Vec<Vec<u8>> = figures
        .iter()
        .flat_map(|f| ["svg", "png"].map(|ext| out.join(format!("{f}.{ext}"))))
        .map(|path| std::fs::read(path).unwrap())
        .collect();
    assert!(drawn == redrawn, "forage plot draws the same figures");
}
