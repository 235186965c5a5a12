//! The decision logic alone: a swarm with no arena, in which every observation is one puck
//! colour drawn independently with the true shares, for any number of tasks. This is the
//! idealised setting of the reference values in docs/model.md §7.2; comparing the arena's
//! figures with it shows what repeated sightings of the same pucks and the robots' own foraging
//! do to the estimates. Its stationary allocation is predicted, robot by robot and without
//! rounds, by `allocation::history_allocation`, which the tests hold the simulator's policies to.

use crate::experiment::allocation::{Estimator, Swarm, Thresholds, history_allocation, predictable};
#[cfg(test)]
use crate::experiment::meanfield::history1_red_share;
use crate::model::scenario::{MAX_TASKS, PolicySpec, Rule, TaskIdx, ThresholdScheme, Variant};
use crate::policy::history::PuckHistory;
use crate::policy::threshold;
use crate::policy::{Observation, Policy};
use crate::rng::{self, RunSeed};

/// The settings of a non-spatial run.
#[derive(Clone, Debug)]
pub struct NonSpatial {
    /// The swarm's size M.
    pub n_robots: usize,
    /// L, the capacity of every robot's puck history.
    pub history_length: usize,
    /// How each robot's thresholds are set, as the simulator sets them.
    pub thresholds: ThresholdScheme,
    /// The rule the thresholds are drawn for (`cumulative` draws one number per robot).
    pub rule: Rule,
    /// The true share of each task's pucks, one per task, summing to 1.
    pub shares: Vec<f64>,
    /// Observations per robot discarded before measuring, so that histories are full.
    pub warmup: u64,
    /// Observations per robot measured after the warm-up.
    pub observations: u64,
}

/// What a non-spatial run measures, over the observations after the warm-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonSpatialStats {
    /// Mean over rounds of the share of robots on each task (slots past the tasks 0).
    pub share_mean: [f64; MAX_TASKS],
    /// Standard deviation over rounds of that share (the spread of a snapshot).
    pub share_sd: [f64; MAX_TASKS],
    /// Task switches per robot per observation.
    pub switches_per_observation: f64,
}

impl NonSpatialStats {
    /// The mean share of robots on task 0 (red).
    pub fn red_share_mean(&self) -> f64 {
        self.share_mean[0]
    }

    /// The standard deviation over rounds of the share of robots on task 0 (red).
    pub fn red_share_sd(&self) -> f64 {
        self.share_sd[0]
    }
}

/// The thresholds a run with `seed` gives its robots, in robot order: the set-up stream's
/// first draws, as the simulator draws them.
pub fn thresholds(settings: &NonSpatial, seed: RunSeed) -> Vec<[f64; MAX_TASKS]> {
    let n = settings.n_robots;
    let n_tasks = settings.shares.len();
    let mut setup = seed.setup();
    (0..n)
        .map(|robot_idx| threshold::thresholds(settings.thresholds, &settings.rule, robot_idx, n, n_tasks, &mut setup))
        .collect()
}

/// Runs `policy` in the non-spatial setting: in each round every robot observes one colour and
/// decides, in robot order. Robots start on task `robot_idx mod N`.
pub fn run<P: Policy>(settings: &NonSpatial, policy: &P, seed: RunSeed) -> NonSpatialStats {
    let n = settings.n_robots;
    let n_tasks = settings.shares.len();
    let thresholds = thresholds(settings, seed);
    let mut tasks: Vec<TaskIdx> = (0..n).map(|robot_idx| TaskIdx((robot_idx % n_tasks) as u8)).collect();
    let mut histories: Vec<PuckHistory> = (0..n).map(|_| PuckHistory::new(settings.history_length)).collect();
    let mut memories: Vec<P::Memory> = (0..n).map(|_| policy.memory(settings.history_length)).collect();
    let (mut switches, mut rounds) = (0u64, 0u64);
    let (mut sum, mut sum_sq) = ([0.0; MAX_TASKS], [0.0; MAX_TASKS]);
    for round in 0..settings.warmup + settings.observations {
        for robot_idx in 0..n {
            let mut rng = seed.robot_step(round, robot_idx as u64);
            let colour = draw_colour(&settings.shares, rng::uniform(&mut rng));
            histories[robot_idx].push(colour);
            let seen = Observation {
                robot_idx,
                task: tasks[robot_idx],
                thresholds: &thresholds[robot_idx][..n_tasks],
                history: &histories[robot_idx],
                pucks_seen: &[colour],
                robots_seen: &[],
                puck_share: &settings.shares,
            };
            let choice = policy.decide(&mut memories[robot_idx], &seen, &mut rng);
            if round >= settings.warmup && choice != tasks[robot_idx] {
                switches += 1;
            }
            tasks[robot_idx] = choice;
        }
        if round >= settings.warmup {
            let mut counts = [0usize; MAX_TASKS];
            for task in &tasks {
                counts[task.index()] += 1;
            }
            for task in 0..n_tasks {
                let share = counts[task] as f64 / n as f64;
                sum[task] += share;
                sum_sq[task] += share * share;
            }
            rounds += 1;
        }
    }
    let rounds_f = rounds.max(1) as f64;
    let share_mean = sum.map(|s| s / rounds_f);
    let mut share_sd = [0.0; MAX_TASKS];
    for task in 0..n_tasks {
        share_sd[task] = (sum_sq[task] / rounds_f - share_mean[task] * share_mean[task]).max(0.0).sqrt();
    }
    NonSpatialStats {
        share_mean,
        share_sd,
        switches_per_observation: switches as f64 / (rounds.max(1) * n as u64) as f64,
    }
}

/// The non-spatial prediction of the robots on one task leaving (or failing) and, when they
/// are restored, coming back: the share of the *active* robots on that task before, during and
/// after, when every observation is an independent draw at the demand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RemovalPrediction {
    /// The stationary share before the event (every robot active).
    pub before: f64,
    /// The stationary share of the robots left once those on the task have gone.
    pub during: f64,
    /// The share after the restoration (the swarm as before), or `during` when none restores.
    pub after: f64,
}

/// Robots per swarm `removal_prediction` draws each robot's stationary probability with.
pub const REMOVAL_DRAWS: u64 = 4_000;

/// The [`RemovalPrediction`] for the robots of `swarm` (its thresholds, estimator, rule and L)
/// when those on `task` at the event go, at demand `shares`; `restored` says whether they come
/// back. Robot i of a swarm holds the task in the stationary state with probability a_i
/// (`history_allocation` for that robot alone, over `REMOVAL_DRAWS` histories), independently
/// of the others, since every robot observes on its own. So it stays active with probability
/// 1 − a_i, and once its history has renewed (L observations, a few hundred steps in the arena)
/// it holds the task with probability a_i again whatever it held when the others left: the
/// share during is Σ a_i (1 − a_i) / Σ (1 − a_i), the ratio of the expected counts (the
/// expected ratio differs from it by O(1/M)). A restored robot comes back with its own state,
/// so the share after is the share before. Only for the swarms `allocation::predictable` covers.
pub fn removal_prediction(
    swarm: &Swarm<'_>,
    shares: &[f64],
    task: usize,
    restored: bool,
    seed: u64,
) -> RemovalPrediction {
    let Thresholds::Given(thresholds) = swarm.thresholds else {
        // Invariant: the caller gives one swarm's thresholds, robot by robot.
        panic!("removal_prediction needs a swarm's given thresholds");
    };
    let held: Vec<f64> = thresholds
        .iter()
        .enumerate()
        .map(|(robot_idx, theta)| {
            let one = Swarm { thresholds: Thresholds::Given(std::slice::from_ref(theta)), ..*swarm };
            history_allocation(&one, shares, REMOVAL_DRAWS, seed.wrapping_add(robot_idx as u64)).share[task]
        })
        .collect();
    let n = held.len().max(1) as f64;
    let before = held.iter().sum::<f64>() / n;
    let left: f64 = held.iter().map(|a| 1.0 - a).sum();
    let during = if left > 0.0 { held.iter().map(|a| a * (1.0 - a)).sum::<f64>() / left } else { 0.0 };
    RemovalPrediction { before, during, after: if restored { before } else { during } }
}

/// The [`RemovalPrediction`] of `variant` when the robots on `task` go at demand `shares`,
/// averaged over the swarms of the job's runs (`first_run..first_run + runs` of `seed`, whose
/// thresholds `thresholds` gives as the simulator draws them; one swarm when they do not depend
/// on the seed). Stochastic robots redraw every task at the demand, so all three are the
/// demand. `None` where `allocation::predict` has none (Ratio, adaptive thresholds, the
/// `deficit` stimulus, fixed tasks).
pub fn removal_prediction_of(
    variant: &Variant,
    shares: &[f64],
    task: usize,
    restored: bool,
    (seed, first_run, runs): (u64, u64, u64),
) -> Option<RemovalPrediction> {
    if variant.policy == PolicySpec::Stochastic {
        let share = shares[task];
        return Some(RemovalPrediction { before: share, during: share, after: share });
    }
    let estimator = Estimator::of(variant.policy)?;
    if !predictable(&variant.rule) {
        return None;
    }
    let settings = NonSpatial {
        n_robots: variant.world.robots,
        history_length: variant.history_length,
        thresholds: variant.thresholds,
        rule: variant.rule,
        shares: shares.to_vec(),
        warmup: 0,
        observations: 0,
    };
    let swarms = if variant.thresholds == ThresholdScheme::Random { runs.max(1) } else { 1 };
    let predictions: Vec<RemovalPrediction> = (first_run..first_run + swarms)
        .map(|run_idx| {
            let thresholds = thresholds(&settings, RunSeed::for_run(seed, run_idx));
            let swarm = Swarm {
                estimator,
                rule: variant.rule,
                thresholds: Thresholds::Given(&thresholds),
                history_length: variant.history_length,
            };
            removal_prediction(&swarm, shares, task, restored, 1)
        })
        .collect();
    let mean = |f: fn(&RemovalPrediction) -> f64| predictions.iter().map(f).sum::<f64>() / predictions.len() as f64;
    Some(RemovalPrediction { before: mean(|p| p.before), during: mean(|p| p.during), after: mean(|p| p.after) })
}

/// The colour a uniform `draw` in [0, 1) picks when colours come with `shares`: the first
/// whose cumulative share exceeds it (the last with a share, past rounding). For two tasks:
/// red iff draw < the red share.
fn draw_colour(shares: &[f64], draw: f64) -> TaskIdx {
    let mut cumulative = 0.0;
    for (task, share) in shares.iter().enumerate() {
        cumulative += share;
        if draw < cumulative {
            return TaskIdx(task as u8);
        }
    }
    TaskIdx(shares.iter().rposition(|&s| s > 0.0).unwrap_or(0) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scenario::{Choice, Response, Weights};
    use crate::policy::{BuiltinPolicy, History1, History2, Stochastic};

    fn settings(red_fraction: f64) -> NonSpatial {
        NonSpatial {
            n_robots: 20,
            history_length: 20,
            thresholds: ThresholdScheme::Even,
            rule: Rule::default(),
            shares: vec![red_fraction, 1.0 - red_fraction],
            warmup: 200,
            observations: 20_000,
        }
    }

    const H1: History1 = History1 { weights: Weights::Uniform, rule: DEFAULT_RULE };
    const H2: History2 = History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform, rule: DEFAULT_RULE };
    const DEFAULT_RULE: Rule = Rule {
        choice: crate::model::scenario::Choice::Argmax,
        task_order: crate::model::scenario::IDENTITY_ORDER,
        response: crate::model::scenario::Response::Deterministic,
        adapt: None,
        stimulus: crate::model::scenario::Stimulus::Demand,
    };

    /// The expected share is p to within 0.001 for p in 0.2–0.8 (docs/model.md §7.1). Under the
    /// tie rule that holds from p = 0.2 up; at p = 0.1 the robot with θ_red = 0 stays red
    /// when its history holds no red (probability 0.9²⁰ = 0.12), which adds 0.006.
    #[test]
    fn predicted_share_is_p_except_for_the_tie_at_low_p() {
        for p in [0.2, 0.3, 0.5, 0.8] {
            let predicted = history1_red_share(p, 20, 20);
            assert!((predicted - p).abs() < 0.001, "p {p}: predicted {predicted}");
        }
        let at_01 = history1_red_share(0.1, 20, 20);
        assert!((at_01 - (0.1 + crate::math::powi(0.9, 20) / 20.0)).abs() < 1e-4, "p 0.1: predicted {at_01}");
    }

    /// The reference values for the decision logic alone (docs/model.md §7.2), each held to its
    /// prediction from independent observations (`meanfield::history1_prediction`), not to a
    /// measured figure. With M = L = 20 no robot ties but the two tie-bound ones, which never
    /// switch, so a robot's task in a round is a function of its last L colours: rounds L or
    /// more apart are independent, and the variance of a mean over R rounds of a per-round
    /// quantity is at most (2m + 1)/R times that of one round, m = L − 1 for the share and its
    /// square and m = L for a switch (which reads L + 1 colours). Robots are independent, so a
    /// round's share has the predicted variance Σ π_i (1 − π_i)/M² and fourth moment, and a
    /// robot's switches add up to the predicted rate. Each bound is four such standard errors
    /// (and, for the variance, the bias of measuring it about the mean of the rounds).
    #[test]
    fn history1_matches_the_reference_values() {
        let rounds = 100_000;
        let window = |m: u64| (2 * m + 1) as f64 / rounds as f64;
        for (p, seed) in [(0.1, 7), (0.3, 8), (0.5, 9), (0.8, 10)] {
            let stats = run(&NonSpatial { observations: rounds, ..settings(p) }, &H1, RunSeed(seed));
            let want = crate::experiment::meanfield::history1_prediction(p, 20, 20);
            let pis = red_probabilities(p);
            assert!((pis.iter().sum::<f64>() / 20.0 - want.red_share).abs() < 1e-12, "p {p}: the robots' π add up");
            let m = 20;
            let share_var = want.red_share_sd * want.red_share_sd;
            let share_bound = 4.0 * (window(m - 1) * share_var).sqrt();
            let got = stats.red_share_mean();
            assert!(
                (got - want.red_share).abs() <= share_bound,
                "p {p}: red share {got} vs {want:?} (± {share_bound})"
            );
            // The share's fourth central moment: a sum of independent centred Bernoulli terms.
            let v: Vec<f64> = pis.iter().map(|&pi| pi * (1.0 - pi) / 400.0).collect();
            let fourth: f64 =
                pis.iter().map(|&pi| pi * (1.0 - pi) * (1.0 - 3.0 * pi * (1.0 - pi)) / 160_000.0).sum::<f64>()
                    + 3.0 * (crate::math::powi(v.iter().sum::<f64>(), 2) - v.iter().map(|x| x * x).sum::<f64>());
            let var_bound = 4.0 * (window(m - 1) * (fourth - share_var * share_var)).sqrt() + window(m - 1) * share_var;
            let got_var = stats.red_share_sd() * stats.red_share_sd();
            assert!(
                (got_var - share_var).abs() <= var_bound,
                "p {p}: sd {} vs {} (variance ± {var_bound})",
                stats.red_share_sd(),
                want.red_share_sd
            );
            let rate = want.switches_per_observation;
            let switch_bound = 4.0 * (window(m) * rate * (1.0 - rate) / 20.0).sqrt();
            let got = stats.switches_per_observation;
            assert!((got - rate).abs() <= switch_bound, "p {p}: switch rate {got} vs {rate} (± {switch_bound})");
        }
        // The figures docs/model.md §7.2 quotes at p = 0.3 are the prediction's.
        let at_03 = crate::experiment::meanfield::history1_prediction(0.3, 20, 20);
        assert_eq!(
            (format!("{:.3}", at_03.red_share_sd), format!("{:.3}", at_03.switches_per_observation)),
            ("0.054".into(), "0.021".into())
        );
    }

    /// Each robot's probability of being red at red share `p` (M = L = 20, even thresholds),
    /// from the binomial, as the prediction counts it: the tie-bound robots are red and green.
    fn red_probabilities(p: f64) -> Vec<f64> {
        let pmf = crate::experiment::meanfield::binomial_pmf(20, p);
        (0..20)
            .map(|i| match i {
                0 => 1.0,
                19 => 0.0,
                _ => (0..=20).filter(|&k| k * 19 > 20 * i).map(|k| pmf[k]).sum(),
            })
            .collect()
    }

    /// The removal prediction against the exact stationary probabilities π_i of the 20 `even`
    /// robots (`red_probabilities`): before Σ π_i / M, during Σ π_i (1 − π_i) / Σ (1 − π_i),
    /// after the same as before when the robots return and as during when they do not. Each
    /// a_i is a Monte Carlo over `REMOVAL_DRAWS` histories, with a standard error of at most
    /// 0.5/√4000 ≈ 0.008; the shares average 20 of them, so 0.01 is several standard errors.
    /// Perfect specialists (π_i 0 or 1) leave no robot that would go back: during is 0.
    #[test]
    fn the_removal_prediction_is_the_robots_left_at_their_stationary_probabilities() {
        let p = 0.3;
        let pis = red_probabilities(p);
        let before = pis.iter().sum::<f64>() / 20.0;
        let during = pis.iter().map(|a| a * (1.0 - a)).sum::<f64>() / pis.iter().map(|a| 1.0 - a).sum::<f64>();
        let settings = settings(p);
        let thresholds = thresholds(&settings, RunSeed(3));
        let swarm = Swarm {
            estimator: Estimator::History1 { weights: Weights::Uniform },
            rule: DEFAULT_RULE,
            thresholds: Thresholds::Given(&thresholds),
            history_length: 20,
        };
        let restored = removal_prediction(&swarm, &settings.shares, 0, true, 5);
        assert!((restored.before - before).abs() < 0.01, "{restored:?}, want before {before}");
        assert!((restored.during - during).abs() < 0.01, "{restored:?}, want during {during}");
        assert_eq!(restored.after, restored.before);
        assert!(restored.during < restored.before / 2.0, "the robots left mostly stay off red: {restored:?}");
        let failed = removal_prediction(&swarm, &settings.shares, 0, false, 5);
        assert_eq!(failed.after, failed.during);
        let (mut red, mut green) = ([0.0; MAX_TASKS], [0.0; MAX_TASKS]);
        (red[1], green[0]) = (1.0, 1.0);
        let specialists = [red, green].repeat(5);
        let split = Swarm { thresholds: Thresholds::Given(&specialists), ..swarm };
        let gone = removal_prediction(&split, &settings.shares, 0, true, 5);
        assert_eq!((gone.before, gone.during), (0.5, 0.0), "{gone:?}");
    }

    #[test]
    fn history2_switches_about_four_times_less() {
        let h1 = run(&settings(0.3), &H1, RunSeed(9));
        let h2 = run(&settings(0.3), &H2, RunSeed(9));
        let ratio = h1.switches_per_observation / h2.switches_per_observation;
        assert!((3.0..5.0).contains(&ratio), "History1/History2 switch ratio {ratio}");
        assert!((h2.red_share_mean() - 0.3).abs() < 0.015, "History2 red share {}", h2.red_share_mean());
    }

    /// The stochastic policy takes each task afresh with its share at every decision, so a robot
    /// switches with probability 2p(1 − p); a switch reads two consecutive decisions, so switches
    /// more than a round apart are independent and the variance of the measured rate is at most
    /// 3 r(1 − r)/(R·M). The bound is four such standard errors.
    #[test]
    fn stochastic_switches_with_probability_2p_1_minus_p() {
        for p in [0.3, 0.5, 0.8] {
            let settings = settings(p);
            let stats = run(&settings, &Stochastic, RunSeed(10));
            let want = 2.0 * p * (1.0 - p);
            let decisions = (settings.observations * settings.n_robots as u64) as f64;
            let bound = 4.0 * (3.0 * want * (1.0 - want) / decisions).sqrt();
            let got = stats.switches_per_observation;
            assert!((got - want).abs() <= bound, "p {p}: {got} vs {want} (± {bound})");
        }
    }

    /// Runs the simulator's History1 or History2 with `rule` and `scheme` at `shares` (200
    /// robots, L = 20) and holds each task's mean share over the rounds to `history_allocation`
    /// for the run's own thresholds, so that the draw of the swarm's thresholds is no part of
    /// the error. The run's error: a robot's task in a round is a function of its last L colours
    /// (History2: 2L − 1) and of that round's draws, so rounds m = L − 1 (2L − 2) or more apart
    /// are independent, and the variance of the mean of R rounds is at most (2m + 1)/R times the
    /// variance of one round's share, which the run measures (`share_sd`). The prediction's is
    /// its Monte Carlo se. The bound is `sigmas` combined standard errors.
    fn matches_prediction(estimator: Estimator, rule: Rule, scheme: ThresholdScheme, shares: &[f64], sigmas: f64) {
        let length = 20;
        let settings = NonSpatial {
            n_robots: 200,
            history_length: length,
            thresholds: scheme,
            rule,
            shares: shares.to_vec(),
            warmup: 200,
            observations: 10_000,
        };
        let (spec, span, draws) = match estimator {
            Estimator::History1 { weights } => (PolicySpec::History1 { weights }, length, 400_000),
            Estimator::History2 { weights, estimate_weights } => {
                (PolicySpec::History2 { weights, estimate_weights }, 2 * length - 1, 100_000)
            }
        };
        let seed = RunSeed(11);
        let stats = run(&settings, &BuiltinPolicy::with_rule(spec, rule), seed);
        let thresholds = thresholds(&settings, seed);
        let swarm = Swarm { estimator, rule, thresholds: Thresholds::Given(&thresholds), history_length: length };
        let predicted = history_allocation(&swarm, shares, draws, 12);
        let window = (2 * span - 1) as f64 / settings.observations as f64;
        for task in 0..shares.len() {
            let run_se = stats.share_sd[task] * window.sqrt();
            let bound = sigmas * (run_se * run_se + predicted.se[task] * predicted.se[task]).sqrt();
            let (got, want) = (stats.share_mean[task], predicted.share[task]);
            assert!(
                (got - want).abs() <= bound,
                "{estimator:?} {rule:?} {scheme:?} at {shares:?}: task {task} runs {got}, predicted {want} (± {bound}); \
                 run {:?}, predicted {:?}",
                &stats.share_mean[..shares.len()],
                predicted.share
            );
        }
    }

    const UNIFORM: Estimator = Estimator::History1 { weights: Weights::Uniform };

    /// `argmax` with random thresholds, `cumulative` with even numbers (in the task list's
    /// order and with the first task in the middle), and the sigmoid with n = 2 and n = 8, at
    /// three and five tasks: the simulator's History1 in the non-spatial run allocates what
    /// the independent-observation prediction says, within four standard errors.
    #[test]
    fn history1_in_the_nonspatial_run_matches_the_prediction() {
        let argmax = Rule::default();
        let cumulative = Rule { choice: Choice::Cumulative, ..argmax };
        // A function rather than a closure: a closure capturing a `Rule` for struct update
        // crashes rustc's borrow checker (an internal compiler error on `task_order`'s length).
        fn sigmoid(steepness: f64) -> Rule {
            Rule { response: Response::Sigmoid { steepness }, ..Rule::default() }
        }
        let middle = Rule { task_order: [1, 0, 2, 3, 4, 5, 6, 7], ..cumulative };
        let three = [0.5, 0.3, 0.2];
        let five = [0.3, 0.25, 0.2, 0.15, 0.1];
        for shares in [&three[..], &five] {
            matches_prediction(UNIFORM, argmax, ThresholdScheme::Random, shares, 4.0);
            matches_prediction(UNIFORM, cumulative, ThresholdScheme::Even, shares, 4.0);
            matches_prediction(UNIFORM, sigmoid(2.0), ThresholdScheme::Random, shares, 4.0);
            matches_prediction(UNIFORM, sigmoid(8.0), ThresholdScheme::Random, shares, 4.0);
        }
        matches_prediction(UNIFORM, middle, ThresholdScheme::Even, &three, 4.0);
    }

    /// `equal` thresholds make `argmax` a plurality vote, which ties often (at (0.4, 0.4, 0.2)
    /// and L = 20 the top count is shared in 12 % of histories) and then keeps the robot's task:
    /// the prediction's walk back through earlier histories is what the run does. A run of
    /// tied histories carries the kept task further than L rounds, so the rounds' dependence
    /// reaches a little past the window; five standard errors leave room for it.
    #[test]
    fn plurality_with_kept_ties_matches_the_prediction() {
        matches_prediction(UNIFORM, Rule::default(), ThresholdScheme::Equal, &[0.4, 0.4, 0.2], 5.0);
        matches_prediction(UNIFORM, Rule::default(), ThresholdScheme::Equal, &[0.3, 0.3, 0.2, 0.1, 0.1], 5.0);
    }

    /// History2 decides on the mean of its last L estimates, 2L − 1 colours: the prediction
    /// draws them and matches the run for `cumulative`/`even` and `argmax`/`random`.
    #[test]
    fn history2_in_the_nonspatial_run_matches_the_prediction() {
        let h2 = Estimator::History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform };
        let cumulative = Rule { choice: Choice::Cumulative, ..Rule::default() };
        matches_prediction(h2, cumulative, ThresholdScheme::Even, &[0.5, 0.3, 0.2], 4.0);
        matches_prediction(h2, Rule::default(), ThresholdScheme::Random, &[0.5, 0.3, 0.2], 4.0);
    }
}
