//! A job: every (variant, run) unit of a scenario, run on a pool the caller owns and gathered
//! in unit order, whatever order the workers finish in. The caller's [`JobHooks`] say whether
//! to go on, hand back units finished earlier, and take each unit as it finishes (the binary
//! saves it to its unit store); the runner itself touches nothing outside memory.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use crate::model::measure::RunResult;
use crate::model::scenario::{MAX_RUNS, Scenario};
#[cfg(feature = "parallel")]
use crate::policy::{BuiltinPolicy, Policy};
use crate::record::Recording;
use crate::rng::RunSeed;
#[cfg(feature = "parallel")]
use crate::sim::{self, Parallelism, RunOptions};

/// One run of a job: run `run_idx` of variant `variant_idx`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Unit {
    /// The variant, as an index into `Scenario::variants`.
    pub variant_idx: usize,
    /// The run's index, from the scenario's `first_run`: it fixes the run's seed.
    pub run_idx: u64,
}

impl Unit {
    /// The unit's seed: run r of every variant shares it, so variants start alike.
    pub fn seed(self, scenario: &Scenario) -> RunSeed {
        RunSeed::for_run(scenario.seed, self.run_idx)
    }
}

/// Every unit of `scenario`'s job, in output order: by variant, then run. Runs are numbered
/// from the scenario's `first_run` (0 unless a file asks to rerun later runs alone).
pub fn units(scenario: &Scenario) -> Vec<Unit> {
    let runs = scenario.first_run..scenario.first_run + scenario.runs;
    (0..scenario.variants.len())
        .flat_map(|variant_idx| runs.clone().map(move |run_idx| Unit { variant_idx, run_idx }))
        .collect()
}

/// The most worker threads a job may be given: far more than any machine it runs on has cores,
/// so that a number beyond it is a slip (`--threads 100000`), not a wish.
pub const MAX_THREADS: u64 = 1024;

/// A number of runs, a seed or a number of worker threads that no job can have. Both shells ask
/// these checks of what their users give, so that `--runs`, `--seed`, `--threads` and Python's
/// `runs`, `seed`, `threads` accept the same numbers and say the same thing about the others.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum JobSettingError {
    /// Runs per variant outside 1 to [`MAX_RUNS`] (the range of the scenario file's `runs`).
    #[error("expected a whole number from 1 to {MAX_RUNS}, found `{0}`")]
    Runs(u64),
    /// Runs that would number past the largest run index, `i64::MAX` (which a scenario's
    /// `first_run` + `runs` must not pass, as the file's keys must not).
    #[error("with first_run = {first_run} the runs would pass the largest run index")]
    PastLastRun {
        /// The runs asked for.
        runs: u64,
        /// The scenario's first run index.
        first_run: u64,
    },
    /// A seed beyond `i64::MAX`, the largest the scenario file's `seed` can hold (so that the
    /// job's `scenario.toml` can be read back).
    #[error("expected a whole number from 0 to {max}, found `{0}`", max = i64::MAX)]
    Seed(u64),
    /// Worker threads outside 1 to [`MAX_THREADS`].
    #[error("expected a whole number from 1 to {MAX_THREADS}, found `{0}`")]
    Threads(u64),
}

/// `runs` if a job may have that many runs per variant (1 to [`MAX_RUNS`]).
pub fn check_runs(runs: u64) -> Result<u64, JobSettingError> {
    if (1..=MAX_RUNS).contains(&runs) { Ok(runs) } else { Err(JobSettingError::Runs(runs)) }
}

/// Sets `scenario`'s runs to `runs` (a shell's override of the file's `runs`), keeping the
/// scenario's invariants: 1 to [`MAX_RUNS`] runs, the last numbered at most `i64::MAX` from
/// its `first_run`. The scenario is unchanged when `runs` is refused.
pub fn set_runs(scenario: &mut Scenario, runs: u64) -> Result<(), JobSettingError> {
    check_runs(runs)?;
    let first_run = scenario.first_run;
    if first_run.checked_add(runs).is_none_or(|end| end > i64::MAX as u64) {
        return Err(JobSettingError::PastLastRun { runs, first_run });
    }
    scenario.runs = runs;
    Ok(())
}

/// Sets `scenario`'s seed to `seed` (a shell's override of the file's `seed`), which must fit
/// the file's `seed` (0 to `i64::MAX`). The scenario is unchanged when `seed` is refused.
pub fn set_seed(scenario: &mut Scenario, seed: u64) -> Result<(), JobSettingError> {
    scenario.seed = check_seed(seed)?;
    Ok(())
}

/// `seed` if a scenario file can hold it (0 to `i64::MAX`).
pub fn check_seed(seed: u64) -> Result<u64, JobSettingError> {
    if seed <= i64::MAX as u64 { Ok(seed) } else { Err(JobSettingError::Seed(seed)) }
}

/// `threads` as a worker count if a job may have that many (1 to [`MAX_THREADS`]).
pub fn check_threads(threads: u64) -> Result<usize, JobSettingError> {
    if (1..=MAX_THREADS).contains(&threads) { Ok(threads as usize) } else { Err(JobSettingError::Threads(threads)) }
}

/// What a job asks of its caller while it runs. Every method has a default that does nothing,
/// so a caller implements only what it needs.
pub trait JobHooks: Sync {
    /// An error of `finished` (the binary's failing disk); it stops the job.
    type Error: Send;

    /// Asked before every unit and every step; `false` stops the job within a step.
    fn keep_going(&self) -> bool {
        true
    }

    /// The result of `unit` if it finished earlier (a resumed job), so it is not run again.
    fn stored(&self, _unit: Unit) -> Option<RunResult> {
        None
    }

    /// Called once for every unit that finishes, on the worker that ran it.
    fn finished(&self, _unit: Unit, _result: &RunResult, _was_stored: bool) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Hooks that never stop a job and keep nothing.
pub struct NoHooks;

impl JobHooks for NoHooks {
    type Error = std::convert::Infallible;
}

/// A unit to record for the replay, keeping robot positions every `every` steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordUnit {
    /// The unit recorded.
    pub unit: Unit,
    /// Robot positions are kept every this many steps (≥ 1), and at the last step.
    pub every: u64,
}

/// What a job ran: one slot per unit asked for, in that order (`None` where the job was stopped
/// before the unit finished), and the recording, if one was asked for and finished.
pub struct JobOutcome {
    /// One slot per unit asked for, in that order.
    pub results: Vec<Option<RunResult>>,
    /// The recording of the [`RecordUnit`] asked for, if it finished.
    pub recording: Option<Recording>,
}

impl JobOutcome {
    /// How many units finished.
    pub fn finished(&self) -> usize {
        self.results.iter().filter(|r| r.is_some()).count()
    }

    /// Every result, in unit order, if every unit finished.
    pub fn complete(self) -> Option<Vec<RunResult>> {
        self.results.into_iter().collect()
    }
}

/// Swarms at least this large spread each step over the pool when there are fewer units than
/// workers; smaller ones gain less from it than the synchronisation costs.
pub const IN_STEP_MIN_ROBOTS: usize = 20_000;

#[cfg(feature = "parallel")]
/// How each run's steps are spread: a job with fewer units than workers and a large swarm uses
/// the pool inside every step; any other job is parallel across units only. The results are
/// the same either way.
pub fn step_parallelism<'p>(scenario: &Scenario, n_units: usize, pool: &'p rayon::ThreadPool) -> Parallelism<'p> {
    let robots = scenario.variants.iter().map(|v| v.world.robots).max().unwrap_or(0);
    if n_units < pool.current_num_threads() && robots >= IN_STEP_MIN_ROBOTS {
        Parallelism::Pool(pool)
    } else {
        Parallelism::Sequential
    }
}

#[cfg(feature = "parallel")]
/// Runs `units` of `scenario` on `pool`'s workers, with the built-in policy of each variant.
/// The unit `record` names, if any, is run again even when stored, so that it is recorded.
pub fn run_units<H: JobHooks>(
    scenario: &Scenario,
    units: &[Unit],
    pool: &rayon::ThreadPool,
    record: Option<RecordUnit>,
    hooks: &H,
) -> Result<JobOutcome, H::Error> {
    run_units_with(scenario, units, pool, record, hooks, &|variant_idx| {
        BuiltinPolicy::for_variant(&scenario.variants[variant_idx])
    })
}

#[cfg(feature = "parallel")]
/// [`run_units`] with the policy of each variant given by `policy_of(variant_idx)`, for a
/// caller that brings policies of its own (the Python package's policies written in Python).
pub fn run_units_with<H: JobHooks, P: Policy>(
    scenario: &Scenario,
    units: &[Unit],
    pool: &rayon::ThreadPool,
    record: Option<RecordUnit>,
    hooks: &H,
    policy_of: &(dyn Fn(usize) -> P + Sync),
) -> Result<JobOutcome, H::Error> {
    let parallelism = step_parallelism(scenario, units.len(), pool);
    let keep_going = || hooks.keep_going();
    let slots: Vec<Option<(RunResult, Option<Recording>)>> = pool.install(|| {
        units
            .par_iter()
            .map(|&unit| -> Result<_, H::Error> {
                if !hooks.keep_going() {
                    return Ok(None);
                }
                let variant = &scenario.variants[unit.variant_idx];
                let policy = policy_of(unit.variant_idx);
                let recorded = record.filter(|r| r.unit == unit);
                let stored = if recorded.is_some() { None } else { hooks.stored(unit) };
                let was_stored = stored.is_some();
                let outcome = match stored {
                    Some(result) => Some((result, None)),
                    None => {
                        let mut recording = recorded.map(|r| Recording::new(r.every, variant.total_steps()));
                        let mut record = |sim: &sim::Sim<'_, P>| {
                            if let Some(recording) = recording.as_mut() {
                                recording.record(sim);
                            }
                        };
                        // Only a recorded run is observed, so that every other runs without the hook.
                        let on_step: Option<&mut sim::StepObserver<'_, P>> =
                            if recorded.is_some() { Some(&mut record) } else { None };
                        let options = RunOptions { parallelism, on_step, keep_going: Some(&keep_going) };
                        sim::run(scenario, variant, &policy, unit.seed(scenario), options)
                            .map(|result| (result, recording))
                    }
                };
                if let Some((result, _)) = &outcome {
                    hooks.finished(unit, result, was_stored)?;
                }
                Ok(outcome)
            })
            .collect::<Result<Vec<_>, H::Error>>()
    })?;
    let mut recording = None;
    let results = slots
        .into_iter()
        .map(|slot| {
            slot.map(|(result, recorded)| {
                recording = recording.take().or(recorded);
                result
            })
        })
        .collect();
    Ok(JobOutcome { results, recording })
}

/// Results in unit order regrouped by variant, then run: `[variant][run]`.
pub fn by_variant(scenario: &Scenario, results: Vec<RunResult>) -> Vec<Vec<RunResult>> {
    // Invariant: the results are those of the whole job, in unit order.
    assert_eq!(results.len() as u64, scenario.runs * scenario.variants.len() as u64, "a whole job's results");
    let mut results = results.into_iter();
    let runs = scenario.runs as usize;
    (0..scenario.variants.len()).map(|_| results.by_ref().take(runs).collect()).collect()
}

#[cfg(feature = "parallel")]
/// Runs the whole job of `scenario` on `pool`, results `[variant][run]`: what a test or a
/// script needs when nothing can stop the job and nothing is kept on the way.
pub fn run_all(scenario: &Scenario, pool: &rayon::ThreadPool) -> Vec<Vec<RunResult>> {
    let Ok(outcome) = run_units(scenario, &units(scenario), pool, None, &NoHooks);
    // Invariant: NoHooks never stops a job, so every unit finished.
    by_variant(scenario, outcome.complete().expect("a job nothing stops finishes"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    /// The runs, seeds and threads a job may have: the bounds themselves pass, one past them does not,
    /// and the runs of a scenario that starts late stop at the largest run index.
    #[test]
    fn runs_and_threads_are_checked_against_their_bounds() {
        for (runs, ok) in
            [(0, false), (1, true), (20, true), (MAX_RUNS, true), (MAX_RUNS + 1, false), (u64::MAX, false)]
        {
            assert_eq!(check_runs(runs), if ok { Ok(runs) } else { Err(JobSettingError::Runs(runs)) }, "{runs}");
        }
        for (threads, ok) in [(0, false), (1, true), (MAX_THREADS, true), (MAX_THREADS + 1, false)] {
            let want = if ok { Ok(threads as usize) } else { Err(JobSettingError::Threads(threads)) };
            assert_eq!(check_threads(threads), want, "{threads}");
        }
        let mut scenario = config::parse("[[phase]]\nsteps = 5\nred_fraction = 0.5\n", "t").unwrap();
        assert_eq!(set_runs(&mut scenario, 7), Ok(()));
        assert_eq!(scenario.runs, 7);
        assert_eq!(set_runs(&mut scenario, 0), Err(JobSettingError::Runs(0)));
        scenario.first_run = i64::MAX as u64 - 3;
        assert_eq!(set_runs(&mut scenario, 3), Ok(()));
        let past = set_runs(&mut scenario, 4);
        assert_eq!(past, Err(JobSettingError::PastLastRun { runs: 4, first_run: i64::MAX as u64 - 3 }));
        assert_eq!(scenario.runs, 3, "a refused number leaves the runs as they were");
        let message = past.unwrap_err().to_string();
        assert_eq!(message, format!("with first_run = {} the runs would pass the largest run index", i64::MAX - 3));
        assert_eq!(JobSettingError::Runs(0).to_string(), "expected a whole number from 1 to 1000000, found `0`");
        assert_eq!(JobSettingError::Threads(0).to_string(), "expected a whole number from 1 to 1024, found `0`");
        assert_eq!(set_seed(&mut scenario, i64::MAX as u64), Ok(()));
        assert_eq!(set_seed(&mut scenario, 1 << 63), Err(JobSettingError::Seed(1 << 63)));
        assert_eq!(scenario.seed, i64::MAX as u64);
        let message = JobSettingError::Seed(1 << 63).to_string();
        assert_eq!(message, "expected a whole number from 0 to 9223372036854775807, found `9223372036854775808`");
    }

    #[test]
    fn a_stopped_run_gives_nothing_and_a_free_run_the_library_result() {
        let scenario = config::parse("[[phase]]\nsteps = 60\nred_fraction = 0.3\n", "t").unwrap();
        for variant in &scenario.variants {
            let policy = BuiltinPolicy::for_variant(variant);
            let seed = RunSeed::for_run(scenario.seed, 3);
            let calls = std::sync::atomic::AtomicUsize::new(0);
            let keep_going = || calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1 < 10;
            let options = RunOptions { keep_going: Some(&keep_going), ..RunOptions::default() };
            assert_eq!(sim::run(&scenario, variant, &policy, seed, options), None);
            assert_eq!(calls.load(std::sync::atomic::Ordering::Relaxed), 10);
            let free = sim::run(&scenario, variant, &policy, seed, RunOptions::default());
            assert_eq!(free, Some(sim::simulate(&scenario, variant, &policy, seed)));
        }
    }

    #[test]
    fn results_come_back_in_unit_order_whatever_the_thread_count() {
        let mut scenario = config::parse("[[phase]]\nsteps = 40\nred_fraction = 0.3\n", "t").unwrap();
        scenario.runs = 3;
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let a = run_all(&scenario, &one);
        assert_eq!(a, run_all(&scenario, &two));
        for (variant, runs) in scenario.variants.iter().zip(&a) {
            let policy = BuiltinPolicy::for_variant(variant);
            for (run_idx, result) in runs.iter().enumerate() {
                let seed = RunSeed::for_run(scenario.seed, run_idx as u64);
                assert_eq!(*result, sim::simulate(&scenario, variant, &policy, seed));
            }
        }
    }
}
