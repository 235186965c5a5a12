//! The history-based threshold models of the paper: History1 (Eq. 3) decides on the share of
//! each colour in the robot's puck history, History2 (Eq. 4) on the mean of its last L
//! History1 estimates. Both respond by the variant's rule (`argmax` or `cumulative`,
//! deterministic or sigmoid), to the estimate itself or to the neglect-driven stimulus it feeds.

use super::history::{self, Estimate, EstimateRing, Ring};
use super::{Observation, Policy, response, threshold};
use crate::model::scenario::{Choice, MAX_TASKS, Response, Rule, Stimulus, TaskIdx, Weights};
use crate::rng::Rng;

/// History1 (Eq. 3): the threshold rule on the share of each colour in the puck history.
#[derive(Clone, Copy, Debug)]
pub struct History1 {
    /// How the history's entries are weighted (Fig. 10).
    pub weights: Weights,
    /// The response rule: the paper's is `Rule::default()`.
    pub rule: Rule,
}

/// History2 (Eq. 4): the threshold rule on the mean of the last L History1 estimates.
#[derive(Clone, Copy, Debug)]
pub struct History2 {
    /// How each History1 estimate weights its history's entries.
    pub weights: Weights,
    /// How the mean weights the last L estimates (`oldest`: the paper's "reversely weighted").
    pub estimate_weights: Weights,
    /// The response rule: the paper's is `Rule::default()`.
    pub rule: Rule,
}

/// What History1 keeps per robot beyond its puck history: the `deficit` stimulus's state when
/// the rule has one. Boxed, so that a robot without it carries one null pointer (the memories of
/// every built-in policy share one enum, as wide as its widest member).
pub type History1Memory = Option<Box<DeficitMemory>>;

/// What History2 keeps per robot beyond its puck history: its last L History1 estimates, and
/// the `deficit` stimulus's state when the rule has one. Boxed as a whole (`History2::Memory`)
/// for the same reason as History1's.
#[derive(Clone, Debug, PartialEq)]
pub struct History2Memory {
    /// The robot's last L History1 estimates, one per observation with a non-empty history.
    pub estimates: EstimateRing,
    /// The `deficit` stimulus's state, when the rule has that stimulus.
    pub deficit: Option<Box<DeficitMemory>>,
}

/// The `deficit` stimulus's per-robot state (docs/model.md §4): one stimulus per task, 1/N each
/// until the robot's first decision sets them going (a memory is made before the number of
/// tasks is known to it), and the tasks of the robots seen, newest L kept.
#[derive(Clone, Debug, PartialEq)]
pub struct DeficitMemory {
    /// The robot's stimulus s_j for each task; `None` until its first decision.
    pub stimuli: Option<[f64; MAX_TASKS]>,
    /// The tasks of the robots it saw, nearest last at each observation, the newest L kept:
    /// its r̂.
    pub robots_seen: Ring<TaskIdx>,
}

fn deficit_memory(rule: &Rule, history_length: usize) -> Option<Box<DeficitMemory>> {
    match rule.stimulus {
        Stimulus::Demand => None,
        Stimulus::Deficit { .. } => {
            Some(Box::new(DeficitMemory { stimuli: None, robots_seen: Ring::new(history_length) }))
        }
    }
}

/// Bytes of heap the deficit state holds: its box and its ring's slots.
fn deficit_heap_bytes(deficit: &Option<Box<DeficitMemory>>) -> usize {
    deficit.as_ref().map_or(0, |d| std::mem::size_of::<DeficitMemory>() + d.robots_seen.heap_bytes())
}

impl Policy for History1 {
    type Memory = History1Memory;

    fn memory(&self, history_length: usize) -> History1Memory {
        deficit_memory(&self.rule, history_length)
    }

    fn decide(&self, memory: &mut History1Memory, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
        let estimate = history::history_estimate(seen.history, self.weights);
        respond(&self.rule, estimate, memory.as_deref_mut(), seen, rng)
    }

    fn sees_robots(&self) -> bool {
        self.rule.stimulus != Stimulus::Demand
    }

    fn memory_heap_bytes(&self, memory: &History1Memory) -> usize {
        deficit_heap_bytes(memory)
    }

    fn stimuli<'m>(&self, memory: &'m History1Memory) -> Option<&'m [f64; MAX_TASKS]> {
        memory.as_ref().and_then(|d| d.stimuli.as_ref())
    }
}

impl Policy for History2 {
    type Memory = Box<History2Memory>;

    fn memory(&self, history_length: usize) -> Box<History2Memory> {
        Box::new(History2Memory {
            estimates: EstimateRing::new(history_length),
            deficit: deficit_memory(&self.rule, history_length),
        })
    }

    fn decide(&self, memory: &mut Box<History2Memory>, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
        let estimate = history::history_estimate(seen.history, self.weights).and_then(|estimate| {
            memory.estimates.push(&estimate[..seen.thresholds.len()]);
            history::estimate_mean(&memory.estimates, self.estimate_weights)
        });
        respond(&self.rule, estimate, memory.deficit.as_deref_mut(), seen, rng)
    }

    fn sees_robots(&self) -> bool {
        self.rule.stimulus != Stimulus::Demand
    }

    fn memory_heap_bytes(&self, memory: &Box<History2Memory>) -> usize {
        std::mem::size_of::<History2Memory>() + memory.estimates.heap_bytes() + deficit_heap_bytes(&memory.deficit)
    }

    fn stimuli<'m>(&self, memory: &'m Box<History2Memory>) -> Option<&'m [f64; MAX_TASKS]> {
        memory.deficit.as_ref().and_then(|d| d.stimuli.as_ref())
    }
}

/// A history model's decision once its estimate is known (`None`: an empty history, which keeps
/// the task): under the `deficit` stimulus the robot first updates its stimuli from the estimate
/// and the robots it saw, then responds to them instead of the estimate.
fn respond(
    rule: &Rule,
    estimate: Option<Estimate>,
    deficit: Option<&mut DeficitMemory>,
    seen: &Observation<'_>,
    rng: &mut Rng,
) -> TaskIdx {
    let n_tasks = seen.thresholds.len();
    let stimulus = match (rule.stimulus, deficit) {
        (Stimulus::Deficit { gain, max }, Some(deficit)) => {
            for &task in seen.robots_seen {
                deficit.robots_seen.push(task);
            }
            let Some(estimate) = estimate else { return seen.task };
            let stimuli = deficit.stimuli.get_or_insert_with(|| {
                let mut start = [0.0; MAX_TASKS];
                start[..n_tasks].fill(1.0 / n_tasks as f64);
                start
            });
            update_deficit(&mut stimuli[..n_tasks], &estimate, &deficit.robots_seen, seen.task, gain, max);
            *stimuli
        }
        _ => match estimate {
            Some(estimate) => estimate,
            None => return seen.task,
        },
    };
    let stimulus = &stimulus[..n_tasks];
    let current = seen.task.index();
    let task = match (rule.choice, rule.response) {
        (Choice::Argmax, Response::Deterministic) => response::argmax(stimulus, seen.thresholds, current),
        (Choice::Argmax, Response::Sigmoid { steepness }) => {
            response::sigmoid(stimulus, seen.thresholds, steepness, current, rng)
        }
        (Choice::Cumulative, _) => {
            let u = threshold::cumulative_point(seen.thresholds, rule);
            let order: [usize; MAX_TASKS] = rule.task_order.map(usize::from);
            response::cumulative(stimulus, u, &order[..n_tasks], current)
        }
    };
    TaskIdx(task as u8)
}

/// s_j ← min(max, max(0, s_j + gain·(p̂_j − r̂_j))) for every task, r̂ being the share of each task
/// among the robots seen (with none seen yet, the robot counts itself).
fn update_deficit(
    stimuli: &mut [f64],
    estimate: &Estimate,
    robots_seen: &Ring<TaskIdx>,
    own: TaskIdx,
    gain: f64,
    max: f64,
) {
    let mut robot_counts = [0u32; MAX_TASKS];
    let mut n_seen = 0u32;
    for task in robots_seen.iter() {
        robot_counts[task.index()] += 1;
        n_seen += 1;
    }
    if n_seen == 0 {
        robot_counts[own.index()] = 1;
        n_seen = 1;
    }
    for (task, s) in stimuli.iter_mut().enumerate() {
        let robot_share = f64::from(robot_counts[task]) / f64::from(n_seen);
        *s = (*s + gain * (estimate[task] - robot_share)).clamp(0.0, max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_deficit_grows_for_a_task_seen_more_in_pucks_than_in_robots() {
        let mut stimuli = [0.5, 0.5];
        let mut estimate = [0.0; MAX_TASKS];
        (estimate[0], estimate[1]) = (0.8, 0.2);
        let mut robots = Ring::new(4);
        // No robot seen: the robot counts itself (red), so red's gap is 0.8 − 1.
        update_deficit(&mut stimuli, &estimate, &robots, TaskIdx::RED, 0.1, 2.0);
        assert!((stimuli[0] - 0.48).abs() < 1e-12 && (stimuli[1] - 0.52).abs() < 1e-12, "{stimuli:?}");
        for _ in 0..4 {
            robots.push(TaskIdx::GREEN);
        }
        update_deficit(&mut stimuli, &estimate, &robots, TaskIdx::RED, 0.1, 2.0);
        assert!((stimuli[0] - 0.56).abs() < 1e-12 && (stimuli[1] - 0.44).abs() < 1e-12, "{stimuli:?}");
        // Clipped to [0, max].
        let mut full = [1.99, 0.01];
        update_deficit(&mut full, &estimate, &robots, TaskIdx::RED, 1.0, 2.0);
        assert_eq!(full, [2.0, 0.0]);
    }
}
