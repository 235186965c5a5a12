//! The two-task reduction: with the two default tasks and the default rule, every column and
//! summary field that forage wrote before a scenario could have more tasks keeps its value, for
//! fig3, fig11 and fig15; N tasks only add columns and fields. The digests are of the outputs of
//! the build that last changed results on purpose (`forage run NAME --runs 2`; the portable core
//! of 0.2: its own normal draws, libm's functions, headings turned by rotation), reduced to those
//! columns and fields: a change that moves one value of the paper's results fails here. Such a
//! change must be shown harmless first (CONTRIBUTING.md); then
//! `FORAGE_PRINT_DIGESTS=1 cargo test -p forage-cli --test it two_tasks` prints the new digests.

use std::path::Path;

use crate::cli::{forage, read};

/// The columns of timeseries.csv and robots.csv that the two-task build wrote.
const OLD_TIMESERIES: &[&str] = &[
    "variant",
    "run",
    "step",
    "red_robots",
    "foraged_red",
    "foraged_green",
    "switches_to_red",
    "switches_to_green",
    "red_puck_fraction",
    "wandering_steps",
    "blocked",
    "decisions",
    "moving_steps",
    "base_variant",
    "sweep_value",
];
const OLD_ROBOTS: &[&str] = &[
    "variant",
    "run",
    "robot",
    "theta_red",
    "foraged_red",
    "foraged_green",
    "switches_to_red",
    "switches_to_green",
    "base_variant",
    "sweep_value",
];
/// The per-phase fields of summary.json that came with N tasks, then with the per-phase
/// division-of-labour indices.
const NEW_PHASE_FIELDS: &[&str] = &[
    "green_puck_fraction",
    "green_robot_fraction",
    "allocation_error",
    "allocation_error_of_means",
    "dol_robots_to_tasks",
    "dol_tasks_to_robots",
    "dol_symmetric",
    "specialisation_f",
];
/// The whole-run fields of summary.json that came with events and the division-of-labour
/// indices.
const NEW_TOTAL_FIELDS: &[&str] = &["dol_robots_to_tasks", "dol_tasks_to_robots", "dol_symmetric", "specialisation_f"];

/// (scenario, digest of timeseries.csv, of robots.csv, of summary.json), reduced as above.
const GOLDEN: &[(&str, u64, u64, u64)] = &[
    ("fig3", 12796821221512277096, 5426843634457185499, 11202786598322994277),
    ("fig11", 6042740173165783676, 8188231781629913294, 13755010594653193338),
    ("fig15", 11485745723592199112, 1445136216888018443, 12426611688887811797),
];

/// FNV-1a, 64 bits: a digest, not a checksum against tampering.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The CSV file reduced to the columns in `keep` that it has, in its order, rewritten by the
/// same writer forage uses.
fn csv_digest(path: &Path, keep: &[&str]) -> u64 {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    let columns: Vec<usize> = (0..header.len()).filter(|&i| keep.contains(&&header[i])).collect();
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(columns.iter().map(|&i| &header[i])).unwrap();
    for record in reader.records() {
        let record = record.unwrap();
        writer.write_record(columns.iter().map(|&i| &record[i])).unwrap();
    }
    fnv1a(&writer.into_inner().unwrap())
}

/// summary.json without the fields the N-task build and events added, as compact JSON with sorted keys.
fn summary_digest(path: &Path) -> u64 {
    let mut summary: serde_json::Value = serde_json::from_str(&read(path)).unwrap();
    for variant in summary["variants"].as_array_mut().unwrap() {
        for phase in variant["phases"].as_array_mut().unwrap() {
            let phase = phase.as_object_mut().unwrap();
            for field in NEW_PHASE_FIELDS {
                phase.remove(*field);
            }
        }
        let total = variant["total"].as_object_mut().unwrap();
        for field in NEW_TOTAL_FIELDS {
            total.remove(*field);
        }
    }
    fnv1a(summary.to_string().as_bytes())
}

fn digests(dir: &Path) -> (u64, u64, u64) {
    (
        csv_digest(&dir.join("timeseries.csv"), OLD_TIMESERIES),
        csv_digest(&dir.join("robots.csv"), OLD_ROBOTS),
        summary_digest(&dir.join("summary.json")),
    )
}

#[test]
fn two_task_results_keep_every_value_they_had() {
    let tmp = tempfile::tempdir().unwrap();
    let mut found = Vec::new();
    for &(name, ..) in GOLDEN {
        let out = tmp.path().join(name);
        let run = forage(tmp.path(), &["run", name, "--runs", "2", "--quiet", "--out", out.to_str().unwrap()]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
        let (t, r, s) = digests(&out);
        if std::env::var_os("FORAGE_PRINT_DIGESTS").is_some() {
            eprintln!("    (\"{name}\", {t}, {r}, {s}),");
        }
        found.push((name, t, r, s));
    }
    assert_eq!(found, GOLDEN, "(scenario, timeseries, robots, summary digests)");
}

/// For two tasks `cumulative` with `even` gives the rows `argmax` with `even` gives, bit for
/// bit, through the scenario file and the whole command.
#[test]
fn cumulative_gives_argmax_rows_on_fig3() {
    let tmp = tempfile::tempdir().unwrap();
    let fig3 = forage(tmp.path(), &["show", "fig3"]).stdout();
    let cumulative = fig3.replace("choice = \"argmax\"\n", "choice = \"cumulative\"\n");
    assert_ne!(cumulative, fig3, "fig3 names its choice");
    crate::cli::write(tmp.path(), "cumulative.toml", &cumulative);
    for (file, out) in [("fig3", "argmax"), ("cumulative.toml", "cumulative")] {
        let run = forage(tmp.path(), &["run", file, "--runs", "2", "--quiet", "--out", out]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
    }
    for file in ["timeseries.csv", "robots.csv"] {
        assert!(
            read(tmp.path().join("argmax").join(file)) == read(tmp.path().join("cumulative").join(file)),
            "{file} differs"
        );
    }
}
