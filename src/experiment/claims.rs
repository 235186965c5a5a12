//! The paper's claims (SPEC §6) as checks computed from a finished experiment, and the rule
//! that turns them into a verdict. Each experiment lists the claim as the paper states it and
//! a few checks, each a comparison of measured numbers written out with those numbers. The
//! verdict rule is the same everywhere: *confirmed* when every check holds, *not reproduced*
//! when none does, *partly* otherwise. Thresholds that read words such as "far more" are
//! stated beside each check and were fixed before looking at the results; they are never
//! tuned to make a claim pass.

use crate::experiment::summary::{Stat, Summary, VariantSummary};
use crate::model::measure::RunResult;
use crate::model::scenario::Scenario;

/// "Far more" / "≫" in the paper is read as at least this factor.
pub const FAR_MORE: f64 = 5.0;
/// "Tens of times" is read as at least this factor.
pub const TENS_OF_TIMES: f64 = 10.0;
/// A red-robot share "matches" the puck share within this distance.
pub const MATCH: f64 = 0.05;

/// A finished experiment: its scenario, summary and per-run results.
#[derive(Clone, Copy)]
pub struct Outcome<'a> {
    pub scenario: &'a Scenario,
    pub summary: &'a Summary,
    pub results: &'a [Vec<RunResult>],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Confirmed,
    Partly,
    NotReproduced,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Confirmed => "confirmed",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

/// One comparison behind a claim, with the numbers it compared.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    pub text: String,
    pub holds: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Assessment {
    pub checks: Vec<Check>,
    pub verdict: Verdict,
}

/// The verdict rule: every check holds → confirmed; none → not reproduced; else partly.
pub fn verdict(checks: &[Check]) -> Verdict {
    let held = checks.iter().filter(|c| c.holds).count();
    if held == checks.len() {
        Verdict::Confirmed
    } else if held == 0 {
        Verdict::NotReproduced
    } else {
        Verdict::Partly
    }
}

/// An experiment of the paper: which built-in scenario runs it and what the paper claims.
pub struct Experiment {
    pub id: &'static str,
    pub scenario: &'static str,
    pub title: &'static str,
    pub claim: &'static str,
}

pub const EXPERIMENTS: &[Experiment] = &[
    Experiment {
        id: "fig3",
        scenario: "fig3",
        title: "Demand change (Fig. 3)",
        claim: "All methods forage steadily; History2 forages most; task switches: History2 < History1 ≪ Ratio.",
    },
    Experiment {
        id: "fig4",
        scenario: "fig4",
        title: "Per-robot specialisation (Fig. 4)",
        claim: "Robots with a low red threshold forage red almost only, those with a high one green; Ratio robots all behave alike.",
    },
    Experiment {
        id: "fig5",
        scenario: "fig5",
        title: "Red-robot share over time (Fig. 5)",
        claim: "History1 and History2 match the puck share; History1 converges faster with more overshoot; Ratio reacts fastest but overshoots and over-allocates the minor colour.",
    },
    Experiment {
        id: "fig6",
        scenario: "fig6",
        title: "Stochastic optimum (Fig. 6)",
        claim: "With global knowledge the swarm gets the most accurate share and forages more red, at tens of times the switches.",
    },
    Experiment {
        id: "fig7",
        scenario: "fig7",
        title: "Red share from 10 % to 90 % (Fig. 7)",
        claim: "Foraged pucks and wandering steps are about equal across policies; switches: Ratio ≫ History1 > History2.",
    },
    Experiment {
        id: "fig8",
        scenario: "fig8",
        title: "History length (Fig. 8)",
        claim: "A longer history gives a more accurate share and fewer switches; History2 converges more slowly.",
    },
    Experiment {
        id: "fig9",
        scenario: "fig9",
        title: "History1 (L=10, 20) vs History2 (L=10) (Fig. 9)",
        claim: "History2 with L = 10 switches less than History1 with L = 20, though History1 (L = 20) is more accurate.",
    },
    Experiment {
        id: "fig10",
        scenario: "fig10",
        title: "Weighted histories (Fig. 10)",
        claim: "Weighting the newest entries responds a bit faster, with fewer switches.",
    },
    Experiment {
        id: "fig11",
        scenario: "fig11",
        title: "Vision period (Fig. 11)",
        claim: "More frequent sensing means more switches; the threshold models are more robust to the period than Ratio.",
    },
    Experiment {
        id: "fig12",
        scenario: "fig12",
        title: "No regeneration (Fig. 12)",
        claim: "Both colours are foraged; threshold models switch less; the swarm drifts to green first, then to red.",
    },
    Experiment {
        id: "fig13",
        scenario: "fig13",
        title: "Random thresholds (Fig. 13)",
        claim: "The share is slightly less accurate than with even thresholds; switches stay far below Ratio's.",
    },
    Experiment {
        id: "fig14",
        scenario: "fig14",
        title: "Camera width and density (Fig. 14)",
        claim: "The robot share is about 30 %, but the foraged red share is below 30 % for threshold models; a narrow camera is slower and less accurate; triple density restores accuracy.",
    },
    Experiment {
        id: "fig15",
        scenario: "fig15",
        title: "Pucks as obstacles (Fig. 15)",
        claim: "The share mismatches slightly; History2 still switches least.",
    },
    Experiment {
        id: "switch-cost",
        scenario: "switch-cost",
        title: "The cost of switching (§4.1)",
        claim: "When switching costs time, the response threshold model is the better choice: it loses fewer pucks than Ratio.",
    },
];

/// Checks the claim of experiment `id`. `reference` is fig3's outcome, for claims that compare
/// with it. Returns `None` for an unknown id or an outcome that lacks the variants it needs.
pub fn assess(id: &str, outcome: &Outcome<'_>, reference: Option<&Outcome<'_>>) -> Option<Assessment> {
    let checks = match id {
        "fig3" => fig3(outcome)?,
        "fig4" => fig4(outcome)?,
        "fig5" => fig5(outcome)?,
        "fig6" => fig6(outcome)?,
        "fig7" => fig7(outcome)?,
        "fig8" => fig8(outcome)?,
        "fig9" => fig9(outcome)?,
        "fig10" => fig10(outcome)?,
        "fig11" => fig11(outcome)?,
        "fig12" => fig12(outcome)?,
        "fig13" => fig13(outcome, reference)?,
        "fig14" => fig14(outcome)?,
        "fig15" => fig15(outcome)?,
        "switch-cost" => switch_cost(outcome)?,
        _ => return None,
    };
    let verdict = verdict(&checks);
    Some(Assessment { checks, verdict })
}

// ---------------------------------------------------------------------------------------------
// Measures derived from an outcome.

fn variant<'a>(o: &'a Outcome<'_>, name: &str) -> Option<(usize, &'a VariantSummary)> {
    o.summary.variants.iter().enumerate().find(|(_, v)| v.name == name)
}

fn pm(s: Stat) -> String {
    format!("{:.1} ± {:.1}", s.mean, s.sd)
}

/// Mean over phases of |red-robot share − red puck share| (each phase's second half).
pub fn share_error(v: &VariantSummary) -> f64 {
    v.phases.iter().map(|p| (p.red_robot_fraction.mean - p.red_puck_fraction.mean).abs()).sum::<f64>()
        / v.phases.len().max(1) as f64
}

fn switches(v: &VariantSummary) -> Stat {
    v.total.switches
}

fn foraged(v: &VariantSummary) -> f64 {
    v.total.foraged_red.mean + v.total.foraged_green.mean
}

/// The mean over runs of the red-robot share at every step.
fn mean_share_curve(o: &Outcome<'_>, variant_idx: usize) -> Vec<f64> {
    let runs = &o.results[variant_idx];
    let robots = o.scenario.variants[variant_idx].world.robots as f64;
    let n_steps = runs.first().map_or(0, |r| r.steps.len());
    (0..n_steps)
        .map(|s| runs.iter().map(|r| f64::from(r.steps[s].red_robots) / robots).sum::<f64>() / runs.len() as f64)
        .collect()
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
        let (from, to) = (variant.phases[k - 1].red_fraction, variant.phases[k].red_fraction);
        let half = (from + to) / 2.0;
        let phase = &curve[start as usize + 1..=end as usize];
        let crossed = phase.iter().position(|&s| if to > from { s >= half } else { s <= half });
        total += crossed.unwrap_or(phase.len()) as f64;
    }
    total / (bounds.len().saturating_sub(1)).max(1) as f64
}

/// After each change of demand: the steps until the mean red-robot share first comes within
/// `MATCH` of the new target (the phase length when it never does: how fast it *converges*),
/// and the largest excursion past the target, averaged over the changes.
fn response(o: &Outcome<'_>, variant_idx: usize) -> (f64, f64) {
    let curve = mean_share_curve(o, variant_idx);
    let variant = &o.scenario.variants[variant_idx];
    let bounds = variant.phase_bounds();
    let (mut time, mut overshoot, mut changes) = (0.0, 0.0, 0.0);
    for (k, &(start, end)) in bounds.iter().enumerate().skip(1) {
        let target = variant.phases[k].red_fraction;
        let rising = target > variant.phases[k - 1].red_fraction;
        let phase = &curve[start as usize + 1..=end as usize];
        let reached = phase.iter().position(|&s| (s - target).abs() < MATCH).unwrap_or(phase.len());
        let past = phase.iter().map(|&s| if rising { s - target } else { target - s }).fold(0.0, f64::max);
        time += reached as f64;
        overshoot += past;
        changes += 1.0;
    }
    if changes == 0.0 { (0.0, 0.0) } else { (time / changes, overshoot / changes) }
}

fn check(holds: bool, text: String) -> Check {
    Check { text, holds }
}

// ---------------------------------------------------------------------------------------------
// The experiments.

fn fig3(o: &Outcome<'_>) -> Option<Vec<Check>> {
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
    Some(vec![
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
            switches(h1).mean > 0.0 && switches(ratio).mean >= FAR_MORE * switches(h1).mean,
            format!(
                "Ratio switches far more (≥ {FAR_MORE}×) than History1: {} vs {} ({:.1}×)",
                pm(switches(ratio)),
                pm(switches(h1)),
                switches(ratio).mean / switches(h1).mean
            ),
        ),
    ])
}

/// The share of a robot's pucks that were red, averaged over runs.
fn robot_red_share(o: &Outcome<'_>, variant_idx: usize, robot_idx: usize) -> f64 {
    let runs = &o.results[variant_idx];
    let (red, total) = runs.iter().fold((0u64, 0u64), |(r, t), run| {
        let tally = &run.robots[robot_idx];
        (r + tally.foraged[0], t + tally.foraged[0] + tally.foraged[1])
    });
    if total == 0 { 0.5 } else { red as f64 / total as f64 }
}

fn fig4(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let mut checks = Vec::new();
    for name in ["History1", "History2"] {
        let (idx, _) = variant(o, name)?;
        let n = o.scenario.variants[idx].world.robots;
        if n < 4 {
            return None;
        }
        let low = (robot_red_share(o, idx, 0) + robot_red_share(o, idx, 1)) / 2.0;
        let high = (robot_red_share(o, idx, n - 1) + robot_red_share(o, idx, n - 2)) / 2.0;
        checks.push(check(
            low >= 0.9 && high <= 0.1,
            format!(
                "{name}: robots 0–1 (lowest θ_red) forage {:.0} % red, robots {}–{} (highest) {:.0} % red (want ≥ 90 % and ≤ 10 %)",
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
            "Ratio robots alike: sd over robots of the red share foraged {spread:.3} (History1 {h1_spread:.3}; want < 0.1 and under a third of History1's)"
        ),
    ));
    Some(checks)
}

fn fig5(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let (i1, h1) = variant(o, "History1")?;
    let (i2, h2) = variant(o, "History2")?;
    let (ir, ratio) = variant(o, "Ratio")?;
    let (t1, over1) = response(o, i1);
    let (t2, over2) = response(o, i2);
    let (h1_react, h2_react, ratio_react) = (half_way_time(o, i1), half_way_time(o, i2), half_way_time(o, ir));
    let (_, over_ratio) = response(o, ir);
    let minor_over = ratio.phases.iter().all(|p| {
        let target = p.red_puck_fraction.mean;
        let share = p.red_robot_fraction.mean;
        if target < 0.45 {
            share > target + 0.02
        } else if target > 0.55 {
            share < target - 0.02
        } else {
            true
        }
    });
    Some(vec![
        check(
            share_error(h1) < MATCH && share_error(h2) < MATCH,
            format!(
                "History1 and History2 match the puck share: mean error {:.3} and {:.3} (want < {MATCH})",
                share_error(h1),
                share_error(h2)
            ),
        ),
        check(
            t1 < t2,
            format!("History1 converges faster: {t1:.0} vs {t2:.0} steps to come within {MATCH} of a new demand"),
        ),
        check(
            over1 > over2,
            format!("History1 overshoots more: {over1:.3} vs {over2:.3} (largest excursion past the target)"),
        ),
        check(
            ratio_react < h1_react && ratio_react < h2_react,
            format!(
                "Ratio reacts fastest: half way to a new demand in {ratio_react:.0} steps vs History1 {h1_react:.0}, History2 {h2_react:.0}"
            ),
        ),
        check(
            over_ratio > over1 && over_ratio > over2,
            format!("Ratio overshoots most: {over_ratio:.3} vs History1 {over1:.3}, History2 {over2:.3}"),
        ),
        check(
            minor_over,
            format!(
                "Ratio over-allocates the minor colour: red share {} at red pucks {}",
                ratio.phases.iter().map(|p| format!("{:.2}", p.red_robot_fraction.mean)).collect::<Vec<_>>().join("/"),
                ratio.phases.iter().map(|p| format!("{:.2}", p.red_puck_fraction.mean)).collect::<Vec<_>>().join("/")
            ),
        ),
    ])
}

fn fig6(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let (_, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, st) = variant(o, "Stochastic")?;
    Some(vec![
        check(
            share_error(st) < share_error(h1) && share_error(st) < share_error(h2),
            format!(
                "most accurate share: error {:.3} vs History1 {:.3}, History2 {:.3}",
                share_error(st),
                share_error(h1),
                share_error(h2)
            ),
        ),
        check(
            st.total.foraged_red.mean > h1.total.foraged_red.mean
                && st.total.foraged_red.mean > h2.total.foraged_red.mean,
            format!(
                "more red foraged: {} vs History1 {}, History2 {}",
                pm(st.total.foraged_red),
                pm(h1.total.foraged_red),
                pm(h2.total.foraged_red)
            ),
        ),
        check(
            switches(h2).mean > 0.0 && switches(st).mean >= TENS_OF_TIMES * switches(h2).mean,
            format!(
                "tens of times the switches (≥ {TENS_OF_TIMES}× History2): {} vs {} ({:.0}×)",
                pm(switches(st)),
                pm(switches(h2)),
                switches(st).mean / switches(h2).mean
            ),
        ),
    ])
}

/// The swept variants of `base`, in sweep order.
fn swept<'a>(o: &'a Outcome<'_>, base: &str) -> Vec<(usize, &'a VariantSummary)> {
    o.summary.variants.iter().enumerate().filter(|(_, v)| v.base.as_deref() == Some(base)).collect()
}

fn fig7(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let h1 = swept(o, "History1");
    let h2 = swept(o, "History2");
    let ratio = swept(o, "Ratio");
    if h1.is_empty() || h1.len() != h2.len() || h1.len() != ratio.len() {
        return None;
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
        ratio_far +=
            usize::from(switches(h1[k].1).mean > 0.0 && switches(ratio[k].1).mean >= FAR_MORE * switches(h1[k].1).mean);
    }
    let n = h1.len();
    let ratios: Vec<String> =
        (0..n).map(|k| format!("{:.1}", switches(ratio[k].1).mean / switches(h1[k].1).mean.max(1e-9))).collect();
    Some(vec![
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

fn fig8(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let mut checks = Vec::new();
    let mut t20 = Vec::new();
    for base in ["History1", "History2"] {
        let points = swept(o, base);
        if points.len() < 6 {
            return None;
        }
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
        let l20 = points.iter().find(|(_, v)| v.sweep_value.as_ref().and_then(|x| x.as_f64()) == Some(20.0))?;
        t20.push(response(o, l20.0).0);
    }
    checks.push(check(
        t20[1] > t20[0],
        format!("History2 converges more slowly at L = 20: {:.0} vs {:.0} steps", t20[1], t20[0]),
    ));
    Some(checks)
}

fn fig9(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let (_, h1_10) = variant(o, "History1 (10)")?;
    let (_, h1_20) = variant(o, "History1 (20)")?;
    let (_, h2_10) = variant(o, "History2 (10)")?;
    Some(vec![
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

fn fig10(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let (iu, uniform) = variant(o, "History1")?;
    let (inw, newest) = variant(o, "History1 newest")?;
    let (tu, _) = response(o, iu);
    let (tn, _) = response(o, inw);
    Some(vec![
        check(tn < tu, format!("newest-weighted responds faster: {tn:.0} vs {tu:.0} steps")),
        check(
            switches(newest).mean < switches(uniform).mean,
            format!("newest-weighted switches less: {} vs {}", pm(switches(newest)), pm(switches(uniform))),
        ),
    ])
}

fn fig11(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let mut checks = Vec::new();
    let mut spans = Vec::new();
    for base in ["History1", "History2", "Ratio"] {
        let points = swept(o, base);
        if points.len() < 2 {
            return None;
        }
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
    Some(checks)
}

fn fig12(o: &Outcome<'_>) -> Option<Vec<Check>> {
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
    Some(vec![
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

fn fig13(o: &Outcome<'_>, reference: Option<&Outcome<'_>>) -> Option<Vec<Check>> {
    let (_, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    let mut checks = Vec::new();
    if let Some(reference) = reference {
        let (_, e1) = variant(reference, "History1")?;
        let (_, e2) = variant(reference, "History2")?;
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
    }
    checks.push(check(
        switches(h1).mean > 0.0 && switches(ratio).mean >= FAR_MORE * switches(h1).mean,
        format!(
            "switches far below Ratio's (Ratio ≥ {FAR_MORE}× History1): History1 {}, History2 {}, Ratio {}",
            pm(switches(h1)),
            pm(switches(h2)),
            pm(switches(ratio))
        ),
    ));
    Some(checks)
}

fn fig14(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let mut checks = Vec::new();
    for base in ["History1", "History2"] {
        let (_, wide) = variant(o, &format!("{base} cam30"))?;
        let (i_narrow, narrow) = variant(o, &format!("{base} cam10"))?;
        let (i_dense, dense) = variant(o, &format!("{base} cam10 150 pucks"))?;
        let (i_wide, _) = variant(o, &format!("{base} cam30"))?;
        let share = wide.phases[0].red_robot_fraction.mean;
        let foraged_share = wide.total.foraged_red.mean / foraged(wide).max(1e-9);
        checks.push(check(
            (share - 0.3).abs() < MATCH && foraged_share < 0.3,
            format!("{base} (±30°): robot share {share:.3} ≈ 0.3, foraged red share {foraged_share:.3} < 0.3 (square law 0.155)"),
        ));
        let settle = |idx: usize| {
            let curve = mean_share_curve(o, idx);
            curve.iter().position(|&s| (s - 0.3).abs() < MATCH).unwrap_or(curve.len())
        };
        checks.push(check(
            share_error(narrow) > share_error(wide) && settle(i_narrow) > settle(i_wide),
            format!(
                "{base}: the narrow camera is less accurate (error {:.3} vs {:.3}) and slower ({} vs {} steps to within {MATCH})",
                share_error(narrow),
                share_error(wide),
                settle(i_narrow),
                settle(i_wide)
            ),
        ));
        checks.push(check(
            share_error(dense) < share_error(narrow),
            format!(
                "{base}: triple density restores accuracy: error {:.3} vs {:.3} with the narrow camera alone ({} steps to settle)",
                share_error(dense),
                share_error(narrow),
                settle(i_dense)
            ),
        ));
    }
    Some(checks)
}

fn fig15(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let (_, h1) = variant(o, "History1")?;
    let (_, h2) = variant(o, "History2")?;
    let (_, ratio) = variant(o, "Ratio")?;
    Some(vec![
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

fn switch_cost(o: &Outcome<'_>) -> Option<Vec<Check>> {
    let mut checks = Vec::new();
    let mut losses = Vec::new();
    for base in ["History1", "History2", "Ratio"] {
        let points = swept(o, base);
        let (first, last) = (points.first()?.1, points.last()?.1);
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
    Some(checks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_rule() {
        let c = |holds| Check { text: String::new(), holds };
        assert_eq!(verdict(&[c(true), c(true)]), Verdict::Confirmed);
        assert_eq!(verdict(&[c(true), c(false)]), Verdict::Partly);
        assert_eq!(verdict(&[c(false), c(false)]), Verdict::NotReproduced);
    }

    #[test]
    fn every_experiment_names_a_builtin() {
        for e in EXPERIMENTS {
            assert!(crate::experiment::builtin::source(e.scenario).is_some(), "{} needs built-in {}", e.id, e.scenario);
        }
    }
}
