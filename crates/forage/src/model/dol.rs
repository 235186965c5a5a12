//! The standard indices of division of labour of a run or of one of its phases (docs/model.md
//! §10.3): Gorelick, Bertram, Killeen & Fewell's (2004) mutual-information indices of the matrix
//! of robot-steps by robot and task, and Gautrais, Theraulaz, Deneubourg & Anderson's (2002)
//! specialisation F. A phase's are those of the difference of the robots' counts at its ends.

use crate::math;
use crate::model::measure::RobotTally;

pub use crate::model::measure::Indices;

/// The indices of matrix `n` (row i: robot i's robot-steps on each of `n_tasks` tasks, rows
/// laid end to end), without F. With p_ij = n_ij / Σn, H the Shannon entropy of the row and
/// column sums and I their mutual information; an index whose entropy is 0 (one task done, or
/// one robot working, or no robot-step at all) is 0.
pub fn mutual_information(n: &[u64], n_tasks: usize) -> Indices {
    // Invariant: whole rows.
    assert!(n_tasks > 0 && n.len().is_multiple_of(n_tasks), "a matrix of {} cells in rows of {n_tasks}", n.len());
    let total: u64 = n.iter().sum();
    if total == 0 {
        return Indices::default();
    }
    let total = total as f64;
    let rows: Vec<f64> = n.chunks_exact(n_tasks).map(|row| row.iter().sum::<u64>() as f64 / total).collect();
    let columns: Vec<f64> =
        (0..n_tasks).map(|j| n.chunks_exact(n_tasks).map(|row| row[j]).sum::<u64>() as f64 / total).collect();
    let entropy = |p: &[f64]| -> f64 { -p.iter().filter(|&&p| p > 0.0).map(|&p| p * math::ln(p)).sum::<f64>() };
    let (h_robots, h_tasks) = (entropy(&rows), entropy(&columns));
    let mut information = 0.0;
    for (row, &p_row) in n.chunks_exact(n_tasks).zip(&rows) {
        for (&cell, &p_column) in row.iter().zip(&columns) {
            if cell > 0 {
                let p = cell as f64 / total;
                information += p * math::ln(p / (p_row * p_column));
            }
        }
    }
    // Rounding may leave I a hair outside [0, min(H)].
    let information = information.max(0.0);
    let ratio = |h: f64| if h > 0.0 { (information / h).clamp(0.0, 1.0) } else { 0.0 };
    Indices {
        robots_to_tasks: ratio(h_tasks),
        tasks_to_robots: ratio(h_robots),
        symmetric: ratio((h_robots * h_tasks).sqrt()),
        specialisation_f: 0.0,
    }
}

/// Gautrais et al.'s F of robots that made `decisions` and `switches` each (see
/// [`Indices::specialisation_f`]).
pub fn specialisation_f(robots: impl IntoIterator<Item = (u64, u64)>) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for (decisions, switches) in robots {
        if decisions > 0 {
            sum += 1.0 - 2.0 * switches as f64 / decisions as f64;
            count += 1;
        }
    }
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// The values a stretch of a run's indices are computed from, `n_tasks + 2` a robot slot: its
/// robot-steps on each task while active, then its decisions and its switches, so far.
/// `Sim::dol_counts` gives them during a run, this from a run's tallies.
pub fn counts(robots: &[RobotTally], n_tasks: usize) -> Vec<u64> {
    let mut out = Vec::with_capacity(robots.len() * (n_tasks + 2));
    for r in robots {
        out.extend_from_slice(&r.steps_on[..n_tasks]);
        out.extend([r.decisions, r.switches_to.iter().sum()]);
    }
    out
}

/// The indices of the stretch of a run between two of its [`counts`]: `before`, taken at the
/// stretch's start (`None` at the run's start), and `now`, at its end.
/// Invariant: both hold the same robot slots, `n_tasks + 2` values each, and counts only grow.
pub fn between(now: &[u64], before: Option<&[u64]>, n_tasks: usize) -> Indices {
    let width = n_tasks + 2;
    assert!(now.len().is_multiple_of(width), "counts of {} values in rows of {width}", now.len());
    assert!(before.is_none_or(|b| b.len() == now.len()), "counts of two runs");
    let at = |idx: usize| now[idx] - before.map_or(0, |b| b[idx]);
    let n_robots = now.len() / width;
    let matrix: Vec<u64> = (0..n_robots).flat_map(|r| (0..n_tasks).map(move |t| r * width + t)).map(at).collect();
    let decided = (0..n_robots).map(|r| (at(r * width + n_tasks), at(r * width + n_tasks + 1)));
    Indices { specialisation_f: specialisation_f(decided), ..mutual_information(&matrix, n_tasks) }
}

/// The indices of a whole run from its robots' tallies.
pub fn of_run(robots: &[RobotTally], n_tasks: usize) -> Indices {
    between(&counts(robots, n_tasks), None, n_tasks)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Matrices worked by hand: each row a robot, each column a task.
    #[test]
    fn indices_of_matrices_computed_by_hand() {
        fn check(matrix: &[u64], n_tasks: usize, expected: [f64; 3]) {
            let i = mutual_information(matrix, n_tasks);
            let got = [i.robots_to_tasks, i.tasks_to_robots, i.symmetric];
            for (g, e) in got.iter().zip(expected) {
                assert!((g - e).abs() < 1e-12, "{matrix:?}: {got:?}, expected {expected:?}");
            }
        }
        // Perfect specialists, as many robots as tasks: every index 1.
        check(&[5, 0, 0, 5], 2, [1.0, 1.0, 1.0]);
        check(&[3, 0, 0, 0, 3, 0, 0, 0, 3], 3, [1.0, 1.0, 1.0]);
        // Robots that all split their time alike: no information, every index 0.
        check(&[3, 1, 3, 1, 6, 2], 2, [0.0, 0.0, 0.0]);
        // One task done by everyone: H(tasks) = 0, every index defined as 0.
        check(&[4, 0, 2, 0], 2, [0.0, 0.0, 0.0]);
        // Nothing done.
        check(&[0, 0, 0, 0], 2, [0.0, 0.0, 0.0]);
        // Four specialists, two on each task: I = ln 2 = H(tasks), H(robots) = ln 4.
        check(&[1, 0, 1, 0, 0, 1, 0, 1], 2, [1.0, 0.5, 1.0 / 2f64.sqrt()]);
        // Two robots, one a specialist on task 0 and one that splits evenly: p = [[1/2, 0],
        // [1/4, 1/4]]; H(robots) = ln 2, H(tasks) = H(3/4, 1/4), I = H(tasks) − ½·ln 2.
        let ln = math::ln;
        let h_tasks = -(0.75 * ln(0.75) + 0.25 * ln(0.25));
        let info = h_tasks - 0.5 * ln(2.0);
        let ln2 = ln(2.0);
        check(&[2, 0, 1, 1], 2, [info / h_tasks, info / ln2, info / (ln2 * h_tasks).sqrt()]);
    }

    #[test]
    fn specialisation_f_by_hand() {
        fn check(robots: &[(u64, u64)], expected: f64) {
            let f = specialisation_f(robots.iter().copied());
            assert!((f - expected).abs() < 1e-12, "{robots:?}: {f}, expected {expected}");
        }
        check(&[(10, 0), (4, 0)], 1.0);
        check(&[(10, 5)], 0.0);
        check(&[(4, 4)], -1.0);
        // A robot that never decided is left out.
        check(&[(10, 0), (0, 0), (10, 5)], 0.5);
        check(&[], 0.0);
    }
}
