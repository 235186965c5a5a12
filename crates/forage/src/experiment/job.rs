//! A job: every (variant, run) unit of a scenario, run on a pool the caller owns and gathered
//! in unit order, whatever order the workers finish in. The caller's [`JobHooks`] say whether
//! to go on, hand back units finished earlier, and take each unit as it finishes (the binary
//! saves it to its unit store); the runner itself touches nothing outside memory.

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use crate::model::measure::RunResult;
use crate::model::scenario::Scenario;
#[cfg(feature = "parallel")]
use crate::policy::{BuiltinPolicy, Policy};
use crate::record::Recording;
use crate::rng::RunSeed;
#[cfg(feature = "parallel")]
use crate::sim::{self, Parallelism, RunOptions};

/// One run of a job: run `run_idx` of variant `variant_idx`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Unit {
    pub variant_idx: usize,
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
    pub unit: Unit,
    pub every: u64,
}

/// What a job ran: one slot per unit asked for, in that order (`None` where the job was stopped
/// before the unit finished), and the recording, if one was asked for and finished.
pub struct JobOutcome {
    pub results: Vec<Option<RunResult>>,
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
