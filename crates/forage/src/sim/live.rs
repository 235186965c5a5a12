//! Live changes to a running [`Sim`]: a new demand from the next step, made exactly as a phase
//! boundary makes one, so that the run's demand schedule afterwards ([`Sim::phases`]) is a list
//! of `[[phase]]` tables that `forage run` reproduces bit for bit.

use super::Sim;
use crate::model::scenario::Phase;
use crate::policy::Policy;

/// How far from 1 a live demand's shares may sum: the tolerance a `[[phase]]`'s shares have, so
/// that every demand taken live can be written as a phase.
const SHARE_SUM_TOLERANCE: f64 = 1e-9;

/// Why a live change was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LiveError {
    /// The shares are not one per task.
    #[error("{given} shares given; the run has {tasks} tasks")]
    Tasks {
        /// The shares given.
        given: usize,
        /// The run's tasks.
        tasks: usize,
    },
    /// A share is negative, above 1 or not a number, or the shares do not sum to 1.
    #[error("the shares must each be from 0 to 1 and sum to 1 (within 1e-9); got {0:?}")]
    Shares(Vec<f64>),
    /// Before the first step the set-up has already coloured the pucks: a new first demand is a
    /// new set-up, not a phase.
    #[error("the run has not started: a demand before the first step is the first phase's, set at set-up")]
    NotStarted,
    /// Every step of the run is done.
    #[error("the run is over: all its {0} steps are done")]
    Over(u64),
}

impl<P: Policy> Sim<'_, P> {
    /// The demand schedule in force: the variant's phases, or, after a live change, the phases
    /// up to it followed by the new demand for the rest of the run. Their steps add up to the
    /// variant's.
    pub fn phases(&self) -> &[Phase] {
        &self.phases
    }

    /// Takes `shares` (one per task, each from 0 to 1, summing to 1) as the demand from the next
    /// step to the end of the run: the phase in force ends after the current step and a phase
    /// with `shares` begins, which recolours the pucks at the start of the next step as any
    /// phase boundary does (phases scheduled after this step are dropped). A second change in
    /// the same step replaces the first.
    pub fn set_demand(&mut self, shares: &[f64]) -> Result<(), LiveError> {
        if shares.len() != self.n_tasks {
            return Err(LiveError::Tasks { given: shares.len(), tasks: self.n_tasks });
        }
        let sum: f64 = shares.iter().sum();
        if shares.iter().any(|s| !(0.0..=1.0).contains(s)) || (sum - 1.0).abs() > SHARE_SUM_TOLERANCE {
            return Err(LiveError::Shares(shares.to_vec()));
        }
        let total: u64 = self.phases.iter().map(|p| p.steps).sum();
        if self.step == 0 {
            return Err(LiveError::NotStarted);
        }
        if self.step >= total {
            return Err(LiveError::Over(total));
        }
        let now = self.step;
        let phases = self.phases.to_mut();
        let mut kept = Vec::with_capacity(phases.len() + 1);
        let mut start = 0;
        for phase in phases.drain(..) {
            if start >= now {
                break;
            }
            kept.push(Phase { steps: phase.steps.min(now - start), shares: phase.shares });
            start += phase.steps;
        }
        kept.push(Phase { steps: total - now, shares: shares.to_vec() });
        // Invariant: a live change moves the demand, never the run's length.
        assert_eq!(kept.iter().map(|p| p.steps).sum::<u64>(), total, "the phases' steps");
        *phases = kept;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::model::scenario::Variant;
    use crate::policy::BuiltinPolicy;
    use crate::rng::RunSeed;
    use crate::sim::simulate;

    /// A run with live demand changes at `changes` (step, shares) against the run of a variant
    /// whose phases are those the changes left: the same measures at every step.
    fn check(text: &str, seed: u64, changes: &[(u64, &[f64])]) {
        let scenario = config::parse(text, "test").unwrap_or_else(|e| panic!("{e}"));
        let variant = &scenario.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(scenario.seed, seed));
        let mut live = vec![*sim.measures()];
        for step in 0..variant.total_steps() {
            for (_, shares) in changes.iter().filter(|(at, _)| *at == step) {
                sim.set_demand(shares).unwrap();
            }
            sim.step();
            live.push(*sim.measures());
        }
        let replayed = Variant { phases: sim.phases().to_vec(), ..variant.clone() };
        assert_eq!(replayed.total_steps(), variant.total_steps());
        let result = simulate(&scenario, &replayed, &policy, RunSeed::for_run(scenario.seed, seed));
        assert_eq!(result.steps.len(), live.len());
        for (step, (a, b)) in live.iter().zip(&result.steps).enumerate() {
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "step {step}");
        }
    }

    const TWO: &str = "[[phase]]\nsteps = 150\nred_fraction = 0.3\n[[phase]]\nsteps = 150\nred_fraction = 0.7\n\
                       [[variant]]\nname = \"h\"\npolicy = \"history1\"\n";
    const THREE: &str = "[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n\
                         [[phase]]\nsteps = 240\nshares = [0.2, 0.3, 0.5]\n[[variant]]\nname = \"h\"\npolicy = \"history1\"\n";

    #[test]
    fn a_live_demand_is_the_phase_it_writes() {
        for seed in 0..3 {
            check(TWO, seed, &[(60, &[0.9, 0.1])]);
            check(TWO, seed, &[(150, &[0.5, 0.5]), (151, &[0.1, 0.9]), (151, &[0.2, 0.8])]);
            check(TWO, seed, &[(200, &[0.6, 0.4]), (299, &[0.0, 1.0])]);
            check(THREE, seed, &[(1, &[0.6, 0.2, 0.2]), (100, &[0.0, 0.0, 1.0])]);
        }
    }

    #[test]
    fn a_live_demand_moves_the_pucks_from_the_next_step() {
        let scenario = config::parse(TWO, "test").unwrap();
        let variant = &scenario.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(1, 0));
        for _ in 0..50 {
            sim.step();
        }
        let before = sim.measures().puck_share;
        sim.set_demand(&[0.9, 0.1]).unwrap();
        assert_eq!(sim.measures().puck_share, before, "nothing changes until the next step");
        sim.step();
        // With regeneration every puck is present, so the new phase's targets are exact.
        assert!((sim.measures().puck_share[0] - 0.9).abs() < 1e-12, "{:?}", sim.measures().puck_share);
        assert_eq!(sim.phases().iter().map(|p| p.steps).collect::<Vec<_>>(), [50, 250]);
    }

    #[test]
    fn bad_live_demands_are_refused() {
        let scenario = config::parse(TWO, "test").unwrap();
        let variant = &scenario.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(1, 0));
        assert_eq!(sim.set_demand(&[0.5, 0.5]), Err(LiveError::NotStarted));
        sim.step();
        assert_eq!(sim.set_demand(&[1.0]), Err(LiveError::Tasks { given: 1, tasks: 2 }));
        assert!(matches!(sim.set_demand(&[0.5, 0.6]), Err(LiveError::Shares(_))));
        assert!(matches!(sim.set_demand(&[1.5, -0.5]), Err(LiveError::Shares(_))));
        assert!(matches!(sim.set_demand(&[f64::NAN, 0.5]), Err(LiveError::Shares(_))));
        while sim.step_count() < variant.total_steps() {
            sim.step();
        }
        assert_eq!(sim.set_demand(&[0.5, 0.5]), Err(LiveError::Over(300)));
        assert_eq!(sim.phases(), variant.phases.as_slice());
    }
}
