//! The output files of a run, each written under a temporary name and renamed into place
//! when complete. `summary.json` is removed first and written last, so a folder holds a
//! `summary.json` only when every other file beside it belongs to the same finished job.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use forage::summary::Summary;
use forage::{RunResult, Scenario, Variant, config};

use super::UsageError;

pub const SCENARIO_FILE: &str = "scenario.toml";
pub const TIMESERIES_FILE: &str = "timeseries.csv";
pub const ROBOTS_FILE: &str = "robots.csv";
pub const SUMMARY_FILE: &str = "summary.json";

pub const TIMESERIES_COLUMNS: [&str; 12] = [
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
];

pub const ROBOTS_COLUMNS: [&str; 8] =
    ["variant", "run", "robot", "theta_red", "foraged_red", "foraged_green", "switches_to_red", "switches_to_green"];

/// Creates the output folder and removes a previous job's completion marker from it, and its
/// recording and replay, which would otherwise sit beside outputs of another job.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    fs::create_dir_all(dir).map_err(|e| UsageError(format!("cannot create output folder {}: {e}", dir.display())))?;
    for name in [SUMMARY_FILE, super::record::RECORDING_FILE, super::view::REPLAY_FILE] {
        let old = dir.join(name);
        if old.exists() {
            fs::remove_file(&old).with_context(|| format!("cannot remove the old {}", old.display()))?;
        }
    }
    Ok(())
}

/// Writes the data files of a job (everything but `summary.json`); returns their paths.
pub fn write_data(dir: &Path, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<Vec<PathBuf>> {
    Ok(vec![
        write_atomic(dir, SCENARIO_FILE, |w| Ok(w.write_all(config::to_toml(scenario).as_bytes())?))?,
        write_atomic(dir, TIMESERIES_FILE, |w| write_timeseries(w, scenario, results))?,
        write_atomic(dir, ROBOTS_FILE, |w| write_robots(w, scenario, results))?,
    ])
}

/// Writes `summary.json`, the mark of a finished job: call it last.
pub fn write_summary(dir: &Path, summary: &Summary) -> Result<PathBuf> {
    write_atomic(dir, SUMMARY_FILE, |w| {
        serde_json::to_writer_pretty(&mut *w, summary)?;
        Ok(w.write_all(b"\n")?)
    })
}

/// Writes `name` in `dir` through `fill` into a temporary file, then renames it into place.
pub(crate) fn write_atomic(
    dir: &Path,
    name: &str,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<()>,
) -> Result<PathBuf> {
    let path = dir.join(name);
    let temp = dir.join(format!(".{name}.tmp"));
    let result = (|| -> Result<()> {
        let file = File::create(&temp).with_context(|| format!("cannot create {}", temp.display()))?;
        let mut writer = BufWriter::new(file);
        fill(&mut writer)?;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&temp);
        return Err(e.context(format!("cannot write {}", path.display())));
    }
    fs::rename(&temp, &path).with_context(|| format!("cannot move {} into place", path.display()))?;
    Ok(path)
}

/// The columns a swept scenario adds at the end of both CSV files.
pub const SWEEP_COLUMNS: [&str; 2] = ["base_variant", "sweep_value"];

/// A variant's values for `SWEEP_COLUMNS`, or nothing when the scenario has no sweep.
fn sweep_cells(scenario: &Scenario, variant: &Variant) -> Vec<String> {
    match (&scenario.sweep, &variant.sweep) {
        (Some(_), Some(point)) => vec![point.base.clone(), point.value.to_string()],
        _ => Vec::new(),
    }
}

fn header(columns: &[&str], scenario: &Scenario) -> Vec<String> {
    let mut header: Vec<String> = columns.iter().map(|c| c.to_string()).collect();
    if scenario.sweep.is_some() {
        header.extend(SWEEP_COLUMNS.iter().map(|c| c.to_string()));
    }
    header
}

fn write_timeseries(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    csv.write_record(header(&TIMESERIES_COLUMNS, scenario))?;
    for (variant, runs) in scenario.variants.iter().zip(results) {
        let sweep = sweep_cells(scenario, variant);
        for (run_idx, run) in runs.iter().enumerate() {
            for m in &run.steps {
                let cells = [
                    variant.name.clone(),
                    run_idx.to_string(),
                    m.step.to_string(),
                    m.red_robots.to_string(),
                    m.foraged[0].to_string(),
                    m.foraged[1].to_string(),
                    m.switches_to[0].to_string(),
                    m.switches_to[1].to_string(),
                    m.red_puck_fraction.to_string(),
                    m.wandering_steps.to_string(),
                    m.blocked.to_string(),
                    m.decisions.to_string(),
                ];
                csv.write_record(cells.iter().chain(&sweep))?;
            }
        }
    }
    csv.flush()?;
    Ok(())
}

fn write_robots(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    csv.write_record(header(&ROBOTS_COLUMNS, scenario))?;
    for (variant, runs) in scenario.variants.iter().zip(results) {
        let sweep = sweep_cells(scenario, variant);
        for (run_idx, run) in runs.iter().enumerate() {
            for (robot_idx, tally) in run.robots.iter().enumerate() {
                let cells = [
                    variant.name.clone(),
                    run_idx.to_string(),
                    robot_idx.to_string(),
                    tally.theta_red.to_string(),
                    tally.foraged[0].to_string(),
                    tally.foraged[1].to_string(),
                    tally.switches_to[0].to_string(),
                    tally.switches_to[1].to_string(),
                ];
                csv.write_record(cells.iter().chain(&sweep))?;
            }
        }
    }
    csv.flush()?;
    Ok(())
}
