//! The sections of `REPRODUCTION.md` headed "beyond the paper": the experiments forage adds to
//! the paper's (more tasks, the sigmoid response, adaptive thresholds, robots that leave or fail). No claim of the paper
//! is at stake, so they carry no verdict: each section says what was measured, beside the
//! non-spatial prediction where the decision logic has one.

use std::fmt::Write as _;

use rayon::prelude::*;

use forage::experiment::allocation;
use forage::experiment::nonspatial;
use forage::experiment::specialisation as spread;
use forage::experiment::specialisation::Window;
use forage::experiment::summary::{PhaseSummary, Stat, Summary, VariantSummary};
use forage::model::event::EventKind;
use forage::model::scenario::PolicySpec;
use forage::rng::RunSeed;
use forage::{RunResult, Scenario};

use crate::cli::output::{figure, plot};

/// The experiments beyond the paper, in the order `forage reproduce` runs them (after the
/// paper's), with their titles.
pub const BEYOND: [(&str, &str); 4] = [
    ("tasks3", "Three tasks: does each rule track a three-way demand?"),
    ("response", "The sigmoid response against the deterministic one"),
    ("specialisation", "Adaptive thresholds: specialists, and does the swarm still follow demand?"),
    ("removal", "Robots that leave and return, or fail: does the swarm put robots back on red?"),
];

/// Whether `id` is one of them.
pub fn is_beyond(id: &str) -> bool {
    BEYOND.iter().any(|(b, _)| *b == id)
}

/// `mean ± sd` with `decimals`.
fn pm(stat: Stat, decimals: usize) -> String {
    format!("{:.*} ± {:.*}", decimals, stat.mean, decimals, stat.sd)
}

/// The non-spatial prediction of variant `idx` at each phase's demand, per task, written as
/// `a / b / c`, or "—" where the decision logic has none.
fn predicted(scenario: &Scenario, idx: usize, phase: usize) -> Option<Vec<f64>> {
    let variant = &scenario.variants[idx];
    allocation::predict(variant, &variant.phases[phase].shares)
}

fn shares_text(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(" / ")
}

/// Writes the section of experiment `id`.
pub fn section(out: &mut String, id: &str, scenario: &Scenario, summary: &Summary, results: &[Vec<RunResult>]) {
    let title = BEYOND.iter().find(|(b, _)| *b == id).map_or("", |(_, t)| t);
    let _ = writeln!(out, "## {id} (beyond the paper)\n");
    let _ = writeln!(out, "**{title}** {}\n", scenario.description);
    let _ = writeln!(
        out,
        "*Beyond the paper:* the paper runs two tasks and one rule; this experiment is forage's ({} per variant, \
         seed {}). What is measured is reported as it comes out, with no verdict.\n",
        crate::cli::count(scenario.runs, "run", "runs"),
        scenario.seed
    );
    match id {
        "specialisation" => specialisation_section(out, scenario, summary, results),
        "removal" => removal_section(out, scenario, summary),
        _ => allocation_section(out, id, scenario, summary),
    }
}

/// tasks3 and response: per variant and phase, the share of robots on every task beside the
/// demand and the prediction, the allocation's error both ways, and the switches.
fn allocation_section(out: &mut String, id: &str, scenario: &Scenario, summary: &Summary) {
    let names = scenario.task_names();
    let _ = writeln!(
        out,
        "Per variant and phase: the share of robots on each task ({}; mean ± sd over runs of the phase's second \
         half), the demand, and the *non-spatial prediction*: the same rule, thresholds, history length and swarm \
         with every observation an independent draw at the demand (docs/model.md, \"The decision logic alone\"; — \
         where the rule has none). *Error* is the mean over tasks of |robot share − puck share|, per step (then \
         averaged over the second half) and of the half's mean shares; they rank rules differently, since a rule \
         that draws at random (the stochastic policy) is noisy at every step but right on average. Switches are \
         counted within the phase.\n",
        names.join(" / ")
    );
    let _ = writeln!(
        out,
        "| variant | phase | robots | demand | prediction | error per step | error of means | switches |\n|---|---|---|---|---|---|---|---|"
    );
    for (idx, v) in summary.variants.iter().enumerate() {
        for (k, phase) in v.phases.iter().enumerate() {
            let robots: Vec<String> = phase.robot_fraction.iter().map(|s| pm(*s, 3)).collect();
            let demand = &scenario.variants[idx].phases[k].shares;
            let prediction = predicted(scenario, idx, k).map_or("—".to_string(), |p| shares_text(&p));
            let _ = writeln!(
                out,
                "| {} | {}–{} | {} | {} | {} | {} | {} | {} |",
                v.name,
                phase.start,
                phase.end,
                robots.join(" / "),
                shares_text(demand),
                prediction,
                pm(phase.allocation_error, 3),
                pm(phase.allocation_error_of_means, 3),
                pm(phase.switches, 1)
            );
        }
    }
    let _ = writeln!(out, "\nTotals over the run (mean ± sd over runs):\n");
    let _ = writeln!(out, "| variant | switches | pucks foraged |\n|---|---|---|");
    for v in &summary.variants {
        let foraged: f64 = v.total.foraged.iter().map(|s| s.mean).sum();
        let _ = writeln!(out, "| {} | {} | {foraged:.0} |", v.name, pm(v.total.switches, 0));
    }
    let _ = writeln!(out);
    if scenario.tasks.len() > 2 {
        figure(out, id, "fig-tasks", "share of robots on each task against its demand");
    } else {
        figure(out, id, "fig-ratio", "red-robot share over time, per variant");
        figure(out, id, "fig-foraging", "foraging and switches over time");
    }
}

/// Steps per window of the specialisation tables: 12 windows of a 3000-step run.
const WINDOW_STEPS: u64 = 250;

/// specialisation: for the fixed-demand variants, the allocation and the specialists at the end
/// of the run and when thresholds saturate; for the variants on fig3's schedule, how far and how
/// fast the allocation follows the demand.
fn specialisation_section(out: &mut String, scenario: &Scenario, summary: &Summary, results: &[Vec<RunResult>]) {
    let _ = writeln!(
        out,
        "Each run is cut into windows of {WINDOW_STEPS} steps (the job's runs observed again: the same seeds give the \
         same steps, docs/model.md, \"Specialisation\"). A robot is a *specialist* in a window when it spent at least \
         95 % of it on one task; *spread* is the sd over robots of their share of the window on red (0 when every \
         robot mixes alike, √(p(1 − p)) when each is a specialist); *saturated* robots have some threshold at 0. \
         Values are means over runs; the \"last 500 steps\" columns average the last two windows.\n"
    );
    let fixed: Vec<usize> = (0..scenario.variants.len()).filter(|&i| scenario.variants[i].phases.len() == 1).collect();
    let scheduled: Vec<usize> =
        (0..scenario.variants.len()).filter(|&i| scenario.variants[i].phases.len() > 1).collect();
    let _ = writeln!(
        out,
        "At a fixed demand ({}):\n",
        scenario.variants.first().map_or(String::new(), |v| format!("red {:.0} %", 100.0 * v.phases[0].red_fraction()))
    );
    let _ = writeln!(
        out,
        "| variant | red share, last 500 steps | specialists, last 500 steps | spread, last 500 steps | saturated at the end | half saturated by step | switches |\n|---|---|---|---|---|---|---|"
    );
    for &idx in &fixed {
        let variant = &scenario.variants[idx];
        let windows = plot::mean_windows(scenario, variant, WINDOW_STEPS);
        let last: Vec<&Window> = windows.iter().rev().take(2).collect();
        let mean = |f: fn(&Window) -> f64| last.iter().map(|w| f(w)).sum::<f64>() / last.len().max(1) as f64;
        let half = windows.iter().find(|w| w.saturated >= 0.5).map_or("never".to_string(), |w| w.end.to_string());
        let v: &VariantSummary = &summary.variants[idx];
        let _ = writeln!(
            out,
            "| {} | {:.3} | {:.2} | {:.3} | {:.2} | {half} | {} |",
            v.name,
            mean(|w| w.red_share),
            mean(|w| w.specialists),
            mean(|w| w.spread),
            windows.last().map_or(0.0, |w| w.saturated),
            pm(v.total.switches, 0)
        );
    }
    if !scheduled.is_empty() {
        let _ = writeln!(
            out,
            "\nOn fig3's schedule: the red-robot share per phase (mean ± sd over runs, second half of each phase) \
             against the demand; how fast it follows the rise to 80 % (the mean red share over the first half of phase \
             2); and switches.\n"
        );
        let _ = writeln!(
            out,
            "| variant | red share per phase | demand | first half of phase 2 | switches |\n|---|---|---|---|---|"
        );
        for &idx in &scheduled {
            let variant = &scenario.variants[idx];
            let v = &summary.variants[idx];
            let shares: Vec<String> = v.phases.iter().map(|p| pm(p.robot_fraction[0], 3)).collect();
            let demand: Vec<String> = variant.phases.iter().map(|p| format!("{:.2}", p.red_fraction())).collect();
            let (start, end) = variant.phase_bounds()[1];
            let robots = variant.world.robots as f64;
            let half_end = start + (end - start) / 2;
            let early = Stat::of(results[idx].iter().map(|r| {
                let steps = &r.steps[start as usize + 1..=half_end as usize];
                steps.iter().map(|m| f64::from(m.task_robots[0]) / robots).sum::<f64>() / steps.len() as f64
            }));
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} |",
                v.name,
                shares.join(" / "),
                demand.join(" / "),
                pm(early, 3),
                pm(v.total.switches, 0)
            );
        }
    }
    let _ = writeln!(out);
    figure(out, "specialisation", "fig-specialisation", "specialists, spread and saturated thresholds over time");
    figure(out, "specialisation", "fig-ratio", "red-robot share over time, per variant");
}

/// removal: per variant, the red share of the active robots in the second half of each phase
/// beside the non-spatial prediction, the recovery after each event, the division-of-labour
/// indices of each phase, and the spread of the red thresholds just before the first event and
/// at the end (the job's runs observed again: the same seeds give the same steps).
fn removal_section(out: &mut String, scenario: &Scenario, summary: &Summary) {
    let _ = writeln!(
        out,
        "Red share: the share of the *active* robots (present and not failed) on red, mean ± sd over runs of each \
         run's mean over the second half of each phase (before the first event, while the robots are away or failed, \
         after the restore). *Prediction*: the non-spatial reference (docs/model.md, \"The decision logic alone\") \
         extended to the event: robot i holds red with its stationary probability a_i at the demand, so the robots \
         on red at the event are gone with probability a_i each and those left put Σ a_i(1 − a_i) / Σ (1 − a_i) of \
         themselves on red once their histories have renewed; restored robots bring the swarm back to Σ a_i / M \
         (the swarms of the job's runs, as they were set up; — where the rule has no prediction: Ratio, adaptive \
         thresholds, the `deficit` stimulus). Recovery: the steps until the allocation error is back within 0.05 of \
         its level before the event for 100 steps (docs/model.md §10), mean ± sd over the runs that recovered, with \
         the number of runs that did not before the next event or the end in brackets.\n"
    );
    let _ = writeln!(
        out,
        "| variant | red share before / during / after | prediction | recovery steps per event (not recovered) |\n|---|---|---|---|"
    );
    for (idx, v) in summary.variants.iter().enumerate() {
        let variant = &scenario.variants[idx];
        let shares: Vec<String> = v.phases.iter().map(|p| pm(p.robot_fraction[0], 3)).collect();
        let restored = variant.events.iter().any(|e| e.kind == EventKind::Restore);
        let demand = &variant.phases[0].shares;
        let job = (scenario.seed, scenario.first_run, scenario.runs);
        let prediction = nonspatial::removal_prediction_of(variant, demand, 0, restored, job)
            .map_or("—".to_string(), |p| shares_text(&[p.before, p.during, p.after]));
        let recovery: Vec<String> = v
            .events
            .iter()
            .map(|e| {
                // One run that recovered has no spread to show.
                let steps = match scenario.runs - e.not_recovered {
                    0 => "never".to_string(),
                    1 => format!("{:.0} in one run", e.recovery_steps.mean),
                    _ => pm(e.recovery_steps, 0),
                };
                format!("{} at {}: {steps} ({})", e.kind, e.step, e.not_recovered)
            })
            .collect();
        let _ = writeln!(out, "| {} | {} | {prediction} | {} |", v.name, shares.join(" / "), recovery.join("; "));
    }
    let _ = writeln!(
        out,
        "\nThe division of labour in each phase, before / during / after (docs/model.md §10; mean ± sd over runs): \
         Gorelick et al.'s mutual-information indices from the robot-steps of each robot on each task while active \
         within the phase, and Gautrais et al.'s specialisation F from the decisions within it (summary.json gives \
         them for the whole run too). *Threshold spread*: the sd over the active robots of their red threshold just \
         before the first event and at the end, averaged over runs (it changes only where thresholds adapt, or as \
         the robots present change; — for Ratio and Stochastic, which use no threshold).\n"
    );
    let _ = writeln!(
        out,
        "| variant | DOL robots → tasks | DOL tasks → robots | DOL symmetric | specialisation F | threshold spread before / end |\n|---|---|---|---|---|---|"
    );
    for (idx, v) in summary.variants.iter().enumerate() {
        let variant = &scenario.variants[idx];
        let per_phase = |f: fn(&PhaseSummary) -> Stat| -> String {
            v.phases.iter().map(|p| pm(f(p), 3)).collect::<Vec<_>>().join(" / ")
        };
        let spread = if matches!(variant.policy, PolicySpec::Ratio { .. } | PolicySpec::Stochastic) {
            "—".to_string()
        } else {
            let before = variant.events.first().map_or(0, |e| e.step);
            let at = [before, variant.total_steps()];
            let runs: Vec<Vec<f64>> = (scenario.first_run..scenario.first_run + scenario.runs)
                .into_par_iter()
                .map(|run_idx| {
                    spread::threshold_spread(scenario, variant, RunSeed::for_run(scenario.seed, run_idx), &at)
                })
                .collect();
            let mean = |k: usize| runs.iter().map(|r| r[k]).sum::<f64>() / runs.len().max(1) as f64;
            format!("{:.3} / {:.3}", mean(0), mean(1))
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {spread} |",
            v.name,
            per_phase(|p| p.dol_robots_to_tasks),
            per_phase(|p| p.dol_tasks_to_robots),
            per_phase(|p| p.dol_symmetric),
            per_phase(|p| p.specialisation_f),
        );
    }
    let _ = writeln!(out);
    figure(out, "removal", "fig-events", "red share of the active robots over time, per variant, events marked");
    figure(out, "removal", "fig-ratio", "red-robot share of the active robots over time, per variant");
}
