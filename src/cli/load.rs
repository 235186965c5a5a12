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
    let variant_idx = |name: &str| scenario.variants.iter().position(|v| v.name == name);

    let path = dir.join(TIMESERIES_FILE);
    let mut reader = csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    for (line, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: bad CSV", path.display()))?;
        let field = |i: usize| record.get(i).unwrap_or("");
        let int = |i: usize| {
            field(i)
                .parse::<u64>()
                .with_context(|| format!("{}:{}: column {} is not a count", path.display(), line + 2, i + 1))
        };
        let Some(v) = variant_idx(field(0)) else {
            bail!("{}:{}: unknown variant {:?}", path.display(), line + 2, field(0))
        };
        let run = int(1)? as usize;
        let Some(result) = results[v].get_mut(run) else {
            bail!("{}:{}: run {run} out of range", path.display(), line + 2)
        };
        result.steps.push(StepMeasures {
            step: int(2)?,
            red_robots: int(3)? as u32,
            foraged: [int(4)?, int(5)?],
            switches_to: [int(6)?, int(7)?],
            red_puck_fraction: field(8)
                .parse()
                .with_context(|| format!("{}:{}: bad red_puck_fraction", path.display(), line + 2))?,
            wandering_steps: int(9)?,
            blocked: int(10)?,
            decisions: int(11)?,
            // Not written to the file; only the energy total in summary.json needs it.
            moving_steps: 0,
        });
    }

    let path = dir.join(ROBOTS_FILE);
    let mut reader = csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    for (line, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: bad CSV", path.display()))?;
        let field = |i: usize| record.get(i).unwrap_or("");
        let int = |i: usize| {
            field(i)
                .parse::<u64>()
                .with_context(|| format!("{}:{}: column {} is not a count", path.display(), line + 2, i + 1))
        };
        let Some(v) = variant_idx(field(0)) else {
            bail!("{}:{}: unknown variant {:?}", path.display(), line + 2, field(0))
        };
        let run = int(1)? as usize;
        let Some(result) = results[v].get_mut(run) else {
            bail!("{}:{}: run {run} out of range", path.display(), line + 2)
        };
        result.robots.push(RobotTally {
            theta_red: field(3).parse().with_context(|| format!("{}:{}: bad theta_red", path.display(), line + 2))?,
            foraged: [int(4)?, int(5)?],
            switches_to: [int(6)?, int(7)?],
        });
    }
    for (variant, runs) in scenario.variants.iter().zip(&results) {
        for (run_idx, run) in runs.iter().enumerate() {
            if run.steps.len() as u64 != variant.total_steps() + 1 || run.robots.len() != variant.world.robots {
                bail!("{}: variant {:?} run {run_idx} is incomplete", dir.display(), variant.name);
            }
        }
    }
    Ok((scenario, results))
}
