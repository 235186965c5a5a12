//! The baselines: the stochastic optimum, which knows the true share of pucks, and a swarm that
//! never switches.

use super::{Observation, Policy};
use crate::model::scenario::TaskIdx;
use crate::rng::{self, Rng};

/// The stochastic optimum (§4.1, Fig. 6): each decision draws the task with probability equal
/// to the true share of pucks of that colour.
#[derive(Clone, Copy, Debug)]
pub struct Stochastic;

impl Policy for Stochastic {
    type Memory = ();

    fn memory(&self, _history_length: usize) {}

    fn decide(&self, _memory: &mut (), seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
        let draw = rng::uniform(rng);
        let mut cumulative = 0.0;
        for (task, share) in seen.puck_share.iter().enumerate() {
            cumulative += share;
            if draw < cumulative {
                return TaskIdx(task as u8);
            }
        }
        // Rounding left the cumulative share a hair below 1, or there are no pucks at all.
        match seen.puck_share.iter().rposition(|&share| share > 0.0) {
            Some(last) => TaskIdx(last as u8),
            None => seen.task,
        }
    }
}

/// Never switches: the baseline of a swarm with no division of labour policy at all.
#[derive(Clone, Copy, Debug)]
pub struct Fixed;

impl Policy for Fixed {
    type Memory = ();

    fn memory(&self, _history_length: usize) {}

    fn decide(&self, _memory: &mut (), seen: &Observation<'_>, _rng: &mut Rng) -> TaskIdx {
        seen.task
    }
}
