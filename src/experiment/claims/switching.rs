//! The claims about task switching under a changing demand: the main experiment (fig3, which
//! also checks steady foraging), the red-share sweep (fig7), and the settings that change how
//! often a robot switches: history length (fig8, fig9), weights (fig10) and vision period (fig11).

use super::{
    Checks, FAR_MORE, Missing, Outcome, at_least, check, foraged, pm, response, share_error, swept, swept_at_least,
    switches, variant,
};
use crate::experiment::summary::VariantSummary;

pub(super) fn fig3(o: &Outcome<'_>) -> Checks {
    let (_, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let steady = [h1, h2, ratio].iter().all(|v| {
        let per_phase: Vec<f64> = v.phases.iter().map(|p| p.foraged_red.mean + p.foraged_green.mean).collect();
        let mean = per_phase.iter().sum::<f64>() / per_phase.len() as f64;
        per_phase.iter().all(|&f| (f - mean).abs() <= 0.25 * mean)
    });
    let phase_rates = |v: &VariantSummary| {
        v.phases
            .iter()
            .map(|p| format!("{:.0}", p.foraged_red.mean + p.foraged_green.mean))
            .collect::<Vec<_>>()
            .join("/")
    };
    Ok(vec![
        check(
            steady,
            format!(
                "steady foraging: pucks per phase within ±25 % of each method's mean (History1 {}, History2 {}, Ratio {})",
                phase_rates(h1),
                phase_rates(h2),
                phase_rates(ratio)
            ),
        ),
        check(
            foraged(h2) > foraged(h1) && foraged(h2) > foraged(ratio),
            format!(
                "History2 forages most: {:.0} pucks vs History1 {:.0}, Ratio {:.0}",
                foraged(h2),
                foraged(h1),
                foraged(ratio)
            ),
        ),
        check(
            switches(h2).mean < switches(h1).mean,
            format!("History2 switches less than History1: {} vs {}", pm(switches(h2)), pm(switches(h1))),
        ),
        check(
            at_least(switches(ratio), switches(h1), FAR_MORE),
            format!(
                "Ratio switches far more (≥ {FAR_MORE}×) than History1: {} vs {} ({:.1}×)",
                pm(switches(ratio)),
                pm(switches(h1)),
                switches(ratio).mean / switches(h1).mean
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
    let (mut h1_above_h2, mut ratio_far) = (0, 0);
    for k in 0..h1.len() {
        let trio = [h1[k].1, h2[k].1, ratio[k].1];
        let f: Vec<f64> = trio.iter().map(|v| foraged(v)).collect();
        let w: Vec<f64> = trio.iter().map(|v| v.total.wandering_steps.mean).collect();
        let spread =
            |x: &[f64]| x.iter().cloned().fold(f64::MIN, f64::max) / x.iter().cloned().fold(f64::MAX, f64::min) - 1.0;
        forage_spread = forage_spread.max(spread(&f));
        wander_spread = wander_spread.max(spread(&w));
        h1_above_h2 += usize::from(switches(h1[k].1).mean > switches(h2[k].1).mean);
        ratio_far += usize::from(at_least(switches(ratio[k].1), switches(h1[k].1), FAR_MORE));
    }
    let n = h1.len();
    let ratios: Vec<String> =
        (0..n).map(|k| format!("{:.1}", switches(ratio[k].1).mean / switches(h1[k].1).mean.max(1e-9))).collect();
    Ok(vec![
        check(
            forage_spread <= 0.1,
            format!(
                "foraged pucks about equal: largest spread between methods {:.1} % (want ≤ 10 %)",
                100.0 * forage_spread
            ),
        ),
        check(
            wander_spread <= 0.1,
            format!("wandering steps about equal: largest spread {:.1} % (want ≤ 10 %)", 100.0 * wander_spread),
        ),
        check(h1_above_h2 == n, format!("History1 switches more than History2 at {h1_above_h2} of {n} red shares")),
        check(
            ratio_far == n,
            format!(
                "Ratio switches ≥ {FAR_MORE}× History1 at {ratio_far} of {n} red shares (Ratio/History1: {})",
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
        checks.push(check(
            long < short,
            format!("{base}: longer L more accurate: mean error {long:.3} at the three longest L vs {short:.3} at the three shortest"),
        ));
        let decreasing = sw.windows(2).all(|w| w[1] <= w[0]);
        checks.push(check(
            decreasing,
            format!(
                "{base}: fewer switches with longer L: {}",
                sw.iter().map(|s| format!("{s:.0}")).collect::<Vec<_>>().join(" → ")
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
        format!("History2 converges more slowly at L = 20: {:.0} vs {:.0} steps", t20[1], t20[0]),
    ));
    Ok(checks)
}

pub(super) fn fig9(o: &Outcome<'_>) -> Checks {
    let (_, h1_10) = variant(o, "History1 (10)")?;
    let (_, h1_20) = variant(o, "History1 (20)")?;
    let (_, h2_10) = variant(o, "History2 (10)")?;
    Ok(vec![
        check(
            switches(h2_10).mean < switches(h1_20).mean,
            format!(
                "History2 (L=10) switches less than History1 (L=20): {} vs {}",
                pm(switches(h2_10)),
                pm(switches(h1_20))
            ),
        ),
        check(
            share_error(h1_20) < share_error(h2_10),
            format!(
                "History1 (L=20) is more accurate than History2 (L=10): error {:.3} vs {:.3}",
                share_error(h1_20),
                share_error(h2_10)
            ),
        ),
        check(
            switches(h1_20).mean < switches(h1_10).mean,
            format!("History1 switches less with L=20 than L=10: {} vs {}", pm(switches(h1_20)), pm(switches(h1_10))),
        ),
    ])
}

pub(super) fn fig10(o: &Outcome<'_>) -> Checks {
    let (iu, uniform) = variant(o, "History1")?;
    let (inw, newest) = variant(o, "History1 newest")?;
    let (tu, _) = response(o, iu);
    let (tn, _) = response(o, inw);
    Ok(vec![
        check(tn < tu, format!("newest-weighted responds faster: {tn:.0} vs {tu:.0} steps")),
        check(
            switches(newest).mean < switches(uniform).mean,
            format!("newest-weighted switches less: {} vs {}", pm(switches(newest)), pm(switches(uniform))),
        ),
    ])
}

pub(super) fn fig11(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    let mut spans = Vec::new();
    for base in ["History1", "History2", "Ratio"] {
        let points = swept_at_least(o, base, 2)?;
        let first = switches(points[0].1).mean;
        let last = switches(points[points.len() - 1].1).mean;
        checks.push(check(
            first > last,
            format!("{base}: more switches with more frequent sensing: {first:.0} at the shortest period vs {last:.0} at the longest"),
        ));
        spans.push(first / last.max(1e-9));
    }
    checks.push(check(
        spans[0] < spans[2] && spans[1] < spans[2],
        format!(
            "threshold models more robust: switches fall by {:.1}× (History1), {:.1}× (History2), {:.1}× (Ratio) from shortest to longest period",
            spans[0], spans[1], spans[2]
        ),
    ));
    Ok(checks)
}
