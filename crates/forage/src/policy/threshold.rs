//! Response thresholds at set-up (Eq. 5–6, §4.5, docs/model.md §4): the thresholds each robot
//! starts with under each scheme and choice rule.

use super::response;
use crate::model::scenario::{Choice, MAX_TASKS, Rule, ThresholdScheme};
use crate::rng::{self, Rng};

/// The thresholds robot `robot_idx` of `n_robots` starts with, for `n_tasks` tasks (slots past
/// them 0).
///
/// Under `argmax`, `Even` is Eq. 5–6 (θ_red = (i−1)/(M−1), θ_green = 1 − θ_red; two tasks
/// only, which `config` checks), `Random` is uniform on the simplex (one draw for two tasks,
/// θ_red uniform in [0, 1]) and `Equal` is 1/N for every task. Under `cumulative` a robot holds
/// one number u (`Even`: (i−1)/(M−1); `Random`: one uniform draw), written as the threshold of
/// the first task of the rule's order and 1 − u for every other task: for two tasks that is the
/// pair an `argmax` robot with θ = u holds, which is the rule `cumulative` then reduces to.
pub fn thresholds(
    scheme: ThresholdScheme,
    rule: &Rule,
    robot_idx: usize,
    n_robots: usize,
    n_tasks: usize,
    rng: &mut Rng,
) -> [f64; MAX_TASKS] {
    let mut theta = [0.0; MAX_TASKS];
    // Eq. 5 with i = robot_idx + 1; a lone robot sits at the middle.
    let even = || if n_robots > 1 { robot_idx as f64 / (n_robots - 1) as f64 } else { 0.5 };
    let u = match (rule.choice, scheme) {
        (_, ThresholdScheme::Equal) => {
            theta[..n_tasks].fill(1.0 / n_tasks as f64);
            return theta;
        }
        (Choice::Argmax, ThresholdScheme::Random) => {
            response::simplex_thresholds(rng, &mut theta[..n_tasks]);
            return theta;
        }
        (_, ThresholdScheme::Even) => even(),
        (Choice::Cumulative, ThresholdScheme::Random) => rng::uniform(rng),
    };
    theta[..n_tasks].fill(1.0 - u);
    theta[usize::from(rule.task_order[0])] = u;
    theta
}

/// The robot's number u under `cumulative`: the threshold of the first task of the order.
pub fn cumulative_point(thresholds: &[f64], rule: &Rule) -> f64 {
    thresholds[usize::from(rule.task_order[0])]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scenario::TaskIdx;
    use crate::policy::response::argmax;

    const R: usize = TaskIdx::RED.0 as usize;
    const G: usize = TaskIdx::GREEN.0 as usize;

    fn two(scheme: ThresholdScheme, robot_idx: usize, n: usize, rng: &mut Rng) -> [f64; 2] {
        let theta = thresholds(scheme, &Rule::default(), robot_idx, n, 2, rng);
        [theta[0], theta[1]]
    }

    #[test]
    fn even_thresholds_follow_eq5_and_eq6() {
        let mut rng = Rng::new(1);
        for (robot_idx, n, want_red) in [(0, 20, 0.0), (19, 20, 1.0), (1, 20, 1.0 / 19.0), (10, 21, 0.5), (0, 1, 0.5)] {
            let [red, green] = two(ThresholdScheme::Even, robot_idx, n, &mut rng);
            assert!((red - want_red).abs() < 1e-15, "robot {robot_idx} of {n}: θ_red {red}");
            assert_eq!(red + green, 1.0);
        }
    }

    #[test]
    fn random_thresholds_are_in_range_and_sum_to_one() {
        let mut rng = Rng::new(7);
        for robot_idx in 0..100 {
            let [red, green] = two(ThresholdScheme::Random, robot_idx, 100, &mut rng);
            assert!((0.0..1.0).contains(&red));
            assert!((red + green - 1.0).abs() < 1e-15);
        }
    }

    /// Under `cumulative` a robot's one number is drawn as `argmax`'s θ_red is, so the two rules
    /// start from the same pairs for two tasks; with more tasks it is one draw, not N − 1.
    #[test]
    fn cumulative_numbers_are_the_two_task_thresholds() {
        let cumulative = Rule { choice: Choice::Cumulative, ..Rule::default() };
        for scheme in [ThresholdScheme::Even, ThresholdScheme::Random] {
            let (mut a, mut b) = (Rng::new(5), Rng::new(5));
            for robot_idx in 0..20 {
                let argmax = thresholds(scheme, &Rule::default(), robot_idx, 20, 2, &mut a);
                let cum = thresholds(scheme, &cumulative, robot_idx, 20, 2, &mut b);
                assert_eq!(argmax, cum, "{scheme:?} robot {robot_idx}");
                assert_eq!(cumulative_point(&cum, &cumulative), cum[0]);
            }
        }
        let theta = thresholds(ThresholdScheme::Equal, &Rule::default(), 3, 20, 4, &mut Rng::new(1));
        assert_eq!(&theta[..5], &[0.25, 0.25, 0.25, 0.25, 0.0]);
    }

    /// (S_red, θ_red, current task, expected task): Eq. 2 for two tasks.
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
            let got = argmax(&[s_red, 1.0 - s_red], &[theta_red, 1.0 - theta_red], current);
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
                    let got = argmax(&[s, 1.0 - s], &[theta, 1.0 - theta], current);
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
    /// differ only by rounding error (0.1 + 0.2 is not 0.3 in floating point). With two tasks a
    /// tie always includes the current task; `response`'s tests cover the tie that does not.
    #[test]
    fn tie_with_the_current_task_keeps_it_even_by_rounding_error() {
        let rounded = 0.1 + 0.2;
        assert_ne!(rounded, 0.3);
        for (s_red, theta_red) in [(0.5, 0.5), (rounded, 0.3), (0.3, rounded), (0.0, 0.0), (1.0, 1.0)] {
            for current in [R, G] {
                let got = argmax(&[s_red, 1.0 - s_red], &[theta_red, 1.0 - theta_red], current);
                assert_eq!(got, current, "S_red {s_red}, θ_red {theta_red}: a tie must keep {current:?}");
            }
        }
        // Just beyond the tolerance the scores decide, whichever task is current.
        for current in [R, G] {
            assert_eq!(argmax(&[0.5 + 1e-9, 0.5 - 1e-9], &[0.5, 0.5], current), R);
            assert_eq!(argmax(&[0.5 - 1e-9, 0.5 + 1e-9], &[0.5, 0.5], current), G);
        }
    }
}
