//! Driving a run from set-up to its last step: [`simulate`] for the common case, [`run`] with
//! [`RunOptions`] for a parallel step, a read-only observer, or a caller that may stop it.

use super::{Parallelism, Sim};
use crate::model::dol;
use crate::model::measure::{PhaseIndices, RobotTally, RunResult};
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
    let mut phases = PhaseTally::new(variant);
    for _ in 0..total {
        if keep_going.is_some_and(|go| !go()) {
            return None;
        }
        sim.step_with(parallelism);
        steps.push(*sim.measures());
        phases.after_step(&sim);
        if let Some(observe) = on_step.as_mut() {
            observe(&sim);
        }
    }
    let robots = sim.tallies();
    let phases = phases.finish(&robots, sim.n_tasks());
    Some(RunResult { steps, robots, phases })
}

/// The division-of-labour indices of each phase, taken as the run passes each phase's end.
struct PhaseTally {
    bounds: Vec<(u64, u64)>,
    done: Vec<PhaseIndices>,
    /// `Sim::dol_counts` at the end of the last phase done (`None` before the first ends).
    before: Option<Vec<u64>>,
}

impl PhaseTally {
    fn new(variant: &Variant) -> PhaseTally {
        let bounds = variant.phase_bounds();
        PhaseTally { done: Vec::with_capacity(bounds.len()), bounds, before: None }
    }

    /// After each step: at the end of every phase but the last, that phase's indices. The last
    /// one's come from the run's tallies in `finish`, so that a run of one phase keeps no copy
    /// of its counts.
    fn after_step<P: Policy>(&mut self, sim: &Sim<'_, P>) {
        let idx = self.done.len();
        let Some(&(start, end)) = self.bounds.get(idx) else { return };
        if idx + 1 < self.bounds.len() && sim.step_count() == end {
            let now = sim.dol_counts();
            let indices = dol::between(&now, self.before.as_deref(), sim.n_tasks());
            self.done.push(PhaseIndices { start, end, indices });
            self.before = Some(now);
        }
    }

    fn finish(mut self, robots: &[RobotTally], n_tasks: usize) -> Vec<PhaseIndices> {
        // Invariant: every phase but the last has ended.
        assert_eq!(self.done.len() + 1, self.bounds.len(), "phases ended before the run's end");
        let (start, end) = self.bounds[self.done.len()];
        let indices = dol::between(&dol::counts(robots, n_tasks), self.before.as_deref(), n_tasks);
        self.done.push(PhaseIndices { start, end, indices });
        self.done
    }
}
