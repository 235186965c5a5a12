//! Tests of the N-task allocation reference: exact values, the two-task mean field and the Monte Carlo.

use super::*;
use crate::experiment::meanfield::history1_red_share;
use crate::model::scenario::IDENTITY_ORDER;

/// The rules the tests name, with the schemes they are drawn with.
fn argmax() -> Rule {
    Rule::default()
}

fn cumulative() -> Rule {
    Rule { choice: Choice::Cumulative, ..Rule::default() }
}

fn sigmoid(steepness: f64) -> Rule {
    Rule { response: Response::Sigmoid { steepness }, ..Rule::default() }
}

const RANDOM: Thresholds<'static> = Thresholds::Drawn { scheme: ThresholdScheme::Random, robots: 1 };
const H1: Estimator = Estimator::History1 { weights: Weights::Uniform };
const H2: Estimator = Estimator::History2 { weights: Weights::Uniform, estimate_weights: Weights::Uniform };

fn even(robots: usize) -> Thresholds<'static> {
    Thresholds::Drawn { scheme: ThresholdScheme::Even, robots }
}

/// Every task's share within `tolerance(task)` of `want`.
fn close(got: &Allocation, want: &[f64], tolerance: impl Fn(usize) -> f64, what: &str) {
    for (task, (g, w)) in got.share.iter().zip(want).enumerate() {
        let t = tolerance(task);
        assert!((g - w).abs() <= t, "{what}: task {task}: {:?} vs {want:?} (± {t}; se {:?})", got.share, got.se);
    }
}

/// `argmax` with random thresholds at (0.5, 0.3, 0.2) allocates (0.62, 0.26, 0.12), exactly:
/// a task wins on a polygon of the simplex. The smallest task k wins where θ_j ≥ θ_k +
/// s_j − s_k for every j, a simplex of relative volume (N·s_k)^(N−1)/N (0.12 here); task 0
/// loses where θ0 − θ1 > 0.2 or θ0 − θ2 > 0.3, of probability 0.8²/2 + 0.7²/2 − 0.185 (the
/// quadrilateral where both hold) = 0.38. At (0.2, 0.2, 0.6) the two small tasks get 0.12
/// each; at five tasks (0.3, 0.25, 0.2, 0.15, 0.1) the smallest gets 0.5⁴/5 = 0.0125. The
/// sigmoid with n = 2 at (0.5, 0.3, 0.2) is its expectation over the simplex, integrated by
/// `sigmoid_on_the_simplex` (about (0.432, 0.323, 0.245)). The tolerance is four of the Monte
/// Carlo's standard errors (plus the quadrature's error bound).
#[test]
fn perfect_estimates_give_the_reference_allocations() {
    let got = perfect_allocation(&argmax(), RANDOM, &[0.5, 0.3, 0.2], 1_000_000, 1);
    close(&got, &[0.62, 0.26, 0.12], |j| 4.0 * got.se[j], "argmax at (0.5, 0.3, 0.2)");
    let got = perfect_allocation(&argmax(), RANDOM, &[0.2, 0.2, 0.6], 1_000_000, 2);
    close(&got, &[0.12, 0.12, 0.76], |j| 4.0 * got.se[j], "argmax at (0.2, 0.2, 0.6)");
    let got = perfect_allocation(&argmax(), RANDOM, &[0.3, 0.25, 0.2, 0.15, 0.1], 1_000_000, 3);
    assert!((got.share[4] - 0.0125).abs() <= 4.0 * got.se[4], "argmax at five tasks: {got:?}");
    let shares = [0.5, 0.3, 0.2];
    let got = perfect_allocation(&sigmoid(2.0), RANDOM, &shares, 1_000_000, 4);
    let (want, quadrature_error) = sigmoid_on_the_simplex(shares, 2.0);
    close(&got, &want, |j| 4.0 * got.se[j] + quadrature_error[j], "sigmoid n = 2");
}

/// The sigmoid's expected allocation with exact estimates `shares` of three tasks and thresholds
/// uniform on the simplex, E[T_j / Σ_k T_k] with T_j = s_j^n / (s_j^n + θ_j^n): the integral over
/// the simplex, written as θ = (u, (1 − u)v, (1 − u)(1 − v)) on the unit square with density
/// 2(1 − u) (θ_0 is Beta(1, 2), and the rest splits uniformly), by the midpoint rule on a
/// 400 × 400 grid. The integrand is smooth (every s_j > 0), so the rule's error falls fourfold
/// when the grid is doubled; the difference from the 200 × 200 grid bounds the error of the
/// finer one, which is returned beside it.
fn sigmoid_on_the_simplex(shares: [f64; 3], steepness: f64) -> ([f64; 3], [f64; 3]) {
    let integral = |n: usize| {
        let mut sum = [0.0; 3];
        for a in 0..n {
            let u = (a as f64 + 0.5) / n as f64;
            for b in 0..n {
                let v = (b as f64 + 0.5) / n as f64;
                let theta = [u, (1.0 - u) * v, (1.0 - u) * (1.0 - v)];
                let t: Vec<f64> = (0..3)
                    .map(|j| {
                        let s = crate::math::pow(shares[j], steepness);
                        s / (s + crate::math::pow(theta[j], steepness))
                    })
                    .collect();
                let total: f64 = t.iter().sum();
                for j in 0..3 {
                    sum[j] += 2.0 * (1.0 - u) * t[j] / total;
                }
            }
        }
        sum.map(|x| x / (n * n) as f64)
    };
    let (coarse, fine) = (integral(200), integral(400));
    (fine, std::array::from_fn(|j| (fine[j] - coarse[j]).abs()))
}

/// With two tasks, `argmax` with random thresholds is proportional: θ_red is uniform, so a
/// robot is red with probability S_red exactly; the Monte Carlo leaves four se.
#[test]
fn perfect_argmax_is_proportional_for_two_tasks() {
    for shares in [[0.3, 0.7], [0.5, 0.5], [0.9, 0.1]] {
        let got = perfect_allocation(&argmax(), RANDOM, &shares, 400_000, 3);
        close(&got, &shares, |j| 4.0 * got.se[j], "two tasks");
    }
}

/// `cumulative` with even numbers puts robot i on the task whose interval holds i/(M − 1):
/// an interval of width s holds between s·(M − 1) − 1 and s·(M − 1) + 1 of the M numbers,
/// so each task gets its share to within 2/M (a number on a boundary goes to one side).
/// Exact, with no Monte Carlo.
#[test]
fn perfect_cumulative_even_is_proportional_for_any_number_of_tasks() {
    for shares in [&[0.5, 0.3, 0.2][..], &[0.1, 0.2, 0.3, 0.4], &[0.125; 8], &[0.05, 0.15, 0.2, 0.25, 0.35]] {
        for robots in [60, 1001] {
            let got = perfect_allocation(&cumulative(), even(robots), shares, 0, 0);
            assert!(got.se.iter().all(|&se| se == 0.0));
            close(&got, shares, |_| 2.0 / robots as f64 + 1e-12, "cumulative");
        }
    }
}

/// For two tasks with `even` thresholds the prediction is the mean field's (an exact sum
/// over the binomial, its tie-bound robots included: the walk back ends them on red and
/// green), to within four standard errors of the Monte Carlo. `cumulative` is the same
/// rule for two tasks: the same draws give the same allocation.
#[test]
fn history_allocation_is_the_mean_field_for_two_tasks() {
    for p in [0.1, 0.3, 0.5, 0.8] {
        let shares = [p, 1.0 - p];
        let swarm = Swarm { estimator: H1, rule: argmax(), thresholds: even(20), history_length: 20 };
        let got = history_allocation(&swarm, &shares, 400_000, 4);
        let want = history1_red_share(p, 20, 20);
        close(&got, &[want, 1.0 - want], |j| 4.0 * got.se[j], "argmax/even");
        let same = history_allocation(&Swarm { rule: cumulative(), ..swarm }, &shares, 400_000, 4);
        assert_eq!(same, got, "cumulative is argmax for two tasks");
    }
}

/// With histories `cumulative`/`even` stays proportional: for each history, the grid of
/// numbers gives task j within 2/M of its interval's width (as with perfect estimates), and
/// the expected width is the expected estimate, the true share (History1 and History2 are
/// unbiased). So the bound is 2/M and four standard errors, for any order of the tasks.
#[test]
fn history_cumulative_even_is_proportional() {
    let middle = [1, 0, 2, 3, 4, 5, 6, 7];
    for (shares, order) in [
        (&[0.5, 0.3, 0.2][..], IDENTITY_ORDER),
        (&[0.5, 0.3, 0.2], middle),
        (&[0.3, 0.7], IDENTITY_ORDER),
        (&[0.3, 0.25, 0.2, 0.15, 0.1], IDENTITY_ORDER),
    ] {
        for (estimator, draws) in [(H1, 400_000), (H2, 100_000)] {
            let rule = Rule { task_order: order, ..cumulative() };
            let swarm = Swarm { estimator, rule, thresholds: even(200), history_length: 20 };
            let got = history_allocation(&swarm, shares, draws, 5);
            close(&got, shares, |j| 2.0 / 200.0 + 4.0 * got.se[j], "cumulative with histories");
        }
    }
}

/// The biases the perfect-estimate allocation shows survive noisy estimates: `argmax` with
/// random thresholds over-allocates the majority task and starves the minority one at
/// three tasks, and the sigmoid pulls every task toward 1/N, at two tasks and at three;
/// each by more than four standard errors.
#[test]
fn argmax_and_sigmoid_keep_their_bias_with_histories() {
    let demand = [0.5, 0.3, 0.2];
    let swarm = Swarm { estimator: H1, rule: argmax(), thresholds: RANDOM, history_length: 20 };
    let got = history_allocation(&swarm, &demand, 400_000, 6);
    assert!(got.share[0] - demand[0] > 4.0 * got.se[0], "argmax {got:?}");
    assert!(demand[2] - got.share[2] > 4.0 * got.se[2], "argmax {got:?}");
    for shares in [&demand[..], &[0.3, 0.7]] {
        let got = history_allocation(&Swarm { rule: sigmoid(2.0), ..swarm }, shares, 400_000, 7);
        let even = 1.0 / shares.len() as f64;
        for (task, share) in shares.iter().enumerate() {
            let pull = (share - even).abs() - (got.share[task] - even).abs();
            assert!(pull > 4.0 * got.se[task], "sigmoid {got:?} at {shares:?}");
        }
    }
}

/// Variants the report asks about: the policies without a model of their own are `None`,
/// Stochastic is the shares and Fixed its initial blocks, exactly; a threshold variant is
/// `history_allocation` of its own settings.
#[test]
fn predict_covers_the_threshold_policies_and_states_the_exact_cases() {
    let text = "[world]\nrobots = 20\n[[phase]]\nsteps = 10\nred_fraction = 0.3\n\
                [[variant]]\npolicy = \"history1\"\nhistory_length = 20\n";
    let scenario = crate::config::parse(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let base = scenario.variants[0].clone();
    let shares = [0.5, 0.3, 0.2];
    let with = |policy: PolicySpec, rule: Rule| Variant { policy, rule, ..base.clone() };
    let h1 = PolicySpec::History1 { weights: Weights::Uniform };
    assert_eq!(predict(&with(PolicySpec::Stochastic, Rule::default()), &shares), Some(shares.to_vec()));
    let fixed = predict(&with(PolicySpec::Fixed, Rule::default()), &shares);
    assert_eq!(fixed, Some(vec![6.0 / 20.0, 7.0 / 20.0, 7.0 / 20.0]));
    let ratio = PolicySpec::Ratio {
        switch: crate::model::scenario::RatioSwitch::Proportional,
        history: crate::model::scenario::RatioHistory::Separate,
    };
    assert_eq!(predict(&with(ratio, Rule::default()), &shares), None);
    let adaptive = Rule { adapt: Some(crate::model::scenario::Adapt { learn: 0.01, forget: 0.001 }), ..argmax() };
    assert_eq!(predict(&with(h1, adaptive), &shares), None);
    let deficit = Rule { stimulus: Stimulus::Deficit { gain: 0.1, max: 2.0 }, ..argmax() };
    assert_eq!(predict(&with(h1, deficit), &shares), None);
    let variant = Variant { thresholds: ThresholdScheme::Random, ..with(h1, argmax()) };
    let swarm = Swarm {
        estimator: H1,
        rule: argmax(),
        thresholds: Thresholds::Drawn { scheme: ThresholdScheme::Random, robots: 20 },
        history_length: 20,
    };
    assert_eq!(predict(&variant, &shares), Some(history_allocation(&swarm, &shares, PREDICT_DRAWS, 1).share));
}
