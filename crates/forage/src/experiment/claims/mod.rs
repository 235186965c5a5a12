//! The paper's claims (its Figs. 3–15, REPRODUCTION.md) as checks computed from a finished
//! experiment, and the rule that turns them into a verdict. Each experiment lists the claim as
//! the paper states it and a few checks, each a comparison of measured numbers written out with
//! those numbers and a margin with its standard error (`margin`): a check holds, fails or is
//! inconclusive by the 2-standard-error rule. The verdict rule is the same everywhere:
//! *confirmed* when every check holds, *inconclusive* when every check is, *not reproduced*
//! when none holds and one fails, *partly* otherwise. Thresholds that read words such as "far
//! more" are stated beside each check and were fixed before looking at the results; they are
//! never tuned to make a claim pass.

mod allocation;
mod margin;
mod numbers;
mod robustness;
mod rules;
mod switching;

pub use margin::{DECIDING_SE, Estimate, Finding, Part, RESAMPLES};
pub use rules::rules;

use crate::experiment::summary::{Stat, Summary, VariantSummary};
use crate::model::measure::{RunResult, robot_share};
use crate::model::scenario::Scenario;

/// "Far more" / "≫" in the paper is read as at least this factor.
pub const FAR_MORE: f64 = 5.0;
/// "Tens of times" is read as at least this factor.
pub const TENS_OF_TIMES: f64 = 10.0;
/// A red-robot share "matches" the puck share within this distance.
pub const MATCH: f64 = 0.05;
/// The paper averages 20 independent runs per experiment (§4); with fewer, more checks come out
/// inconclusive.
pub const PAPER_RUNS: u64 = 20;

/// A finished experiment: its scenario, summary and per-run results.
#[derive(Clone, Copy)]
pub struct Outcome<'a> {
    /// The scenario that ran.
    pub scenario: &'a Scenario,
    /// Its summary (`summary::summarise` of the results).
    pub summary: &'a Summary,
    /// Its results, `[variant][run]`.
    pub results: &'a [Vec<RunResult>],
}

/// What the checks of a claim say together ([`verdict`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every check holds.
    Confirmed,
    /// Some checks hold and others fail or are inconclusive.
    Partly,
    /// No check holds and one fails.
    NotReproduced,
    /// Every check is inconclusive: more runs are needed to say anything.
    Inconclusive,
}

impl Verdict {
    /// The words REPRODUCTION.md writes for it.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Confirmed => "confirmed",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not reproduced",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// One check behind a claim: its text with the numbers it compared, and its comparisons, each a
/// margin in the claim's direction (one for most checks; one per red share, per model or per
/// phase for a check that asks "at every …").
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What the check compared, with the numbers it compared.
    pub text: String,
    /// Its comparisons (at least one).
    pub parts: Vec<Part>,
}

impl Check {
    /// What the check says: holds when every comparison holds, fails when one fails,
    /// inconclusive otherwise.
    pub fn finding(&self) -> Finding {
        margin::all_of(&self.parts)
    }

    /// Whether the check holds.
    pub fn holds(&self) -> bool {
        self.finding() == Finding::Holds
    }

    /// The comparison that decides the finding (the tightest that holds, the worst that fails,
    /// the weakest that is undecided).
    pub fn deciding(&self) -> &Part {
        // Invariant: every check is built with at least one comparison (`check` asserts it).
        margin::deciding(&self.parts).expect("a check has a comparison")
    }

    /// About how many runs per variant would decide every undecided comparison at the spread
    /// observed over `runs` runs; `None` when one of them has a margin of exactly zero.
    pub fn runs_to_decide(&self, runs: u64) -> Option<u64> {
        margin::runs_to_decide(&self.parts, runs)
    }
}

/// A claim checked on an outcome ([`assess`]): its checks and their verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Assessment {
    /// The checks, in the order the report lists them.
    pub checks: Vec<Check>,
    /// What they say together.
    pub verdict: Verdict,
}

/// The verdict rule: every check holds → confirmed; every check inconclusive → inconclusive;
/// none holds (and one fails) → not reproduced; some hold → partly.
pub fn verdict(checks: &[Check]) -> Verdict {
    let held = checks.iter().filter(|c| c.finding() == Finding::Holds).count();
    let failed = checks.iter().filter(|c| c.finding() == Finding::Fails).count();
    if held == checks.len() {
        Verdict::Confirmed
    } else if held == 0 && failed == 0 {
        Verdict::Inconclusive
    } else if held == 0 {
        Verdict::NotReproduced
    } else {
        Verdict::Partly
    }
}

/// An experiment of the paper: which built-in scenario runs it and what the paper claims.
pub struct Experiment {
    /// The id `forage reproduce` takes (`fig3`, …, `switch-cost`).
    pub id: &'static str,
    /// The built-in scenario that runs it.
    pub scenario: &'static str,
    /// The heading of its section in REPRODUCTION.md.
    pub title: &'static str,
    /// What the paper claims, in a sentence.
    pub claim: &'static str,
}

/// The paper's experiments, in the order REPRODUCTION.md reports them.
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

/// Why a claim could not be checked. Every experiment's built-in holds what its claim needs, so
/// either error means the caller asked for an experiment that does not exist or the built-ins
/// and the checks have drifted apart (a variant was renamed, a sweep shortened): a bug to fix,
/// never a verdict to print.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ClaimError {
    /// No experiment in [`EXPERIMENTS`] has this id.
    #[error("no experiment of the paper is named `{0}`")]
    UnknownExperiment(String),
    /// The outcome lacks what the experiment's claim needs.
    #[error("the claim of {experiment} cannot be checked: {missing}")]
    Incomplete {
        /// The experiment's id.
        experiment: String,
        /// What the outcome lacks.
        missing: Missing,
    },
}

/// What an outcome lacks that a claim needs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Missing {
    /// A variant the claim compares, by name.
    #[error("the runs have no variant named `{0}`")]
    Variant(String),
    /// Enough swept variants of a base.
    #[error("the runs sweep {base} over {found} values, the claim needs {needed}")]
    Sweep {
        /// The base variant swept.
        base: String,
        /// Its swept variants in the outcome.
        found: usize,
        /// The fewest the claim needs.
        needed: usize,
    },
    /// A point of a sweep the claim reads (fig8's L = 20).
    #[error("the sweep of {base} has no point at {value}")]
    SweepPoint {
        /// The base variant swept.
        base: String,
        /// The point, as the message writes it.
        value: String,
    },
    /// Enough robots for a claim about some of them (fig4's lowest and highest thresholds).
    #[error("variant `{variant}` has {robots} robots, the claim needs at least {needed}")]
    Robots {
        /// The variant.
        variant: String,
        /// Its robots.
        robots: usize,
        /// The fewest the claim needs.
        needed: usize,
    },
    /// The outcome of another experiment the claim compares with (fig13's fig3).
    #[error("the claim compares with {0}, whose outcome was not given")]
    Reference(&'static str),
    /// A variant of that other experiment.
    #[error("its reference {reference} has no variant named `{variant}`")]
    ReferenceVariant {
        /// The other experiment's id.
        reference: &'static str,
        /// The variant it lacks.
        variant: String,
    },
    /// Exactly two tasks, red and green, for a claim about them (most of the paper's).
    #[error("the claim is about red and green, and the runs have {tasks} tasks")]
    TwoTasks {
        /// The outcome's number of tasks.
        tasks: usize,
    },
}

/// Checks the claim of experiment `id`. `reference` is fig3's outcome, which fig13's claim
/// compares with; the other experiments ignore it. Fails for an unknown id and for an outcome
/// that lacks a variant (or sweep point, or reference) its claim needs.
pub fn assess(id: &str, outcome: &Outcome<'_>, reference: Option<&Outcome<'_>>) -> Result<Assessment, ClaimError> {
    let checks = match id {
        "fig3" => switching::fig3(outcome),
        "fig4" => allocation::fig4(outcome),
        "fig5" => allocation::fig5(outcome),
        "fig6" => allocation::fig6(outcome),
        "fig7" => switching::fig7(outcome),
        "fig8" => switching::fig8(outcome),
        "fig9" => switching::fig9(outcome),
        "fig10" => switching::fig10(outcome),
        "fig11" => switching::fig11(outcome),
        "fig12" => robustness::fig12(outcome),
        "fig13" => robustness::fig13(outcome, reference),
        "fig14" => allocation::fig14(outcome),
        "fig15" => robustness::fig15(outcome),
        "switch-cost" => robustness::switch_cost(outcome),
        _ => return Err(ClaimError::UnknownExperiment(id.to_string())),
    }
    .map_err(|missing| ClaimError::Incomplete { experiment: id.to_string(), missing })?;
    let verdict = verdict(&checks);
    Ok(Assessment { checks, verdict })
}

/// What a claim's checks give: the checks, or what the outcome lacks for them.
type Checks = Result<Vec<Check>, Missing>;

// ---------------------------------------------------------------------------------------------
// Measures derived from an outcome.

/// An outcome whose scenario has exactly two tasks, red (task 0) and green (task 1): what a
/// claim about red and green reads. Only [`red_and_green`] makes one, and every measure of red
/// alone (the red-robot share, the share error, a robot's red share) takes one, so that no
/// claim can read task 0 of an outcome of other tasks as if it were red against green.
#[derive(Clone, Copy)]
struct RedGreen<'o, 'a>(&'o Outcome<'a>);

impl<'a> std::ops::Deref for RedGreen<'_, 'a> {
    type Target = Outcome<'a>;

    fn deref(&self) -> &Outcome<'a> {
        self.0
    }
}

/// `o` as an outcome of red and green, or what it lacks for a claim about them.
fn red_and_green<'o, 'a>(o: &'o Outcome<'a>) -> Result<RedGreen<'o, 'a>, Missing> {
    match o.scenario.tasks.len() {
        2 => Ok(RedGreen(o)),
        tasks => Err(Missing::TwoTasks { tasks }),
    }
}

/// Variant `name` of the outcome, with its index.
fn variant<'a>(o: &'a Outcome<'_>, name: &str) -> Result<(usize, &'a VariantSummary), Missing> {
    o.summary
        .variants
        .iter()
        .enumerate()
        .find(|(_, v)| v.name == name)
        .ok_or_else(|| Missing::Variant(name.to_string()))
}

/// The share error of a variant of red and green: the mean over its phases of |red-robot share
/// − red puck share|, the robot share taken over each phase's second half (the summary's
/// `red_robot_fraction` and `red_puck_fraction`). Of a variant of more tasks it would be task
/// 0's error alone; `PhaseSummary::allocation_error_of_means` is the N-task measure.
pub fn share_error(v: &VariantSummary) -> f64 {
    v.phases.iter().map(|p| (p.robot_fraction[0].mean - p.puck_fraction[0].mean).abs()).sum::<f64>()
        / v.phases.len().max(1) as f64
}

/// The share error of variant `idx` with its bootstrap standard error (the error of the mean
/// shares of each resample of the runs).
fn share_error_of(o: &RedGreen<'_, '_>, idx: usize) -> Estimate {
    let shares = numbers::run_shares(o, idx);
    let phases = shares.first().map_or(0, Vec::len);
    let se = margin::bootstrap(shares.len(), o.scenario.seed, idx, |picks| {
        let n = picks.len() as f64;
        (0..phases)
            .map(|p| {
                let robot = picks.iter().map(|&r| shares[r][p].0).sum::<f64>() / n;
                let puck = picks.iter().map(|&r| shares[r][p].1).sum::<f64>() / n;
                (robot - puck).abs()
            })
            .sum::<f64>()
            / phases.max(1) as f64
    })
    .se;
    Estimate { value: share_error(&o.summary.variants[idx]), se }
}

fn switches(v: &VariantSummary) -> Stat {
    v.total.switches
}

/// Each run's red-robot share (of the active robots) at every step, for variant `variant_idx`.
fn run_curves(o: &RedGreen<'_, '_>, variant_idx: usize) -> Vec<Vec<f64>> {
    let robots = o.scenario.variants[variant_idx].world.robots;
    o.results[variant_idx].iter().map(|r| r.steps.iter().map(|m| robot_share(m, 0, robots)).collect()).collect()
}

/// The mean over the picked runs of their curves, step by step.
fn mean_curve(curves: &[Vec<f64>], picks: &[usize]) -> Vec<f64> {
    let n_steps = curves.first().map_or(0, Vec::len);
    (0..n_steps).map(|s| picks.iter().map(|&r| curves[r][s]).sum::<f64>() / picks.len() as f64).collect()
}

/// The mean over runs of the red-robot share at every step.
fn mean_share_curve(o: &RedGreen<'_, '_>, variant_idx: usize) -> Vec<f64> {
    let curves = run_curves(o, variant_idx);
    mean_curve(&curves, &(0..curves.len()).collect::<Vec<_>>())
}

/// A number read off variant `idx`'s mean curve over runs, with its bootstrap standard error
/// (the number read off the mean curve of each resample of the runs).
fn on_mean_curve(o: &RedGreen<'_, '_>, idx: usize, read: impl Fn(&[f64]) -> f64) -> Estimate {
    let curves = run_curves(o, idx);
    margin::bootstrap(curves.len(), o.scenario.seed, idx, |picks| read(&mean_curve(&curves, picks)))
}

/// After each change of demand, on `curve`: the steps until the curve first comes within
/// `MATCH` of the new target (the phase length when it never does: how fast it *converges*),
/// and the largest excursion past the target, averaged over the changes.
fn response(curve: &[f64], variant: &crate::model::scenario::Variant) -> (f64, f64) {
    let bounds = variant.phase_bounds();
    let (mut time, mut overshoot, mut changes) = (0.0, 0.0, 0.0);
    for (k, &(start, end)) in bounds.iter().enumerate().skip(1) {
        let target = variant.phases[k].red_fraction();
        let rising = target > variant.phases[k - 1].red_fraction();
        let phase = &curve[start as usize + 1..=end as usize];
        let reached = phase.iter().position(|&s| (s - target).abs() < MATCH).unwrap_or(phase.len());
        let past = phase.iter().map(|&s| if rising { s - target } else { target - s }).fold(0.0, f64::max);
        time += reached as f64;
        overshoot += past;
        changes += 1.0;
    }
    if changes == 0.0 { (0.0, 0.0) } else { (time / changes, overshoot / changes) }
}

/// The convergence time of [`response`] on variant `idx`'s mean curve, with its standard error.
fn convergence_time(o: &RedGreen<'_, '_>, idx: usize) -> Estimate {
    let variant = &o.scenario.variants[idx];
    on_mean_curve(o, idx, |curve| response(curve, variant).0)
}

/// The overshoot of [`response`] on variant `idx`'s mean curve, with its standard error.
fn overshoot(o: &RedGreen<'_, '_>, idx: usize) -> Estimate {
    let variant = &o.scenario.variants[idx];
    on_mean_curve(o, idx, |curve| response(curve, variant).1)
}

/// A check of one or more comparisons. Invariant: at least one.
fn check(text: String, parts: Vec<Part>) -> Check {
    assert!(!parts.is_empty(), "the check `{text}` compares nothing");
    Check { text, parts }
}

/// A comparison named `what` (the name shows in the report when a check has several).
fn part(what: impl Into<String>, margin: Estimate) -> Part {
    Part { what: what.into(), margin }
}

/// The only comparison of a check.
fn only(margin: Estimate) -> Vec<Part> {
    vec![part("", margin)]
}

/// `more − factor × less` of two means: the margin of "at least `factor` times" (the reading of
/// "far more" and "tens of times"), with Welch's standard error.
fn at_least(more: Stat, less: Stat, factor: f64) -> Estimate {
    Estimate::mean(more).minus(Estimate::mean(less).times(factor))
}

/// `more − less` of two means, with Welch's standard error.
fn above(more: Stat, less: Stat) -> Estimate {
    Estimate::mean(more).minus(Estimate::mean(less))
}

/// The swept variants of `base`, in sweep order.
fn swept<'a>(o: &'a Outcome<'_>, base: &str) -> Vec<(usize, &'a VariantSummary)> {
    o.summary.variants.iter().enumerate().filter(|(_, v)| v.base.as_deref() == Some(base)).collect()
}

/// The swept variants of `base`, in sweep order, when there are at least `needed` of them.
fn swept_at_least<'a>(
    o: &'a Outcome<'_>,
    base: &str,
    needed: usize,
) -> Result<Vec<(usize, &'a VariantSummary)>, Missing> {
    let points = swept(o, base);
    if points.len() < needed {
        return Err(Missing::Sweep { base: base.to_string(), found: points.len(), needed });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_rule() {
        let c = |value: f64| Check { text: String::new(), parts: only(Estimate { value, se: 1.0 }) };
        let (holds, fails, open) = (c(3.0), c(-3.0), c(0.5));
        let check = |checks: &[&Check], want: Verdict| {
            let checks: Vec<Check> = checks.iter().map(|&c| c.clone()).collect();
            assert_eq!(verdict(&checks), want, "{:?}", checks.iter().map(Check::finding).collect::<Vec<_>>());
        };
        check(&[&holds, &holds], Verdict::Confirmed);
        check(&[&holds, &fails], Verdict::Partly);
        check(&[&holds, &open], Verdict::Partly);
        check(&[&fails, &fails], Verdict::NotReproduced);
        check(&[&fails, &open], Verdict::NotReproduced);
        check(&[&open, &open], Verdict::Inconclusive);
        check(&[&open], Verdict::Inconclusive);
    }

    #[test]
    fn every_experiment_names_a_builtin() {
        for e in EXPERIMENTS {
            assert!(crate::experiment::builtin::source(e.scenario).is_some(), "{} needs built-in {}", e.id, e.scenario);
        }
    }

    /// A finished experiment held by the test, for `Outcome` to borrow.
    struct Finished {
        scenario: Scenario,
        summary: Summary,
        results: Vec<Vec<RunResult>>,
    }

    impl Finished {
        fn outcome(&self) -> Outcome<'_> {
            Outcome { scenario: &self.scenario, summary: &self.summary, results: &self.results }
        }
    }

    /// Built-in `name` cut to one run of 10 steps per phase: enough for every claim to find the
    /// variants it needs, far too short for its verdict to mean anything.
    fn tiny(name: &str) -> Finished {
        let mut scenario = crate::experiment::builtin::load(name).unwrap().unwrap();
        scenario.runs = 1;
        for phase in scenario.phases.iter_mut().chain(scenario.variants.iter_mut().flat_map(|v| v.phases.iter_mut())) {
            phase.steps = 10;
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let results = crate::experiment::job::run_all(&scenario, &pool);
        let summary = crate::experiment::summary::summarise(&scenario, &results);
        Finished { scenario, summary, results }
    }

    /// Renaming a variant the claim needs makes `assess` fail and name that variant, where it
    /// once returned "not assessed". One case per way a claim looks a variant up: by name, by
    /// a name built from a base (fig14), and as a sweep over a base (fig8, fig11).
    #[test]
    fn a_renamed_variant_fails_the_assessment_and_names_the_variant() {
        let by_name = |v: &str| Missing::Variant(v.to_string());
        let sweep = |base: &str, needed| Missing::Sweep { base: base.to_string(), found: 0, needed };
        let cases = [
            ("fig3", "History2", by_name("History2")),
            ("fig9", "History1 (20)", by_name("History1 (20)")),
            ("fig10", "History1 newest", by_name("History1 newest")),
            ("fig14", "History2 cam10 150 pucks", by_name("History2 cam10 150 pucks")),
            ("fig8", "History1", sweep("History1", 6)),
            ("fig11", "Ratio", sweep("Ratio", 2)),
        ];
        for (id, renamed, missing) in cases {
            let mut f = tiny(id);
            assert!(assess(id, &f.outcome(), None).is_ok(), "{id} before renaming");
            let mut hits = 0;
            for v in &mut f.summary.variants {
                if v.name == renamed {
                    v.name = format!("{renamed}, renamed");
                    hits += 1;
                }
                if v.base.as_deref() == Some(renamed) {
                    v.base = Some(format!("{renamed}, renamed"));
                    hits += 1;
                }
            }
            assert!(hits > 0, "{id} has no variant {renamed} to rename");
            let err = assess(id, &f.outcome(), None).unwrap_err();
            assert_eq!(err, ClaimError::Incomplete { experiment: id.to_string(), missing }, "{id}");
            let message = err.to_string();
            assert!(message.contains(id) && message.contains(renamed), "{message}");
        }
    }

    /// The per-run shares behind the share error's standard error are the summary's: their mean
    /// over runs is each phase's mean share, so the bootstrap measures the spread of the very
    /// number the checks compare.
    #[test]
    fn the_per_run_shares_average_to_the_summary() {
        let f = tiny("fig3");
        let outcome = f.outcome();
        let o = red_and_green(&outcome).unwrap();
        for (idx, v) in f.summary.variants.iter().enumerate() {
            let shares = numbers::run_shares(&o, idx);
            for (k, phase) in v.phases.iter().enumerate() {
                let n = shares.len() as f64;
                let robot = shares.iter().map(|run| run[k].0).sum::<f64>() / n;
                let puck = shares.iter().map(|run| run[k].1).sum::<f64>() / n;
                assert!((robot - phase.robot_fraction[0].mean).abs() < 1e-12, "{} phase {k}", v.name);
                assert!((puck - phase.puck_fraction[0].mean).abs() < 1e-12, "{} phase {k}", v.name);
            }
            let e = share_error_of(&o, idx);
            assert_eq!(e.value, share_error(v));
            assert!(e.se >= 0.0 && e.se.is_finite());
        }
    }

    /// A three-task job with fig3's variant names: the claims about red and green refuse it with
    /// `Missing::TwoTasks` (fig13 also when its reference has three), fig3's claim counts the
    /// pucks of all three tasks, and the claims about sweeps look for their sweeps, not for
    /// red and green.
    #[test]
    fn claims_count_every_task_or_refuse_an_outcome_that_is_not_red_and_green() {
        let text = "runs = 2\n[[task]]\nname = \"a\"\n[[task]]\nname = \"b\"\n[[task]]\nname = \"c\"\n\
                    [[phase]]\nsteps = 150\nshares = [0.5, 0.3, 0.2]\n[[phase]]\nsteps = 150\nshares = [0.2, 0.3, 0.5]\n\
                    [[variant]]\nname = \"History1\"\npolicy = \"history1\"\n\
                    [[variant]]\nname = \"History2\"\npolicy = \"history2\"\n\
                    [[variant]]\nname = \"Ratio\"\npolicy = \"ratio\"\n";
        let scenario = crate::config::parse(text, "three tasks").unwrap_or_else(|e| panic!("{e}"));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let results = crate::experiment::job::run_all(&scenario, &pool);
        let summary = crate::experiment::summary::summarise(&scenario, &results);
        let f = Finished { scenario, summary, results };
        let three = Missing::TwoTasks { tasks: 3 };
        for id in ["fig4", "fig5", "fig6", "fig8", "fig9", "fig10", "fig12", "fig13", "fig14", "fig15"] {
            let err = assess(id, &f.outcome(), Some(&f.outcome())).unwrap_err();
            assert_eq!(err, ClaimError::Incomplete { experiment: id.to_string(), missing: three.clone() }, "{id}");
            assert!(err.to_string().contains("about red and green, and the runs have 3 tasks"), "{err}");
        }
        let reference = tiny("fig3");
        let err = assess("fig13", &reference.outcome(), Some(&f.outcome())).unwrap_err();
        assert_eq!(err, ClaimError::Incomplete { experiment: "fig13".to_string(), missing: three });
        for (id, base) in [("fig7", "History1"), ("fig11", "History1"), ("switch-cost", "History1")] {
            let err = assess(id, &f.outcome(), None).unwrap_err();
            assert!(
                matches!(&err, ClaimError::Incomplete { missing: Missing::Sweep { base: b, .. }, .. } if b == base),
                "{id}: {err}"
            );
        }
        // fig3's "forages most" compares every task's pucks: each run's total over the three.
        let fig3 = assess("fig3", &f.outcome(), None).unwrap();
        let runs_of = |idx: usize, tasks: usize| {
            Stat::of(f.results[idx].iter().map(|r| r.last().foraged[..tasks].iter().sum::<u64>() as f64))
        };
        let totals = |idx: usize| runs_of(idx, 3);
        for idx in 0..3 {
            assert!(totals(idx).mean > runs_of(idx, 2).mean, "variant {idx} forages task c, so the sum tells");
        }
        let most = &fig3.checks[1];
        let want = numbers::vs_each(totals(1), &[("History1", totals(0)), ("Ratio", totals(2))], 1);
        assert_eq!(most.text, format!("History2 forages most: pucks {want}"));
    }

    #[test]
    fn an_unknown_experiment_and_fig13_without_its_reference_are_errors() {
        let f = tiny("fig13");
        assert_eq!(assess("fig99", &f.outcome(), None), Err(ClaimError::UnknownExperiment("fig99".to_string())));
        let missing = Missing::Reference("fig3");
        assert_eq!(
            assess("fig13", &f.outcome(), None),
            Err(ClaimError::Incomplete { experiment: "fig13".to_string(), missing })
        );
        let reference = tiny("fig3");
        assert!(assess("fig13", &f.outcome(), Some(&reference.outcome())).is_ok());
    }
}
