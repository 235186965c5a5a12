//! The claims that the threshold models keep working when the world or the robots change:
//! no puck regeneration (fig12), random thresholds (fig13, compared with fig3's even ones),
//! pucks as obstacles (fig15), and a pause on every switch (switch-cost).

use super::{
    Checks, FAR_MORE, Missing, Outcome, at_least, check, foraged, mean_share_curve, pm, share_error, swept_at_least,
    switches, variant,
};

pub(super) fn fig12(o: &Outcome<'_>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let both = [h1, h2, ratio].iter().all(|v| v.total.foraged_red.mean > 0.0 && v.total.foraged_green.mean > 0.0);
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
                "both colours foraged: red {:.0}, green {:.0} pucks (History1)",
                h1.total.foraged_red.mean, h1.total.foraged_green.mean
            ),
        ),
        check(
            switches(h1).mean < switches(ratio).mean && switches(h2).mean < switches(ratio).mean,
            format!(
                "threshold models switch less: History1 {}, History2 {}, Ratio {}",
                pm(switches(h1)),
                pm(switches(h2)),
                pm(switches(ratio))
            ),
        ),
        check(
            min < 0.4 && later_max > min + 0.1,
            format!(
                "History1 drifts to green first (red share falls to {min:.2} by step {min_idx}), then to red (rises to {later_max:.2})"
            ),
        ),
    ])
}

/// fig13's claim compares random thresholds with fig3's even ones, so it needs fig3's outcome as
/// `reference`: without it a check of the claim would be dropped in silence.
pub(super) fn fig13(o: &Outcome<'_>, reference: Option<&Outcome<'_>>) -> Checks {
    let (_, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let reference = reference.ok_or(Missing::Reference("fig3"))?;
    let in_reference = |name: &str| {
        variant(reference, name).map_err(|_| Missing::ReferenceVariant { reference: "fig3", variant: name.to_string() })
    };
    let mut checks = Vec::new();
    let (_, e1) = in_reference("History1")?;
    let (_, e2) = in_reference("History2")?;
    checks.push(check(
        share_error(h1) + share_error(h2) > share_error(e1) + share_error(e2),
        format!(
            "slightly less accurate than even thresholds: errors {:.3}/{:.3} (History1/History2) vs {:.3}/{:.3} in fig3",
            share_error(h1),
            share_error(h2),
            share_error(e1),
            share_error(e2)
        ),
    ));
    checks.push(check(
        at_least(switches(ratio), switches(h1), FAR_MORE),
        format!(
            "switches far below Ratio's (Ratio ≥ {FAR_MORE}× History1): History1 {}, History2 {}, Ratio {}",
            pm(switches(h1)),
            pm(switches(h2)),
            pm(switches(ratio))
        ),
    ));
    Ok(checks)
}

pub(super) fn fig15(o: &Outcome<'_>) -> Checks {
    let (_, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    Ok(vec![
        check(
            share_error(h1) < 0.1 && share_error(h2) < 0.1,
            format!(
                "only a slight mismatch: errors {:.3} (History1), {:.3} (History2) (want < 0.1)",
                share_error(h1),
                share_error(h2)
            ),
        ),
        check(
            switches(h2).mean < switches(h1).mean && switches(h2).mean < switches(ratio).mean,
            format!(
                "History2 switches least: {} vs History1 {}, Ratio {}",
                pm(switches(h2)),
                pm(switches(h1)),
                pm(switches(ratio))
            ),
        ),
    ])
}

pub(super) fn switch_cost(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    let mut losses = Vec::new();
    for base in ["History1", "History2", "Ratio"] {
        let points = swept_at_least(o, base, 1)?;
        let (first, last) = (points[0].1, points[points.len() - 1].1);
        let loss = 1.0 - foraged(last) / foraged(first).max(1e-9);
        losses.push((base, loss, foraged(last)));
    }
    let (_, ratio_loss, ratio_last) = losses[2];
    for &(base, loss, last) in &losses[..2] {
        checks.push(check(
            loss < ratio_loss && last > ratio_last,
            format!(
                "{base} loses {:.1} % of its pucks at the longest pause ({last:.0} left) vs Ratio {:.1} % ({ratio_last:.0} left)",
                100.0 * loss,
                100.0 * ratio_loss
            ),
        ));
    }
    Ok(checks)
}
