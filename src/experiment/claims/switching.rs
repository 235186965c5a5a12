//! The claims about task switching under a changing demand: the main experiment (fig3, which
//! also checks steady foraging), the red-share sweep (fig7), and the settings that change how
//! often a robot switches: history length (fig8, fig9), weights (fig10) and vision period (fig11).

use super::numbers::{
    err_mean, err_vs, factor_margin, foraged_runs, phase_foraged_runs, pm, pm_p, ratio_text, share_error_stat, vs,
    vs_each,
};
use super::{
    Checks, FAR_MORE, Missing, Outcome, at_least, check, foraged, response, share_error, swept, swept_at_least,
    switches, variant,
};
use crate::experiment::summary::VariantSummary;

/// The swept value of a variant as the texts write it ("?" when it has none, which a swept
/// variant always has).
pub(super) fn point(v: &VariantSummary) -> String {
    v.sweep_value.as_ref().and_then(|x| x.as_f64()).map_or_else(|| "?".to_string(), |x| format!("{x}"))
}

pub(super) fn fig3(o: &Outcome<'_>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (ir, ratio) = variant(o, "Ratio")?;
    let steady = [h1, h2, ratio].iter().all(|v| {
        let per_phase: Vec<f64> = v.phases.iter().map(|p| p.foraged[0].mean + p.foraged[1].mean).collect();
        let mean = per_phase.iter().sum::<f64>() / per_phase.len() as f64;
        per_phase.iter().all(|&f| (f - mean).abs() <= 0.25 * mean)
    });
    let phase_rates = |idx: usize| {
        (0..o.summary.variants[idx].phases.len())
            .map(|k| pm_p(phase_foraged_runs(o, idx, k), 0))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    Ok(vec![
        check(
            steady,
            format!(
                "steady foraging: every phase's mean pucks within ±25 % of the method's mean over phases (History1 {}; History2 {}; Ratio {})",
                phase_rates(i1),
                phase_rates(i2),
                phase_rates(ir)
            ),
        ),
        check(
            foraged(h2) > foraged(h1) && foraged(h2) > foraged(ratio),
            format!(
                "History2 forages most: pucks {}",
                vs_each(foraged_runs(o, i2), &[("History1", foraged_runs(o, i1)), ("Ratio", foraged_runs(o, ir))], 1)
            ),
        ),
        check(
            switches(h2).mean < switches(h1).mean,
            format!("History2 switches less than History1: {}", vs(switches(h2), switches(h1))),
        ),
        check(
            at_least(switches(ratio), switches(h1), FAR_MORE),
            format!(
                "Ratio switches far more (≥ {FAR_MORE}×) than History1: {} vs {} ({})",
                pm(switches(ratio)),
                pm(switches(h1)),
                factor_margin("Ratio", switches(ratio), "History1", switches(h1), FAR_MORE)
            ),
        ),
    ])
}

pub(super) fn fig7(o: &Outcome<'_>) -> Checks {
    let h1 = swept_at_least(o, "History1", 1)?;
    let h2 = swept(o, "History2");
    let ratio = swept(o, "Ratio");
    // The policies are compared red share by red share, so their sweeps must pair up.
    for (base, points) in [("History2", &h2), ("Ratio", &ratio)] {
        if points.len() != h1.len() {
            return Err(Missing::Sweep { base: base.to_string(), found: points.len(), needed: h1.len() });
        }
    }
    let (mut forage_spread, mut wander_spread) = (0.0f64, 0.0f64);
    let (mut forage_at, mut wander_at) = (0, 0);
    let (mut h1_above_h2, mut ratio_far) = (0, 0);
    // Where History1 is closest to History2: the red share that decides the ordering check.
    let (mut closest, mut closest_gap) = (0, f64::MAX);
    for k in 0..h1.len() {
        let trio = [h1[k].1, h2[k].1, ratio[k].1];
        let f: Vec<f64> = trio.iter().map(|v| foraged(v)).collect();
        let w: Vec<f64> = trio.iter().map(|v| v.total.wandering_steps.mean).collect();
        let spread =
            |x: &[f64]| x.iter().cloned().fold(f64::MIN, f64::max) / x.iter().cloned().fold(f64::MAX, f64::min) - 1.0;
        if spread(&f) > forage_spread {
            forage_at = k;
        }
        if spread(&w) > wander_spread {
            wander_at = k;
        }
        forage_spread = forage_spread.max(spread(&f));
        wander_spread = wander_spread.max(spread(&w));
        h1_above_h2 += usize::from(switches(h1[k].1).mean > switches(h2[k].1).mean);
        ratio_far += usize::from(at_least(switches(ratio[k].1), switches(h1[k].1), FAR_MORE));
        let gap = switches(h1[k].1).mean - switches(h2[k].1).mean;
        if gap < closest_gap {
            (closest, closest_gap) = (k, gap);
        }
    }
    let n = h1.len();
    let ratios: Vec<String> =
        (0..n).map(|k| format!("{:.1}", switches(ratio[k].1).mean / switches(h1[k].1).mean.max(1e-9))).collect();
    let trio_text = |k: usize, stat: &dyn Fn(usize) -> crate::experiment::summary::Stat| {
        format!(
            "History1 {}, History2 {}, Ratio {}",
            pm_p(stat(h1[k].0), 0),
            pm_p(stat(h2[k].0), 0),
            pm_p(stat(ratio[k].0), 0)
        )
    };
    let wandering = |idx: usize| o.summary.variants[idx].total.wandering_steps;
    Ok(vec![
        check(
            forage_spread <= 0.1,
            format!(
                "foraged pucks about equal: largest spread between the methods' means (largest ÷ smallest − 1) {:.1} % (want ≤ 10 %), at red share {}: {}",
                100.0 * forage_spread,
                point(h1[forage_at].1),
                trio_text(forage_at, &|idx| foraged_runs(o, idx))
            ),
        ),
        check(
            wander_spread <= 0.1,
            format!(
                "wandering steps about equal: largest spread {:.1} % (want ≤ 10 %), at red share {}: {}",
                100.0 * wander_spread,
                point(h1[wander_at].1),
                trio_text(wander_at, &wandering)
            ),
        ),
        check(
            h1_above_h2 == n,
            format!(
                "History1 switches more than History2 at {h1_above_h2} of {n} red shares; closest at red share {}: {}",
                point(h1[closest].1),
                vs(switches(h1[closest].1), switches(h2[closest].1))
            ),
        ),
        check(
            ratio_far == n,
            format!(
                "Ratio switches ≥ {FAR_MORE}× History1 at {ratio_far} of {n} red shares (ratio of the mean switches, Ratio/History1: {})",
                ratios.join(", ")
            ),
        ),
    ])
}

pub(super) fn fig8(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    let mut t20 = Vec::new();
    for base in ["History1", "History2"] {
        let points = swept_at_least(o, base, 6)?;
        let errors: Vec<f64> = points.iter().map(|(_, v)| share_error(v)).collect();
        let sw: Vec<f64> = points.iter().map(|(_, v)| switches(v).mean).collect();
        let short = errors[..3].iter().sum::<f64>() / 3.0;
        let long = errors[errors.len() - 3..].iter().sum::<f64>() / 3.0;
        let error_stats: Vec<_> = points.iter().map(|&(idx, v)| share_error_stat(o, idx, share_error(v))).collect();
        let lengths =
            |range: &[(usize, &VariantSummary)]| range.iter().map(|(_, v)| point(v)).collect::<Vec<_>>().join(", ");
        checks.push(check(
            long < short,
            format!(
                "{base}: longer L more accurate: mean share error at the three longest L ({}) vs the three shortest ({}): {}",
                lengths(&points[points.len() - 3..]),
                lengths(&points[..3]),
                err_vs(err_mean(&error_stats[error_stats.len() - 3..]), err_mean(&error_stats[..3]))
            ),
        ));
        let decreasing = sw.windows(2).all(|w| w[1] <= w[0]);
        // The step between neighbouring lengths with the smallest fall decides the check.
        let tightest =
            (1..points.len()).min_by(|&a, &b| (sw[a - 1] - sw[a]).total_cmp(&(sw[b - 1] - sw[b]))).unwrap_or(1);
        checks.push(check(
            decreasing,
            format!(
                "{base}: fewer switches with longer L (L = {}): {}; smallest fall from L = {} to {}: {}",
                lengths(&points),
                points.iter().map(|(_, v)| pm_p(switches(v), 0)).collect::<Vec<_>>().join(" → "),
                point(points[tightest - 1].1),
                point(points[tightest].1),
                vs(switches(points[tightest - 1].1), switches(points[tightest].1))
            ),
        ));
        let l20 = points
            .iter()
            .find(|(_, v)| v.sweep_value.as_ref().and_then(|x| x.as_f64()) == Some(20.0))
            .ok_or_else(|| Missing::SweepPoint { base: base.to_string(), value: "L = 20".to_string() })?;
        t20.push(response(o, l20.0).0);
    }
    checks.push(check(
        t20[1] > t20[0],
        format!(
            "History2 converges more slowly at L = 20: {:.0} vs {:.0} steps (History1) to come within {} of a new demand, of the mean curve over runs",
            t20[1],
            t20[0],
            super::MATCH
        ),
    ));
    Ok(checks)
}

pub(super) fn fig9(o: &Outcome<'_>) -> Checks {
    let (_, h1_10) = variant(o, "History1 (10)")?;
    let (i1_20, h1_20) = variant(o, "History1 (20)")?;
    let (i2_10, h2_10) = variant(o, "History2 (10)")?;
    Ok(vec![
        check(
            switches(h2_10).mean < switches(h1_20).mean,
            format!("History2 (L=10) switches less than History1 (L=20): {}", vs(switches(h2_10), switches(h1_20))),
        ),
        check(
            share_error(h1_20) < share_error(h2_10),
            format!(
                "History1 (L=20) is more accurate than History2 (L=10): share error {}",
                err_vs(share_error_stat(o, i1_20, share_error(h1_20)), share_error_stat(o, i2_10, share_error(h2_10)))
            ),
        ),
        check(
            switches(h1_20).mean < switches(h1_10).mean,
            format!("History1 switches less with L=20 than L=10: {}", vs(switches(h1_20), switches(h1_10))),
        ),
    ])
}

pub(super) fn fig10(o: &Outcome<'_>) -> Checks {
    let (iu, uniform) = variant(o, "History1")?;
    let (inw, newest) = variant(o, "History1 newest")?;
    let (tu, _) = response(o, iu);
    let (tn, _) = response(o, inw);
    Ok(vec![
        check(
            tn < tu,
            format!(
                "newest-weighted responds faster: {tn:.0} vs {tu:.0} steps (uniform) to come within {} of a new demand, of the mean curve over runs",
                super::MATCH
            ),
        ),
        check(
            switches(newest).mean < switches(uniform).mean,
            format!("newest-weighted switches less: {}", vs(switches(newest), switches(uniform))),
        ),
    ])
}

pub(super) fn fig11(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    let mut spans = Vec::new();
    let mut span_texts = Vec::new();
    let mut periods = (String::new(), String::new());
    for base in ["History1", "History2", "Ratio"] {
        let points = swept_at_least(o, base, 2)?;
        let (first_v, last_v) = (points[0].1, points[points.len() - 1].1);
        let first = switches(first_v).mean;
        let last = switches(last_v).mean;
        periods = (point(first_v), point(last_v));
        checks.push(check(
            first > last,
            format!(
                "{base}: more switches with more frequent sensing: at period {} (the shortest) vs period {} (the longest) {}",
                periods.0,
                periods.1,
                vs(switches(first_v), switches(last_v))
            ),
        ));
        spans.push(first / last.max(1e-9));
        span_texts.push(format!("{} ({base})", ratio_text(switches(first_v), switches(last_v))));
    }
    checks.push(check(
        spans[0] < spans[2] && spans[1] < spans[2],
        format!(
            "threshold models more robust: mean switches fall by {} from period {} to period {} (want both threshold models' factors below Ratio's)",
            span_texts.join(", "),
            periods.0,
            periods.1
        ),
    ));
    Ok(checks)
}
