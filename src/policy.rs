//! Task policies (SPEC §3): what a robot decides right after each observation.
//!
//! A policy is a small pure function of its per-robot memory, what the robot saw, its
//! thresholds and the robot's random stream. The simulator is generic over [`Policy`], so a
//! user of the library can add a policy without touching the crate; the built-in ones are
//! gathered in [`BuiltinPolicy`], which a scenario's variants select by name.

use std::fmt::Debug;

use crate::history::{self, PuckHistory, Ring};
use crate::rng::{self, Rng};
use crate::scenario::{N_TASKS, PolicySpec, RatioHistory, RatioSwitch, TaskIdx, Weights};
use crate::threshold;

/// What a robot knows when it decides, right after an observation.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    pub robot_idx: usize,
    /// The task the robot holds now.
    pub task: TaskIdx,
    /// θ per task.
    pub thresholds: &'a [f64; N_TASKS],
    /// The robot's puck history, this observation already appended.
    pub history: &'a PuckHistory,
    /// The colours of the pucks in view at this observation, nearest last.
    pub pucks_seen: &'a [TaskIdx],
    /// The current tasks of the robots in view at this observation, nearest last.
    pub robots_seen: &'a [TaskIdx],
    /// The true share of the arena's pucks of each colour: global knowledge, for baselines.
    pub puck_share: &'a [f64; N_TASKS],
}

/// A task policy. `Memory` is what the policy keeps per robot between observations.
pub trait Policy: Sync {
    type Memory: Clone + Debug + Send + Sync;

    /// A robot's memory at the start of a run; `history_length` is the variant's L.
    fn memory(&self, history_length: usize) -> Self::Memory;

    /// The task the robot takes after this observation (its current one to stay).
    fn decide(&self, memory: &mut Self::Memory, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx;

    /// Whether the policy needs `robots_seen`; finding the robots in view costs a camera query,
    /// so policies that ignore them leave this false.
    fn sees_robots(&self) -> bool {
        false
    }

    /// Bytes of heap a robot's memory holds beyond its own size, for memory accounting
    /// (`Sim::heap_bytes`); policies whose memory owns no heap keep the default.
    fn memory_heap_bytes(&self, _memory: &Self::Memory) -> usize {
        0
    }
}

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
}

/// One entry of the ratio model's shared view history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sighting {
    Puck(TaskIdx),
    Robot(TaskIdx),
}

/// The ratio model of Jones & Matarić (2003), as the paper describes it (SPEC §3).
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
        if seen.puck_share.iter().sum::<f64>() > 0.0 { TaskIdx((N_TASKS - 1) as u8) } else { seen.task }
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

/// The policies a scenario file can name.
#[derive(Clone, Copy, Debug)]
pub enum BuiltinPolicy {
    History1(History1),
    History2(History2),
    Ratio(Ratio),
    Stochastic(Stochastic),
    Fixed(Fixed),
}

/// The memory of a built-in policy.
#[derive(Clone, Debug, PartialEq)]
pub enum BuiltinMemory {
    None,
    Estimates(Ring<[f64; N_TASKS]>),
    Ratio(RatioMemory),
}

impl BuiltinPolicy {
    pub fn from_spec(spec: PolicySpec) -> BuiltinPolicy {
        match spec {
            PolicySpec::History1 { weights } => BuiltinPolicy::History1(History1 { weights }),
            PolicySpec::History2 { weights, estimate_weights } => {
                BuiltinPolicy::History2(History2 { weights, estimate_weights })
            }
            PolicySpec::Ratio { switch, history } => BuiltinPolicy::Ratio(Ratio { switch, history }),
            PolicySpec::Stochastic => BuiltinPolicy::Stochastic(Stochastic),
            PolicySpec::Fixed => BuiltinPolicy::Fixed(Fixed),
        }
    }
}

impl Policy for BuiltinPolicy {
    type Memory = BuiltinMemory;

    fn memory(&self, history_length: usize) -> BuiltinMemory {
        match self {
            BuiltinPolicy::History2(p) => BuiltinMemory::Estimates(p.memory(history_length)),
            BuiltinPolicy::Ratio(p) => BuiltinMemory::Ratio(p.memory(history_length)),
            BuiltinPolicy::History1(_) | BuiltinPolicy::Stochastic(_) | BuiltinPolicy::Fixed(_) => BuiltinMemory::None,
        }
    }

    fn decide(&self, memory: &mut BuiltinMemory, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
        match (self, memory) {
            (BuiltinPolicy::History1(p), _) => p.decide(&mut (), seen, rng),
            (BuiltinPolicy::History2(p), BuiltinMemory::Estimates(m)) => p.decide(m, seen, rng),
            (BuiltinPolicy::Ratio(p), BuiltinMemory::Ratio(m)) => p.decide(m, seen, rng),
            (BuiltinPolicy::Stochastic(p), _) => p.decide(&mut (), seen, rng),
            (BuiltinPolicy::Fixed(p), _) => p.decide(&mut (), seen, rng),
            (policy, memory) => unreachable!("{policy:?} was given the memory of another policy: {memory:?}"),
        }
    }

    fn sees_robots(&self) -> bool {
        matches!(self, BuiltinPolicy::Ratio(_))
    }

    fn memory_heap_bytes(&self, memory: &BuiltinMemory) -> usize {
        match memory {
            BuiltinMemory::None => 0,
            BuiltinMemory::Estimates(ring) => ring.heap_bytes(),
            BuiltinMemory::Ratio(RatioMemory::Shared(ring)) => ring.heap_bytes(),
            BuiltinMemory::Ratio(RatioMemory::Separate(ring)) => ring.heap_bytes(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: TaskIdx = TaskIdx::RED;
    const G: TaskIdx = TaskIdx::GREEN;

    fn history(capacity: usize, colours: &[TaskIdx]) -> PuckHistory {
        let mut ring = Ring::new(capacity);
        for &c in colours {
            ring.push(c);
        }
        ring
    }

    fn observation<'a>(task: TaskIdx, theta_red: &'a [f64; 2], history: &'a PuckHistory) -> Observation<'a> {
        Observation {
            robot_idx: 0,
            task,
            thresholds: theta_red,
            history,
            pucks_seen: &[],
            robots_seen: &[],
            puck_share: &[0.3, 0.7],
        }
    }

    #[test]
    fn history1_decides_on_the_history_share() {
        let mut rng = Rng::new(1);
        let policy = History1 { weights: Weights::Uniform };
        let h = history(20, &[R, R, R, G]); // S_red = 0.75
        for (theta_red, current, want) in [(0.5, G, R), (0.8, R, G), (0.75, G, G), (0.75, R, R)] {
            let thresholds = [theta_red, 1.0 - theta_red];
            let got = policy.decide(&mut (), &observation(current, &thresholds, &h), &mut rng);
            assert_eq!(got, want, "θ_red {theta_red}");
        }
        let empty = history(20, &[]);
        let thresholds = [0.0, 1.0];
        assert_eq!(policy.decide(&mut (), &observation(G, &thresholds, &empty), &mut rng), G);
    }

    #[test]
    fn history2_smooths_the_estimates() {
        let mut rng = Rng::new(1);
        let policy = History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform };
        let mut memory = policy.memory(3);
        let thresholds = [0.5, 0.5];
        // Three observations with S_red = 0, 1, 1: History2 means 0, 0.5, 0.667.
        let steps = [(&[G][..], G), (&[R][..], G), (&[R][..], R)];
        let mut seen = Ring::new(1);
        for (colours, want) in steps {
            seen.push(colours[0]);
            let got = policy.decide(&mut memory, &observation(G, &thresholds, &seen), &mut rng);
            assert_eq!(got, want);
        }
        assert_eq!(memory.len(), 3);
    }

    #[test]
    fn ratio_rule_conditions() {
        let mut rng = Rng::new(3);
        // (p̂, r̂, task, expected with "always")
        let cases = [
            (0.2, 0.5, R, G), // fewer red pucks than red robots: red leaves
            (0.8, 0.5, R, R),
            (0.8, 0.5, G, R), // fewer green pucks than green robots: green leaves
            (0.2, 0.5, G, G),
            (0.5, 0.5, R, R), // balanced: nobody moves
            (0.5, 0.5, G, G),
        ];
        for (p, r, task, want) in cases {
            assert_eq!(ratio_rule(p, r, task, RatioSwitch::Always, &mut rng), want, "p̂ {p} r̂ {r} {task:?}");
        }
    }

    #[test]
    fn proportional_ratio_switches_with_probability_of_the_gap() {
        let mut rng = Rng::new(11);
        let n = 100_000;
        let switched = (0..n).filter(|_| ratio_rule(0.2, 0.5, R, RatioSwitch::Proportional, &mut rng) == G).count();
        let rate = switched as f64 / n as f64;
        assert!((rate - 0.3).abs() < 0.01, "switch rate {rate}, want 0.3");
    }

    #[test]
    fn ratio_shared_view_mixes_pucks_and_robots() {
        let mut rng = Rng::new(5);
        let policy = Ratio { switch: RatioSwitch::Always, history: RatioHistory::Shared };
        let mut memory = policy.memory(4);
        let h = history(4, &[]);
        let thresholds = [0.5, 0.5];
        let mut seen = observation(R, &thresholds, &h);
        // Pucks all green, robots all red: a red robot leaves red.
        seen.pucks_seen = &[G, G];
        seen.robots_seen = &[R, R];
        assert_eq!(policy.decide(&mut memory, &seen, &mut rng), G);
        // Four entries fit: two more robots push the pucks out; no puck entry keeps the task.
        seen.pucks_seen = &[];
        seen.robots_seen = &[G, G];
        assert_eq!(policy.decide(&mut memory, &seen, &mut rng), R);
    }

    #[test]
    fn stochastic_draws_the_true_share() {
        let mut rng = Rng::new(9);
        let h = history(1, &[]);
        let thresholds = [0.5, 0.5];
        let seen = observation(G, &thresholds, &h);
        let n = 100_000;
        let red = (0..n).filter(|_| Stochastic.decide(&mut (), &seen, &mut rng) == R).count();
        let rate = red as f64 / n as f64;
        assert!((rate - 0.3).abs() < 0.01, "red rate {rate}");
    }
}
