//! The paper's claims (SPEC §6) as checks computed from a finished experiment, and the rule
//! that turns them into a verdict. Each experiment lists the claim as the paper states it and
//! a few checks, each a comparison of measured numbers written out with those numbers. The
//! verdict rule is the same everywhere: *confirmed* when every check holds, *not reproduced*
//! when none does, *partly* otherwise. Thresholds that read words such as "far more" are
//! stated beside each check and were fixed before looking at the results; they are never
//! tuned to make a claim pass.

mod allocation;
mod robustness;
mod switching;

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
        "fig3" => switching::fig3(outcome)?,
        "fig4" => allocation::fig4(outcome)?,
        "fig5" => allocation::fig5(outcome)?,
        "fig6" => allocation::fig6(outcome)?,
        "fig7" => switching::fig7(outcome)?,
        "fig8" => switching::fig8(outcome)?,
        "fig9" => switching::fig9(outcome)?,
        "fig10" => switching::fig10(outcome)?,
        "fig11" => switching::fig11(outcome)?,
        "fig12" => robustness::fig12(outcome)?,
        "fig13" => robustness::fig13(outcome, reference)?,
        "fig14" => allocation::fig14(outcome)?,
        "fig15" => robustness::fig15(outcome)?,
        "switch-cost" => robustness::switch_cost(outcome)?,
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

/// The swept variants of `base`, in sweep order.
fn swept<'a>(o: &'a Outcome<'_>, base: &str) -> Vec<(usize, &'a VariantSummary)> {
    o.summary.variants.iter().enumerate().filter(|(_, v)| v.base.as_deref() == Some(base)).collect()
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
