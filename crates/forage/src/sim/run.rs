//! Driving a run from set-up to its last step: [`simulate`] for the common case, [`run`] with
//! [`RunOptions`] for a parallel step, a read-only observer, or a caller that may stop it.

use super::{Parallelism, Sim};
use crate::model::measure::RunResult;
use crate::model::scenario::{Scenario, Variant};
use crate::policy::Policy;
use crate::rng::RunSeed;

/// A read-only observer of a run: called with the state after set-up and after every step.
pub type StepObserver<'o, P> = dyn FnMut(&Sim<'_, P>) + 'o;

/// How [`run`] drives a run. Every option leaves the result unchanged: the parallelism and the
/// observer cannot change a value, and a run that is not stopped is the same run.
pub struct RunOptions<'o, P: Policy> {
    /// How each step spreads its work (a pool pays for swarms of tens of thousands of robots).
    pub parallelism: Parallelism<'o>,
    /// Called with the state after set-up and after every step; it only reads (a recorder).
    pub on_step: Option<&'o mut StepObserver<'o, P>>,
    /// Asked before every step; a `false` stops the run (the binary's Ctrl-C).
    pub keep_going: Option<&'o (dyn Fn() -> bool + Sync)>,
}

impl<P: Policy> Default for RunOptions<'_, P> {
    fn default() -> Self {
        RunOptions { parallelism: Parallelism::Sequential, on_step: None, keep_going: None }
    }
}

/// Runs `variant` of `scenario` once with `policy`, from set-up to the last step.
pub fn simulate<P: Policy>(scenario: &Scenario, variant: &Variant, policy: &P, seed: RunSeed) -> RunResult {
    // Invariant: a run that nothing can stop finishes.
    run(scenario, variant, policy, seed, RunOptions::default()).expect("a run without keep_going finishes")
}

/// Runs `variant` of `scenario` once with `policy` as `options` say: the measures after set-up
/// and after every step, and the robots' tallies; `None` when `keep_going` stopped it.
pub fn run<P: Policy>(
    scenario: &Scenario,
    variant: &Variant,
    policy: &P,
    seed: RunSeed,
    options: RunOptions<'_, P>,
) -> Option<RunResult> {
    let RunOptions { parallelism, mut on_step, keep_going } = options;
    let mut sim = Sim::new(scenario, variant, policy, seed);
    let total = variant.total_steps();
    let mut steps = Vec::with_capacity(total as usize + 1);
    steps.push(*sim.measures());
    if let Some(observe) = on_step.as_mut() {
        observe(&sim);
    }
    for _ in 0..total {
        if keep_going.is_some_and(|go| !go()) {
            return None;
        }
        sim.step_with(parallelism);
        steps.push(*sim.measures());
        if let Some(observe) = on_step.as_mut() {
            observe(&sim);
        }
    }
    Some(RunResult { steps, robots: sim.tallies() })
}
