//! A robot's memory of what it saw: the fixed-capacity ring buffer, the puck history built
//! on it, and the demand estimates of §3.2 computed from a history (Eq. 3, its weighted
//! form of Fig. 10, and the per-entry weights used by History2's Eq. 4).

use crate::model::scenario::{MAX_TASKS, TaskIdx, Weights};

/// An estimate of the demand for each task: one share per task, the slots past the
/// scenario's tasks 0.
pub type Estimate = [f64; MAX_TASKS];

/// Where a ring of `capacity` slots writes its next item and where its oldest item is. Until
/// the ring is full, items `0..len` in push order; once full, the oldest item is at `head` and
/// the order wraps around the end. Two 32-bit counters, so that a ring costs 8 bytes beside
/// its slots.
#[derive(Clone, Copy, Debug, Default)]
struct Cursor {
    head: u32,
    len: u32,
}

impl Cursor {
    /// The slot the next item goes to in a ring of `capacity`, moving the cursor past it.
    fn push(&mut self, capacity: usize) -> usize {
        let (head, len) = (self.head as usize, self.len as usize);
        let slot = if len < capacity {
            self.len += 1;
            len
        } else {
            self.head = if head + 1 == capacity { 0 } else { self.head + 1 };
            head
        };
        // Invariant: a ring never holds more than its capacity, and only a full ring wraps.
        debug_assert!(self.len as usize <= capacity && (self.head == 0 || self.len as usize == capacity));
        slot
    }

    /// The occupied slots, oldest first, as two ranges: the older part, then the newer.
    fn ranges(self) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let (head, len) = (self.head as usize, self.len as usize);
        (head..len, 0..head)
    }
}

/// Invariant: 1 ≤ capacity < 2³² (a scenario's history length is validated to be at least 1
/// and far below that).
fn check_capacity(capacity: usize) {
    assert!(capacity >= 1 && u32::try_from(capacity).is_ok(), "a ring needs room for 1 to 2³² − 1 items");
}

/// The newest `capacity` items pushed, oldest first. Pushing into a full ring drops the oldest.
///
/// Every robot holds one, so it is kept small: the slots in one boxed slice (its length is the
/// capacity) and a cursor, 24 bytes beside the slots, where a `VecDeque` and its capacity took
/// 40.
#[derive(Clone, Debug)]
pub struct Ring<T> {
    slots: Box<[T]>,
    cursor: Cursor,
}

impl<T: Copy + Default> Ring<T> {
    /// An empty ring of `capacity` slots. Invariant: 1 ≤ capacity < 2³² (a history length is
    /// validated to be at least 1).
    pub fn new(capacity: usize) -> Ring<T> {
        check_capacity(capacity);
        Ring { slots: vec![T::default(); capacity].into_boxed_slice(), cursor: Cursor::default() }
    }

    /// Appends `item` as the newest, dropping the oldest when the ring is full.
    pub fn push(&mut self, item: T) {
        let slot = self.cursor.push(self.slots.len());
        self.slots[slot] = item;
    }

    /// How many items the ring holds (at most its capacity).
    pub fn len(&self) -> usize {
        self.cursor.len as usize
    }

    /// Whether nothing has been pushed yet.
    pub fn is_empty(&self) -> bool {
        self.cursor.len == 0
    }

    /// The most items the ring keeps: L for a history.
    pub fn capacity(&self) -> usize {
        self.slots.len()
    }

    /// Bytes of heap the ring's slots hold.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(&*self.slots)
    }

    /// The items from oldest to newest.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = T> + '_ {
        let (older, newer) = self.cursor.ranges();
        self.slots[older].iter().chain(&self.slots[newer]).copied()
    }
}

// Invariant: a robot's puck history costs 24 bytes beside its slots on 64-bit targets.
const _: () = assert!(std::mem::size_of::<Ring<TaskIdx>>() <= 24);

/// Rings are equal when they hold the same items in the same order and have the same capacity,
/// wherever in their slots the items lie.
impl<T: Copy + Default + PartialEq> PartialEq for Ring<T> {
    fn eq(&self, other: &Ring<T>) -> bool {
        self.capacity() == other.capacity() && self.len() == other.len() && self.iter().eq(other.iter())
    }
}

/// History2's last L estimates, oldest first, each of the scenario's `n_tasks` shares only: a
/// ring of rows in one boxed slice, 8·N bytes an estimate rather than an `Estimate`'s
/// 8·`MAX_TASKS`. The number of tasks is taken from the first estimate pushed (a policy's
/// memory is made before it is known), and the rows are allocated then.
#[derive(Clone, Debug)]
pub struct EstimateRing {
    /// `capacity × n_tasks` shares once an estimate has been pushed, else empty.
    shares: Box<[f64]>,
    capacity: u32,
    cursor: Cursor,
}

impl EstimateRing {
    /// An empty ring of `capacity` estimates. Invariant: 1 ≤ capacity < 2³².
    pub fn new(capacity: usize) -> EstimateRing {
        check_capacity(capacity);
        EstimateRing { shares: Box::default(), capacity: capacity as u32, cursor: Cursor::default() }
    }

    /// Pushes one estimate: a share for each of the scenario's tasks. Invariant: every estimate
    /// pushed has the same number of shares.
    pub fn push(&mut self, estimate: &[f64]) {
        if self.shares.is_empty() {
            self.shares = vec![0.0; self.capacity() * estimate.len()].into_boxed_slice();
        }
        let n = self.n_tasks();
        assert_eq!(estimate.len(), n, "an estimate with another number of tasks");
        let row = self.cursor.push(self.capacity());
        self.shares[row * n..(row + 1) * n].copy_from_slice(estimate);
    }

    /// How many estimates the ring holds (at most its capacity).
    pub fn len(&self) -> usize {
        self.cursor.len as usize
    }

    /// Whether no estimate has been pushed yet.
    pub fn is_empty(&self) -> bool {
        self.cursor.len == 0
    }

    /// The most estimates the ring keeps: L.
    pub fn capacity(&self) -> usize {
        self.capacity as usize
    }

    /// The shares in an estimate: 0 until the first is pushed.
    fn n_tasks(&self) -> usize {
        self.shares.len() / self.capacity()
    }

    /// Bytes of heap the ring's rows hold.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(&*self.shares)
    }

    /// The estimates from oldest to newest, `n_tasks` shares each.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &[f64]> + '_ {
        let n = self.n_tasks().max(1);
        let (older, newer) = self.cursor.ranges();
        let rows = |slots: std::ops::Range<usize>| &self.shares[slots.start * n..slots.end * n];
        rows(older).chunks_exact(n).chain(rows(newer).chunks_exact(n))
    }
}

impl PartialEq for EstimateRing {
    fn eq(&self, other: &EstimateRing) -> bool {
        self.capacity == other.capacity && self.len() == other.len() && self.iter().eq(other.iter())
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
    if weights == Weights::Uniform {
        // Each weight is 1, so the weighted sums are the counts, which f64 holds exactly: the
        // same bits as the weighted loop below, for a count and a division.
        let mut counts = [0u32; MAX_TASKS];
        for colour in history.iter() {
            counts[colour.index()] += 1;
        }
        let total = history.len() as f64;
        return Some(counts.map(|c| f64::from(c) / total));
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
pub fn estimate_mean(estimates: &EstimateRing, weights: Weights) -> Option<Estimate> {
    mean_of_rows(estimates.iter(), estimates.capacity(), weights)
}

/// The weighted mean of `rows` (oldest first) held in a ring of `capacity`, under `weights`, or
/// `None` when there are none; the slots past a row's length are 0.
fn mean_of_rows<'r>(
    rows: impl DoubleEndedIterator<Item = &'r [f64]>,
    capacity: usize,
    weights: Weights,
) -> Option<Estimate> {
    let mut weighted = [0.0; MAX_TASKS];
    let mut total = 0.0;
    let mut any = false;
    for (age, row) in rows.rev().enumerate() {
        let w = entry_weight(weights, age, capacity);
        for (sum, share) in weighted.iter_mut().zip(row) {
            *sum += w * share;
        }
        total += w;
        any = true;
    }
    any.then(|| weighted.map(|w| w / total))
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

    proptest::proptest! {
        /// The ring holds what a deque that drops its oldest item past the capacity holds, in
        /// both directions, after every push; equal contents compare equal wherever they lie.
        #[test]
        fn ring_matches_a_bounded_deque(capacity in 1usize..8, items in proptest::collection::vec(0u8..8, 0..40)) {
            let mut ring = Ring::new(capacity);
            let mut model = std::collections::VecDeque::new();
            for &item in &items {
                ring.push(TaskIdx(item));
                if model.len() == capacity {
                    model.pop_front();
                }
                model.push_back(TaskIdx(item));
                proptest::prop_assert_eq!(ring.iter().collect::<Vec<_>>(), model.iter().copied().collect::<Vec<_>>());
                proptest::prop_assert_eq!(ring.iter().rev().collect::<Vec<_>>(), model.iter().rev().copied().collect::<Vec<_>>());
                proptest::prop_assert_eq!(ring.len(), model.len());
            }
            let model: Vec<TaskIdx> = model.into_iter().collect();
            proptest::prop_assert_eq!(&ring, &history(capacity, &model));
        }

        /// The estimate ring keeps the same estimates as a ring of whole `Estimate`s, and
        /// History2's mean of them is the same to the bit.
        #[test]
        fn estimate_ring_matches_a_ring_of_estimates(
            capacity in 1usize..6,
            n_tasks in 2usize..=MAX_TASKS,
            reds in proptest::collection::vec(0.0f64..1.0, 0..20),
        ) {
            let mut rows = EstimateRing::new(capacity);
            let mut whole: Ring<Estimate> = Ring::new(capacity);
            for &red in &reds {
                let mut estimate = [0.0; MAX_TASKS];
                estimate[0] = red;
                estimate[1..n_tasks].fill((1.0 - red) / (n_tasks - 1) as f64);
                rows.push(&estimate[..n_tasks]);
                whole.push(estimate);
                let got: Vec<&[f64]> = rows.iter().collect();
                let want: Vec<Estimate> = whole.iter().collect();
                proptest::prop_assert_eq!(got.len(), want.len());
                for (g, w) in got.iter().zip(&want) {
                    proptest::prop_assert_eq!(*g, &w[..n_tasks]);
                }
                for weights in [Weights::Uniform, Weights::Newest, Weights::Oldest] {
                    proptest::prop_assert_eq!(estimate_mean(&rows, weights), mean_of_whole(&whole, weights));
                }
            }
        }
    }

    /// History2's mean as it was computed before the estimate ring: over whole `Estimate`s,
    /// every task slot included (the zero ones too), which the ring must match bit for bit.
    fn mean_of_whole(estimates: &Ring<Estimate>, weights: Weights) -> Option<Estimate> {
        let whole: Vec<Estimate> = estimates.iter().collect();
        mean_of_rows(whole.iter().map(|e| e.as_slice()), estimates.capacity(), weights)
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
        let mut estimates = EstimateRing::new(3);
        assert_eq!(estimate_mean(&estimates, Weights::Uniform), None);
        for red in [0.0, 0.5, 1.0, 0.25] {
            estimates.push(&[red, 1.0 - red]);
        }
        assert_eq!(estimates.iter().map(|e| e[0]).collect::<Vec<_>>(), vec![0.5, 1.0, 0.25]);
        // The ring holds 0.5, 1.0, 0.25.
        let mean = estimate_mean(&estimates, Weights::Uniform).unwrap();
        assert!((mean[0] - 1.75 / 3.0).abs() < 1e-12);
        // Oldest-heavy: weights 9, 4, 1 oldest→newest.
        let oldest = estimate_mean(&estimates, Weights::Oldest).unwrap();
        assert!((oldest[0] - (9.0 * 0.5 + 4.0 * 1.0 + 0.25) / 14.0).abs() < 1e-12);
    }
}
