//! How the checks write their numbers, and the per-run measures behind them. A mean over runs
//! is always written with its sd over runs; a comparison of two means adds their difference
//! and its standard error, so that a reader sees how many standard errors a verdict rests on.
//! None of this decides a verdict: the checks' conditions compare the means exactly as before.

use super::Outcome;
use crate::experiment::summary::{Stat, phase_shares};

/// `mean ± sd` with `prec` decimals.
pub(super) fn pm_p(s: Stat, prec: usize) -> String {
    format!("{:.prec$} ± {:.prec$}", s.mean, s.sd)
}

/// `mean ± sd` with one decimal: the counts (pucks, switches).
pub(super) fn pm(s: Stat) -> String {
    pm_p(s, 1)
}

/// `x` with `prec` decimals and a true minus sign; a value that rounds to zero has no sign, so
/// that "−0.0" never appears.
pub(super) fn signed(x: f64, prec: usize) -> String {
    let text = format!("{x:.prec$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().any(|c| c.is_ascii_digit() && c != '0') => format!("−{rest}"),
        Some(rest) => rest.to_string(),
        None => text,
    }
}

/// The standard error of the difference of two means from independent runs (Welch's):
/// √(sd_a²/n_a + sd_b²/n_b), which is √(se_a² + se_b²).
pub(super) fn welch_se(a: Stat, b: Stat) -> f64 {
    (a.se * a.se + b.se * b.se).sqrt()
}

/// "difference d ± se se" of `a − b`, with `prec` decimals.
pub(super) fn diff_p(a: Stat, b: Stat, prec: usize) -> String {
    format!("difference {} ± {:.prec$} se", signed(a.mean - b.mean, prec), welch_se(a, b))
}

/// "a ± sd vs b ± sd (difference d ± se se)", with `prec` decimals.
pub(super) fn vs_p(a: Stat, b: Stat, prec: usize) -> String {
    format!("{} vs {} ({})", pm_p(a, prec), pm_p(b, prec), diff_p(a, b, prec))
}

/// "a ± sd vs B b ± sd (difference d ± se se), C c ± sd (…)": one mean against several, with
/// `prec` decimals.
pub(super) fn vs_each(a: Stat, others: &[(&str, Stat)], prec: usize) -> String {
    let rest: Vec<String> =
        others.iter().map(|(name, b)| format!("{name} {} ({})", pm_p(*b, prec), diff_p(a, *b, prec))).collect();
    format!("{} vs {}", pm_p(a, prec), rest.join(", "))
}

/// [`vs_p`] with one decimal: the counts.
pub(super) fn vs(a: Stat, b: Stat) -> String {
    vs_p(a, b, 1)
}

/// For a check that `more` is at least `factor` times `less`: the ratio of the means, and the
/// margin `more − factor × less` with its standard error (the check asks the margin to be ≥ 0).
pub(super) fn factor_margin(more_name: &str, more: Stat, less_name: &str, less: Stat, factor: f64) -> String {
    let scaled = Stat { mean: factor * less.mean, sd: factor * less.sd, se: factor * less.se, ci95: None };
    format!(
        "ratio of the means {:.1}×; margin {more_name} − {factor} × {less_name} = {} ± {:.1} se",
        more.mean / less.mean.max(1e-9),
        signed(more.mean - scaled.mean, 1),
        welch_se(more, scaled)
    )
}

/// "r× ± se se": the ratio of two means from independent runs with its standard error by the
/// delta method, r·√((se_a/a)² + (se_b/b)²).
pub(super) fn ratio_text(a: Stat, b: Stat) -> String {
    let r = a.mean / b.mean.max(1e-9);
    let rel = |s: Stat| if s.mean == 0.0 { 0.0 } else { s.se / s.mean };
    format!("{r:.1}× ± {:.1} se", r * (rel(a).powi(2) + rel(b).powi(2)).sqrt())
}

/// Pucks foraged (both colours) in each run of variant `idx`, over runs.
pub(super) fn foraged_runs(o: &Outcome<'_>, idx: usize) -> Stat {
    Stat::of(o.results[idx].iter().map(|r| r.last().foraged_total() as f64))
}

/// Pucks foraged (both colours) within phase `k` of variant `idx`, over runs.
pub(super) fn phase_foraged_runs(o: &Outcome<'_>, idx: usize, k: usize) -> Stat {
    let (start, end) = o.scenario.variants[idx].phase_bounds()[k];
    Stat::of(
        o.results[idx]
            .iter()
            .map(|r| (r.steps[end as usize].foraged_total() - r.steps[start as usize].foraged_total()) as f64),
    )
}

/// The red-robot share (of the phase's second half) and the red puck share (of the whole
/// phase) of every phase of every run of variant `idx`, computed as the summary computes them.
pub(super) fn run_shares(o: &Outcome<'_>, idx: usize) -> Vec<Vec<(f64, f64)>> {
    let variant = &o.scenario.variants[idx];
    let bounds = variant.phase_bounds();
    o.results[idx]
        .iter()
        .map(|run| {
            bounds
                .iter()
                .map(|&(start, end)| {
                    let shares = phase_shares(&run.steps, variant.world.robots, variant.n_tasks(), start, end);
                    (shares.red_robot(), shares.red_puck())
                })
                .collect()
        })
        .collect()
}

/// The share error of variant `idx` as the checks compare it, [`super::share_error`] of the
/// mean shares over runs, with its jackknife standard error: the error is recomputed from the
/// mean shares of the runs but one, for each run left out in turn, and the spread of those
/// values gives the se. The error is a function of means, not a mean over runs, so it has no
/// sd over runs; the jackknife is deterministic, so the report stays the same for the same runs.
pub(super) fn share_error_stat(o: &Outcome<'_>, idx: usize, error_of_means: f64) -> Stat {
    let shares = run_shares(o, idx);
    let n = shares.len();
    if n < 2 {
        return Stat { mean: error_of_means, sd: 0.0, se: 0.0, ci95: None };
    }
    let phases = shares[0].len();
    let sum = |p: usize| shares.iter().fold((0.0, 0.0), |(r, q), run| (r + run[p].0, q + run[p].1));
    let sums: Vec<(f64, f64)> = (0..phases).map(sum).collect();
    let left_out: Vec<f64> = shares
        .iter()
        .map(|run| {
            let m = (n - 1) as f64;
            let total: f64 = (0..phases).map(|p| ((sums[p].0 - run[p].0) / m - (sums[p].1 - run[p].1) / m).abs()).sum();
            total / phases.max(1) as f64
        })
        .collect();
    let centre = left_out.iter().sum::<f64>() / n as f64;
    let se = ((n - 1) as f64 / n as f64 * left_out.iter().map(|x| (x - centre).powi(2)).sum::<f64>()).sqrt();
    Stat { mean: error_of_means, sd: se * (n as f64).sqrt(), se, ci95: None }
}

/// A share error as the reports write it: "e ± se se" (of the mean shares; see
/// [`share_error_stat`]).
pub(super) fn err(s: Stat) -> String {
    format!("{:.3} ± {:.3} se", s.mean, s.se)
}

/// "a ± se vs b ± se (difference d ± se se)" of two share errors.
pub(super) fn err_vs(a: Stat, b: Stat) -> String {
    format!("{} vs {} ({})", err(a), err(b), diff_p(a, b, 3))
}

/// The mean of several share errors (fig8's three longest and three shortest histories), with
/// the se of a mean of independent estimates.
pub(super) fn err_mean(errors: &[Stat]) -> Stat {
    let k = errors.len().max(1) as f64;
    let mean = errors.iter().map(|e| e.mean).sum::<f64>() / k;
    let se = errors.iter().map(|e| e.se * e.se).sum::<f64>().sqrt() / k;
    Stat { mean, sd: 0.0, se, ci95: None }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_carry_welch_standard_errors_and_a_true_minus() {
        let a = Stat::from_moments(45.5, 7.2, 20);
        let b = Stat::from_moments(129.1, 10.4, 20);
        let se = (7.2f64.powi(2) / 20.0 + 10.4f64.powi(2) / 20.0).sqrt();
        assert!((welch_se(a, b) - se).abs() < 1e-12);
        assert_eq!(vs(a, b), "45.5 ± 7.2 vs 129.1 ± 10.4 (difference −83.6 ± 2.8 se)");
        assert_eq!(signed(-0.04, 1), "0.0");
        assert_eq!(signed(2.0, 1), "2.0");
    }
}
