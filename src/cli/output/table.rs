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
    fn of(self, stat: Stat) -> f64 {
        match self {
            Interval::Sd => stat.sd,
            Interval::Se => stat.se,
            Interval::Ci95 => stat.ci95_half(),
        }
    }

    fn meaning(self) -> &'static str {
        match self {
            Interval::Sd => "the sd over runs",
            Interval::Se => "the standard error of the mean over runs",
            Interval::Ci95 => "half the 95 % confidence interval of the mean (Student's t over runs)",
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
        "\n{} robots: share of robots on {}, mean over the second half of the phase; ± is {}.\n",
        names[0],
        names[0],
        interval.meaning()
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
        "\nrobots: share of robots on the task, mean over the second half of the phase, with the phase's demand in brackets; ± is {}.\n",
        interval.meaning()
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
