//! Resource guards: a job whose memory or output would be absurd is refused before any run
//! starts, with the estimate and the flag that overrides the limit.

use forage::model::measure::{RobotTally, StepMeasures};
use forage::{RunResult, Scenario};

use crate::cli::UsageError;

/// The default limits (`--max-output-gb`, `--max-memory-gb`).
pub const DEFAULT_MAX_OUTPUT_GB: f64 = 10.0;
pub const DEFAULT_MAX_MEMORY_GB: f64 = 16.0;

const GB: f64 = 1e9;
/// Bytes of a CSV row besides the variant's name and sweep cells (measured on 3000-step jobs:
/// about 40 and 33; rounded up, since counts, and so their digits, grow with longer runs).
const TIMESERIES_ROW_BYTES: f64 = 45.0;
const ROBOTS_ROW_BYTES: f64 = 40.0;
/// A robot's state besides its history (pose, task, thresholds, memory, scratch and grid cells).
const ROBOT_STATE_BYTES: f64 = 400.0;
/// Bytes of one history entry (a colour and its bookkeeping).
const HISTORY_ENTRY_BYTES: f64 = 17.0;
const PUCK_STATE_BYTES: f64 = 64.0;

/// What a job would take, in bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub timeseries_rows: f64,
    pub robots_rows: f64,
    pub output_bytes: f64,
    pub memory_bytes: f64,
}

/// Estimates a job's output size (the two CSV files) and peak memory (every run's results are
/// kept until written, and each worker holds one simulation's state).
pub fn estimate(scenario: &Scenario, threads: usize) -> Estimate {
    let runs = scenario.runs as f64;
    let sweep_cell_bytes = if scenario.sweeps.is_empty() { 0.0 } else { 8.0 + 8.0 * scenario.sweeps.len() as f64 };
    let mut e = Estimate { timeseries_rows: 0.0, robots_rows: 0.0, output_bytes: 0.0, memory_bytes: 0.0 };
    let mut sim_bytes: f64 = 0.0;
    for v in &scenario.variants {
        let steps = v.total_steps() as f64 + 1.0;
        let robots = v.world.robots as f64;
        let name = v.name.len() as f64 + sweep_cell_bytes;
        e.timeseries_rows += runs * steps;
        e.robots_rows += runs * robots;
        e.output_bytes += runs * (steps * (TIMESERIES_ROW_BYTES + name) + robots * (ROBOTS_ROW_BYTES + name));
        let result_bytes = steps * std::mem::size_of::<StepMeasures>() as f64
            + robots * std::mem::size_of::<RobotTally>() as f64
            + std::mem::size_of::<RunResult>() as f64;
        e.memory_bytes += runs * result_bytes;
        let one_sim = robots * (ROBOT_STATE_BYTES + v.history_length as f64 * HISTORY_ENTRY_BYTES)
            + v.world.pucks as f64 * PUCK_STATE_BYTES
            + result_bytes;
        sim_bytes = sim_bytes.max(one_sim);
    }
    let workers = threads.min(scenario.variants.len() * scenario.runs as usize).max(1) as f64;
    e.memory_bytes += workers * sim_bytes;
    e
}

/// Refuses a job above either limit (in GB); the message gives the estimate and the way out.
pub fn check(scenario: &Scenario, threads: usize, max_output_gb: f64, max_memory_gb: f64) -> Result<(), UsageError> {
    let e = estimate(scenario, threads);
    let output_gb = e.output_bytes / GB;
    let memory_gb = e.memory_bytes / GB;
    if output_gb > max_output_gb {
        return Err(UsageError(format!(
            "refusing to start: the outputs of `{}` would take about {} (timeseries.csv: {:.0} rows, robots.csv: \
             {:.0} rows), above the limit of {max_output_gb} GB; lower runs, steps or robots, or raise the limit with \
             `--max-output-gb {}` (or `--force` to skip the guards)",
            scenario.name,
            gb_text(output_gb),
            e.timeseries_rows,
            e.robots_rows,
            output_gb.ceil()
        )));
    }
    if memory_gb > max_memory_gb {
        return Err(UsageError(format!(
            "refusing to start: `{}` would need about {} of memory (every run's results are kept until written, \
             and each of the {threads} workers holds a simulation), above the limit of {max_memory_gb} GB; lower \
             runs, steps, robots, history_length or --threads, or raise the limit with `--max-memory-gb {}` (or \
             `--force` to skip the guards)",
            scenario.name,
            gb_text(memory_gb),
            memory_gb.ceil()
        )));
    }
    Ok(())
}

fn gb_text(gb: f64) -> String {
    if gb < 1e4 { format!("{gb:.1} GB") } else { format!("{gb:.2e} GB") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(text: &str) -> Scenario {
        forage::config::parse(text, "t").unwrap()
    }

    #[test]
    fn the_paper_scenarios_pass_and_absurd_ones_do_not() {
        let fig3 = forage::experiment::builtin::load("fig3").unwrap().unwrap();
        let e = estimate(&fig3, 2);
        // fig3 writes about 10 MB; the estimate errs high but stays of that order.
        assert!(e.output_bytes > 5e6 && e.output_bytes < 3e7, "{e:?}");
        assert!(check(&fig3, 2, DEFAULT_MAX_OUTPUT_GB, DEFAULT_MAX_MEMORY_GB).is_ok());

        let long = scenario("runs = 1000\n[[phase]]\nsteps = 1000000\nred_fraction = 0.5\n");
        let message = check(&long, 2, DEFAULT_MAX_OUTPUT_GB, DEFAULT_MAX_MEMORY_GB).unwrap_err().0;
        assert!(message.contains("--max-output-gb") && message.contains("timeseries.csv"), "{message}");

        let crowd = scenario(
            "runs = 1\n[world]\narena_area_m2 = 1e12\nrobots = 100000000\n[[phase]]\nsteps = 1\nred_fraction = 0.5\n",
        );
        let message = check(&crowd, 2, 1e9, DEFAULT_MAX_MEMORY_GB).unwrap_err().0;
        assert!(message.contains("--max-memory-gb"), "{message}");
    }
}
