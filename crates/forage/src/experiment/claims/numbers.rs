//! How the checks write their numbers, and the per-run measures behind them. A mean over runs
//! is always written with its sd over runs; a comparison of two means adds their difference
//! and its standard error, so that a reader sees how many standard errors a verdict rests on.
//! What decides a check is its margin (`margin`); these are the words around it.

use super::{Estimate, Outcome, RedGreen};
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

/// For a check that one mean is at least some factor times another: the ratio of the means
/// (the check's margin, `more − factor × less`, is written beside it by the report).
pub(super) fn factor_text(more: Stat, less: Stat) -> String {
    format!("ratio of the means {:.1}×", more.mean / less.mean.max(1e-9))
}

/// "r× ± se se": the ratio of two means from independent runs with its standard error by the
/// delta method, r·√((se_a/a)² + (se_b/b)²).
pub(super) fn ratio_text(a: Stat, b: Stat) -> String {
    let r = a.mean / b.mean.max(1e-9);
    let rel = |s: Stat| if s.mean == 0.0 { 0.0 } else { s.se / s.mean };
    format!("{r:.1}× ± {:.1} se", r * crate::math::hypot(rel(a), rel(b)))
}

/// Pucks foraged (of every task) in each run of variant `idx`, over runs.
pub(super) fn foraged_runs(o: &Outcome<'_>, idx: usize) -> Stat {
    Stat::of(o.results[idx].iter().map(|r| r.last().foraged_total() as f64))
}

/// Pucks foraged (of every task) within phase `k` of variant `idx`, in each run.
pub(super) fn phase_foraged_values(o: &Outcome<'_>, idx: usize, k: usize) -> Vec<f64> {
    let (start, end) = o.scenario.variants[idx].phase_bounds()[k];
    o.results[idx]
        .iter()
        .map(|r| (r.steps[end as usize].foraged_total() - r.steps[start as usize].foraged_total()) as f64)
        .collect()
}

/// Pucks foraged (of every task) within phase `k` of variant `idx`, over runs.
pub(super) fn phase_foraged_runs(o: &Outcome<'_>, idx: usize, k: usize) -> Stat {
    Stat::of(phase_foraged_values(o, idx, k))
}

/// The red-robot share (of the phase's second half) and the red puck share (of the whole
/// phase) of every phase of every run of variant `idx`, computed as the summary computes them.
pub(super) fn run_shares(o: &RedGreen<'_, '_>, idx: usize) -> Vec<Vec<(f64, f64)>> {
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

/// A share error as the reports write it: "e ± se se" (of the mean shares, its standard error
/// the bootstrap's).
pub(super) fn err(e: Estimate) -> String {
    format!("{:.3} ± {:.3} se", e.value, e.se)
}

/// "a ± se vs b ± se (difference d ± se se)" of two share errors.
pub(super) fn err_vs(a: Estimate, b: Estimate) -> String {
    let d = a.minus(b);
    format!("{} vs {} (difference {} ± {:.3} se)", err(a), err(b), signed(d.value, 3), d.se)
}

/// The mean of several share errors (fig8's three longest and three shortest histories), with
/// the se of a mean of independent estimates.
pub(super) fn err_mean(errors: &[Estimate]) -> Estimate {
    let k = errors.len().max(1) as f64;
    let value = errors.iter().map(|e| e.value).sum::<f64>() / k;
    let se = errors.iter().map(|e| e.se * e.se).sum::<f64>().sqrt() / k;
    Estimate { value, se }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_carry_welch_standard_errors_and_a_true_minus() {
        let a = Stat::from_moments(45.5, 7.2, 20);
        let b = Stat::from_moments(129.1, 10.4, 20);
        let se = (7.2 * 7.2 / 20.0 + 10.4 * 10.4 / 20.0f64).sqrt();
        assert!((welch_se(a, b) - se).abs() < 1e-12);
        assert_eq!(vs(a, b), "45.5 ± 7.2 vs 129.1 ± 10.4 (difference −83.6 ± 2.8 se)");
        assert_eq!(signed(-0.04, 1), "0.0");
        assert_eq!(signed(2.0, 1), "2.0");
    }
}
