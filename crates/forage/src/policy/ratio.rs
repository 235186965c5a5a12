//! The ratio model of Jones & Matarić (2003), the paper's comparison: a robot compares the
//! share of each colour among the pucks it saw with the share among the robots it saw.

use super::history::Ring;
use super::{Observation, Policy};
use crate::model::scenario::{MAX_TASKS, RatioHistory, RatioSwitch, TaskIdx};
use crate::rng::{self, Rng};

/// One entry of the ratio model's shared view history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sighting {
    /// A puck of this colour.
    Puck(TaskIdx),
    /// A robot on this task.
    Robot(TaskIdx),
}

/// What an unused slot of a ring of sightings holds; it is never read.
impl Default for Sighting {
    fn default() -> Sighting {
        Sighting::Puck(TaskIdx::default())
    }
}

/// The ratio model of Jones & Matarić (2003), as the paper describes it (docs/model.md §4.6).
#[derive(Clone, Copy, Debug)]
pub struct Ratio {
    /// When a robot switches once the condition holds.
    pub switch: RatioSwitch,
    /// What it remembers of what it saw.
    pub history: RatioHistory,
}

/// The ratio model's memory: one shared view history, or (with `separate`) the robot entries
/// alone, the puck entries being the robot's puck history. `Ratio::Memory` boxes it, so that
/// the enum of every built-in policy's memory stays one pointer wide.
#[derive(Clone, Debug, PartialEq)]
pub enum RatioMemory {
    /// `shared`: the last L sightings, pucks and robots together.
    Shared(Ring<Sighting>),
    /// `separate`: the tasks of the last L robots seen (the pucks are the puck history's).
    Separate(Ring<TaskIdx>),
}

impl Policy for Ratio {
    type Memory = Box<RatioMemory>;

    fn memory(&self, history_length: usize) -> Box<RatioMemory> {
        Box::new(match self.history {
            RatioHistory::Shared => RatioMemory::Shared(Ring::new(history_length)),
            RatioHistory::Separate => RatioMemory::Separate(Ring::new(history_length)),
        })
    }

    fn decide(&self, memory: &mut Box<RatioMemory>, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
        // Counts of each task among the puck entries (p̂) and the robot entries (r̂).
        let (mut pucks, mut robots) = ([0u32; MAX_TASKS], [0u32; MAX_TASKS]);
        match &mut **memory {
            RatioMemory::Shared(view) => {
                for &colour in seen.pucks_seen {
                    view.push(Sighting::Puck(colour));
                }
                for &task in seen.robots_seen {
                    view.push(Sighting::Robot(task));
                }
                for sighting in view.iter() {
                    match sighting {
                        Sighting::Puck(c) => pucks[c.index()] += 1,
                        Sighting::Robot(t) => robots[t.index()] += 1,
                    }
                }
            }
            RatioMemory::Separate(robot_view) => {
                for &task in seen.robots_seen {
                    robot_view.push(task);
                }
                for colour in seen.history.iter() {
                    pucks[colour.index()] += 1;
                }
                for task in robot_view.iter() {
                    robots[task.index()] += 1;
                }
            }
        }
        let n_tasks = seen.puck_share.len();
        let (Some(puck_share), Some(robot_share)) = (shares(&pucks[..n_tasks]), shares(&robots[..n_tasks])) else {
            return seen.task; // No puck entry or no robot entry: nothing to compare.
        };
        ratio_rule(&puck_share[..n_tasks], &robot_share[..n_tasks], seen.task, self.switch, rng)
    }

    fn sees_robots(&self) -> bool {
        true
    }

    fn memory_heap_bytes(&self, memory: &Box<RatioMemory>) -> usize {
        let ring = match &**memory {
            RatioMemory::Shared(view) => view.heap_bytes(),
            RatioMemory::Separate(robot_view) => robot_view.heap_bytes(),
        };
        std::mem::size_of::<RatioMemory>() + ring
    }
}

/// Each count's share of their total, or `None` when there is nothing to count.
fn shares(counts: &[u32]) -> Option<[f64; MAX_TASKS]> {
    let total: u32 = counts.iter().sum();
    (total > 0).then(|| {
        let mut out = [0.0; MAX_TASKS];
        for (share, &count) in out.iter_mut().zip(counts) {
            *share = f64::from(count) / f64::from(total);
        }
        out
    })
}

/// The ratio model's switching rule for any number of tasks: a robot on task i leaves it when
/// the share of i among the pucks seen (p̂_i) is below its share among the robots seen (r̂_i),
/// for the task j ≠ i with the largest deficit p̂_j − r̂_j (ties to the lower index), always under
/// `always` and with probability r̂_i − p̂_i under `proportional`. For two tasks: a red robot
/// switches to green when the red share of pucks is below the red share of robots, a green robot
/// to red when the green share of pucks is below the green share of robots.
pub fn ratio_rule(
    puck_share: &[f64],
    robot_share: &[f64],
    task: TaskIdx,
    switch: RatioSwitch,
    rng: &mut Rng,
) -> TaskIdx {
    let i = task.index();
    if puck_share[i] >= robot_share[i] {
        return task;
    }
    let deficit = |j: usize| puck_share[j] - robot_share[j];
    let mut target = None;
    for j in (0..puck_share.len()).filter(|&j| j != i) {
        if target.is_none_or(|best| deficit(j) > deficit(best)) {
            target = Some(j);
        }
    }
    let Some(target) = target else { return task };
    let switches = match switch {
        RatioSwitch::Always => true,
        RatioSwitch::Proportional => rng::uniform(rng) < robot_share[i] - puck_share[i],
    };
    if switches { TaskIdx(target as u8) } else { task }
}
