//! What a run measures (SPEC §5): the swarm's counters after every step and each robot's
//! tallies at the end. Counts are cumulative from step 0.

use crate::scenario::N_TASKS;

/// The swarm's state and cumulative counters after a step (step 0 is the initial state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepMeasures {
    pub step: u64,
    /// Robots whose task is red, a pausing robot counting for its new task.
    pub red_robots: u32,
    /// Pucks gripped, by colour.
    pub foraged: [u64; N_TASKS],
    /// Task switches, by the task switched to.
    pub switches_to: [u64; N_TASKS],
    /// The true share of red among the pucks in the arena (0 when none is left).
    pub red_puck_fraction: f64,
    /// Robot-steps spent wandering (behaviour 5).
    pub wandering_steps: u64,
    /// Moves shortened or refused to keep bodies apart and inside the wall.
    pub blocked: u64,
    /// Policy evaluations, one per observation.
    pub decisions: u64,
    /// Robot-steps in which the robot moved forward (for the energy measure).
    pub moving_steps: u64,
}

impl StepMeasures {
    pub fn switches(&self) -> u64 {
        self.switches_to.iter().sum()
    }

    pub fn foraged_total(&self) -> u64 {
        self.foraged.iter().sum()
    }
}

/// One robot's totals over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotTally {
    pub theta_red: f64,
    pub foraged: [u64; N_TASKS],
    pub switches_to: [u64; N_TASKS],
}

/// Everything a run produces: measures for steps 0..=total, and per-robot tallies.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub steps: Vec<StepMeasures>,
    pub robots: Vec<RobotTally>,
}

impl RunResult {
    /// The measures after the last step.
    pub fn last(&self) -> &StepMeasures {
        // Invariant: a run result always holds step 0.
        self.steps.last().expect("a run result holds at least step 0")
    }
}
