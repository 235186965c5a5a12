//! Resource guards: a job whose memory, output or running time would be absurd is refused
//! before any run starts, with the estimate and the flag that overrides the limit; and the
//! estimate of a long job's time, printed before it starts.

use forage::experiment::job::Unit;
use forage::model::measure::{RobotTally, StepMeasures};
use forage::{RunResult, Scenario};

use crate::cli::{UsageError, count};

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
        let robots = v.robot_slots() as f64;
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
             and {} holds a simulation), above the limit of {max_memory_gb} GB; lower runs, steps, robots, \
             history_length or --threads, or raise the limit with `--max-memory-gb {}` (or `--force` to skip the \
             guards)",
            scenario.name,
            gb_text(memory_gb),
            if threads == 1 { String::from("the one worker") } else { format!("each of the {threads} workers") },
            memory_gb.ceil()
        )));
    }
    Ok(())
}

/// Jobs estimated to take longer than this are announced with their estimate.
pub const ANNOUNCE_SECONDS: f64 = 60.0;

/// Robot-steps per second assumed before anything is measured: above what one core does, so
/// that a job this rate puts under a minute is certainly short and needs no measurement.
const OPTIMISTIC_RATE: f64 = 1e7;

/// The robot-steps of `units` of `scenario`, weighted by how a step's cost per robot grows
/// with the swarm (measured by `forage bench`: about 2× from 10³ to 10⁶ robots, as caches
/// stop holding the swarm), so that one rate measured on a small swarm serves every size.
pub fn weighted_robot_steps(scenario: &Scenario, units: &[Unit]) -> f64 {
    units
        .iter()
        .map(|u| {
            let v = &scenario.variants[u.variant_idx];
            let robots = v.world.robots as f64;
            let growth = 1.0 + (robots / 1000.0).log10().max(0.0) / 3.0;
            robots * v.total_steps() as f64 * growth
        })
        .sum()
}

/// The job's wall time in seconds at `rate` robot-steps per second per worker: units run in
/// parallel on at most `threads` workers (a lone large unit spreads its steps, at about
/// 1.6× on two, `forage bench`'s figure).
pub fn job_seconds(scenario: &Scenario, units: &[Unit], threads: usize, rate: f64) -> f64 {
    let across = threads.min(units.len()).max(1) as f64;
    let robots = scenario.variants.iter().map(|v| v.world.robots).max().unwrap_or(0);
    let within = if units.len() < threads && robots >= forage::experiment::job::IN_STEP_MIN_ROBOTS {
        0.8 * threads as f64
    } else {
        0.0
    };
    weighted_robot_steps(scenario, units) / (rate * across.max(within))
}

/// One worker's robot-steps per second on this machine now: a 1,000-robot swarm at the paper's
/// density stepped for about a tenth of a second. The shell's own clock; the runs never see it.
pub fn measured_rate() -> f64 {
    use forage::policy::BuiltinPolicy;
    use forage::rng::RunSeed;
    let scenario = forage::experiment::builtin::at_paper_density(1000, 1000, "history1", 20);
    let variant = &scenario.variants[0];
    let policy = BuiltinPolicy::for_variant(variant);
    let mut sim = forage::sim::Sim::new(&scenario, variant, &policy, RunSeed(1));
    sim.step();
    let started = std::time::Instant::now();
    let mut steps = 0u64;
    while steps < 1000 && started.elapsed().as_secs_f64() < 0.1 {
        sim.step();
        steps += 1;
    }
    1000.0 * steps as f64 / started.elapsed().as_secs_f64().max(1e-9)
}

/// One scenario's part of a job: the units of it that will run.
pub type JobPart<'a> = (&'a Scenario, &'a [Unit]);

/// The estimate of a job's time, for jobs that may take longer than a minute: `None` when the
/// job is certainly short; otherwise (seconds, rate) from a rate measured now. A job of several
/// scenarios (`forage reproduce`) runs them one after the other.
pub fn time_estimate(parts: &[JobPart<'_>], threads: usize) -> Option<(f64, f64)> {
    let seconds_at = |rate: f64| -> f64 { parts.iter().map(|(s, units)| job_seconds(s, units, threads, rate)).sum() };
    if seconds_at(OPTIMISTIC_RATE) < ANNOUNCE_SECONDS / 10.0 {
        return None;
    }
    let rate = measured_rate();
    Some((seconds_at(rate), rate))
}

/// Before a job made of `parts`, called `name` in a refusal and `what` in the notice ("12 runs
/// of `fig3`"): refuses it when its estimated time is above `max_hours`, and returns the notice
/// to print when it may take more than a minute and `announce` is on.
pub fn time_notice(
    parts: &[JobPart<'_>],
    name: &str,
    what: &str,
    threads: usize,
    max_hours: Option<f64>,
    announce: bool,
) -> Result<Option<String>, UsageError> {
    if !announce && max_hours.is_none() {
        return Ok(None);
    }
    let Some((seconds, rate)) = time_estimate(parts, threads) else { return Ok(None) };
    if let Some(max_hours) = max_hours {
        check_time(name, seconds, rate, max_hours)?;
    }
    Ok((announce && seconds > ANNOUNCE_SECONDS).then(|| {
        format!(
            "estimated time: about {} for {what} ({rate:.1e} robot-steps/s per worker, measured now, on {}); \
             --no-estimate skips this, --max-hours H refuses longer jobs",
            duration_text(seconds),
            count(threads as u64, "thread", "threads")
        )
    }))
}

/// Refuses a job estimated above `max_hours`; the message gives the estimate and the way out.
fn check_time(name: &str, seconds: f64, rate: f64, max_hours: f64) -> Result<(), UsageError> {
    if seconds / 3600.0 > max_hours {
        return Err(UsageError(format!(
            "refusing to start: `{name}` would take about {} ({rate:.1e} robot-steps/s per worker, measured now), \
             above --max-hours {max_hours}; lower runs, steps or robots, raise the limit, or pass `--force`",
            duration_text(seconds)
        )));
    }
    Ok(())
}

/// A duration as people read it: seconds, minutes or hours.
pub fn duration_text(seconds: f64) -> String {
    if seconds < 90.0 {
        format!("{seconds:.0} s")
    } else if seconds < 5400.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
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

    #[test]
    fn a_long_job_is_announced_and_refused_above_its_hours_and_a_short_one_is_not() {
        let big = scenario(
            "runs = 50\n[world]\narena_area_m2 = 100000\nrobots = 100000\n[[phase]]\nsteps = 1000\nred_fraction = 0.5\n",
        );
        let units = forage::experiment::job::units(&big);
        let parts = [(&big, &units[..])];
        let notice =
            time_notice(&parts, "big", "50 runs", 2, None, true).unwrap().expect("a job of 5·10⁹ robot-steps is long");
        assert!(notice.contains("estimated time: about") && notice.contains("--no-estimate"), "{notice}");
        let refused = time_notice(&parts, "big", "50 runs", 2, Some(0.01), true).unwrap_err().0;
        assert!(refused.contains("--max-hours 0.01") && refused.contains("--force"), "{refused}");
        assert_eq!(time_notice(&parts, "big", "50 runs", 2, None, false).unwrap(), None, "--no-estimate");

        let fig3 = forage::experiment::builtin::load("fig3").unwrap().unwrap();
        let units = forage::experiment::job::units(&fig3);
        assert_eq!(
            time_notice(&[(&fig3, &units)], "fig3", "60 runs", 2, Some(1.0), true).unwrap(),
            None,
            "fig3 takes seconds"
        );
    }

    #[test]
    fn durations_read_as_people_read_them() {
        assert_eq!(duration_text(42.0), "42 s");
        assert_eq!(duration_text(600.0), "10 min");
        assert_eq!(duration_text(7200.0), "2.0 h");
    }
}
