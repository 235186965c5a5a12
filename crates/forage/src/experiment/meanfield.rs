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
    let pmf = binomial_pmf(history_length, red_fraction);
    let mut total = 0.0;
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
            pmf.iter()
                .enumerate()
                .filter(|&(k, _)| k as f64 / history_length as f64 > theta + 1e-12)
                .map(|(_, q)| q)
                .sum()
        };
        total += p_red;
    }
    total / n_robots as f64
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

    #[test]
    fn short_histories_are_coarse() {
        // With L = 1 a robot sees all red or all green: every robot but the two tie-bound ones
        // is red with probability p.
        let share = history1_red_share(0.3, 20, 1);
        assert!((share - (1.0 + 18.0 * 0.3) / 20.0).abs() < 1e-12, "{share}");
    }
}
