//! The claims about who does which task and how closely the swarm's red-robot share follows
//! the demand: per-robot specialisation (fig4), the share over time (fig5), the stochastic
//! optimum with global knowledge (fig6), and camera width and puck density (fig14).

use super::numbers::{err, err_vs, factor_margin, pm, pm_p, share_error_stat, vs_each};
use super::{
    Checks, MATCH, Missing, Outcome, TENS_OF_TIMES, at_least, check, foraged, mean_share_curve, response, share_error,
    switches, variant,
};
use crate::experiment::summary::Stat;

/// The share of a robot's pucks that were red, pooled over runs (its red pucks in all runs ÷
/// all its pucks in all runs).
fn robot_red_share(o: &Outcome<'_>, variant_idx: usize, robot_idx: usize) -> f64 {
    let runs = &o.results[variant_idx];
    let (red, total) = runs.iter().fold((0u64, 0u64), |(r, t), run| {
        let tally = &run.robots[robot_idx];
        (r + tally.foraged[0], t + tally.foraged[0] + tally.foraged[1])
    });
    if total == 0 { 0.5 } else { red as f64 / total as f64 }
}

pub(super) fn fig4(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    for name in ["History1", "History2"] {
        let (idx, _) = variant(o, name)?;
        let n = o.scenario.variants[idx].world.robots;
        if n < 4 {
            return Err(Missing::Robots { variant: name.to_string(), robots: n, needed: 4 });
        }
        let low = (robot_red_share(o, idx, 0) + robot_red_share(o, idx, 1)) / 2.0;
        let high = (robot_red_share(o, idx, n - 1) + robot_red_share(o, idx, n - 2)) / 2.0;
        checks.push(check(
            low >= 0.9 && high <= 0.1,
            format!(
                "{name}: robots 0–1 (lowest θ_red) forage {:.0} % red, robots {}–{} (highest) {:.0} % red, pooled over runs (want ≥ 90 % and ≤ 10 %)",
                100.0 * low,
                n - 2,
                n - 1,
                100.0 * high
            ),
        ));
    }
    let (idx, _) = variant(o, "Ratio")?;
    let n = o.scenario.variants[idx].world.robots;
    let shares: Vec<f64> = (0..n).map(|r| robot_red_share(o, idx, r)).collect();
    let spread = Stat::of(shares.iter().copied()).sd;
    let (h1_idx, _) = variant(o, "History1")?;
    let h1_robots = o.scenario.variants[h1_idx].world.robots;
    let h1_spread = Stat::of((0..h1_robots).map(|r| robot_red_share(o, h1_idx, r))).sd;
    checks.push(check(
        spread < 0.1 && spread < h1_spread / 3.0,
        format!(
            "Ratio robots alike: sd over robots of each robot's red share foraged (pooled over runs) {spread:.3} (History1 {h1_spread:.3}; want < 0.1 and under a third of History1's)"
        ),
    ));
    Ok(checks)
}

/// After each change of demand, averaged over the changes: the steps until the mean red-robot
/// share first covers half the way from the previous target to the new one (how fast the swarm
/// *reacts*, whether or not it ends on target).
fn half_way_time(o: &Outcome<'_>, variant_idx: usize) -> f64 {
    let curve = mean_share_curve(o, variant_idx);
    let variant = &o.scenario.variants[variant_idx];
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
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (ir, ratio) = variant(o, "Ratio")?;
    let (t1, over1) = response(o, i1);
    let (t2, over2) = response(o, i2);
    let (h1_react, h2_react, ratio_react) = (half_way_time(o, i1), half_way_time(o, i2), half_way_time(o, ir));
    let (_, over_ratio) = response(o, ir);
    let minor_over = ratio.phases.iter().all(|p| {
        let target = p.puck_fraction[0].mean;
        let share = p.robot_fraction[0].mean;
        if target < 0.45 {
            share > target + 0.02
        } else if target > 0.55 {
            share < target - 0.02
        } else {
            true
        }
    });
    Ok(vec![
        check(
            share_error(h1) < MATCH && share_error(h2) < MATCH,
            format!(
                "History1 and History2 match the puck share: share error {} and {} (want < {MATCH})",
                err(share_error_stat(o, i1, share_error(h1))),
                err(share_error_stat(o, i2, share_error(h2)))
            ),
        ),
        check(
            t1 < t2,
            format!(
                "History1 converges faster: {t1:.0} vs {t2:.0} steps (History2) to come within {MATCH} of a new demand, of the mean curve over runs"
            ),
        ),
        check(
            over1 > over2,
            format!(
                "History1 overshoots more: {over1:.3} vs {over2:.3} (History2), the largest excursion past the new target, of the mean curve over runs"
            ),
        ),
        check(
            ratio_react < h1_react && ratio_react < h2_react,
            format!(
                "Ratio reacts fastest: half way to a new demand in {ratio_react:.0} steps vs History1 {h1_react:.0}, History2 {h2_react:.0}, of the mean curve over runs"
            ),
        ),
        check(
            over_ratio > over1 && over_ratio > over2,
            format!(
                "Ratio overshoots most: {over_ratio:.3} vs History1 {over1:.3}, History2 {over2:.3}, of the mean curve over runs"
            ),
        ),
        check(
            minor_over,
            format!(
                "Ratio over-allocates the minor colour: red-robot share {} at red puck shares {} (want above the puck share by more than 0.02 where it is below 0.45, below it by more than 0.02 where it is above 0.55)",
                ratio.phases.iter().map(|p| pm_p(p.robot_fraction[0], 2)).collect::<Vec<_>>().join(" / "),
                ratio.phases.iter().map(|p| pm_p(p.puck_fraction[0], 2)).collect::<Vec<_>>().join(" / ")
            ),
        ),
    ])
}

pub(super) fn fig6(o: &Outcome<'_>) -> Checks {
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (is, st) = variant(o, "Stochastic")?;
    let error = |idx: usize, v| share_error_stat(o, idx, share_error(v));
    Ok(vec![
        check(
            share_error(st) < share_error(h1) && share_error(st) < share_error(h2),
            format!(
                "most accurate share: share error {} vs History1 {}, History2 {}",
                err(error(is, st)),
                err(error(i1, h1)),
                err(error(i2, h2))
            ),
        ),
        check(
            st.total.foraged[0].mean > h1.total.foraged[0].mean && st.total.foraged[0].mean > h2.total.foraged[0].mean,
            format!(
                "more red foraged: {}",
                vs_each(
                    st.total.foraged[0],
                    &[("History1", h1.total.foraged[0]), ("History2", h2.total.foraged[0])],
                    1
                )
            ),
        ),
        check(
            at_least(switches(st), switches(h2), TENS_OF_TIMES),
            format!(
                "tens of times the switches (≥ {TENS_OF_TIMES}× History2): {} vs {} ({})",
                pm(switches(st)),
                pm(switches(h2)),
                factor_margin("Stochastic", switches(st), "History2", switches(h2), TENS_OF_TIMES)
            ),
        ),
    ])
}

pub(super) fn fig14(o: &Outcome<'_>) -> Checks {
    let mut checks = Vec::new();
    for base in ["History1", "History2"] {
        let (_, wide) = variant(o, &format!("{base} cam30"))?;
        let (i_narrow, narrow) = variant(o, &format!("{base} cam10"))?;
        let (i_dense, dense) = variant(o, &format!("{base} cam10 150 pucks"))?;
        let (i_wide, _) = variant(o, &format!("{base} cam30"))?;
        let share = wide.phases[0].robot_fraction[0].mean;
        let foraged_share = wide.total.foraged[0].mean / foraged(wide).max(1e-9);
        checks.push(check(
            (share - 0.3).abs() < MATCH && foraged_share < 0.3,
            format!(
                "{base} (±30°): robot share {} ≈ 0.3 (want within {MATCH}), foraged red share {foraged_share:.3} < 0.3 (mean red pucks ÷ mean pucks; square law 0.155)",
                pm_p(wide.phases[0].robot_fraction[0], 3)
            ),
        ));
        let settle = |idx: usize| {
            let curve = mean_share_curve(o, idx);
            curve.iter().position(|&s| (s - 0.3).abs() < MATCH).unwrap_or(curve.len())
        };
        let error = |idx: usize, v| share_error_stat(o, idx, share_error(v));
        checks.push(check(
            share_error(narrow) > share_error(wide) && settle(i_narrow) > settle(i_wide),
            format!(
                "{base}: the narrow camera is less accurate, share error {}, and slower, {} vs {} steps until the mean curve over runs first comes within {MATCH} of 0.3",
                err_vs(error(i_narrow, narrow), error(i_wide, wide)),
                settle(i_narrow),
                settle(i_wide)
            ),
        ));
        checks.push(check(
            share_error(dense) < share_error(narrow),
            format!(
                "{base}: triple density restores accuracy: share error with 150 pucks vs the narrow camera alone {}; {} steps to settle, of the mean curve",
                err_vs(error(i_dense, dense), error(i_narrow, narrow)),
                settle(i_dense)
            ),
        ));
    }
    Ok(checks)
}
