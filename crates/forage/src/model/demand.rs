//! The demand schedule's arithmetic: how many pucks of each colour a phase asks for, computed
//! so that floating point cannot decide a count (docs/model.md §5).

use super::scenario::MAX_TASKS;

/// Two quotas or remainders closer than this are equal: a share given as 0.3 is not exactly
/// 0.3, and the product with a puck count must not round on that difference.
const TOLERANCE: f64 = 1e-9;

/// The number of pucks of each task that `shares` (one per task, summing to 1) asks for among
/// `n_pucks`: the largest-remainder apportionment. A quota within the tolerance of an integer
/// is that integer; remainders within the tolerance of each other tie, to the lower task index.
/// For two tasks this is round(share × n) for task 0 with halves rounded up.
pub fn target_counts(shares: &[f64], n_pucks: usize) -> [usize; MAX_TASKS] {
    let n_tasks = shares.len();
    // Invariant: a scenario has between 1 and MAX_TASKS tasks.
    assert!((1..=MAX_TASKS).contains(&n_tasks), "{n_tasks} tasks");
    let mut counts = [0usize; MAX_TASKS];
    let mut remainders = [0.0f64; MAX_TASKS];
    for (task, &share) in shares.iter().enumerate() {
        let quota = share * n_pucks as f64;
        let nearest = quota.round();
        let (whole, remainder) =
            if (quota - nearest).abs() <= TOLERANCE { (nearest, 0.0) } else { (quota.floor(), quota - quota.floor()) };
        counts[task] = whole as usize;
        remainders[task] = remainder;
    }
    let assigned: usize = counts[..n_tasks].iter().sum();
    let mut left = n_pucks.saturating_sub(assigned);
    // Hand the pucks left over to the largest remainders, one each, ties to the lower index.
    let mut by_remainder: [usize; MAX_TASKS] = std::array::from_fn(|i| i);
    let order = &mut by_remainder[..n_tasks];
    order.sort_by(|&a, &b| {
        let (ra, rb) = (remainders[a], remainders[b]);
        if (ra - rb).abs() <= TOLERANCE { a.cmp(&b) } else { rb.total_cmp(&ra) }
    });
    for &task in order.iter() {
        if left == 0 {
            break;
        }
        if remainders[task] > 0.0 {
            counts[task] += 1;
            left -= 1;
        }
    }
    // Shares summing to 1 within 10⁻⁹ leave at most rounding over or under; that goes to (or
    // comes from) the last tasks, so that the counts always add up to the pucks present.
    for count in counts[..n_tasks].iter_mut().take(left) {
        *count += 1;
    }
    let mut excess = counts[..n_tasks].iter().sum::<usize>().saturating_sub(n_pucks);
    for count in counts[..n_tasks].iter_mut().rev() {
        let taken = excess.min(*count);
        *count -= taken;
        excess -= taken;
    }
    // Invariant: every puck present has exactly one colour to take.
    debug_assert_eq!(counts[..n_tasks].iter().sum::<usize>(), n_pucks, "targets {counts:?}");
    counts
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn two_tasks_round_halves_up() {
        let check = |share: f64, n: usize, want_red: usize| {
            let counts = target_counts(&[share, 1.0 - share], n);
            assert_eq!((counts[0], counts[1]), (want_red, n - want_red), "{share} of {n}");
        };
        check(0.3, 50, 15);
        check(0.8, 50, 40);
        check(0.5, 50, 25);
        check(0.5, 51, 26);
        check(0.29, 50, 15); // 14.499999999999998 is a half within the tolerance
        check(0.0, 50, 0);
        check(1.0, 50, 50);
        check(0.5, 0, 0);
    }

    #[test]
    fn three_tasks_take_the_largest_remainders() {
        assert_eq!(&target_counts(&[0.5, 0.3, 0.2], 150)[..3], &[75, 45, 30]);
        assert_eq!(&target_counts(&[0.34, 0.33, 0.33], 150)[..3], &[51, 50, 49]);
        // 1/3 each of 10: 3.33 each, one left over, to the lowest index.
        let third = 1.0 / 3.0;
        assert_eq!(&target_counts(&[third, third, third], 10)[..3], &[4, 3, 3]);
    }

    proptest! {
        /// The targets add up to the pucks present, and no task is more than one puck from its
        /// quota.
        #[test]
        fn targets_apportion_every_puck(raw in proptest::collection::vec(0.0f64..1.0, 2..=MAX_TASKS), n in 0usize..10_000) {
            let total: f64 = raw.iter().sum();
            prop_assume!(total > 0.0);
            let shares: Vec<f64> = raw.iter().map(|r| r / total).collect();
            let counts = target_counts(&shares, n);
            prop_assert_eq!(counts[..shares.len()].iter().sum::<usize>(), n);
            for (count, share) in counts.iter().zip(&shares) {
                prop_assert!((*count as f64 - share * n as f64).abs() < 1.0 + 1e-6);
            }
        }
    }
}
