//! How a check decides. Every check computes a *margin*: how far the measured numbers lie in
//! the direction the paper claims (positive: the claim's way), with its standard error. The
//! rule has three outcomes: the check **holds** when the margin exceeds twice its standard
//! error, **fails** when it lies below minus twice its standard error, and is **inconclusive**
//! in between, where the runs cannot tell the claim from its opposite. A check made of several
//! comparisons (at every red share, for both models) holds when every part holds, fails when
//! any part fails, and is inconclusive otherwise.
//!
//! Standard errors: a difference of means of independent runs carries Welch's, √(se_a² + se_b²);
//! a ratio of two means the delta method's; every other number (a share error, a time or an
//! excursion read off the mean curve, a pooled share, a spread over robots) the bootstrap's:
//! the number recomputed on `RESAMPLES` resamples of the runs, drawn with replacement from a
//! generator seeded by the experiment's seed and the variant, and the sd of those values. The
//! bootstrap serves numbers that are not smooth in the data (the first step a curve comes
//! within a band), where a jackknife's standard error can come out zero.

use crate::experiment::summary::Stat;
use crate::math;
use crate::rng::{self, Rng};

/// A margin decides a check when it lies this many standard errors from zero.
pub const DECIDING_SE: f64 = 2.0;
/// The bootstrap's resamples of the runs.
pub const RESAMPLES: usize = 1000;

/// A number with its standard error. As a check's margin, positive means the claim's way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The number.
    pub value: f64,
    /// Its standard error (0 for a number taken as exact, such as a claim's threshold).
    pub se: f64,
}

/// What a margin, or a whole check, says of its claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finding {
    /// The margin exceeds [`DECIDING_SE`] standard errors: the runs show the claim.
    Holds,
    /// The margin lies below minus [`DECIDING_SE`] standard errors: the runs show its opposite.
    Fails,
    /// In between: the runs cannot tell the claim from its opposite.
    Inconclusive,
}

impl Finding {
    /// The word a report writes for it: `holds`, `fails` or `inconclusive`.
    pub fn label(self) -> &'static str {
        match self {
            Finding::Holds => "holds",
            Finding::Fails => "fails",
            Finding::Inconclusive => "inconclusive",
        }
    }

    /// The mark a report puts before the check.
    pub fn mark(self) -> &'static str {
        match self {
            Finding::Holds => "✔",
            Finding::Fails => "✘",
            Finding::Inconclusive => "?",
        }
    }
}

impl Estimate {
    /// A number known exactly (a bound the claim sets).
    pub fn exact(value: f64) -> Estimate {
        Estimate { value, se: 0.0 }
    }

    /// The mean over runs, with its standard error.
    pub fn mean(s: Stat) -> Estimate {
        Estimate { value: s.mean, se: s.se }
    }

    /// `self − other` for independent estimates (Welch's standard error of a difference).
    pub fn minus(self, other: Estimate) -> Estimate {
        Estimate { value: self.value - other.value, se: math::hypot(self.se, other.se) }
    }

    /// `self + other` for independent estimates.
    pub fn plus(self, other: Estimate) -> Estimate {
        Estimate { value: self.value + other.value, se: math::hypot(self.se, other.se) }
    }

    /// `k × self`.
    pub fn times(self, k: f64) -> Estimate {
        Estimate { value: k * self.value, se: k.abs() * self.se }
    }

    /// `self ÷ other` for independent estimates, by the delta method: r·√((se_a/a)² + (se_b/b)²).
    /// A zero denominator is taken as 10⁻⁹, as the reports' ratios are.
    pub fn ratio(self, other: Estimate) -> Estimate {
        let r = self.value / other.value.max(1e-9);
        let rel = |e: Estimate| if e.value == 0.0 { 0.0 } else { e.se / e.value };
        Estimate { value: r, se: (r * math::hypot(rel(self), rel(other))).abs() }
    }

    /// How many standard errors the value lies from zero (±∞ for an exact non-zero value, 0
    /// for an exact zero).
    pub fn z(self) -> f64 {
        if self.se > 0.0 {
            self.value / self.se
        } else if self.value == 0.0 {
            0.0
        } else {
            self.value.signum() * f64::INFINITY
        }
    }

    /// The finding of this estimate as a margin.
    pub fn finding(self) -> Finding {
        let z = self.z();
        if z > DECIDING_SE {
            Finding::Holds
        } else if z < -DECIDING_SE {
            Finding::Fails
        } else {
            Finding::Inconclusive
        }
    }

    /// About how many runs per variant would decide this margin if the spread of the runs stayed
    /// as observed with `runs` runs (the standard error falls as 1/√runs): `None` for a margin of
    /// exactly zero, which no number of runs decides.
    pub fn runs_to_decide(self, runs: u64) -> Option<u64> {
        if self.value == 0.0 {
            return None;
        }
        let needed = runs as f64 * math::powi(DECIDING_SE * self.se / self.value.abs(), 2);
        Some((needed.ceil() as u64).max(runs + 1))
    }

    /// `value ± se`, with decimals enough for the standard error's second significant digit (or
    /// the value's third, when it is exact).
    pub fn text(self) -> String {
        let scale = if self.se > 0.0 { self.se } else { self.value.abs() / 10.0 };
        let decimals = if scale > 0.0 { (1.0 - math::log10(scale).floor()).clamp(0.0, 4.0) as usize } else { 0 };
        format!("{} ± {:.decimals$}", super::numbers::signed(self.value, decimals), self.se)
    }
}

/// The bootstrap estimate of `statistic`, a number computed from some of a variant's `n_runs`
/// runs (given as their indices, with repeats): its value on all the runs, and as standard
/// error the sd of its values on `RESAMPLES` resamples. The resamples are drawn from a stream
/// keyed by `seed` and `variant_idx` alone, so an estimate does not depend on which other
/// estimates a report makes, and the same runs always give the same standard error.
pub fn bootstrap(n_runs: usize, seed: u64, variant_idx: usize, statistic: impl Fn(&[usize]) -> f64) -> Estimate {
    let all: Vec<usize> = (0..n_runs).collect();
    let value = statistic(&all);
    if n_runs < 2 {
        return Estimate::exact(value);
    }
    let mut rng: Rng = rng::resampling(seed, variant_idx as u64);
    let mut picks = vec![0; n_runs];
    let values: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            for pick in picks.iter_mut() {
                *pick = rng::index(&mut rng, n_runs);
            }
            statistic(&picks)
        })
        .collect();
    Estimate { value, se: Stat::of(values).sd }
}

/// One comparison of a check, named for the report when the check has several.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// What is compared (`History1 − History2`, `red share 0.3: …`); empty for a check's only
    /// comparison.
    pub what: String,
    /// The comparison's margin, positive the claim's way.
    pub margin: Estimate,
}

/// The finding of several parts taken together: holds when every part holds, fails when any
/// fails, inconclusive otherwise.
pub fn all_of(parts: &[Part]) -> Finding {
    if parts.iter().any(|p| p.margin.finding() == Finding::Fails) {
        Finding::Fails
    } else if parts.iter().all(|p| p.margin.finding() == Finding::Holds) {
        Finding::Holds
    } else {
        Finding::Inconclusive
    }
}

/// The part that decides: the one fewest standard errors on the claim's side (for a check that
/// holds, its tightest part; that fails, its worst; that is inconclusive, its weakest).
pub fn deciding(parts: &[Part]) -> Option<&Part> {
    parts.iter().min_by(|a, b| a.margin.z().total_cmp(&b.margin.z()))
}

/// About how many runs per variant would decide every undecided part (the most any of them
/// needs), or `None` when one of them has a margin of exactly zero.
pub fn runs_to_decide(parts: &[Part], runs: u64) -> Option<u64> {
    parts
        .iter()
        .filter(|p| p.margin.finding() == Finding::Inconclusive)
        .map(|p| p.margin.runs_to_decide(runs))
        .try_fold(0, |most, needed| needed.map(|n| most.max(n)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(value: f64, se: f64) -> Estimate {
        Estimate { value, se }
    }

    fn part(value: f64, se: f64) -> Part {
        Part { what: String::new(), margin: e(value, se) }
    }

    #[test]
    fn a_margin_decides_beyond_two_standard_errors() {
        let check = |margin: Estimate, want: Finding| assert_eq!(margin.finding(), want, "{margin:?}");
        check(e(0.021, 0.01), Finding::Holds);
        check(e(0.019, 0.01), Finding::Inconclusive);
        check(e(-0.019, 0.01), Finding::Inconclusive);
        check(e(-0.021, 0.01), Finding::Fails);
        // The two cases the rule was made for: −0.001 ± 0.005 and 0.001 ± 0.003 decide nothing.
        check(e(-0.001, 0.005), Finding::Inconclusive);
        check(e(0.001, 0.003), Finding::Inconclusive);
        check(e(1.0, 0.0), Finding::Holds);
        check(e(-1.0, 0.0), Finding::Fails);
        check(e(0.0, 0.0), Finding::Inconclusive);
    }

    #[test]
    fn parts_hold_together_and_fail_alone() {
        let check = |parts: &[Part], want: Finding| assert_eq!(all_of(parts), want, "{parts:?}");
        check(&[part(3.0, 1.0), part(5.0, 1.0)], Finding::Holds);
        check(&[part(3.0, 1.0), part(1.0, 1.0)], Finding::Inconclusive);
        check(&[part(3.0, 1.0), part(1.0, 1.0), part(-3.0, 1.0)], Finding::Fails);
        assert_eq!(deciding(&[part(3.0, 1.0), part(1.0, 1.0), part(8.0, 1.0)]).unwrap().margin, e(1.0, 1.0));
    }

    /// The standard error falls as 1/√runs, so a margin of 1 ± 1 at 20 runs needs 4× the runs
    /// to reach 2 standard errors; the undecided part needing most decides a check's count.
    #[test]
    fn runs_to_decide_scale_with_the_spread() {
        assert_eq!(e(1.0, 1.0).runs_to_decide(20), Some(80));
        assert_eq!(e(-0.001, 0.005).runs_to_decide(20), Some(2000));
        assert_eq!(e(0.0, 0.1).runs_to_decide(20), None);
        assert_eq!(e(1.9, 1.0).runs_to_decide(20), Some(23));
        assert_eq!(runs_to_decide(&[part(1.0, 1.0), part(5.0, 1.0), part(1.0, 0.5)], 20), Some(80));
        assert_eq!(runs_to_decide(&[part(1.0, 1.0), part(0.0, 1.0)], 20), None);
    }

    #[test]
    fn arithmetic_carries_the_standard_errors() {
        let d = e(3.0, 0.3).minus(e(1.0, 0.4));
        assert!((d.value - 2.0).abs() < 1e-12 && (d.se - 0.5).abs() < 1e-12);
        assert_eq!(e(2.0, 0.5).times(-3.0), e(-6.0, 1.5));
        let r = e(4.0, 0.4).ratio(e(2.0, 0.2));
        assert!((r.value - 2.0).abs() < 1e-12 && (r.se - 2.0 * 0.02f64.sqrt()).abs() < 1e-12);
        assert_eq!(e(83.6, 2.8).text(), "83.6 ± 2.8");
        assert_eq!(e(-0.0012, 0.005).text(), "−0.0012 ± 0.0050");
        assert_eq!(e(370.0, 12.0).text(), "370 ± 12");
    }

    /// The bootstrap's standard error of a mean approaches the mean's own (sd/√n, up to the
    /// factor √((n−1)/n) of a resample's plug-in sd), and is the same on every call.
    #[test]
    fn the_bootstrap_of_a_mean_gives_the_standard_error_of_the_mean() {
        let values: Vec<f64> = (0..20).map(|k| f64::from(k * k % 7)).collect();
        let mean = |picks: &[usize]| picks.iter().map(|&k| values[k]).sum::<f64>() / picks.len() as f64;
        let boot = bootstrap(values.len(), 1, 0, mean);
        let stat = Stat::of(values.iter().copied());
        let plug_in = stat.se * (19.0f64 / 20.0).sqrt();
        assert!((boot.value - stat.mean).abs() < 1e-12);
        // With 1000 resamples the standard error itself is known to about 1/√2000 ≈ 2 %.
        assert!((boot.se / plug_in - 1.0).abs() < 0.08, "bootstrap {} vs {plug_in}", boot.se);
        assert_eq!(boot, bootstrap(values.len(), 1, 0, mean));
        assert_ne!(boot, bootstrap(values.len(), 1, 1, mean));
    }
}
