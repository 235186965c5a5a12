//! Task policies: what a robot decides right after each observation.
//!
//! A policy is a small pure function of its per-robot memory, what the robot saw, its
//! thresholds and the robot's random stream. The simulator is generic over [`Policy`], so a
//! user of the library can add a policy without touching the crate; the built-in ones are
//! gathered in [`BuiltinPolicy`], which a scenario's variants select by name. Each family has
//! its file; the `registry!` line at the end of this file is what makes one built-in.

mod baseline;
pub mod history;
mod history_models;
mod ratio;
pub mod response;
pub mod threshold;

use std::fmt::Debug;

pub use baseline::{Fixed, Stochastic};
pub use history::PuckHistory;
pub use history_models::{DeficitMemory, History1, History1Memory, History2, History2Memory};
pub use ratio::{Ratio, RatioMemory, Sighting, ratio_rule};

use crate::model::scenario::{MAX_TASKS, PolicySpec, Rule, TaskIdx, Variant};
use crate::rng::Rng;

/// What a robot knows when it decides, right after an observation.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// The deciding robot's index (0 ≤ robot_idx < M).
    pub robot_idx: usize,
    /// The task the robot holds now.
    pub task: TaskIdx,
    /// θ per task, one per task of the scenario (so its length is the number of tasks).
    pub thresholds: &'a [f64],
    /// The robot's puck history, this observation already appended.
    pub history: &'a PuckHistory,
    /// The colours of the pucks in view at this observation, nearest last.
    pub pucks_seen: &'a [TaskIdx],
    /// The current tasks of the robots in view at this observation, nearest last.
    pub robots_seen: &'a [TaskIdx],
    /// The true share of the arena's pucks of each colour, one per task: global knowledge, for
    /// baselines.
    pub puck_share: &'a [f64],
}

/// A task policy. `Memory` is what the policy keeps per robot between observations.
pub trait Policy: Sync {
    /// What the policy keeps per robot between observations (`()` for none). A robot's memory
    /// is only ever given to the policy that made it.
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

    /// The robot's per-task stimuli, for policies that keep their own (the `deficit` stimulus),
    /// so that the replay can show them; `None` for the others.
    fn stimuli<'m>(&self, _memory: &'m Self::Memory) -> Option<&'m [f64; MAX_TASKS]> {
        None
    }
}

/// Declares the built-in policies: the enum a scenario's variants select from, the enum of
/// their memories, and the dispatch of [`Policy`] to each. A new built-in policy is its file
/// and one line here (plus its spelling in the scenario file and `from_spec`).
macro_rules! registry {
    ($($name:ident),+ $(,)?) => {
        /// The policies a scenario file can name.
        #[derive(Clone, Copy, Debug)]
        pub enum BuiltinPolicy {
            $(
                #[doc = concat!("[`", stringify!($name), "`].")]
                $name($name),
            )+
        }

        /// The memory of a built-in policy: that policy's own.
        #[derive(Clone, Debug, PartialEq)]
        pub enum BuiltinMemory {
            $(
                #[doc = concat!("The memory of [`", stringify!($name), "`].")]
                $name(<$name as Policy>::Memory),
            )+
        }

        impl Policy for BuiltinPolicy {
            type Memory = BuiltinMemory;

            fn memory(&self, history_length: usize) -> BuiltinMemory {
                match self {
                    $(BuiltinPolicy::$name(p) => BuiltinMemory::$name(p.memory(history_length)),)+
                }
            }

            fn decide(&self, memory: &mut BuiltinMemory, seen: &Observation<'_>, rng: &mut Rng) -> TaskIdx {
                match (self, memory) {
                    $((BuiltinPolicy::$name(p), BuiltinMemory::$name(m)) => p.decide(m, seen, rng),)+
                    // Invariant: `Sim` makes every robot's memory with the policy it runs.
                    #[allow(unreachable_patterns)]
                    (policy, memory) => unreachable!("{policy:?} was given the memory of another policy: {memory:?}"),
                }
            }

            fn sees_robots(&self) -> bool {
                match self {
                    $(BuiltinPolicy::$name(p) => p.sees_robots(),)+
                }
            }

            fn memory_heap_bytes(&self, memory: &BuiltinMemory) -> usize {
                match (self, memory) {
                    $((BuiltinPolicy::$name(p), BuiltinMemory::$name(m)) => p.memory_heap_bytes(m),)+
                    #[allow(unreachable_patterns)]
                    _ => 0,
                }
            }

            fn stimuli<'m>(&self, memory: &'m BuiltinMemory) -> Option<&'m [f64; MAX_TASKS]> {
                match (self, memory) {
                    $((BuiltinPolicy::$name(p), BuiltinMemory::$name(m)) => p.stimuli(m),)+
                    #[allow(unreachable_patterns)]
                    _ => None,
                }
            }
        }
    };
}

registry!(History1, History2, Ratio, Stochastic, Fixed);

impl BuiltinPolicy {
    /// The built-in policy `variant` runs, with its response rule.
    pub fn for_variant(variant: &Variant) -> BuiltinPolicy {
        BuiltinPolicy::with_rule(variant.policy, variant.rule)
    }

    /// The built-in policy a policy spec names, with the paper's response rule (a variant's
    /// own rule: [`BuiltinPolicy::for_variant`]).
    pub fn from_spec(spec: PolicySpec) -> BuiltinPolicy {
        BuiltinPolicy::with_rule(spec, Rule::default())
    }

    /// The built-in policy a policy spec names, responding by `rule` when it is a threshold
    /// policy.
    pub fn with_rule(spec: PolicySpec, rule: Rule) -> BuiltinPolicy {
        match spec {
            PolicySpec::History1 { weights } => BuiltinPolicy::History1(History1 { weights, rule }),
            PolicySpec::History2 { weights, estimate_weights } => {
                BuiltinPolicy::History2(History2 { weights, estimate_weights, rule })
            }
            PolicySpec::Ratio { switch, history } => BuiltinPolicy::Ratio(Ratio { switch, history }),
            PolicySpec::Stochastic => BuiltinPolicy::Stochastic(Stochastic),
            PolicySpec::Fixed => BuiltinPolicy::Fixed(Fixed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scenario::{RatioHistory, RatioSwitch, Weights};
    use history::Ring;

    const R: TaskIdx = TaskIdx::RED;
    const G: TaskIdx = TaskIdx::GREEN;

    fn history(capacity: usize, colours: &[TaskIdx]) -> PuckHistory {
        history::history_of(capacity, colours)
    }

    fn observation<'a>(task: TaskIdx, theta_red: &'a [f64], history: &'a PuckHistory) -> Observation<'a> {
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
        let policy = History1 { weights: Weights::Uniform, rule: Rule::default() };
        let mut memory = policy.memory(20);
        let h = history(20, &[R, R, R, G]); // S_red = 0.75
        for (theta_red, current, want) in [(0.5, G, R), (0.8, R, G), (0.75, G, G), (0.75, R, R)] {
            let thresholds = [theta_red, 1.0 - theta_red];
            let got = policy.decide(&mut memory, &observation(current, &thresholds, &h), &mut rng);
            assert_eq!(got, want, "θ_red {theta_red}");
        }
        let empty = history(20, &[]);
        let thresholds = [0.0, 1.0];
        assert_eq!(policy.decide(&mut memory, &observation(G, &thresholds, &empty), &mut rng), G);
    }

    #[test]
    fn history2_smooths_the_estimates() {
        let mut rng = Rng::new(1);
        let policy = History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform, rule: Rule::default() };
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
        assert_eq!(memory.estimates.len(), 3);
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
            let got = ratio_rule(&[p, 1.0 - p], &[r, 1.0 - r], task, RatioSwitch::Always, &mut rng);
            assert_eq!(got, want, "p̂ {p} r̂ {r} {task:?}");
        }
    }

    #[test]
    fn proportional_ratio_switches_with_probability_of_the_gap() {
        let mut rng = Rng::new(11);
        let n = 100_000;
        let switched = (0..n)
            .filter(|_| ratio_rule(&[0.2, 0.8], &[0.5, 0.5], R, RatioSwitch::Proportional, &mut rng) == G)
            .count();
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
