//! The response rules for any number of tasks, as pure functions of a robot's estimates, its
//! thresholds and its random stream: how thresholds are drawn on the simplex, the `argmax`
//! rule of Eq. 2 with its ties, the `cumulative` rule (a robot's number falls into one task's
//! interval of the cumulative estimate), Bonabeau's probabilistic `sigmoid` response, and the
//! adaptive thresholds of Theraulaz et al. (docs/model.md §4). With two tasks and θ_green =
//! 1 − θ_red, `argmax` is "red iff S_red > θ_red" (Eq. 2) and `cumulative` is the same rule.

use crate::rng::{self, Rng};

pub use crate::model::scenario::MAX_TASKS;

/// Scores (and positions on the cumulative estimate) closer than this are a tie: estimates and
/// thresholds are computed in floating point, and a difference of rounding error must not
/// decide a task.
const TIE_TOLERANCE: f64 = 1e-12;

/// Thresholds drawn uniformly on the simplex (Dirichlet(1, …, 1)) into `out` (one per task):
/// the spacings of `out.len() − 1` sorted uniform draws. For two tasks that is θ = (u, 1 − u)
/// with the one draw u, the two-task `random` thresholds draw for draw.
pub fn simplex_thresholds(rng: &mut Rng, out: &mut [f64]) {
    let n = out.len();
    // Invariant: a scenario has between one and MAX_TASKS tasks.
    assert!((1..=MAX_TASKS).contains(&n), "{n} tasks");
    let mut cuts = [0.0f64; MAX_TASKS + 1];
    for cut in &mut cuts[1..n] {
        *cut = rng::uniform(rng);
    }
    cuts[1..n].sort_by(f64::total_cmp);
    cuts[n] = 1.0;
    for (j, theta) in out.iter_mut().enumerate() {
        *theta = cuts[j + 1] - cuts[j];
    }
}

/// Eq. 2 for N tasks: the task with the highest score S_j − θ_j. Scores within the tolerance of
/// the best tie; a tie that includes the current task keeps it, any other goes to the lowest
/// index.
pub fn argmax(estimate: &[f64], thresholds: &[f64], current: usize) -> usize {
    debug_assert_eq!(estimate.len(), thresholds.len());
    let score = |task: usize| estimate[task] - thresholds[task];
    let mut best = 0;
    for task in 1..estimate.len() {
        if score(task) > score(best) + TIE_TOLERANCE {
            best = task;
        }
    }
    if (score(current) - score(best)).abs() <= TIE_TOLERANCE {
        return current;
    }
    best
}

/// The `cumulative` rule: the robot's number `u` in [0, 1] falls into task j's interval
/// [C_{j−1}, C_j) of the cumulative estimate C_j = S_1 + … + S_j, the tasks taken in `order`
/// (a permutation of the task indices). A `u` within the tolerance of a boundary that the
/// current task's interval touches keeps the current task (empty intervals included); a `u` at
/// or past the last boundary takes the last task (in `order`) with a positive share.
pub fn cumulative(estimate: &[f64], u: f64, order: &[usize], current: usize) -> usize {
    debug_assert_eq!(estimate.len(), order.len());
    // The boundaries on either side of every task's interval, in `order`.
    let mut lower = 0.0;
    let mut boundaries = [(0.0f64, 0.0f64); MAX_TASKS];
    for (slot, &task) in order.iter().enumerate() {
        let upper = lower + estimate[task];
        boundaries[slot] = (lower, upper);
        lower = upper;
    }
    let bounds = &boundaries[..order.len()];
    let current_slot = order.iter().position(|&t| t == current);
    if let Some(slot) = current_slot {
        let (lo, hi) = bounds[slot];
        let near = |edge: f64| (u - edge).abs() <= TIE_TOLERANCE;
        if near(lo) || near(hi) {
            return current;
        }
    }
    for (slot, &(lo, hi)) in bounds.iter().enumerate() {
        if u >= lo && u < hi {
            return order[slot];
        }
    }
    // Past the last boundary (rounding, or estimates summing to less than 1).
    order.iter().rev().copied().find(|&t| estimate[t] > 0.0).unwrap_or(current)
}

/// Bonabeau et al.'s response T_j = S_j^n / (S_j^n + θ_j^n) (T_j = 0 when S_j = 0, 1 when
/// θ_j = 0 < S_j), written into `out`.
pub fn sigmoid_responses(estimate: &[f64], thresholds: &[f64], steepness: f64, out: &mut [f64]) {
    for ((t, &s), &theta) in out.iter_mut().zip(estimate).zip(thresholds) {
        *t = if s <= 0.0 {
            0.0
        } else if theta <= 0.0 {
            1.0
        } else {
            let sn = crate::math::pow(s, steepness);
            sn / (sn + crate::math::pow(theta, steepness))
        };
    }
}

/// The `sigmoid` response: task j with probability T_j / Σ_k T_k, one uniform draw from `rng`;
/// when every T_j is 0 the robot keeps its task.
pub fn sigmoid(estimate: &[f64], thresholds: &[f64], steepness: f64, current: usize, rng: &mut Rng) -> usize {
    let mut responses = [0.0f64; MAX_TASKS];
    let responses = &mut responses[..estimate.len()];
    sigmoid_responses(estimate, thresholds, steepness, responses);
    let total: f64 = responses.iter().sum();
    if total <= 0.0 {
        return current;
    }
    let draw = rng::uniform(rng) * total;
    let mut cumulative = 0.0;
    for (task, &t) in responses.iter().enumerate() {
        cumulative += t;
        if draw < cumulative {
            return task;
        }
    }
    // Rounding left the sum a hair below the draw: the last task with a response.
    responses.iter().rposition(|&t| t > 0.0).unwrap_or(current)
}

/// Adaptive thresholds after a decision for `task`: its threshold falls by `learn`, every
/// other task's rises by `forget`, each kept in [0, 1].
pub fn adapt(thresholds: &mut [f64], task: usize, learn: f64, forget: f64) {
    for (j, theta) in thresholds.iter_mut().enumerate() {
        let moved = if j == task { *theta - learn } else { *theta + forget };
        *theta = moved.clamp(0.0, 1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    use crate::rng::Rng;

    proptest! {
        /// With two tasks and thresholds that sum to 1, the N-task rules are the two-task rule:
        /// `argmax` for any estimate, and `cumulative` with u = θ_red away from the tie band.
        #[test]
        fn two_tasks_reduce_to_the_two_task_rule(s_red in 0.0f64..=1.0, theta_red in 0.0f64..=1.0, current in 0usize..2) {
            let estimate = [s_red, 1.0 - s_red];
            let thresholds = [theta_red, 1.0 - theta_red];
            // Eq. 2 for two tasks: red iff S_red > θ_red, a tie keeps the current task.
            let two = if s_red > theta_red + 1e-12 { 0 } else if s_red < theta_red - 1e-12 { 1 } else { current };
            prop_assert_eq!(argmax(&estimate, &thresholds, current), two);
            prop_assume!((s_red - theta_red).abs() > 1e-9);
            prop_assert_eq!(cumulative(&estimate, theta_red, &[0, 1], current), two);
        }

        /// Thresholds on the simplex are non-negative and sum to 1, for every number of tasks.
        #[test]
        fn simplex_thresholds_lie_on_the_simplex(seed in any::<u64>(), n in 1usize..=MAX_TASKS) {
            let mut rng = Rng::new(u128::from(seed));
            let mut theta = [0.0; MAX_TASKS];
            simplex_thresholds(&mut rng, &mut theta[..n]);
            prop_assert!(theta[..n].iter().all(|&t| t >= 0.0));
            prop_assert!((theta[..n].iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn two_task_simplex_thresholds_are_the_two_task_draws() {
        for seed in 0..50 {
            let (mut a, mut b) = (Rng::new(seed), Rng::new(seed));
            let mut theta = [0.0; 2];
            simplex_thresholds(&mut a, &mut theta);
            let u = crate::rng::uniform(&mut b);
            assert_eq!(theta, [u, 1.0 - u], "seed {seed}");
        }
    }

    #[test]
    fn ties_keep_the_current_task_or_go_to_the_lowest_index() {
        let check = |estimate: &[f64], thresholds: &[f64], current: usize, want: usize| {
            assert_eq!(argmax(estimate, thresholds, current), want, "{estimate:?} {thresholds:?} from {current}");
        };
        let third = 1.0 / 3.0;
        check(&[0.4, 0.4, 0.2], &[third; 3], 1, 1);
        check(&[0.4, 0.4, 0.2], &[third; 3], 2, 0);
        check(&[0.2, 0.4, 0.4], &[third; 3], 0, 1);
        check(&[0.1 + 0.2, 0.3, 0.4], &[0.0, 0.0, 0.1], 1, 1);
    }

    #[test]
    fn cumulative_boundaries_keep_the_current_task_and_order_places_the_intervals() {
        let estimate = [0.5, 0.3, 0.2];
        let natural = [0, 1, 2];
        for (u, current, want) in
            [(0.1, 2, 0), (0.5, 0, 0), (0.5, 1, 1), (0.5, 2, 1), (0.79, 0, 1), (0.95, 0, 2), (1.0, 0, 2)]
        {
            assert_eq!(cumulative(&estimate, u, &natural, current), want, "u {u} from {current}");
        }
        // Task 2 first: [0, 0.2) is task 2's, [0.2, 0.7) task 0's, [0.7, 1) task 1's.
        assert_eq!(cumulative(&estimate, 0.1, &[2, 0, 1], 0), 2);
        assert_eq!(cumulative(&estimate, 0.75, &[2, 0, 1], 0), 1);
        // An empty interval: a robot on the empty task keeps it only at its boundary.
        assert_eq!(cumulative(&[0.5, 0.0, 0.5], 0.5, &natural, 1), 1);
        assert_eq!(cumulative(&[0.5, 0.0, 0.5], 0.7, &natural, 1), 2);
    }

    #[test]
    fn sigmoid_responses_follow_bonabeaus_formula_and_its_edge_cases() {
        let mut t = [0.0; 3];
        sigmoid_responses(&[0.5, 0.0, 0.3], &[0.5, 0.2, 0.0], 2.0, &mut t);
        assert_eq!(t, [0.5, 0.0, 1.0]);
        let mut rng = Rng::new(3);
        assert_eq!(sigmoid(&[0.0, 0.0], &[0.5, 0.5], 2.0, 1, &mut rng), 1, "no response keeps the task");
    }

    #[test]
    fn adaptation_learns_the_task_done_forgets_the_others_and_clips() {
        let mut theta = [0.005, 0.5, 0.9995];
        adapt(&mut theta, 0, 0.01, 0.001);
        assert_eq!((theta[0], theta[2]), (0.0, 1.0), "clipped to [0, 1]");
        assert!((theta[1] - 0.501).abs() < 1e-15);
    }
}
