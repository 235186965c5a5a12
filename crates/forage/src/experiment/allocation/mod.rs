//! The expected allocation of a threshold swarm when every observation is independent: the
//! reference the N-task decision logic is read against, in the non-spatial run and beside the
//! arena. Each prediction is the mean, over a robot's thresholds and its estimate, of the task
//! the robot holds, with the thresholds set up by `policy::threshold::thresholds` as the
//! simulator sets them up and the choice made by `policy::response`:
//!
//! - `perfect_allocation`: every robot's estimate is the true shares. `cumulative` with `even`
//!   numbers is then exactly proportional to demand for any number of tasks; `argmax` with
//!   thresholds uniform on the simplex is so only for two tasks; the `sigmoid` response pulls
//!   every task toward 1/N.
//! - `history_allocation`: every robot's estimate is that of a full history of L independent
//!   draws with the true shares (History1: Multinomial(L, shares)/L with uniform weights; History2:
//!   the mean of the L estimates of 2L − 1 draws), the stationary state of the non-spatial run
//!   computed robot by robot, with no swarm and no rounds. For two tasks with `even`
//!   thresholds it is `meanfield::history1_red_share`.
//! - `predict`: a variant's prediction at given shares, for the report.

use crate::model::scenario::{
    Choice, MAX_TASKS, PolicySpec, Response, Rule, Stimulus, ThresholdScheme, Variant, Weights,
};
use crate::policy::history::entry_weight;
use crate::policy::{response, threshold};
use crate::rng::{self, Rng, RunSeed};

/// The share of robots on each task, with its Monte Carlo standard error (0 for a share that is
/// computed exactly).
#[derive(Clone, Debug, PartialEq)]
pub struct Allocation {
    /// The share of robots on each task, in task order.
    pub share: Vec<f64>,
    /// The standard error of each share (0 where it is exact).
    pub se: Vec<f64>,
}

/// The robots a prediction averages over: sample d is robot d mod M, so that every robot of
/// the swarm counts equally.
#[derive(Clone, Copy, Debug)]
pub enum Thresholds<'a> {
    /// The robots of a swarm of `robots` set up by `scheme`. Under `random` every sample draws
    /// its robot's thresholds afresh, so the mean is over swarms, not over one swarm's draws.
    Drawn {
        /// How the thresholds are set.
        scheme: ThresholdScheme,
        /// The swarm's size M, which `even` thresholds are spaced over.
        robots: usize,
    },
    /// The robots of one swarm, by the thresholds it gave them (`nonspatial::thresholds` gives a
    /// non-spatial run's): the prediction for that swarm.
    Given(&'a [[f64; MAX_TASKS]]),
}

impl Thresholds<'_> {
    fn robots(&self) -> usize {
        match self {
            Thresholds::Drawn { robots, .. } => *robots,
            Thresholds::Given(thresholds) => thresholds.len(),
        }
    }

    /// Whether a robot's thresholds are fixed by its index, so that one sample per robot
    /// gives the perfect-estimate allocation exactly.
    fn fixed(&self) -> bool {
        !matches!(self, Thresholds::Drawn { scheme: ThresholdScheme::Random, .. })
    }

    fn of_sample(&self, rule: &Rule, sample: u64, n_tasks: usize, rng: &mut Rng) -> [f64; MAX_TASKS] {
        let robot_idx = (sample % self.robots() as u64) as usize;
        match self {
            Thresholds::Drawn { scheme, robots } => {
                threshold::thresholds(*scheme, rule, robot_idx, *robots, n_tasks, rng)
            }
            Thresholds::Given(thresholds) => thresholds[robot_idx],
        }
    }
}

/// The estimate a threshold policy decides on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Estimator {
    /// History1 (Eq. 3): the weighted share of each colour in the last L observations.
    History1 {
        /// How the history's entries are weighted.
        weights: Weights,
    },
    /// History2 (Eq. 4): the weighted mean of the last L History1 estimates.
    History2 {
        /// How each History1 estimate weights its entries.
        weights: Weights,
        /// How the mean weights the estimates.
        estimate_weights: Weights,
    },
}

impl Estimator {
    /// The estimate of a threshold policy; `None` for the policies without thresholds.
    pub fn of(policy: PolicySpec) -> Option<Estimator> {
        match policy {
            PolicySpec::History1 { weights } => Some(Estimator::History1 { weights }),
            PolicySpec::History2 { weights, estimate_weights } => {
                Some(Estimator::History2 { weights, estimate_weights })
            }
            PolicySpec::Ratio { .. } | PolicySpec::Stochastic | PolicySpec::Fixed => None,
        }
    }
}

/// A swarm of threshold robots as `history_allocation` sees it.
#[derive(Clone, Copy, Debug)]
pub struct Swarm<'a> {
    /// The estimate the robots decide on.
    pub estimator: Estimator,
    /// The response rule; its thresholds must stay fixed and it must respond to the demand
    /// estimate (`predictable`).
    pub rule: Rule,
    /// The robots' thresholds.
    pub thresholds: Thresholds<'a>,
    /// L, the length of every history.
    pub history_length: usize,
}

/// Whether the predictions cover `rule`: fixed thresholds and the demand estimate as the
/// stimulus. Adaptive thresholds and the `deficit` stimulus carry a state that the robot's own
/// past decisions and the robots it sees set, which independent observations of pucks do not
/// describe.
pub fn predictable(rule: &Rule) -> bool {
    rule.adapt.is_none() && rule.stimulus == Stimulus::Demand
}

/// The share of robots on each task when every robot's estimate is the true `shares`.
///
/// Thresholds fixed by the robot's index (`even`, `equal`, given) take each robot once, and
/// the result is exact (the sigmoid's choice is taken as its expectation T_j / Σ_k T_k).
/// `random` thresholds are a Monte Carlo over `draws` independent robots from `seed`, whose
/// standard error is at most 0.5/√draws per task (√(a(1 − a)/draws) for a deterministic
/// response at share a; the sigmoid's expectation spreads less); `se` holds its estimate.
/// An estimate that never changes cannot break a tie, which then keeps the task the robot
/// started with: this counts the robot on the task the rule gives from task 0 (under `argmax`
/// the lowest-index task of the tie).
pub fn perfect_allocation(
    rule: &Rule,
    thresholds: Thresholds<'_>,
    shares: &[f64],
    draws: u64,
    seed: u64,
) -> Allocation {
    let n = check(rule, shares);
    let mut estimate = [0.0; MAX_TASKS];
    estimate[..n].copy_from_slice(shares);
    let samples = if thresholds.fixed() { thresholds.robots() as u64 } else { draws };
    let mut rng = RunSeed(seed).setup();
    let mut tally = Tally::new(n);
    let mut probabilities = [0.0; MAX_TASKS];
    for sample in 0..samples {
        let theta = thresholds.of_sample(rule, sample, n, &mut rng);
        let p = &mut probabilities[..n];
        p.fill(0.0);
        match rule.response {
            Response::Sigmoid { steepness } => sigmoid_probabilities(&estimate[..n], &theta[..n], steepness, p),
            Response::Deterministic => p[choose(rule, &estimate[..n], &theta[..n], 0)] = 1.0,
        }
        tally.add(p);
    }
    tally.finish(thresholds.fixed())
}

/// The expected share of robots on each task when every observation is an independent draw
/// with the true `shares`: the stationary state of the non-spatial run (after its warm-up), or of
/// Eq. 1 with the N-task transition rates of independent observations.
///
/// A Monte Carlo over `draws` (thresholds, history) pairs from `seed`, each a robot of
/// `swarm.thresholds` (sample d is robot d mod M) with a full history of independently drawn
/// colours, evaluated alone: no swarm, no rounds. The sigmoid's choice is taken as its
/// expectation T_j / Σ_k T_k (Σ T > 0 for any estimate, which sums to 1), so a sample is a
/// probability; a deterministic response's sample is the task's indicator. The standard error
/// is at most 0.5/√draws per task; `se` holds its estimate from the samples, which treats them
/// as independent and so slightly overstates it when robots are taken in turn (`even`,
/// `equal`, given thresholds).
///
/// Ties: a robot's current task matters only at a tie (for `argmax`, scores within 10⁻¹²; for
/// `cumulative`, a number on a boundary), and the current task is what the robot decided on
/// the previous observation's history, which holds all but the newest colour of this one. So
/// when a history ties, the prediction draws the colours before it, one at a time, until a
/// history decides the task whatever the robot held, then replays the rule forward to the
/// newest history: the task a robot that has observed for ever holds, exactly. Random
/// thresholds under `argmax` tie with probability 0 and `cumulative` with `even` numbers only
/// where a number i/(M − 1) equals a boundary k/L (the first and last robot, which end on the
/// first and last task of the order and stay; others only when M − 1 and L share a factor);
/// `equal` thresholds (a plurality vote) tie often. A tie that no history within 20·L
/// observations breaks (only when a share is 0, for example the robot at u = 0 when the first
/// task of the order has no pucks, which keeps the task it started with) is counted on the
/// task the rule gives from task 0.
pub fn history_allocation(swarm: &Swarm<'_>, shares: &[f64], draws: u64, seed: u64) -> Allocation {
    let rule = &swarm.rule;
    let n = check(rule, shares);
    let length = swarm.history_length;
    // Invariant: a history holds at least one observation.
    assert!(length >= 1, "a history of length 0");
    let mut rng = RunSeed(seed).setup();
    let mut observations = Observations::new(shares, swarm.estimator, length);
    let mut tally = Tally::new(n);
    let mut probabilities = [0.0; MAX_TASKS];
    for sample in 0..draws {
        let theta = swarm.thresholds.of_sample(rule, sample, n, &mut rng);
        let theta = &theta[..n];
        observations.clear();
        let p = &mut probabilities[..n];
        p.fill(0.0);
        match rule.response {
            Response::Sigmoid { steepness } => {
                let estimate = observations.estimate(0, &mut rng);
                sigmoid_probabilities(&estimate[..n], theta, steepness, p);
            }
            Response::Deterministic => p[stationary_task(rule, theta, &mut observations, &mut rng)] = 1.0,
        }
        tally.add(p);
    }
    tally.finish(false)
}

/// Samples behind `predict`: a standard error of at most 0.5/√200,000 ≈ 0.0011 per task.
pub const PREDICT_DRAWS: u64 = 200_000;

/// The non-spatial prediction of `variant`'s allocation at `shares` (one per task): what its
/// robots would do if every observation were an independent draw with these shares.
///
/// - History1 and History2 with fixed thresholds and the demand stimulus: `history_allocation`
///   for the variant's estimate, rule, thresholds, L and robot count, with `PREDICT_DRAWS`
///   samples (Monte Carlo, seeded, so the same variant always gets the same figures).
/// - Stochastic: exactly `shares`, since every decision takes task j with probability share j
///   whatever came before.
/// - Fixed: exactly the initial blocks of §7.1's split, ⌊(j + 1)·M/N⌋ − ⌊j·M/N⌋ robots on task
///   j, which no robot ever leaves.
/// - `None` for Ratio (it decides on the robots it sees, which independent puck draws do not
///   describe) and for adaptive thresholds or the `deficit` stimulus (`predictable`).
pub fn predict(variant: &Variant, shares: &[f64]) -> Option<Vec<f64>> {
    let robots = variant.world.robots;
    match variant.policy {
        PolicySpec::Stochastic => Some(shares.to_vec()),
        PolicySpec::Fixed => {
            let n = shares.len();
            let block = |j: usize| ((j + 1) * robots / n - j * robots / n) as f64 / robots.max(1) as f64;
            Some((0..n).map(block).collect())
        }
        PolicySpec::Ratio { .. } => None,
        PolicySpec::History1 { .. } | PolicySpec::History2 { .. } => {
            let estimator = Estimator::of(variant.policy)?;
            if !predictable(&variant.rule) {
                return None;
            }
            let swarm = Swarm {
                estimator,
                rule: variant.rule,
                thresholds: Thresholds::Drawn { scheme: variant.thresholds, robots },
                history_length: variant.history_length,
            };
            Some(history_allocation(&swarm, shares, PREDICT_DRAWS, 1).share)
        }
    }
}

/// The number of tasks, once the shares and the rule are checked.
fn check(rule: &Rule, shares: &[f64]) -> usize {
    let n = shares.len();
    // Invariant: a scenario has between one and MAX_TASKS tasks, with shares that sum to 1.
    assert!((1..=MAX_TASKS).contains(&n), "{n} tasks");
    assert!(shares.iter().all(|&s| s >= 0.0) && (shares.iter().sum::<f64>() - 1.0).abs() < 1e-9, "shares {shares:?}");
    assert!(predictable(rule), "the predictions cover fixed thresholds with the demand stimulus, not {rule:?}");
    n
}

/// The task a deterministic rule chooses on `estimate` for a robot on `current`.
fn choose(rule: &Rule, estimate: &[f64], theta: &[f64], current: usize) -> usize {
    match rule.choice {
        Choice::Argmax => response::argmax(estimate, theta, current),
        Choice::Cumulative => {
            let order = rule.task_order.map(usize::from);
            response::cumulative(estimate, threshold::cumulative_point(theta, rule), &order[..estimate.len()], current)
        }
    }
}

/// The task `estimate` decides whatever task the robot holds, if it decides one.
fn decisive(rule: &Rule, estimate: &[f64], theta: &[f64]) -> Option<usize> {
    let first = choose(rule, estimate, theta, 0);
    (1..estimate.len()).all(|current| choose(rule, estimate, theta, current) == first).then_some(first)
}

/// The sigmoid's probability of each task, T_j / Σ_k T_k, into `out`.
fn sigmoid_probabilities(estimate: &[f64], theta: &[f64], steepness: f64, out: &mut [f64]) {
    response::sigmoid_responses(estimate, theta, steepness, out);
    let total: f64 = out.iter().sum();
    // Invariant: an estimate sums to 1, so some S_j > 0, whose T_j > 0.
    assert!(total > 0.0, "no response to {estimate:?}");
    out.iter_mut().for_each(|t| *t /= total);
}

/// The task a robot holds after deciding on its newest history under a deterministic rule,
/// walking back through earlier histories while they tie (see `history_allocation`).
fn stationary_task(rule: &Rule, theta: &[f64], observations: &mut Observations, rng: &mut Rng) -> usize {
    let n = theta.len();
    let limit = 20 * observations.length;
    let mut lag = 0;
    let mut task = loop {
        let estimate = observations.estimate(lag, rng);
        if let Some(task) = decisive(rule, &estimate[..n], theta) {
            break task;
        }
        if lag == limit {
            break choose(rule, &estimate[..n], theta, 0);
        }
        lag += 1;
    };
    for back in (0..lag).rev() {
        let estimate = observations.estimate(back, rng);
        task = choose(rule, &estimate[..n], theta, task);
    }
    task
}

/// One robot's observations, newest first, each an independent colour draw with the true
/// shares, drawn as far back as its estimates need them.
struct Observations {
    /// The cumulative shares, and the last task with a share, which takes a draw past them.
    cumulative: [f64; MAX_TASKS],
    n_tasks: usize,
    last: usize,
    estimator: Estimator,
    length: usize,
    /// History2's weight of the colour a observations before the one it decides on: the sum,
    /// over its L History1 estimates, of the estimate's weight times the colour's weight in it.
    kernel: Vec<f64>,
    /// colours[a] is the colour observed a observations before the newest.
    colours: Vec<u8>,
}

impl Observations {
    fn new(shares: &[f64], estimator: Estimator, length: usize) -> Observations {
        let mut cumulative = [0.0; MAX_TASKS];
        let mut sum = 0.0;
        for (c, &share) in cumulative.iter_mut().zip(shares) {
            sum += share;
            *c = sum;
        }
        let last = shares.iter().rposition(|&s| s > 0.0).unwrap_or(0);
        let mut kernel = Vec::new();
        if let Estimator::History2 { weights, estimate_weights } = estimator {
            let normalised = |weights: Weights| {
                let w: Vec<f64> = (0..length).map(|age| entry_weight(weights, age, length)).collect();
                let total: f64 = w.iter().sum();
                w.into_iter().map(move |w| w / total)
            };
            kernel = vec![0.0; 2 * length - 1];
            for (age, outer) in normalised(estimate_weights).enumerate() {
                for (within, inner) in normalised(weights).enumerate() {
                    kernel[age + within] += outer * inner;
                }
            }
        }
        Observations { cumulative, n_tasks: shares.len(), last, estimator, length, kernel, colours: Vec::new() }
    }

    fn clear(&mut self) {
        self.colours.clear();
    }

    /// The colour observed `age` observations before the newest.
    fn colour(&mut self, age: usize, rng: &mut Rng) -> usize {
        while self.colours.len() <= age {
            let draw = rng::uniform(rng);
            let colour = self.cumulative[..self.n_tasks].iter().position(|&c| draw < c).unwrap_or(self.last);
            self.colours.push(colour as u8);
        }
        usize::from(self.colours[age])
    }

    /// The estimate the robot decided on `lag` observations before the newest.
    ///
    /// History1's sums are of whole numbers, exact in floating point, so it is the simulator's
    /// estimate of the same history to the last bit. History2's, through the kernel, may differ
    /// from the simulator's mean of estimates in the last bits; that changes no decision, since
    /// scores within 10⁻¹² tie, and two of these rational estimates and fixed thresholds that
    /// do not tie differ by far more.
    fn estimate(&mut self, lag: usize, rng: &mut Rng) -> [f64; MAX_TASKS] {
        let mut weighted = [0.0; MAX_TASKS];
        match self.estimator {
            Estimator::History1 { weights } => {
                let mut total = 0.0;
                for age in 0..self.length {
                    let w = entry_weight(weights, age, self.length);
                    weighted[self.colour(lag + age, rng)] += w;
                    total += w;
                }
                weighted.map(|w| w / total)
            }
            Estimator::History2 { .. } => {
                for age in 0..self.kernel.len() {
                    let colour = self.colour(lag + age, rng);
                    weighted[colour] += self.kernel[age];
                }
                weighted
            }
        }
    }
}

/// Per-task sums of the samples' probabilities, for their mean and its standard error.
struct Tally {
    n_tasks: usize,
    samples: u64,
    sum: [f64; MAX_TASKS],
    sum_sq: [f64; MAX_TASKS],
}

impl Tally {
    fn new(n_tasks: usize) -> Tally {
        Tally { n_tasks, samples: 0, sum: [0.0; MAX_TASKS], sum_sq: [0.0; MAX_TASKS] }
    }

    fn add(&mut self, probabilities: &[f64]) {
        for (task, &p) in probabilities.iter().enumerate() {
            self.sum[task] += p;
            self.sum_sq[task] += p * p;
        }
        self.samples += 1;
    }

    /// The mean, and its standard error unless the samples are every case once (`exact`).
    fn finish(&self, exact: bool) -> Allocation {
        let s = self.samples.max(1) as f64;
        let share: Vec<f64> = self.sum[..self.n_tasks].iter().map(|sum| sum / s).collect();
        let se =
            share
                .iter()
                .zip(&self.sum_sq)
                .map(|(mean, sum_sq)| {
                    if exact || self.samples < 2 {
                        0.0
                    } else {
                        ((sum_sq / s - mean * mean).max(0.0) / (s - 1.0)).sqrt()
                    }
                })
                .collect();
        Allocation { share, se }
    }
}

#[cfg(test)]
mod tests;
