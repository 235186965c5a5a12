//! What each response rule allocates when every robot's estimate is exact (S_i = the true
//! shares): the swarm's share of robots per task, the reference against which the N-task
//! decision logic is read. `cumulative` with `even` numbers is exactly proportional to demand;
//! `argmax` with thresholds drawn on the simplex is so only for two tasks; the `sigmoid`
//! response pulls every task toward 1/N. Random rules are estimated by Monte Carlo over
//! independently drawn robots, whose standard error is at most 0.5/√draws per task. The same
//! rules with real histories (each robot's estimate the shares in its own last L sightings,
//! observations drawn independently) are `allocation_with_histories`, the N-task form of the
//! non-spatial reference.

use crate::policy::history::Ring;
use crate::policy::response::{self, MAX_TASKS};
use crate::rng::{self, Rng, RunSeed};

/// A rule a robot decides by, as `perfect_allocation` evaluates it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// `argmax` with thresholds uniform on the simplex.
    ArgmaxRandom,
    /// `cumulative` with the swarm's `even` numbers u_i = (i − 1)/(M − 1), in task order.
    CumulativeEven,
    /// `sigmoid` with thresholds uniform on the simplex and this steepness.
    SigmoidRandom { steepness: f64 },
}

/// The share of robots on each task when every robot knows `shares` exactly: over `robots`
/// robots for the deterministic `CumulativeEven` (each robot once, its number by index), over
/// `robots` independent robots drawn from `seed` for the random rules.
pub fn perfect_allocation(rule: Rule, shares: &[f64], robots: usize, seed: u64) -> Vec<f64> {
    let n = shares.len();
    // Invariant: a scenario has between one and MAX_TASKS tasks, and at least one robot.
    assert!((1..=MAX_TASKS).contains(&n) && robots > 0, "{n} tasks, {robots} robots");
    let order: Vec<usize> = (0..n).collect();
    let mut counts = vec![0u64; n];
    let mut rng: Rng = RunSeed(seed).setup();
    let mut theta = [0.0f64; MAX_TASKS];
    for robot_idx in 0..robots {
        // Every robot starts on task 0; with exact estimates only ties could keep it there.
        let task = match rule {
            Rule::ArgmaxRandom => {
                response::simplex_thresholds(&mut rng, &mut theta[..n]);
                response::argmax(shares, &theta[..n], 0)
            }
            Rule::CumulativeEven => {
                let u = if robots > 1 { robot_idx as f64 / (robots - 1) as f64 } else { 0.5 };
                response::cumulative(shares, u, &order, 0)
            }
            Rule::SigmoidRandom { steepness } => {
                response::simplex_thresholds(&mut rng, &mut theta[..n]);
                response::sigmoid(shares, &theta[..n], steepness, 0, &mut rng)
            }
        };
        counts[task] += 1;
    }
    counts.iter().map(|&c| c as f64 / robots as f64).collect()
}

/// The settings of an allocation measured with real histories: `robots` robots, each
/// observing one puck colour a round (drawn independently with the true `shares`) into a
/// history of `history_length`, and deciding by the rule after every observation.
#[derive(Clone, Copy, Debug)]
pub struct WithHistories {
    pub robots: usize,
    pub history_length: usize,
    /// Rounds discarded before measuring, so that histories are full.
    pub warmup: u64,
    /// Rounds measured after the warm-up.
    pub rounds: u64,
}

/// The decision logic alone for N tasks: the mean over rounds of the share of robots on each
/// task, when each robot's estimate is the share of each colour in its own history (History1,
/// uniform weights) rather than the truth. Robots start on task 0.
pub fn allocation_with_histories(rule: Rule, shares: &[f64], settings: &WithHistories, seed: u64) -> Vec<f64> {
    let n = shares.len();
    let m = settings.robots;
    // Invariant: between one and MAX_TASKS tasks, at least one robot, a history of at least one.
    assert!((1..=MAX_TASKS).contains(&n) && m > 0 && settings.history_length > 0);
    let seed = RunSeed(seed);
    let mut setup = seed.setup();
    let mut thresholds = vec![[0.0f64; MAX_TASKS]; m];
    if !matches!(rule, Rule::CumulativeEven) {
        for theta in &mut thresholds {
            response::simplex_thresholds(&mut setup, &mut theta[..n]);
        }
    }
    let order: Vec<usize> = (0..n).collect();
    let mut histories: Vec<Ring<u8>> = (0..m).map(|_| Ring::new(settings.history_length)).collect();
    let mut tasks = vec![0usize; m];
    let mut totals = vec![0u64; n];
    let mut estimate = [0.0f64; MAX_TASKS];
    for round in 0..settings.warmup + settings.rounds {
        for robot_idx in 0..m {
            let mut rng = seed.robot_step(round, robot_idx as u64);
            let draw = rng::uniform(&mut rng);
            let mut colour = n - 1;
            let mut cumulative = 0.0;
            for (j, &share) in shares.iter().enumerate() {
                cumulative += share;
                if draw < cumulative {
                    colour = j;
                    break;
                }
            }
            let history = &mut histories[robot_idx];
            history.push(colour as u8);
            estimate[..n].fill(0.0);
            for c in history.iter() {
                estimate[usize::from(c)] += 1.0;
            }
            let len = history.len() as f64;
            estimate[..n].iter_mut().for_each(|e| *e /= len);
            let current = tasks[robot_idx];
            tasks[robot_idx] = match rule {
                Rule::ArgmaxRandom => response::argmax(&estimate[..n], &thresholds[robot_idx][..n], current),
                Rule::CumulativeEven => {
                    let u = if m > 1 { robot_idx as f64 / (m - 1) as f64 } else { 0.5 };
                    response::cumulative(&estimate[..n], u, &order, current)
                }
                Rule::SigmoidRandom { steepness } => {
                    response::sigmoid(&estimate[..n], &thresholds[robot_idx][..n], steepness, current, &mut rng)
                }
            };
        }
        if round >= settings.warmup {
            for &task in &tasks {
                totals[task] += 1;
            }
        }
    }
    let samples = (settings.rounds.max(1) * m as u64) as f64;
    totals.iter().map(|&t| t as f64 / samples).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: &[f64], want: &[f64], tolerance: f64, what: &str) {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= tolerance, "{what}: {got:?} vs {want:?} (± {tolerance})");
        }
    }

    /// The Monte Carlo figures of the N-task model's definition, at shares (0.5, 0.3, 0.2):
    /// `argmax` with random thresholds gives (0.620, 0.260, 0.120), the sigmoid with n = 2
    /// (0.432, 0.323, 0.245). 400,000 robots: a share's se is at most 0.0008, so 0.004 is
    /// five of them (the quoted figures carry their own Monte Carlo error of up to 0.0008).
    #[test]
    fn random_rules_give_the_reference_allocations_at_three_tasks() {
        let shares = [0.5, 0.3, 0.2];
        close(&perfect_allocation(Rule::ArgmaxRandom, &shares, 400_000, 1), &[0.620, 0.260, 0.120], 0.004, "argmax");
        let sigmoid = perfect_allocation(Rule::SigmoidRandom { steepness: 2.0 }, &shares, 400_000, 2);
        close(&sigmoid, &[0.432, 0.323, 0.245], 0.004, "sigmoid n = 2");
    }

    /// With two tasks, `argmax` with random thresholds is proportional: θ_red is uniform, so a
    /// robot is red with probability S_red.
    #[test]
    fn argmax_is_proportional_for_two_tasks() {
        close(&perfect_allocation(Rule::ArgmaxRandom, &[0.3, 0.7], 400_000, 3), &[0.3, 0.7], 0.004, "two tasks");
    }

    /// `cumulative` with even numbers puts robot i on the task whose interval holds (i−1)/(M−1),
    /// so each task gets its share of the M robots to within two robots: one for the grid of
    /// numbers, one for a number exactly on a boundary, which the current task keeps.
    #[test]
    fn cumulative_even_is_proportional_for_any_number_of_tasks() {
        for shares in [&[0.5, 0.3, 0.2][..], &[0.1, 0.2, 0.3, 0.4], &[0.125; 8], &[0.05, 0.15, 0.2, 0.25, 0.35]] {
            let robots = 1001;
            close(
                &perfect_allocation(Rule::CumulativeEven, shares, robots, 0),
                shares,
                2.0 / robots as f64 + 1e-12,
                "cumulative",
            );
        }
    }

    const HISTORIES: WithHistories = WithHistories { robots: 200, history_length: 20, warmup: 40, rounds: 2000 };

    /// With histories, `cumulative`/`even` still allocates in proportion: a robot's number is
    /// uniform over the swarm and a full history's expected estimate is the true share, so each
    /// task's expected allocation is its share, up to the grid of 200 numbers (2/M = 0.01).
    #[test]
    fn cumulative_even_with_histories_allocates_in_proportion() {
        for shares in [&[0.5, 0.3, 0.2][..], &[0.3, 0.7], &[0.1, 0.2, 0.3, 0.4]] {
            let got = allocation_with_histories(Rule::CumulativeEven, shares, &HISTORIES, 1);
            close(&got, shares, 0.01, "cumulative with histories");
        }
    }

    /// The other rules keep, with noisy estimates, the bias their exact-estimate allocation
    /// predicts (far larger than the Monte Carlo error here, about 0.01): `argmax` with random
    /// thresholds over-allocates the majority task and starves the minority one at three tasks;
    /// the sigmoid pulls every task toward 1/N, at two tasks and at three.
    #[test]
    fn argmax_and_sigmoid_keep_their_predicted_bias_with_histories() {
        let demand = [0.5, 0.3, 0.2];
        let argmax = allocation_with_histories(Rule::ArgmaxRandom, &demand, &HISTORIES, 1);
        assert!(argmax[0] > demand[0] + 0.05 && argmax[2] < demand[2] - 0.03, "argmax {argmax:?}");
        for shares in [&demand[..], &[0.3, 0.7]] {
            let sigmoid = allocation_with_histories(Rule::SigmoidRandom { steepness: 2.0 }, shares, &HISTORIES, 2);
            let even = 1.0 / shares.len() as f64;
            for (got, share) in sigmoid.iter().zip(shares) {
                assert!((got - even).abs() < (share - even).abs(), "sigmoid {sigmoid:?} at {shares:?}");
            }
        }
    }
}
