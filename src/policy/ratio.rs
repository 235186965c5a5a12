//! The ratio model of Jones & Matarić (2003), the paper's comparison: a robot compares the
//! share of each colour among the pucks it saw with the share among the robots it saw.

use super::history::Ring;
use super::{Observation, Policy};
use crate::model::scenario::{RatioHistory, RatioSwitch, TaskIdx};
use crate::rng::{self, Rng};

/// One entry of the ratio model's shared view history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sighting {
    Puck(TaskIdx),
    Robot(TaskIdx),
}

/// The ratio model of Jones & Matarić (2003), as the paper describes it (docs/model.md §4.6).
#[derive(Clone, Copy, Debug)]
pub struct Ratio {
    pub switch: RatioSwitch,
    pub history: RatioHistory,
}

/// The ratio model's memory: one shared view history, or (with `separate`) the robot entries
/// alone, the puck entries being the robot's puck history.
#[derive(Clone, Debug, PartialEq)]
pub enum RatioMemory {
    Shared(Ring<Sighting>),
    Separate(Ring<TaskIdx>),
}

impl Policy for Ratio {
    type Memory = RatioMemory;

    fn memory(&self, history_length: usize) -> RatioMemory {
        match self.history {
            RatioHistory::Shared => RatioMemory::Shared(Ring::new(history_length)),
            RatioHistory::Separate => RatioMemory::Separate(Ring::new(history_length)),
        }
    }

    fn decide(&self, memory: &mut RatioMemory, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
        // Red fractions of the puck entries (p̂) and robot entries (r̂).
        let (puck_red, robot_red) = match memory {
            RatioMemory::Shared(view) => {
                for &colour in seen.pucks_seen {
                    view.push(Sighting::Puck(colour));
                }
                for &task in seen.robots_seen {
                    view.push(Sighting::Robot(task));
                }
                let (mut pucks, mut puck_red, mut robots, mut robot_red) = (0u32, 0u32, 0u32, 0u32);
                for sighting in view.iter() {
                    match sighting {
                        Sighting::Puck(c) => {
                            pucks += 1;
                            puck_red += u32::from(c == TaskIdx::RED);
                        }
                        Sighting::Robot(t) => {
                            robots += 1;
                            robot_red += u32::from(t == TaskIdx::RED);
                        }
                    }
                }
                (share(puck_red, pucks), share(robot_red, robots))
            }
            RatioMemory::Separate(robot_view) => {
                for &task in seen.robots_seen {
                    robot_view.push(task);
                }
                let puck_red = seen.history.iter().filter(|&c| c == TaskIdx::RED).count();
                let robot_red = robot_view.iter().filter(|&t| t == TaskIdx::RED).count();
                (share(puck_red as u32, seen.history.len() as u32), share(robot_red as u32, robot_view.len() as u32))
            }
        };
        let (Some(p), Some(r)) = (puck_red, robot_red) else {
            return seen.task; // No puck entry or no robot entry: nothing to compare.
        };
        ratio_rule(p, r, seen.task, self.switch, rng)
    }

    fn sees_robots(&self) -> bool {
        true
    }
}

/// `count / total`, or `None` when there is nothing to count.
fn share(count: u32, total: u32) -> Option<f64> {
    (total > 0).then(|| f64::from(count) / f64::from(total))
}

/// The ratio model's switching condition. A red robot switches to green when the red share of
/// pucks seen (p̂) is below the red share of robots seen (r̂); a green robot switches to red when
/// the green share of pucks is below the green share of robots.
pub fn ratio_rule(puck_red: f64, robot_red: f64, task: TaskIdx, switch: RatioSwitch, rng: &mut Rng) -> TaskIdx {
    let condition = if task == TaskIdx::RED { puck_red < robot_red } else { (1.0 - puck_red) < (1.0 - robot_red) };
    if !condition {
        return task;
    }
    let switches = match switch {
        RatioSwitch::Always => true,
        RatioSwitch::Proportional => rng::uniform(rng) < (puck_red - robot_red).abs(),
    };
    if switches { task.other() } else { task }
}
