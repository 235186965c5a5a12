//! The table `forage run` prints: per variant and phase, the target red share, the red-robot
//! share reached (mean ± sd over runs), pucks foraged and task switches; with more than two
//! tasks, the share of robots on every task beside its demand, and the allocation's error.

use forage::Scenario;
use forage::experiment::summary::{Stat, Summary};

/// What the ± of the table shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Interval {
    /// The standard deviation over runs (the spread of single runs).
    #[default]
    Sd,
    /// The standard error of the mean over runs.
    Se,
    /// Half the width of the 95 % confidence interval of the mean (Student's t over runs).
    Ci95,
}

impl Interval {
    /// The half-width of `stat`'s interval, or `n/a` where it is undefined (the 95 % interval
    /// of a single run, `null` in summary.json), so that the table never prints an undefined
    /// interval as ± 0.
    fn of(self, stat: Stat) -> Half {
        Half(match self {
            Interval::Sd => Some(stat.sd),
            Interval::Se => Some(stat.se),
            Interval::Ci95 => stat.ci95.map(|_| stat.ci95_half()),
        })
    }

    /// The footer's sentence on undefined intervals, when some cell of `summary` has one.
    fn undefined_note(self, summary: &Summary) -> &'static str {
        let undefined = summary.variants.iter().any(|v| self.of(v.total.switches).0.is_none());
        if undefined { " n/a: a single run has no 95 % interval (null in summary.json)." } else { "" }
    }

    fn meaning(self) -> &'static str {
        match self {
            Interval::Sd => "the sd over runs",
            Interval::Se => "the standard error of the mean over runs",
            Interval::Ci95 => "half the 95 % confidence interval of the mean (Student's t over runs)",
        }
    }
}

/// A half-width as the table prints it: formatted with the cell's precision, or `n/a`.
struct Half(Option<f64>);

impl std::fmt::Display for Half {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.0, f.precision()) {
            (Some(v), Some(decimals)) => write!(f, "{v:.decimals$}"),
            (Some(v), None) => write!(f, "{v}"),
            // Not `pad`: the cell's precision would cut the text short.
            (None, _) => f.write_str("n/a"),
        }
    }
}

/// The table of `summary`: a row per variant and phase, and a total row per variant when it has
/// more than one phase; each cell is the mean over runs ± `interval`.
pub fn summary_table(scenario: &Scenario, summary: &Summary, interval: Interval) -> String {
    if scenario.tasks.len() > 2 {
        return tasks_table(scenario, summary, interval);
    }
    let pm = |stat: Stat, decimals: usize| format!("{:.*} ± {:.*}", decimals, stat.mean, decimals, interval.of(stat));
    let names = scenario.task_names();
    let header: Vec<String> = vec![
        "variant".into(),
        "steps".into(),
        format!("target {}", names[0]),
        format!("{} robots", names[0]),
        format!("foraged {}", names[0]),
        format!("foraged {}", names[1]),
        "switches".into(),
    ];
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (variant_idx, variant) in summary.variants.iter().enumerate() {
        for (phase, spec) in variant.phases.iter().zip(&scenario.variants[variant_idx].phases) {
            rows.push(vec![
                variant.name.clone(),
                format!("{}-{}", phase.start, phase.end),
                format!("{:.2}", spec.red_fraction()),
                pm(phase.robot_fraction[0], 3),
                pm(phase.foraged[0], 1),
                pm(phase.foraged[1], 1),
                pm(phase.switches, 1),
            ]);
        }
        if variant.phases.len() < 2 {
            // One phase is the whole run: a total row would repeat it.
            continue;
        }
        let t = &variant.total;
        rows.push(vec![
            variant.name.clone(),
            "total".into(),
            String::new(),
            String::new(),
            pm(t.foraged[0], 1),
            pm(t.foraged[1], 1),
            pm(t.switches, 1),
        ]);
    }
    let mut out = layout_table(&header, &rows);
    out.push_str(&format!(
        "\n{} robots: share of robots on {}, mean over the second half of the phase; ± is {}.{}\n",
        names[0],
        names[0],
        interval.meaning(),
        interval.undefined_note(summary)
    ));
    out.push_str("switches: task switches in both directions; foraged and switches are counts within the phase.\n");
    out
}

/// The table of a scenario with more than two tasks: per variant and phase, each task's robot
/// share with its demand in brackets, the pucks foraged and switches of all tasks, and the
/// allocation's error (the mean over tasks of |robot share − puck share| at each step).
fn tasks_table(scenario: &Scenario, summary: &Summary, interval: Interval) -> String {
    let pm = |stat: Stat, decimals: usize| format!("{:.*} ± {:.*}", decimals, stat.mean, decimals, interval.of(stat));
    let names = scenario.task_names();
    let mut header: Vec<String> = vec!["variant".into(), "steps".into()];
    header.extend(names.iter().map(|name| format!("{name} robots (demand)")));
    header.extend(["foraged".into(), "switches".into(), "error".into()]);
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (variant_idx, variant) in summary.variants.iter().enumerate() {
        for (phase, spec) in variant.phases.iter().zip(&scenario.variants[variant_idx].phases) {
            let mut row = vec![variant.name.clone(), format!("{}-{}", phase.start, phase.end)];
            row.extend(
                phase
                    .robot_fraction
                    .iter()
                    .zip(&spec.shares)
                    .map(|(&robots, share)| format!("{} ({share:.2})", pm(robots, 3))),
            );
            let foraged: f64 = phase.foraged.iter().map(|s| s.mean).sum();
            row.extend([format!("{foraged:.1}"), pm(phase.switches, 1), pm(phase.allocation_error, 3)]);
            rows.push(row);
        }
    }
    let mut out = layout_table(&header, &rows);
    out.push_str(&format!(
        "\nrobots: share of robots on the task, mean over the second half of the phase, with the phase's demand in brackets; ± is {}.{}\n",
        interval.meaning(),
        interval.undefined_note(summary)
    ));
    out.push_str(
        "foraged: mean pucks of all tasks foraged in the phase; error: mean over tasks of |robot share − puck share| per step, second half.\n",
    );
    out
}

/// Aligns `rows` under `header`: the first column left, the others right.
fn layout_table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::new();
        for (i, (cell, w)) in cells.iter().zip(&widths).enumerate() {
            let pad = w - cell.chars().count();
            if i == 0 {
                s.push_str(cell);
                s.push_str(&" ".repeat(pad));
            } else {
                s.push_str("  ");
                s.push_str(&" ".repeat(pad));
                s.push_str(cell);
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(header);
    out.push_str(&line(&widths.iter().map(|&w| "-".repeat(w)).collect::<Vec<_>>()));
    for row in rows {
        out.push_str(&line(row));
    }
    out
}
