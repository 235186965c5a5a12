//! Response thresholds (Eq. 2, 5, 6): how each robot's thresholds are set, and the choice
//! rule that turns demand estimates and thresholds into a task.

use crate::model::scenario::{N_TASKS, TaskIdx, ThresholdScheme};
use crate::rng::{self, Rng};

/// Two scores closer than this are a tie: estimates and thresholds are computed in floating
/// point, and a difference of rounding error must not decide a task.
const TIE_TOLERANCE: f64 = 1e-12;

/// The thresholds of robot `robot_idx` of `n_robots` (θ_red, θ_green), with θ_green = 1 − θ_red.
/// `Random` draws θ_red from `rng`; `Even` draws nothing.
pub fn thresholds(scheme: ThresholdScheme, robot_idx: usize, n_robots: usize, rng: &mut Rng) -> [f64; N_TASKS] {
    let red = match scheme {
        // Eq. 5 with i = robot_idx + 1; a lone robot sits at the middle.
        ThresholdScheme::Even if n_robots > 1 => robot_idx as f64 / (n_robots - 1) as f64,
        ThresholdScheme::Even => 0.5,
        ThresholdScheme::Random => rng::uniform(rng),
    };
    [red, 1.0 - red]
}

/// Eq. 2: the task with the highest score S_j − θ_j. A tie that includes the current task
/// keeps it; any other tie goes to the lowest task index.
pub fn choose(estimate: &[f64; N_TASKS], thresholds: &[f64; N_TASKS], current: TaskIdx) -> TaskIdx {
    let score = |task: usize| estimate[task] - thresholds[task];
    let mut best = 0;
    for task in 1..N_TASKS {
        if score(task) > score(best) + TIE_TOLERANCE {
            best = task;
        }
    }
    if (score(current.index()) - score(best)).abs() <= TIE_TOLERANCE {
        return current;
    }
    TaskIdx(best as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: TaskIdx = TaskIdx::RED;
    const G: TaskIdx = TaskIdx::GREEN;

    #[test]
    fn even_thresholds_follow_eq5_and_eq6() {
        let mut rng = Rng::new(1);
        for (robot_idx, n, want_red) in [(0, 20, 0.0), (19, 20, 1.0), (1, 20, 1.0 / 19.0), (10, 21, 0.5), (0, 1, 0.5)] {
            let [red, green] = thresholds(ThresholdScheme::Even, robot_idx, n, &mut rng);
            assert!((red - want_red).abs() < 1e-15, "robot {robot_idx} of {n}: θ_red {red}");
            assert_eq!(red + green, 1.0);
        }
    }

    #[test]
    fn random_thresholds_are_in_range_and_sum_to_one() {
        let mut rng = Rng::new(7);
        for robot_idx in 0..100 {
            let [red, green] = thresholds(ThresholdScheme::Random, robot_idx, 100, &mut rng);
            assert!((0.0..1.0).contains(&red));
            assert!((red + green - 1.0).abs() < 1e-15);
        }
    }

    /// (S_red, θ_red, current task, expected task)
    #[test]
    fn choice_rule_and_ties() {
        let cases = [
            (0.6, 0.5, G, R), // demand above threshold: red
            (0.4, 0.5, R, G), // below: green
            (0.5, 0.5, R, R), // tie keeps the current task …
            (0.5, 0.5, G, G), // … whichever it is
            (0.0, 0.0, G, G), // θ_red = 0 with no red seen is a tie, not a switch
            (1.0, 1.0, R, R),
            (1.0, 0.0, G, R),
            (0.0, 1.0, R, G),
        ];
        for (s_red, theta_red, current, want) in cases {
            let got = choose(&[s_red, 1.0 - s_red], &[theta_red, 1.0 - theta_red], current);
            assert_eq!(got, want, "S_red {s_red}, θ_red {theta_red}, current {current:?}");
        }
    }

    #[test]
    fn two_task_rule_is_red_iff_demand_exceeds_threshold() {
        // With θ_green = 1 − θ_red the argmax rule is "red iff S_red > θ_red".
        for n in 0..=20 {
            for k in 0..20 {
                let s = n as f64 / 20.0;
                let theta = k as f64 / 19.0;
                for current in [R, G] {
                    let got = choose(&[s, 1.0 - s], &[theta, 1.0 - theta], current);
                    let want = if s > theta + 1e-12 {
                        R
                    } else if s < theta - 1e-12 {
                        G
                    } else {
                        current
                    };
                    assert_eq!(got, want, "S {s} θ {theta}");
                }
            }
        }
    }

    /// A tie that includes the current task keeps it, red or green, also when the two scores
    /// differ only by rounding error (0.1 + 0.2 is not 0.3 in floating point). The other tie
    /// rule of `choose`, "a tie the current task is not part of goes to the lowest index", cannot
    /// be reached: `choose` takes arrays of `N_TASKS` = 2 scores, and a tie between both tasks
    /// always includes the current one.
    #[test]
    fn tie_with_the_current_task_keeps_it_even_by_rounding_error() {
        assert_eq!(N_TASKS, 2, "with more tasks, add a tie that excludes the current task");
        let rounded = 0.1 + 0.2;
        assert_ne!(rounded, 0.3);
        for (s_red, theta_red) in [(0.5, 0.5), (rounded, 0.3), (0.3, rounded), (0.0, 0.0), (1.0, 1.0)] {
            for current in [R, G] {
                let got = choose(&[s_red, 1.0 - s_red], &[theta_red, 1.0 - theta_red], current);
                assert_eq!(got, current, "S_red {s_red}, θ_red {theta_red}: a tie must keep {current:?}");
            }
        }
        // Just beyond the tolerance the scores decide, whichever task is current.
        for current in [R, G] {
            assert_eq!(choose(&[0.5 + 1e-9, 0.5 - 1e-9], &[0.5, 0.5], current), R);
            assert_eq!(choose(&[0.5 - 1e-9, 0.5 + 1e-9], &[0.5, 0.5], current), G);
        }
    }
}
