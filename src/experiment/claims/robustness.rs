//! The claims that the threshold models keep working when the world or the robots change:
//! no puck regeneration (fig12), random thresholds (fig13, compared with fig3's even ones),
//! pucks as obstacles (fig15), and a pause on every switch (switch-cost).

use super::numbers::{err, factor_margin, foraged_runs, pm, pm_p, share_error_stat, vs_each};
use super::switching::point;
use super::{
    Checks, FAR_MORE, Missing, Outcome, at_least, check, foraged, mean_share_curve, share_error, swept_at_least,
    switches, variant,
};

pub(super) fn fig12(o: &Outcome<'_>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let both = [h1, h2, ratio].iter().all(|v| v.total.foraged[0].mean > 0.0 && v.total.foraged[1].mean > 0.0);
    let curve = mean_share_curve(o, i1);
    let third = curve.len() / 3;
    let (min_idx, min) = curve[..third.max(1)]
        .iter()
        .enumerate()
        .fold((0, f64::MAX), |best, (i, &s)| if s < best.1 { (i, s) } else { best });
    let later_max = curve[min_idx..].iter().cloned().fold(f64::MIN, f64::max);
    Ok(vec![
        check(
            both,
            format!(
                "both colours foraged by every method (mean above 0): History1 red {}, green {} pucks",
                pm(h1.total.foraged[0]),
                pm(h1.total.foraged[1])
            ),
        ),
        check(
            switches(h1).mean < switches(ratio).mean && switches(h2).mean < switches(ratio).mean,
            format!(
                "threshold models switch less: Ratio {}",
                vs_each(switches(ratio), &[("History1", switches(h1)), ("History2", switches(h2))], 1)
            ),
        ),
        check(
            min < 0.4 && later_max > min + 0.1,
            format!(
                "History1 drifts to green first (the red-robot share of the mean curve over runs falls to {min:.2} by step {min_idx}, want < 0.4 in the first third), then to red (rises to {later_max:.2}, want 0.1 above that low)"
            ),
        ),
    ])
}

/// fig13's claim compares random thresholds with fig3's even ones, so it needs fig3's outcome as
/// `reference`: without it a check of the claim would be dropped in silence.
pub(super) fn fig13(o: &Outcome<'_>, reference: Option<&Outcome<'_>>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let reference = reference.ok_or(Missing::Reference("fig3"))?;
    let in_reference = |name: &str| {
        variant(reference, name).map_err(|_| Missing::ReferenceVariant { reference: "fig3", variant: name.to_string() })
    };
    let mut checks = Vec::new();
    let (j1, e1) = in_reference("History1")?;
    let (j2, e2) = in_reference("History2")?;
    let error = |o: &Outcome<'_>, idx: usize, v| err(share_error_stat(o, idx, share_error(v)));
    checks.push(check(
        share_error(h1) + share_error(h2) > share_error(e1) + share_error(e2),
        format!(
            "slightly less accurate than even thresholds: share errors {} / {} (History1 / History2) vs {} / {} in fig3 (want the sum above fig3's)",
            error(o, i1, h1),
            error(o, i2, h2),
            error(reference, j1, e1),
            error(reference, j2, e2)
        ),
    ));
    checks.push(check(
        at_least(switches(ratio), switches(h1), FAR_MORE),
        format!(
            "switches far below Ratio's (Ratio ≥ {FAR_MORE}× History1): History1 {}, History2 {}, Ratio {} ({})",
            pm(switches(h1)),
            pm(switches(h2)),
            pm(switches(ratio)),
            factor_margin("Ratio", switches(ratio), "History1", switches(h1), FAR_MORE)
        ),
    ));
    Ok(checks)
}

pub(super) fn fig15(o: &Outcome<'_>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    Ok(vec![
        check(
            share_error(h1) < 0.1 && share_error(h2) < 0.1,
            format!(
                "only a slight mismatch: share errors {} (History1), {} (History2) (want < 0.1)",
                err(share_error_stat(o, i1, share_error(h1))),
                err(share_error_stat(o, i2, share_error(h2)))
            ),
        ),
        check(
            switches(h2).mean < switches(h1).mean && switches(h2).mean < switches(ratio).mean,
            format!(
                "History2 switches least: {}",
                vs_each(switches(h2), &[("History1", switches(h1)), ("Ratio", switches(ratio))], 1)
            ),
        ),
    ])
}

pub(super) fn switch_cost(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    let mut losses = Vec::new();
    for base in ["History1", "History2", "Ratio"] {
        let points = swept_at_least(o, base, 1)?;
        let ((i_first, first), (i_last, last)) = (points[0], points[points.len() - 1]);
        let loss = 1.0 - foraged(last) / foraged(first).max(1e-9);
        let texts = (point(first), point(last), pm_p(foraged_runs(o, i_first), 0), foraged_runs(o, i_last));
        losses.push((base, loss, foraged(last), texts));
    }
    let (_, ratio_loss, ratio_last, ref ratio_texts) = losses[2];
    for (base, loss, last, texts) in &losses[..2] {
        checks.push(check(
            *loss < ratio_loss && *last > ratio_last,
            format!(
                "{base} loses {:.1} % of its pucks from a {}-step to a {}-step pause ({} → {}) vs Ratio {:.1} % ({} → {}); pucks left at the longest pause: {}",
                100.0 * loss,
                texts.0,
                texts.1,
                texts.2,
                pm_p(texts.3, 0),
                100.0 * ratio_loss,
                ratio_texts.2,
                pm_p(ratio_texts.3, 0),
                vs_each(texts.3, &[("Ratio", ratio_texts.3)], 0)
            ),
        ));
    }
    Ok(checks)
}
