//! Extreme but valid scenarios run through the real command and give sensible outputs: every
//! row there, no NaN, counts within bounds.

use std::process::Command;

/// (label, the scenario text after its phases, steps per run in total)
const CASES: &[(&str, &str, usize)] = &[
    ("one robot", "[world]\nrobots = 1\n", 30),
    ("no red pucks", "[world]\npucks = 10\n", 30),
    ("only red pucks", "[world]\npucks = 10\n", 30),
    ("no pucks at all", "[world]\npucks = 0\n", 30),
    (
        "history of one",
        "[[variant]]\nhistory_length = 1\n[[variant]]\nname = \"H2\"\npolicy = \"history2\"\nhistory_length = 1\n",
        30,
    ),
    ("vision every step", "[robot]\nvision_period_steps = 1\nvision_clock = \"steps\"\n", 30),
    ("camera sees all around", "[robot]\ncamera_half_angle_deg = 180.0\n", 30),
    ("half the arena covered", "[world]\narena_area_m2 = 20.0\nrobots = 141\n", 30),
    ("one step", "", 1),
    ("one phase", "", 30),
    ("a hundred phases", "", 200),
];

fn phases(label: &str, steps: usize) -> String {
    let one = |steps: usize, red: f64| format!("[[phase]]\nsteps = {steps}\nred_fraction = {red}\n");
    match label {
        "no red pucks" => one(steps, 0.0),
        "only red pucks" => one(steps, 1.0),
        "a hundred phases" => (0..100).map(|i| one(2, (i % 11) as f64 / 10.0)).collect(),
        _ => one(steps, 0.4),
    }
}

#[test]
fn extreme_valid_scenarios_run_and_give_sensible_output() {
    let tmp = tempfile::tempdir().unwrap();
    for (n, &(label, body, steps)) in CASES.iter().enumerate() {
        // Phases go before any [[variant]] table so that they stay top-level.
        let text = format!("name = \"x{n}\"\nruns = 2\n{}{body}", phases(label, steps));
        let file = format!("x{n}.toml");
        std::fs::write(tmp.path().join(&file), &text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_forage"))
            .args(["run", &file, "--quiet", "--out", &format!("o{n}")])
            .current_dir(tmp.path())
            .env("RUST_BACKTRACE", "1")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{label}: {stderr}\n{text}");
        let dir = tmp.path().join(format!("o{n}"));
        let scenario = forage::config::parse(&text, &file).unwrap();
        let timeseries = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
        let rows = timeseries.lines().count() - 1;
        assert_eq!(rows, scenario.variants.len() * 2 * (steps + 1), "{label}: timeseries rows");
        let robots = std::fs::read_to_string(dir.join("robots.csv")).unwrap();
        let robots_rows = robots.lines().count() - 1;
        assert_eq!(robots_rows, scenario.variants.len() * 2 * scenario.world.robots, "{label}: robots rows");
        assert!(!timeseries.contains("NaN") && !robots.contains("NaN"), "{label}: NaN in a CSV");
        let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        let _: serde_json::Value = serde_json::from_str(&summary).unwrap();
        let n_robots = scenario.world.robots as u64;
        for line in timeseries.lines().skip(1) {
            let cells: Vec<&str> = line.split(',').collect();
            let red: u64 = cells[3].parse().unwrap();
            let fraction: f64 = cells[8].parse().unwrap();
            assert!(red <= n_robots, "{label}: {line}");
            assert!((0.0..=1.0).contains(&fraction), "{label}: {line}");
            match label {
                "no pucks at all" => assert_eq!(&cells[4..6], ["0", "0"], "{label}: nothing to forage"),
                "no red pucks" => assert_eq!(cells[4], "0", "{label}: no red puck to forage"),
                "only red pucks" => assert_eq!(cells[5], "0", "{label}: no green puck to forage"),
                _ => {}
            }
        }
    }
}
