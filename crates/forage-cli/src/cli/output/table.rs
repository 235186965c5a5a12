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
/// share with its demand in brackets, the pucks of each task foraged and the switches, and the
/// allocation's error (the mean over tasks of |robot share − puck share| at each step); then,
/// as in the two-task table, a total row per variant of more than one phase, with every count
/// over the whole run. Every cell is a mean over runs ± `interval`.
fn tasks_table(scenario: &Scenario, summary: &Summary, interval: Interval) -> String {
    let pm = |stat: Stat, decimals: usize| format!("{:.*} ± {:.*}", decimals, stat.mean, decimals, interval.of(stat));
    let names = scenario.task_names();
    let mut header: Vec<String> = vec!["variant".into(), "steps".into()];
    header.extend(names.iter().map(|name| format!("{name} robots (demand)")));
    header.extend(names.iter().map(|name| format!("foraged {name}")));
    header.extend(["switches".into(), "error".into()]);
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
            row.extend(phase.foraged.iter().map(|&foraged| pm(foraged, 1)));
            row.extend([pm(phase.switches, 1), pm(phase.allocation_error, 3)]);
            rows.push(row);
        }
        if variant.phases.len() < 2 {
            // One phase is the whole run: a total row would repeat it.
            continue;
        }
        let t = &variant.total;
        let mut row = vec![variant.name.clone(), "total".into()];
        row.extend(names.iter().map(|_| String::new()));
        row.extend(t.foraged.iter().map(|&foraged| pm(foraged, 1)));
        row.extend([pm(t.switches, 1), String::new()]);
        rows.push(row);
    }
    let mut out = layout_table(&header, &rows);
    out.push_str(&format!(
        "\nrobots: share of robots on the task, mean over the second half of the phase, with the phase's demand in brackets; ± is {}.{}\n",
        interval.meaning(),
        interval.undefined_note(summary)
    ));
    out.push_str(
        "foraged: pucks of the task foraged; switches: task switches to every task; both are counts within the phase (the run, for total).\n",
    );
    out.push_str("error: mean over tasks of |robot share − puck share| per step, second half of the phase.\n");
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `tasks` tasks, `phases` phases of 30 steps, two policies, 2 runs.
    fn scenario(tasks: usize, phases: usize) -> Scenario {
        let mut text = String::from("runs = 2\n[world]\narena_area_m2 = 120.0\nrobots = 9\npucks = 24\n");
        for idx in 0..tasks {
            text.push_str(&format!("[[task]]\nname = \"t{idx}\"\n"));
        }
        let share = vec![format!("{}", 1.0 / tasks as f64); tasks].join(", ");
        for _ in 0..phases {
            text.push_str(&format!("[[phase]]\nsteps = 30\nshares = [{share}]\n"));
        }
        text.push_str(
            "[[variant]]\nname = \"H1\"\npolicy = \"history1\"\n[[variant]]\nname = \"R\"\npolicy = \"ratio\"\n",
        );
        forage::config::parse(&text, "test scenario").expect("the test scenario parses")
    }

    /// The table's cells of the rows of `variant`, by column name.
    fn rows<'a>(table: &'a str, header: &[&'a str], variant: &str) -> Vec<Vec<(&'a str, &'a str)>> {
        // Cells are separated by two spaces or more; a cell holds single spaces only.
        let split = |line: &'a str| -> Vec<&'a str> {
            line.split("  ").map(str::trim).filter(|c| !c.is_empty()).collect::<Vec<_>>()
        };
        table
            .lines()
            .filter(|line| line.starts_with(variant) && line[variant.len()..].starts_with("  "))
            .map(|line| {
                let cells = split(line);
                // A total row leaves its robot and error cells empty: its cells are the named ones.
                let names: Vec<&str> = if cells[1] == "total" {
                    header.iter().copied().filter(|h| !h.ends_with("(demand)") && *h != "error").collect()
                } else {
                    header.to_vec()
                };
                names.into_iter().zip(cells).collect()
            })
            .collect()
    }

    /// A table of more than two tasks gives every count (foraged per task, switches) with its
    /// ±, and a total row per variant of more than one phase whose counts are the run's: the
    /// sum of the phases' counts.
    fn check(tasks: usize, phases: usize) {
        let scenario = scenario(tasks, phases);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let results = forage::experiment::job::run_all(&scenario, &pool);
        let summary = forage::experiment::summary::summarise(&scenario, &results);
        let table = summary_table(&scenario, &summary, Interval::Sd);
        let header_line = table.lines().next().unwrap();
        let header: Vec<&str> = header_line.split("  ").map(str::trim).filter(|c| !c.is_empty()).collect();
        let names = scenario.task_names();
        for name in &names {
            assert!(header.contains(&format!("foraged {name}").as_str()), "{header:?}");
        }
        for variant in &summary.variants {
            let rows = rows(&table, &header, &variant.name);
            let totals: Vec<_> = rows.iter().filter(|r| r[1].1 == "total").collect();
            assert_eq!(rows.len(), phases + usize::from(phases > 1), "{}:\n{table}", variant.name);
            assert_eq!(totals.len(), usize::from(phases > 1), "{}:\n{table}", variant.name);
            for row in &rows {
                for (column, cell) in row.iter().filter(|(c, _)| c.starts_with("foraged ") || *c == "switches") {
                    assert!(cell.contains(" ± "), "{}: {column} is {cell:?}", variant.name);
                }
            }
            let Some(total) = totals.first() else { continue };
            for (task, name) in names.iter().enumerate() {
                let column = format!("foraged {name}");
                let cell = total.iter().find(|(c, _)| *c == column).unwrap().1;
                let printed: f64 = cell.split(" ± ").next().unwrap().parse().unwrap();
                let sum: f64 = variant.phases.iter().map(|p| p.foraged[task].mean).sum();
                assert!(
                    (printed - sum).abs() <= 0.05 + 1e-9,
                    "{}: {column} total {printed} vs phases {sum}",
                    variant.name
                );
            }
        }
    }

    #[test]
    fn the_n_task_table_has_a_total_row_and_every_count_with_its_interval() {
        for (tasks, phases) in [(3, 2), (5, 3), (4, 1)] {
            check(tasks, phases);
        }
    }
}
