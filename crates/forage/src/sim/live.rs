//! Live changes to a running [`Sim`]: a new demand, new noises or a new observation period from
//! the next step, made exactly as a phase boundary makes them, so that the run's schedule
//! afterwards ([`Sim::phases`]) is a list of `[[phase]]` tables that `forage run` reproduces bit
//! for bit. Also where a phase's robot keys take effect (`enter_phase_robot`).

use super::Sim;
use crate::model::scenario::{Phase, PhaseRobot};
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
    /// A robot key out of the bounds the scenario file has for it.
    #[error("{key} must be {expected}; got {value}")]
    Robot {
        /// The key.
        key: &'static str,
        /// Its bounds, in words.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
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
    /// with `shares` (and the robot keys in force) begins, which recolours the pucks at the start
    /// of the next step as any phase boundary does (phases scheduled after this step are
    /// dropped). A second change in the same step replaces the first.
    pub fn set_demand(&mut self, shares: &[f64]) -> Result<(), LiveError> {
        if shares.len() != self.n_tasks {
            return Err(LiveError::Tasks { given: shares.len(), tasks: self.n_tasks });
        }
        let sum: f64 = shares.iter().sum();
        if shares.iter().any(|s| !(0.0..=1.0).contains(s)) || (sum - 1.0).abs() > SHARE_SUM_TOLERANCE {
            return Err(LiveError::Shares(shares.to_vec()));
        }
        self.begin_live_phase(|phase| phase.shares = shares.to_vec())
    }

    /// Takes `robot`'s keys (those it sets; the others stay as they are) from the next step to
    /// the end of the run, as [`Sim::set_demand`] takes a demand: a new phase with the demand in
    /// force.
    pub fn set_robot(&mut self, robot: PhaseRobot) -> Result<(), LiveError> {
        for (key, value) in
            [("turn_noise_sd_deg", robot.turn_noise_sd_deg), ("heading_noise_sd_deg", robot.heading_noise_sd_deg)]
        {
            if let Some(v) = value.filter(|v| !(0.0..=360.0).contains(v)) {
                return Err(LiveError::Robot { key, expected: "from 0 to 360 degrees", value: v });
            }
        }
        if let Some(v) = robot.vision_period_steps.filter(|v| !(1..=1_000_000).contains(v)) {
            return Err(LiveError::Robot {
                key: "vision_period_steps",
                expected: "from 1 to 1000000 steps",
                value: f64::from(v),
            });
        }
        // Every value given is written, even one equal to the variant's, so that arms of other
        // variants given the same changes keep the same schedule.
        self.begin_live_phase(|phase| {
            let r = &mut phase.robot;
            r.turn_noise_sd_deg = robot.turn_noise_sd_deg.or(r.turn_noise_sd_deg);
            r.heading_noise_sd_deg = robot.heading_noise_sd_deg.or(r.heading_noise_sd_deg);
            r.vision_period_steps = robot.vision_period_steps.or(r.vision_period_steps);
        })
    }

    /// Ends the phase in force after the current step and begins one for the rest of the run
    /// that is the phase in force with `edit` made, or, when a phase already begins at the next
    /// step, makes `edit` to it.
    fn begin_live_phase(&mut self, edit: impl FnOnce(&mut Phase)) -> Result<(), LiveError> {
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
        let mut in_force = None;
        for phase in phases.drain(..) {
            if start >= now {
                // The phase that would have begun at the next step: a change made since then
                // in the same step replaces it.
                if start == now {
                    in_force = Some(phase);
                }
                break;
            }
            let end = start + phase.steps;
            in_force = Some(phase.clone());
            kept.push(Phase { steps: phase.steps.min(now - start), ..phase });
            start = end;
        }
        // Invariant: a run that has started and not ended is inside a phase.
        let mut next = in_force.expect("a phase in force");
        next.steps = total - now;
        edit(&mut next);
        kept.push(next);
        // Invariant: a live change moves the demand and the robot keys, never the run's length.
        assert_eq!(kept.iter().map(|p| p.steps).sum::<u64>(), total, "the phases' steps");
        *phases = kept;
        Ok(())
    }

    /// Sets the robot keys of phase `phase_idx` (the variant's where it sets none) for the steps
    /// from here, as the step does at every phase's first step and the set-up for the first.
    pub(super) fn enter_phase_robot(&mut self, phase_idx: usize) {
        let base = &self.variant.robot;
        let r = self.phases[phase_idx].robot;
        // The same computation as `Body::new`'s, so that a phase without robot keys changes no bit.
        self.body.turn_noise_sd_rad = r.turn_noise_sd_deg.unwrap_or(base.turn_noise_sd_deg).to_radians();
        self.body.heading_noise_sd_rad = r.heading_noise_sd_deg.unwrap_or(base.heading_noise_sd_deg).to_radians();
        self.vision_period_steps = r.vision_period_steps.unwrap_or(base.vision_period_steps);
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
        let changes: Vec<(u64, Change)> = changes.iter().map(|&(at, shares)| (at, Change::Demand(shares))).collect();
        check_changes(text, seed, &changes);
    }

    /// A live change.
    enum Change<'c> {
        Demand(&'c [f64]),
        Robot(PhaseRobot),
    }

    fn check_changes(text: &str, seed: u64, changes: &[(u64, Change)]) {
        let scenario = config::parse(text, "test").unwrap_or_else(|e| panic!("{e}"));
        let variant = &scenario.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(scenario.seed, seed));
        let mut live = vec![*sim.measures()];
        for step in 0..variant.total_steps() {
            for (_, change) in changes.iter().filter(|(at, _)| *at == step) {
                match change {
                    Change::Demand(shares) => sim.set_demand(shares).unwrap(),
                    Change::Robot(robot) => sim.set_robot(*robot).unwrap(),
                }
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
    fn live_noise_and_vision_period_are_the_phases_they_write() {
        let noisy =
            PhaseRobot { turn_noise_sd_deg: Some(40.0), heading_noise_sd_deg: Some(9.5), vision_period_steps: None };
        let seeing = PhaseRobot { vision_period_steps: Some(2), ..PhaseRobot::default() };
        let back = PhaseRobot { turn_noise_sd_deg: Some(15.0), vision_period_steps: Some(8), ..PhaseRobot::default() };
        for seed in 0..3 {
            check_changes(
                TWO,
                seed,
                &[(40, Change::Robot(noisy)), (90, Change::Demand(&[0.8, 0.2])), (150, Change::Robot(seeing))],
            );
            check_changes(
                THREE,
                seed,
                &[(10, Change::Robot(seeing)), (10, Change::Demand(&[0.1, 0.1, 0.8])), (200, Change::Robot(back))],
            );
        }
        // The phases carry what is in force: the demand with the noise, the noise with the demand.
        let scenario = config::parse(TWO, "test").unwrap();
        let variant = &scenario.variants[0];
        let policy = BuiltinPolicy::for_variant(variant);
        let mut sim = Sim::new(&scenario, variant, &policy, RunSeed::for_run(1, 0));
        sim.step();
        sim.set_robot(noisy).unwrap();
        sim.step();
        sim.set_demand(&[0.6, 0.4]).unwrap();
        sim.step();
        sim.set_robot(back).unwrap();
        let robots: Vec<PhaseRobot> = sim.phases().iter().map(|p| p.robot).collect();
        let last = PhaseRobot { heading_noise_sd_deg: Some(9.5), ..back };
        assert_eq!(robots, [PhaseRobot::default(), noisy, noisy, last]);
        assert_eq!(sim.phases()[3].shares, [0.6, 0.4]);
        let bad = PhaseRobot { vision_period_steps: Some(0), ..PhaseRobot::default() };
        assert!(matches!(sim.set_robot(bad), Err(LiveError::Robot { key: "vision_period_steps", .. })));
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
