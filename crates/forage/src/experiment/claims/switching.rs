//! The claims about task switching under a changing demand: the main experiment (fig3, which
//! also checks steady foraging), the red-share sweep (fig7), and the settings that change how
//! often a robot switches: history length (fig8, fig9), weights (fig10) and vision period (fig11).

use super::numbers::{
    err_mean, err_vs, factor_text, foraged_runs, phase_foraged_runs, phase_foraged_values, pm, pm_p, ratio_text, vs,
    vs_each,
};
use super::{
    Checks, Estimate, FAR_MORE, MATCH, Missing, Outcome, above, at_least, check, convergence_time, only, part,
    red_and_green, share_error_of, swept, swept_at_least, switches, variant,
};
use crate::experiment::summary::{Stat, VariantSummary};

/// The swept value of a variant as the texts write it ("?" when it has none, which a swept
/// variant always has).
pub(super) fn point(v: &VariantSummary) -> String {
    v.sweep_value.as_ref().and_then(|x| x.as_f64()).map_or_else(|| "?".to_string(), |x| format!("{x}"))
}

/// "Steady" for variant `idx`, one comparison per phase: the phase's mean pucks lie within ±25 %
/// of the mean over phases. Each run's phase-minus-mean is a linear function of that run's
/// pucks, so the margin 0.25 × mean − |phase − mean| is a mean over runs of per-run values (the
/// sign of the phase's mean deviation taken as given), with the standard error of a mean.
fn steady_parts(o: &Outcome<'_>, idx: usize, name: &str) -> Vec<super::Part> {
    let phases = o.summary.variants[idx].phases.len();
    let per_phase: Vec<Vec<f64>> = (0..phases).map(|k| phase_foraged_values(o, idx, k)).collect();
    let n_runs = per_phase.first().map_or(0, Vec::len);
    let run_mean = |r: usize| per_phase.iter().map(|p| p[r]).sum::<f64>() / phases as f64;
    (0..phases)
        .map(|k| {
            let deviation = Stat::of((0..n_runs).map(|r| per_phase[k][r] - run_mean(r))).mean;
            let sign = if deviation < 0.0 { -1.0 } else { 1.0 };
            let margin = Stat::of((0..n_runs).map(|r| 0.25 * run_mean(r) - sign * (per_phase[k][r] - run_mean(r))));
            part(format!("{name} phase {}", k + 1), Estimate::mean(margin))
        })
        .collect()
}

pub(super) fn fig3(o: &Outcome<'_>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (ir, ratio) = variant(o, "Ratio")?;
    let phase_rates = |idx: usize| {
        (0..o.summary.variants[idx].phases.len())
            .map(|k| pm_p(phase_foraged_runs(o, idx, k), 0))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let steady: Vec<_> = [(i1, "History1"), (i2, "History2"), (ir, "Ratio")]
        .iter()
        .flat_map(|&(idx, name)| steady_parts(o, idx, name))
        .collect();
    let (f1, f2, fr) = (foraged_runs(o, i1), foraged_runs(o, i2), foraged_runs(o, ir));
    Ok(vec![
        check(
            format!(
                "steady foraging: every phase's mean pucks within ±25 % of the method's mean over phases (History1 {}; History2 {}; Ratio {})",
                phase_rates(i1),
                phase_rates(i2),
                phase_rates(ir)
            ),
            steady,
        ),
        check(
            format!("History2 forages most: pucks {}", vs_each(f2, &[("History1", f1), ("Ratio", fr)], 1)),
            vec![part("History2 − History1", above(f2, f1)), part("History2 − Ratio", above(f2, fr))],
        ),
        check(
            format!("History2 switches less than History1: {}", vs(switches(h2), switches(h1))),
            vec![part("History1 − History2", above(switches(h1), switches(h2)))],
        ),
        check(
            format!(
                "Ratio switches far more (≥ {FAR_MORE}×) than History1: {} vs {} ({})",
                pm(switches(ratio)),
                pm(switches(h1)),
                factor_text(switches(ratio), switches(h1))
            ),
            vec![part(format!("Ratio − {FAR_MORE} × History1"), at_least(switches(ratio), switches(h1), FAR_MORE))],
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
    let names = ["History1", "History2", "Ratio"];
    let wandering = |idx: usize| o.summary.variants[idx].total.wandering_steps;
    let (mut forage_spread, mut wander_spread) = (0.0f64, 0.0f64);
    let (mut forage_at, mut wander_at) = (0, 0);
    let (mut forage_parts, mut wander_parts, mut order_parts, mut far_parts) = (vec![], vec![], vec![], vec![]);
    for k in 0..h1.len() {
        let trio = [h1[k], h2[k], ratio[k]];
        let at = point(h1[k].1);
        let f: Vec<Stat> = trio.iter().map(|&(idx, _)| foraged_runs(o, idx)).collect();
        let w: Vec<Stat> = trio.iter().map(|&(idx, _)| wandering(idx)).collect();
        let spread = |x: &[Stat]| {
            x.iter().map(|s| s.mean).fold(f64::MIN, f64::max) / x.iter().map(|s| s.mean).fold(f64::MAX, f64::min) - 1.0
        };
        if spread(&f) > forage_spread {
            (forage_at, forage_spread) = (k, spread(&f));
        }
        if spread(&w) > wander_spread {
            (wander_at, wander_spread) = (k, spread(&w));
        }
        // "At most 10 % apart" is "each method at most 1.1 × every other", one comparison per
        // ordered pair.
        for i in 0..3 {
            for j in (0..3).filter(|&j| j != i) {
                let what = format!("red share {at}: 1.1 × {} − {}", names[j], names[i]);
                let within = |x: &[Stat]| Estimate::mean(x[j]).times(1.1).minus(Estimate::mean(x[i]));
                forage_parts.push(part(what.clone(), within(&f)));
                wander_parts.push(part(what, within(&w)));
            }
        }
        let (s1, s2, sr) = (switches(h1[k].1), switches(h2[k].1), switches(ratio[k].1));
        order_parts.push(part(format!("red share {at}: History1 − History2"), above(s1, s2)));
        far_parts.push(part(format!("red share {at}: Ratio − {FAR_MORE} × History1"), at_least(sr, s1, FAR_MORE)));
    }
    let n = h1.len();
    let ratios: Vec<String> =
        (0..n).map(|k| format!("{:.1}", switches(ratio[k].1).mean / switches(h1[k].1).mean.max(1e-9))).collect();
    let trio_text = |k: usize, stat: &dyn Fn(usize) -> Stat| {
        format!(
            "History1 {}, History2 {}, Ratio {}",
            pm_p(stat(h1[k].0), 0),
            pm_p(stat(h2[k].0), 0),
            pm_p(stat(ratio[k].0), 0)
        )
    };
    let h1_above_h2 = (0..n).filter(|&k| switches(h1[k].1).mean > switches(h2[k].1).mean).count();
    let closest = (0..n)
        .min_by(|&a, &b| {
            let gap = |k: usize| switches(h1[k].1).mean - switches(h2[k].1).mean;
            gap(a).total_cmp(&gap(b))
        })
        .unwrap_or(0);
    Ok(vec![
        check(
            format!(
                "foraged pucks about equal: largest spread between the methods' means (largest ÷ smallest − 1) {:.1} % (want ≤ 10 %), at red share {}: {}",
                100.0 * forage_spread,
                point(h1[forage_at].1),
                trio_text(forage_at, &|idx| foraged_runs(o, idx))
            ),
            forage_parts,
        ),
        check(
            format!(
                "wandering steps about equal: largest spread {:.1} % (want ≤ 10 %), at red share {}: {}",
                100.0 * wander_spread,
                point(h1[wander_at].1),
                trio_text(wander_at, &wandering)
            ),
            wander_parts,
        ),
        check(
            format!(
                "History1 switches more than History2 at {h1_above_h2} of {n} red shares (of the means); closest at red share {}: {}",
                point(h1[closest].1),
                vs(switches(h1[closest].1), switches(h2[closest].1))
            ),
            order_parts,
        ),
        check(
            format!(
                "Ratio switches ≥ {FAR_MORE}× History1 at every red share (ratio of the mean switches, Ratio/History1: {})",
                ratios.join(", ")
            ),
            far_parts,
        ),
    ])
}

pub(super) fn fig8(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let mut checks = Vec::new();
    let mut t20 = Vec::new();
    for base in ["History1", "History2"] {
        let points = swept_at_least(o, base, 6)?;
        let errors: Vec<Estimate> = points.iter().map(|&(idx, _)| share_error_of(o, idx)).collect();
        let (long, short) = (err_mean(&errors[errors.len() - 3..]), err_mean(&errors[..3]));
        let lengths =
            |range: &[(usize, &VariantSummary)]| range.iter().map(|(_, v)| point(v)).collect::<Vec<_>>().join(", ");
        checks.push(check(
            format!(
                "{base}: longer L more accurate: mean share error at the three longest L ({}) vs the three shortest ({}): {}",
                lengths(&points[points.len() - 3..]),
                lengths(&points[..3]),
                err_vs(long, short)
            ),
            only(short.minus(long)),
        ));
        let falls: Vec<_> = points
            .windows(2)
            .map(|w| {
                part(format!("L = {} → {}", point(w[0].1), point(w[1].1)), above(switches(w[0].1), switches(w[1].1)))
            })
            .collect();
        // The step between neighbouring lengths with the smallest fall, in standard errors.
        let tightest = (1..points.len()).min_by(|&a, &b| falls[a - 1].margin.z().total_cmp(&falls[b - 1].margin.z()));
        let tightest = tightest.unwrap_or(1);
        checks.push(check(
            format!(
                "{base}: fewer switches with longer L (L = {}): {}; tightest fall from L = {} to {}: {}",
                lengths(&points),
                points.iter().map(|(_, v)| pm_p(switches(v), 0)).collect::<Vec<_>>().join(" → "),
                point(points[tightest - 1].1),
                point(points[tightest].1),
                vs(switches(points[tightest - 1].1), switches(points[tightest].1))
            ),
            falls,
        ));
        let l20 = points
            .iter()
            .find(|(_, v)| v.sweep_value.as_ref().and_then(|x| x.as_f64()) == Some(20.0))
            .ok_or_else(|| Missing::SweepPoint { base: base.to_string(), value: "L = 20".to_string() })?;
        t20.push(convergence_time(o, l20.0));
    }
    checks.push(check(
        format!(
            "History2 converges more slowly at L = 20: {:.0} vs {:.0} steps (History1) to come within {MATCH} of a new demand, of the mean curve over runs",
            t20[1].value, t20[0].value,
        ),
        vec![part("History2 − History1, steps", t20[1].minus(t20[0]))],
    ));
    Ok(checks)
}

pub(super) fn fig9(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let (_, h1_10) = variant(o, "History1 (10)")?;
    let (i1_20, h1_20) = variant(o, "History1 (20)")?;
    let (i2_10, h2_10) = variant(o, "History2 (10)")?;
    let (e1_20, e2_10) = (share_error_of(o, i1_20), share_error_of(o, i2_10));
    Ok(vec![
        check(
            format!("History2 (L=10) switches less than History1 (L=20): {}", vs(switches(h2_10), switches(h1_20))),
            vec![part("History1 (20) − History2 (10)", above(switches(h1_20), switches(h2_10)))],
        ),
        check(
            format!("History1 (L=20) is more accurate than History2 (L=10): share error {}", err_vs(e1_20, e2_10)),
            vec![part("History2 (10) − History1 (20)", e2_10.minus(e1_20))],
        ),
        check(
            format!("History1 switches less with L=20 than L=10: {}", vs(switches(h1_20), switches(h1_10))),
            vec![part("History1 (10) − History1 (20)", above(switches(h1_10), switches(h1_20)))],
        ),
    ])
}

pub(super) fn fig10(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let (iu, uniform) = variant(o, "History1")?;
    let (inw, newest) = variant(o, "History1 newest")?;
    let (tu, tn) = (convergence_time(o, iu), convergence_time(o, inw));
    Ok(vec![
        check(
            format!(
                "newest-weighted responds faster: {:.0} vs {:.0} steps (uniform) to come within {MATCH} of a new demand, of the mean curve over runs",
                tn.value, tu.value
            ),
            vec![part("uniform − newest, steps", tu.minus(tn))],
        ),
        check(
            format!("newest-weighted switches less: {}", vs(switches(newest), switches(uniform))),
            vec![part("uniform − newest", above(switches(uniform), switches(newest)))],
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
        periods = (point(first_v), point(last_v));
        checks.push(check(
            format!(
                "{base}: more switches with more frequent sensing: at period {} (the shortest) vs period {} (the longest) {}",
                periods.0,
                periods.1,
                vs(switches(first_v), switches(last_v))
            ),
            vec![part(
                format!("period {} − period {}", periods.0, periods.1),
                above(switches(first_v), switches(last_v)),
            )],
        ));
        spans.push(Estimate::mean(switches(first_v)).ratio(Estimate::mean(switches(last_v))));
        span_texts.push(format!("{} ({base})", ratio_text(switches(first_v), switches(last_v))));
    }
    checks.push(check(
        format!(
            "threshold models more robust: mean switches fall by {} from period {} to period {} (want both threshold models' factors below Ratio's)",
            span_texts.join(", "),
            periods.0,
            periods.1
        ),
        vec![
            part("Ratio's factor − History1's", spans[2].minus(spans[0])),
            part("Ratio's factor − History2's", spans[2].minus(spans[1])),
        ],
    ));
    Ok(checks)
}
