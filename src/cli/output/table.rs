//! The table `forage run` prints: per variant and phase, the target red share, the red-robot
//! share reached (mean ± sd over runs), pucks foraged and task switches.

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
    let pm = |stat: Stat, decimals: usize| format!("{:.*} ± {:.*}", decimals, stat.mean, decimals, interval.of(stat));
    let header = ["variant", "steps", "target red", "red robots", "foraged red", "foraged green", "switches"];
    let mut rows: Vec<[String; 7]> = Vec::new();
    for (variant_idx, variant) in summary.variants.iter().enumerate() {
        for (phase, spec) in variant.phases.iter().zip(&scenario.variants[variant_idx].phases) {
            rows.push([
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
        rows.push([
            variant.name.clone(),
            "total".into(),
            String::new(),
            String::new(),
            pm(t.foraged[0], 1),
            pm(t.foraged[1], 1),
            pm(t.switches, 1),
        ]);
    }
    let mut widths = header.map(|h| h.chars().count());
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::new();
        for (i, (cell, w)) in cells.iter().zip(widths).enumerate() {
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
    let mut out = line(&header.map(String::from));
    out.push_str(&line(&widths.map(|w| "-".repeat(w))));
    for row in &rows {
        out.push_str(&line(row));
    }
    out.push_str(&format!(
        "\nred robots: share of robots on red, mean over the second half of the phase; ± is {}.\n",
        interval.meaning()
    ));
    out.push_str("switches: task switches in both directions; foraged and switches are counts within the phase.\n");
    out
}
