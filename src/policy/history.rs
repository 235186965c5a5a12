//! A robot's memory of what it saw: the fixed-capacity ring buffer, the puck history built
//! on it, and the demand estimates of §3.2 computed from a history (Eq. 3, its weighted
//! form of Fig. 10, and the per-entry weights used by History2's Eq. 4).

use std::collections::VecDeque;

use crate::model::scenario::{MAX_TASKS, TaskIdx, Weights};

/// An estimate of the demand for each task: one share per task, the slots past the
/// scenario's tasks 0.
pub type Estimate = [f64; MAX_TASKS];

/// The newest `capacity` items pushed, oldest first. Pushing into a full ring drops the oldest.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring<T> {
    items: VecDeque<T>,
    capacity: usize,
}

impl<T: Copy> Ring<T> {
    /// Invariant: capacity ≥ 1 (a scenario's history length is validated to be at least 1).
    pub fn new(capacity: usize) -> Ring<T> {
        assert!(capacity >= 1, "a ring needs room for one item");
        Ring { items: VecDeque::with_capacity(capacity), capacity }
    }

    pub fn push(&mut self, item: T) {
        if self.items.len() == self.capacity {
            self.items.pop_front();
        }
        self.items.push_back(item);
        // Invariant: a ring never holds more than its capacity.
        debug_assert!(self.items.len() <= self.capacity);
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Bytes of heap the ring's buffer holds.
    pub fn heap_bytes(&self) -> usize {
        self.items.capacity() * std::mem::size_of::<T>()
    }

    /// The items from oldest to newest.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = T> + ExactSizeIterator + '_ {
        self.items.iter().copied()
    }
}

/// The colours of the last L pucks a robot recorded (Eq. 3's `color^l`).
pub type PuckHistory = Ring<TaskIdx>;

/// The weight of an entry `age` places from the newest (age 0 = newest) in a ring of
/// `capacity`, under `weights` (Fig. 10). `newest` gives the newest entry L², the one before
/// (L−1)², …; `oldest` reverses that, so the newest entry weighs 1², the next 2², …. A ring that
/// is not yet full uses the weights of the entries it has.
pub fn entry_weight(weights: Weights, age: usize, capacity: usize) -> f64 {
    match weights {
        Weights::Uniform => 1.0,
        Weights::Newest => {
            let rank = (capacity - age) as f64;
            rank * rank
        }
        Weights::Oldest => {
            let rank = (age + 1) as f64;
            rank * rank
        }
    }
}

/// History1's estimate of the demand for each task (Eq. 3): the weighted share of each colour
/// in the history. Returns `None` for an empty history, which carries no information.
pub fn history_estimate(history: &PuckHistory, weights: Weights) -> Option<Estimate> {
    if history.is_empty() {
        return None;
    }
    let mut weighted = [0.0; MAX_TASKS];
    let mut total = 0.0;
    for (age, colour) in history.iter().rev().enumerate() {
        let w = entry_weight(weights, age, history.capacity());
        weighted[colour.index()] += w;
        total += w;
    }
    Some(weighted.map(|w| w / total))
}

/// History2's estimate (Eq. 4): the weighted mean of the last L History1 estimates.
/// Returns `None` when there are none yet.
pub fn estimate_mean(estimates: &Ring<Estimate>, weights: Weights) -> Option<Estimate> {
    if estimates.is_empty() {
        return None;
    }
    let mut weighted = [0.0; MAX_TASKS];
    let mut total = 0.0;
    for (age, estimate) in estimates.iter().rev().enumerate() {
        let w = entry_weight(weights, age, estimates.capacity());
        for (sum, share) in weighted.iter_mut().zip(estimate) {
            *sum += w * share;
        }
        total += w;
    }
    Some(weighted.map(|w| w / total))
}

/// A history of `capacity` holding `colours`, oldest first: the tests' way to state one.
#[cfg(test)]
pub(crate) fn history_of(capacity: usize, colours: &[TaskIdx]) -> PuckHistory {
    let mut ring = Ring::new(capacity);
    for &c in colours {
        ring.push(c);
    }
    ring
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: TaskIdx = TaskIdx::RED;
    const G: TaskIdx = TaskIdx::GREEN;

    fn history(capacity: usize, colours: &[TaskIdx]) -> PuckHistory {
        history_of(capacity, colours)
    }

    #[test]
    fn ring_keeps_the_newest() {
        let ring = history(3, &[R, R, G, G, R]);
        assert_eq!(ring.iter().collect::<Vec<_>>(), vec![G, G, R]);
        assert_eq!(ring.len(), 3);
    }

    /// (capacity, history oldest→newest, weights, expected red share)
    #[test]
    fn history1_estimates() {
        let check = |capacity: usize, colours: &[TaskIdx], weights: Weights, want_red: f64| {
            let got = history_estimate(&history(capacity, colours), weights).unwrap();
            assert!((got[0] - want_red).abs() < 1e-12, "{colours:?} {weights:?}: got {got:?}, want red {want_red}");
            assert!((got[0] + got[1] - 1.0).abs() < 1e-12);
        };
        check(20, &[R, G, G, G], Weights::Uniform, 0.25);
        check(4, &[R, R, G, G, G, G], Weights::Uniform, 0.0);
        check(20, &[R; 20], Weights::Uniform, 1.0);
        // Newest-heavy, full ring of 3: weights oldest→newest 1, 4, 9.
        check(3, &[R, G, G], Weights::Newest, 1.0 / 14.0);
        check(3, &[G, G, R], Weights::Newest, 9.0 / 14.0);
        // Not full: the two entries present are the newest, weights 4 (older) and 9 (newest).
        check(3, &[R, G], Weights::Newest, 4.0 / 13.0);
        // Oldest-heavy reverses: weights oldest→newest 9, 4, 1.
        check(3, &[R, G, G], Weights::Oldest, 9.0 / 14.0);
        check(3, &[R, G], Weights::Oldest, 4.0 / 5.0);
        assert_eq!(history_estimate(&Ring::new(5), Weights::Uniform), None);
    }

    #[test]
    fn history2_means_the_estimates() {
        let mut estimates = Ring::new(3);
        assert_eq!(estimate_mean(&estimates, Weights::Uniform), None);
        for red in [0.0, 0.5, 1.0, 0.25] {
            let mut estimate = [0.0; MAX_TASKS];
            (estimate[0], estimate[1]) = (red, 1.0 - red);
            estimates.push(estimate);
        }
        // The ring holds 0.5, 1.0, 0.25.
        let mean = estimate_mean(&estimates, Weights::Uniform).unwrap();
        assert!((mean[0] - 1.75 / 3.0).abs() < 1e-12);
        // Oldest-heavy: weights 9, 4, 1 oldest→newest.
        let oldest = estimate_mean(&estimates, Weights::Oldest).unwrap();
        assert!((oldest[0] - (9.0 * 0.5 + 4.0 * 1.0 + 0.25) / 14.0).abs() < 1e-12);
    }
}
