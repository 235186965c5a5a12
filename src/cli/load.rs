//! Reading a finished output folder back: the resolved scenario and the per-step and
//! per-robot results, so that figures and reports can be redrawn without rerunning.

use std::path::Path;

use anyhow::{Context, Result, bail};

use forage::{RobotTally, RunResult, Scenario, StepMeasures, config};

use super::UsageError;
use super::output::{ROBOTS_FILE, SCENARIO_FILE, SUMMARY_FILE, TIMESERIES_FILE};

/// The scenario and results of the finished job in `dir`, results indexed [variant][run].
pub fn load_job(dir: &Path) -> Result<(Scenario, Vec<Vec<RunResult>>)> {
    if !dir.join(SUMMARY_FILE).is_file() {
        return Err(UsageError(format!(
            "{} holds no finished job (no {SUMMARY_FILE}); run `forage run` with `--out {}` first",
            dir.display(),
            dir.display()
        ))
        .into());
    }
    let scenario_path = dir.join(SCENARIO_FILE);
    let text =
        std::fs::read_to_string(&scenario_path).with_context(|| format!("cannot read {}", scenario_path.display()))?;
    let scenario = config::parse(&text, &scenario_path.display().to_string())?;
    let runs = scenario.runs as usize;
    let mut results: Vec<Vec<RunResult>> = scenario
        .variants
        .iter()
        .map(|v| {
            (0..runs)
                .map(|_| RunResult { steps: Vec::with_capacity(v.total_steps() as usize + 1), robots: Vec::new() })
                .collect()
        })
        .collect();
    for_each_row(&dir.join(TIMESERIES_FILE), &scenario, &mut results, |row, result| {
        result.steps.push(StepMeasures {
            step: row.count(2)?,
            red_robots: row.count(3)? as u32,
            foraged: [row.count(4)?, row.count(5)?],
            switches_to: [row.count(6)?, row.count(7)?],
            red_puck_fraction: row.number(8)?,
            wandering_steps: row.count(9)?,
            blocked: row.count(10)?,
            decisions: row.count(11)?,
            // Not written to the file; only the energy total in summary.json needs it.
            moving_steps: 0,
        });
        Ok(())
    })?;
    for_each_row(&dir.join(ROBOTS_FILE), &scenario, &mut results, |row, result| {
        result.robots.push(RobotTally {
            theta_red: row.number(3)?,
            foraged: [row.count(4)?, row.count(5)?],
            switches_to: [row.count(6)?, row.count(7)?],
        });
        Ok(())
    })?;
    for (variant, runs) in scenario.variants.iter().zip(&results) {
        for (run_idx, run) in runs.iter().enumerate() {
            if run.steps.len() as u64 != variant.total_steps() + 1 || run.robots.len() != variant.world.robots {
                bail!("{}: variant {:?} run {run_idx} is incomplete", dir.display(), variant.name);
            }
        }
    }
    Ok((scenario, results))
}

/// One CSV row, whose errors name the file, the line and the column.
struct Row<'a> {
    path: &'a Path,
    line: usize,
    record: &'a csv::StringRecord,
}

impl Row<'_> {
    fn field(&self, i: usize) -> &str {
        self.record.get(i).unwrap_or("")
    }

    fn count(&self, i: usize) -> Result<u64> {
        self.field(i)
            .parse()
            .with_context(|| format!("{}:{}: column {} is not a count", self.path.display(), self.line, i + 1))
    }

    fn number(&self, i: usize) -> Result<f64> {
        self.field(i)
            .parse()
            .with_context(|| format!("{}:{}: column {} is not a number", self.path.display(), self.line, i + 1))
    }
}

/// Reads the CSV file at `path`, whose rows start with `variant,run`, and hands each row to
/// `fill` with the result of its run.
fn for_each_row(
    path: &Path,
    scenario: &Scenario,
    results: &mut [Vec<RunResult>],
    mut fill: impl FnMut(&Row<'_>, &mut RunResult) -> Result<()>,
) -> Result<()> {
    let mut reader = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    for (idx, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: bad CSV", path.display()))?;
        // Line 1 is the header.
        let row = Row { path, line: idx + 2, record: &record };
        let Some(v) = scenario.variants.iter().position(|v| v.name == row.field(0)) else {
            bail!("{}:{}: unknown variant {:?}", path.display(), row.line, row.field(0))
        };
        let run = row.count(1)? as usize;
        let Some(result) = results[v].get_mut(run) else {
            bail!("{}:{}: run {run} out of range", path.display(), row.line)
        };
        fill(&row, result)?;
    }
    Ok(())
}
