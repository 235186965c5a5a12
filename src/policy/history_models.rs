//! The history-based threshold models of the paper: History1 (Eq. 3) decides on the share of
//! each colour in the robot's puck history, History2 (Eq. 4) on the mean of its last L
//! History1 estimates.

use super::history::{self, Ring};
use super::threshold;
use super::{Observation, Policy};
use crate::model::scenario::{N_TASKS, TaskIdx, Weights};
use crate::rng::Rng;

/// History1 (Eq. 3): the threshold rule on the share of each colour in the puck history.
#[derive(Clone, Copy, Debug)]
pub struct History1 {
    pub weights: Weights,
}

impl Policy for History1 {
    type Memory = ();

    fn memory(&self, _history_length: usize) {}

    fn decide(&self, _memory: &mut (), seen: &Observation<'_>, _rng: &mut Rng) -> TaskIdx {
        match history::history_estimate(seen.history, self.weights) {
            Some(estimate) => threshold::choose(&estimate, seen.thresholds, seen.task),
            None => seen.task,
        }
    }
}

/// History2 (Eq. 4): the threshold rule on the mean of the last L History1 estimates.
#[derive(Clone, Copy, Debug)]
pub struct History2 {
    pub weights: Weights,
    pub estimate_weights: Weights,
}

impl Policy for History2 {
    type Memory = Ring<[f64; N_TASKS]>;

    fn memory(&self, history_length: usize) -> Self::Memory {
        Ring::new(history_length)
    }

    fn decide(&self, estimates: &mut Self::Memory, seen: &Observation<'_>, _rng: &mut Rng) -> TaskIdx {
        let Some(estimate) = history::history_estimate(seen.history, self.weights) else {
            return seen.task;
        };
        estimates.push(estimate);
        match history::estimate_mean(estimates, self.estimate_weights) {
            Some(mean) => threshold::choose(&mean, seen.thresholds, seen.task),
            None => seen.task,
        }
    }

    fn memory_heap_bytes(&self, estimates: &Self::Memory) -> usize {
        estimates.heap_bytes()
    }
}
