//! The mean-field prediction of §3.1 (Eq. 1 and 7): what the decision rule does when every
//! observation is independent. A robot's History1 estimate of a history of length L at puck
//! share p is Bin(L, p)/L, so robot i is on red with probability P(Bin(L, p)/L > θ_i); the
//! transition rates α_jk of Eq. 7 then hold the swarm at the mean of these probabilities, the
//! steady state of Eq. 1. The arena departs from it because a robot sees the same pucks again
//! and approaches pucks of its own colour; the difference between this prediction and the
//! simulated share measures those spatial correlations. The same prediction for any number of
//! tasks, every fixed-threshold rule and History2 is `allocation::history_allocation`.

use crate::math;
use crate::model::scenario::{Rule, ThresholdScheme};
use crate::policy::threshold;
use crate::rng::RunSeed;

/// The steady-state share of robots on red under History1 with uniform weights and `even`
/// thresholds. Two robots are exceptions because of the tie rule: the one with θ_red = 0 never
/// leaves red once there (S_red = 0 is a tie, which keeps its task) and the one with θ_red = 1
/// never leaves green, so with 0 < p < 1 they end red and green for good.
pub fn history1_red_share(red_fraction: f64, n_robots: usize, history_length: usize) -> f64 {
    history1_prediction(red_fraction, n_robots, history_length).red_share
}

/// What independent observations predict of a History1 swarm (uniform weights, `even`
/// thresholds) once every history is full: [`history1_red_share`], and for the non-spatial run
/// (`experiment::nonspatial`, one observation per robot and round) the spread of the red-robot
/// share over rounds and the rate of switches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct History1Prediction {
    /// The expected share of robots on red, (1/M) Σ_i π_i, robot i being red with probability
    /// π_i = P(Bin(L, p)/L > θ_i).
    pub red_share: f64,
    /// The standard deviation of the red-robot share at one moment, √(Σ_i π_i (1 − π_i)) / M:
    /// the robots' histories are independent, so their tasks are independent Bernoulli(π_i).
    pub red_share_sd: f64,
    /// The expected task switches per robot per observation. Robot i is red while its count K
    /// of red entries is at least k_i (the least count above θ_i L), so it switches when K
    /// crosses between k_i − 1 and k_i: up with probability P(K = k_i − 1) (L − k_i + 1)/L · p
    /// (the oldest entry green, the new one red), down with P(K = k_i) k_i/L · (1 − p), which
    /// are equal in the steady state; the rate is the swarm's mean of their sum,
    /// 2 P(K = k_i) (k_i/L) (1 − p). The tie-bound robots never switch.
    pub switches_per_observation: f64,
}

/// [`History1Prediction`] at red puck share `red_fraction` for `n_robots` robots with histories
/// of `history_length`. It is exact, tie rule included, when no robot's threshold but 0 and 1 is
/// a multiple of 1/L (so for M = L = 20): a robot whose threshold a full history's estimate can
/// equal keeps its task at that estimate, which makes its task depend on older observations
/// than its history holds, and this prediction counts such a tie as green.
pub fn history1_prediction(red_fraction: f64, n_robots: usize, history_length: usize) -> History1Prediction {
    let pmf = binomial_pmf(history_length, red_fraction);
    let length = history_length as f64;
    let (mut total, mut variance, mut switches) = (0.0, 0.0, 0.0);
    for robot_idx in 0..n_robots {
        // `even` draws nothing from the generator; any stream will do.
        let rule = Rule::default();
        let theta =
            threshold::thresholds(ThresholdScheme::Even, &rule, robot_idx, n_robots, 2, &mut RunSeed(0).setup())[0];
        let p_red: f64 = if theta <= 0.0 && red_fraction > 0.0 {
            1.0
        } else if theta >= 1.0 && red_fraction < 1.0 {
            0.0
        } else {
            pmf.iter().enumerate().filter(|&(k, _)| k as f64 / length > theta + 1e-12).map(|(_, q)| q).sum()
        };
        total += p_red;
        variance += p_red * (1.0 - p_red);
        // The least count of red entries that makes the robot red: it switches at that count's
        // edge. A tie-bound robot (p_red 0 or 1) has none it ever crosses.
        let edge = (0..=history_length).find(|&k| k as f64 / length > theta + 1e-12);
        if let (Some(k), true) = (edge, p_red > 0.0 && p_red < 1.0) {
            switches += 2.0 * pmf[k] * (k as f64 / length) * (1.0 - red_fraction);
        }
    }
    let robots = n_robots as f64;
    History1Prediction {
        red_share: total / robots,
        red_share_sd: variance.sqrt() / robots,
        switches_per_observation: switches / robots,
    }
}

/// P(Bin(n, p) = k) for k = 0..=n.
pub fn binomial_pmf(n: usize, p: f64) -> Vec<f64> {
    let mut pmf = vec![0.0; n + 1];
    let mut coefficient = 1.0;
    for (k, slot) in pmf.iter_mut().enumerate() {
        if k > 0 {
            coefficient *= (n - k + 1) as f64 / k as f64;
        }
        *slot = coefficient * math::powi(p, k as u32) * math::powi(1.0 - p, (n - k) as u32);
    }
    pmf
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomial_sums_to_one() {
        for (n, p) in [(1, 0.3), (20, 0.3), (40, 0.9)] {
            let total: f64 = binomial_pmf(n, p).iter().sum();
            assert!((total - 1.0).abs() < 1e-12);
        }
    }

    /// With L = 1 a robot between the tie-bound two is red exactly when its one entry is, so it
    /// holds red with probability p, its task is a fresh draw at every observation and it
    /// switches with probability 2p(1 − p): the prediction's three figures in closed form.
    #[test]
    fn a_history_of_one_is_a_fresh_draw_each_time() {
        for p in [0.1, 0.3, 0.5] {
            let got = history1_prediction(p, 20, 1);
            assert!((got.red_share - (1.0 + 18.0 * p) / 20.0).abs() < 1e-12, "{got:?}");
            assert!((got.red_share_sd - (18.0 * p * (1.0 - p)).sqrt() / 20.0).abs() < 1e-12, "{got:?}");
            assert!((got.switches_per_observation - 18.0 * 2.0 * p * (1.0 - p) / 20.0).abs() < 1e-12, "{got:?}");
        }
    }

    #[test]
    fn short_histories_are_coarse() {
        // With L = 1 a robot sees all red or all green: every robot but the two tie-bound ones
        // is red with probability p.
        let share = history1_red_share(0.3, 20, 1);
        assert!((share - (1.0 + 18.0 * 0.3) / 20.0).abs() < 1e-12, "{share}");
    }
}
