//! The claims that the threshold models keep working when the world or the robots change:
//! no puck regeneration (fig12), random thresholds (fig13, compared with fig3's even ones),
//! pucks as obstacles (fig15), and a pause on every switch (switch-cost).

use super::numbers::{err, factor_text, foraged_runs, pm, pm_p, vs_each};
use super::switching::point;
use super::{
    Checks, Estimate, FAR_MORE, Missing, Outcome, above, at_least, check, on_mean_curve, part, red_and_green,
    share_error_of, swept_at_least, switches, variant,
};

/// The lowest point of the first third of a curve, and where it lies.
fn early_low(curve: &[f64]) -> (usize, f64) {
    let third = curve.len() / 3;
    curve[..third.max(1)].iter().enumerate().fold((0, f64::MAX), |best, (i, &s)| if s < best.1 { (i, s) } else { best })
}

/// How far a curve rises after its early low, beyond that low.
fn rise_after_low(curve: &[f64]) -> f64 {
    let (at, low) = early_low(curve);
    curve[at..].iter().cloned().fold(f64::MIN, f64::max) - low
}

pub(super) fn fig12(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let (i1, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let mut both = Vec::new();
    for (name, v) in [("History1", h1), ("History2", h2), ("Ratio", ratio)] {
        for (colour, foraged) in [("red", v.total.foraged[0]), ("green", v.total.foraged[1])] {
            both.push(part(format!("{name}, {colour} pucks"), Estimate::mean(foraged)));
        }
    }
    let low = on_mean_curve(o, i1, |curve| early_low(curve).1);
    let rise = on_mean_curve(o, i1, rise_after_low);
    let low_at = early_low(&super::mean_share_curve(o, i1)).0;
    Ok(vec![
        check(
            format!(
                "both colours foraged by every method (mean above 0): History1 red {}, green {} pucks",
                pm(h1.total.foraged[0]),
                pm(h1.total.foraged[1])
            ),
            both,
        ),
        check(
            format!(
                "threshold models switch less: Ratio {}",
                vs_each(switches(ratio), &[("History1", switches(h1)), ("History2", switches(h2))], 1)
            ),
            vec![
                part("Ratio − History1", above(switches(ratio), switches(h1))),
                part("Ratio − History2", above(switches(ratio), switches(h2))),
            ],
        ),
        check(
            format!(
                "History1 drifts to green first (the red-robot share of the mean curve over runs falls to {:.2} by step {low_at}, want < 0.4 in the first third), then to red (rises to {:.2}, want 0.1 above that low)",
                low.value,
                low.value + rise.value
            ),
            vec![
                part("0.4 − the early low", Estimate::exact(0.4).minus(low)),
                part("the later rise − 0.1", rise.minus(Estimate::exact(0.1))),
            ],
        ),
    ])
}

/// fig13's claim compares random thresholds with fig3's even ones, so it needs fig3's outcome as
/// `reference`: without it a check of the claim would be dropped in silence.
pub(super) fn fig13(o: &Outcome<'_>, reference: Option<&Outcome<'_>>) -> Checks {
    let o = &red_and_green(o)?;
    let (i1, h1) = variant(o, "History1")?;
    let (i2, _) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let reference = &red_and_green(reference.ok_or(Missing::Reference("fig3"))?)?;
    let in_reference = |name: &str| {
        variant(reference, name).map_err(|_| Missing::ReferenceVariant { reference: "fig3", variant: name.to_string() })
    };
    let (j1, _) = in_reference("History1")?;
    let (j2, _) = in_reference("History2")?;
    let (e1, e2) = (share_error_of(o, i1), share_error_of(o, i2));
    let (f1, f2) = (share_error_of(reference, j1), share_error_of(reference, j2));
    Ok(vec![
        check(
            format!(
                "slightly less accurate than even thresholds: share errors {} / {} (History1 / History2) vs {} / {} in fig3 (want the sum above fig3's)",
                err(e1),
                err(e2),
                err(f1),
                err(f2)
            ),
            vec![part("the sum of share errors − fig3's", e1.plus(e2).minus(f1.plus(f2)))],
        ),
        check(
            format!(
                "switches far below Ratio's (Ratio ≥ {FAR_MORE}× History1): History1 {}, Ratio {} ({})",
                pm(switches(h1)),
                pm(switches(ratio)),
                factor_text(switches(ratio), switches(h1))
            ),
            vec![part(format!("Ratio − {FAR_MORE} × History1"), at_least(switches(ratio), switches(h1), FAR_MORE))],
        ),
    ])
}

pub(super) fn fig15(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let (e1, e2) = (share_error_of(o, i1), share_error_of(o, i2));
    Ok(vec![
        check(
            format!("only a slight mismatch: share errors {} (History1), {} (History2) (want < 0.1)", err(e1), err(e2)),
            vec![
                part("History1: 0.1 − share error", Estimate::exact(0.1).minus(e1)),
                part("History2: 0.1 − share error", Estimate::exact(0.1).minus(e2)),
            ],
        ),
        check(
            format!(
                "History2 switches least: {}",
                vs_each(switches(h2), &[("History1", switches(h1)), ("Ratio", switches(ratio))], 1)
            ),
            vec![
                part("History1 − History2", above(switches(h1), switches(h2))),
                part("Ratio − History2", above(switches(ratio), switches(h2))),
            ],
        ),
    ])
}

pub(super) fn switch_cost(o: &Outcome<'_>) -> Checks {
    let mut losses = Vec::new();
    for base in ["History1", "History2", "Ratio"] {
        let points = swept_at_least(o, base, 1)?;
        let ((i_first, first), (i_last, last)) = (points[0], points[points.len() - 1]);
        let (at_first, at_last) = (foraged_runs(o, i_first), foraged_runs(o, i_last));
        // The loss 1 − last ÷ first, a ratio of two means (the delta method's standard error).
        let loss = Estimate::exact(1.0).minus(Estimate::mean(at_last).ratio(Estimate::mean(at_first)));
        losses.push((base, loss, at_first, at_last, point(first), point(last)));
    }
    let (_, ratio_loss, ratio_first, ratio_last, _, _) = losses[2].clone();
    let mut checks = Vec::new();
    for (base, loss, at_first, at_last, from, to) in &losses[..2] {
        checks.push(check(
            format!(
                "{base} loses {:.1} % of its pucks from a {from}-step to a {to}-step pause ({} → {}) vs Ratio {:.1} % ({} → {}); pucks left at the longest pause: {}",
                100.0 * loss.value,
                pm_p(*at_first, 0),
                pm_p(*at_last, 0),
                100.0 * ratio_loss.value,
                pm_p(ratio_first, 0),
                pm_p(ratio_last, 0),
                vs_each(*at_last, &[("Ratio", ratio_last)], 0)
            ),
            vec![
                part(format!("Ratio's loss − {base}'s"), ratio_loss.minus(*loss)),
                part(format!("{base}'s pucks − Ratio's, at the longest pause"), above(*at_last, ratio_last)),
            ],
        ));
    }
    Ok(checks)
}
