//! The claims about who does which task and how closely the swarm's red-robot share follows
//! the demand: per-robot specialisation (fig4), the share over time (fig5), the stochastic
//! optimum with global knowledge (fig6), and camera width and puck density (fig14).

use super::margin::bootstrap;
use super::numbers::{err, err_vs, factor_text, pm, pm_p, run_shares, vs_each};
use super::{
    Checks, Estimate, MATCH, Missing, Outcome, RedGreen, TENS_OF_TIMES, above, at_least, check, convergence_time,
    mean_share_curve, on_mean_curve, only, overshoot, part, red_and_green, share_error_of, switches, variant,
};
use crate::experiment::summary::Stat;

/// The share of a robot's pucks that were red, pooled over the picked runs (its red pucks in
/// those runs ÷ all its pucks in them).
fn robot_red_share(o: &RedGreen<'_, '_>, variant_idx: usize, robot_idx: usize, picks: &[usize]) -> f64 {
    let runs = &o.results[variant_idx];
    let n_tasks = o.scenario.tasks.len();
    let (red, total) = picks.iter().fold((0u64, 0u64), |(r, t), &run| {
        let tally = &runs[run].robots[robot_idx];
        (r + tally.foraged[0], t + tally.foraged[..n_tasks].iter().sum::<u64>())
    });
    if total == 0 { 0.5 } else { red as f64 / total as f64 }
}

/// A number computed from some of variant `idx`'s runs, with its bootstrap standard error.
fn over_runs(o: &Outcome<'_>, idx: usize, statistic: impl Fn(&[usize]) -> f64) -> Estimate {
    bootstrap(o.results[idx].len(), o.scenario.seed, idx, statistic)
}

/// The sd over robots of each robot's red share foraged, pooled over the picked runs.
fn robot_spread(o: &RedGreen<'_, '_>, idx: usize) -> Estimate {
    let n = o.scenario.variants[idx].world.robots;
    over_runs(o, idx, |picks| Stat::of((0..n).map(|r| robot_red_share(o, idx, r, picks))).sd)
}

pub(super) fn fig4(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let mut checks = Vec::new();
    for name in ["History1", "History2"] {
        let (idx, _) = variant(o, name)?;
        let n = o.scenario.variants[idx].world.robots;
        if n < 4 {
            return Err(Missing::Robots { variant: name.to_string(), robots: n, needed: 4 });
        }
        let pair = |a: usize, b: usize| {
            over_runs(o, idx, |picks| (robot_red_share(o, idx, a, picks) + robot_red_share(o, idx, b, picks)) / 2.0)
        };
        let (low, high) = (pair(0, 1), pair(n - 1, n - 2));
        checks.push(check(
            format!(
                "{name}: robots 0–1 (lowest θ_red) forage {:.0} % red, robots {}–{} (highest) {:.0} % red, pooled over runs (want ≥ 90 % and ≤ 10 %)",
                100.0 * low.value,
                n - 2,
                n - 1,
                100.0 * high.value
            ),
            vec![
                part("robots 0–1: red share − 0.9", low.minus(Estimate::exact(0.9))),
                part(format!("robots {}–{}: 0.1 − red share", n - 2, n - 1), Estimate::exact(0.1).minus(high)),
            ],
        ));
    }
    let (idx, _) = variant(o, "Ratio")?;
    let (h1_idx, _) = variant(o, "History1")?;
    let (spread, h1_spread) = (robot_spread(o, idx), robot_spread(o, h1_idx));
    checks.push(check(
        format!(
            "Ratio robots alike: sd over robots of each robot's red share foraged (pooled over runs) {:.3} (History1 {:.3}; want < 0.1 and under a third of History1's)",
            spread.value, h1_spread.value
        ),
        vec![
            part("0.1 − Ratio's sd", Estimate::exact(0.1).minus(spread)),
            part("History1's sd ÷ 3 − Ratio's sd", h1_spread.times(1.0 / 3.0).minus(spread)),
        ],
    ));
    Ok(checks)
}

/// After each change of demand, averaged over the changes: the steps until `curve` first covers
/// half the way from the previous target to the new one (how fast the swarm *reacts*, whether
/// or not it ends on target).
fn half_way_time(curve: &[f64], variant: &crate::model::scenario::Variant) -> f64 {
    let bounds = variant.phase_bounds();
    let mut total = 0.0;
    for (k, &(start, end)) in bounds.iter().enumerate().skip(1) {
        let (from, to) = (variant.phases[k - 1].red_fraction(), variant.phases[k].red_fraction());
        let half = (from + to) / 2.0;
        let phase = &curve[start as usize + 1..=end as usize];
        let crossed = phase.iter().position(|&s| if to > from { s >= half } else { s <= half });
        total += crossed.unwrap_or(phase.len()) as f64;
    }
    total / (bounds.len().saturating_sub(1)).max(1) as f64
}

pub(super) fn fig5(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let (i1, _) = variant(o, "History1")?;
    let (i2, _) = variant(o, "History2")?;
    let (ir, ratio) = variant(o, "Ratio")?;
    let (e1, e2) = (share_error_of(o, i1), share_error_of(o, i2));
    let (t1, t2) = (convergence_time(o, i1), convergence_time(o, i2));
    let (over1, over2, over_ratio) = (overshoot(o, i1), overshoot(o, i2), overshoot(o, ir));
    let half_way = |idx: usize| {
        let variant = &o.scenario.variants[idx];
        on_mean_curve(o, idx, |curve| half_way_time(curve, variant))
    };
    let (h1_react, h2_react, ratio_react) = (half_way(i1), half_way(i2), half_way(ir));
    // Ratio's minor colour, phase by phase: each run's red-robot share against its puck share,
    // where the puck share is clearly a minority (below 0.45) or a majority (above 0.55).
    let shares = run_shares(o, ir);
    let mut minor = Vec::new();
    for (k, p) in ratio.phases.iter().enumerate() {
        let target = p.puck_fraction[0].mean;
        let sign = if target < 0.45 {
            1.0
        } else if target > 0.55 {
            -1.0
        } else {
            continue;
        };
        let margin = Stat::of(shares.iter().map(|run| sign * (run[k].0 - run[k].1) - 0.02));
        let what =
            if sign > 0.0 { "robot share − puck share − 0.02" } else { "puck share − robot share − 0.02" };
        minor.push(part(format!("phase {} (red pucks {target:.2}): {what}", k + 1), Estimate::mean(margin)));
    }
    if minor.is_empty() {
        minor.push(part("no phase has a minor colour", Estimate::exact(0.0)));
    }
    Ok(vec![
        check(
            format!(
                "History1 and History2 match the puck share: share error {} and {} (want < {MATCH})",
                err(e1),
                err(e2)
            ),
            vec![
                part(format!("History1: {MATCH} − share error"), Estimate::exact(MATCH).minus(e1)),
                part(format!("History2: {MATCH} − share error"), Estimate::exact(MATCH).minus(e2)),
            ],
        ),
        check(
            format!(
                "History1 converges faster: {:.0} vs {:.0} steps (History2) to come within {MATCH} of a new demand, of the mean curve over runs",
                t1.value, t2.value
            ),
            vec![part("History2 − History1, steps", t2.minus(t1))],
        ),
        check(
            format!(
                "History1 overshoots more: {:.3} vs {:.3} (History2), the largest excursion past the new target, of the mean curve over runs",
                over1.value, over2.value
            ),
            vec![part("History1 − History2", over1.minus(over2))],
        ),
        check(
            format!(
                "Ratio reacts fastest: half way to a new demand in {:.0} steps vs History1 {:.0}, History2 {:.0}, of the mean curve over runs",
                ratio_react.value, h1_react.value, h2_react.value
            ),
            vec![
                part("History1 − Ratio, steps", h1_react.minus(ratio_react)),
                part("History2 − Ratio, steps", h2_react.minus(ratio_react)),
            ],
        ),
        check(
            format!(
                "Ratio overshoots most: {:.3} vs History1 {:.3}, History2 {:.3}, of the mean curve over runs",
                over_ratio.value, over1.value, over2.value
            ),
            vec![part("Ratio − History1", over_ratio.minus(over1)), part("Ratio − History2", over_ratio.minus(over2))],
        ),
        check(
            format!(
                "Ratio over-allocates the minor colour: red-robot share {} at red puck shares {} (want above the puck share by more than 0.02 where it is below 0.45, below it by more than 0.02 where it is above 0.55)",
                ratio.phases.iter().map(|p| pm_p(p.robot_fraction[0], 2)).collect::<Vec<_>>().join(" / "),
                ratio.phases.iter().map(|p| pm_p(p.puck_fraction[0], 2)).collect::<Vec<_>>().join(" / ")
            ),
            minor,
        ),
    ])
}

pub(super) fn fig6(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (is, st) = variant(o, "Stochastic")?;
    let (e1, e2, es) = (share_error_of(o, i1), share_error_of(o, i2), share_error_of(o, is));
    let red = |v: &crate::experiment::summary::VariantSummary| v.total.foraged[0];
    Ok(vec![
        check(
            format!("most accurate share: share error {} vs History1 {}, History2 {}", err(es), err(e1), err(e2)),
            vec![part("History1 − Stochastic", e1.minus(es)), part("History2 − Stochastic", e2.minus(es))],
        ),
        check(
            format!("more red foraged: {}", vs_each(red(st), &[("History1", red(h1)), ("History2", red(h2))], 1)),
            vec![
                part("Stochastic − History1", above(red(st), red(h1))),
                part("Stochastic − History2", above(red(st), red(h2))),
            ],
        ),
        check(
            format!(
                "tens of times the switches (≥ {TENS_OF_TIMES}× History2): {} vs {} ({})",
                pm(switches(st)),
                pm(switches(h2)),
                factor_text(switches(st), switches(h2))
            ),
            vec![part(
                format!("Stochastic − {TENS_OF_TIMES} × History2"),
                at_least(switches(st), switches(h2), TENS_OF_TIMES),
            )],
        ),
    ])
}

/// The steps until `curve` first comes within `MATCH` of 0.3 (its length when it never does).
fn settle(curve: &[f64]) -> f64 {
    curve.iter().position(|&s| (s - 0.3).abs() < MATCH).unwrap_or(curve.len()) as f64
}

pub(super) fn fig14(o: &Outcome<'_>) -> Checks {
    let o = &red_and_green(o)?;
    let mut checks = Vec::new();
    for base in ["History1", "History2"] {
        let (i_wide, wide) = variant(o, &format!("{base} cam30"))?;
        let (i_narrow, _) = variant(o, &format!("{base} cam10"))?;
        let (i_dense, _) = variant(o, &format!("{base} cam10 150 pucks"))?;
        let share = wide.phases[0].robot_fraction[0];
        let runs = &o.results[i_wide];
        let foraged_share = over_runs(o, i_wide, |picks| {
            let red: u64 = picks.iter().map(|&r| runs[r].last().foraged[0]).sum();
            let all: u64 = picks.iter().map(|&r| runs[r].last().foraged_total()).sum();
            red as f64 / (all as f64).max(1e-9)
        });
        checks.push(check(
            format!(
                "{base} (±30°): robot share {} ≈ 0.3 (want within {MATCH}), foraged red share {:.3} < 0.3 (mean red pucks ÷ mean pucks; square law 0.155)",
                pm_p(share, 3),
                foraged_share.value
            ),
            vec![
                part(
                    format!("{MATCH} − |robot share − 0.3|"),
                    Estimate { value: MATCH - (share.mean - 0.3).abs(), se: share.se },
                ),
                part("0.3 − foraged red share", Estimate::exact(0.3).minus(foraged_share)),
            ],
        ));
        let (e_wide, e_narrow, e_dense) =
            (share_error_of(o, i_wide), share_error_of(o, i_narrow), share_error_of(o, i_dense));
        let settling = |idx: usize| on_mean_curve(o, idx, settle);
        let (s_narrow, s_wide) = (settling(i_narrow), settling(i_wide));
        checks.push(check(
            format!(
                "{base}: the narrow camera is less accurate, share error {}, and slower, {:.0} vs {:.0} steps until the mean curve over runs first comes within {MATCH} of 0.3",
                err_vs(e_narrow, e_wide),
                s_narrow.value,
                s_wide.value
            ),
            vec![
                part("share error: ±10° − ±30°", e_narrow.minus(e_wide)),
                part("settling: ±10° − ±30°, steps", s_narrow.minus(s_wide)),
            ],
        ));
        checks.push(check(
            format!(
                "{base}: triple density restores accuracy: share error with 150 pucks vs the narrow camera alone {}; {:.0} steps to settle, of the mean curve",
                err_vs(e_dense, e_narrow),
                settle(&mean_share_curve(o, i_dense))
            ),
            only(e_narrow.minus(e_dense)),
        ));
    }
    Ok(checks)
}
