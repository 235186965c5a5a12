//! The table `forage run` prints: per variant and phase, the robots' shares against the demand,
//! the pucks of each task foraged and the task switches (mean ± sd over runs): for two tasks the
//! first task's target and robot share, for more every task's share beside its demand and the
//! allocation's error.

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

/// How the table gives the robots' shares. Every other column is the same for any number of
/// tasks (the pucks of each task foraged, then the switches), so the two layouts differ only
/// here and in the footer's words.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Shares {
    /// Two tasks: the first task's demand and robot share, which fix the second's (the paper's
    /// tables of red against green). Its bytes are what the two-task build always printed, so a
    /// two-task table is not laid out as the N-task one would lay it out.
    FirstTask,
    /// More tasks: each task's robot share with its demand in brackets, and the allocation's
    /// error (the mean over tasks of |robot share − puck share| at each step).
    EveryTask,
}

/// The table of `summary`: a row per variant and phase, and a total row per variant when it has
/// more than one phase, with every count over the whole run; each cell is the mean over runs
/// ± `interval`.
pub fn summary_table(scenario: &Scenario, summary: &Summary, interval: Interval) -> String {
    let shares = if scenario.tasks.len() > 2 { Shares::EveryTask } else { Shares::FirstTask };
    let pm = |stat: Stat, decimals: usize| format!("{:.*} ± {:.*}", decimals, stat.mean, decimals, interval.of(stat));
    let names = scenario.task_names();
    let mut header: Vec<String> = vec!["variant".into(), "steps".into()];
    match shares {
        Shares::FirstTask => header.extend([format!("target {}", names[0]), format!("{} robots", names[0])]),
        Shares::EveryTask => header.extend(names.iter().map(|name| format!("{name} robots (demand)"))),
    }
    header.extend(names.iter().map(|name| format!("foraged {name}")));
    header.push("switches".into());
    if shares == Shares::EveryTask {
        header.push("error".into());
    }
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (variant_idx, variant) in summary.variants.iter().enumerate() {
        for (phase, spec) in variant.phases.iter().zip(&scenario.variants[variant_idx].phases) {
            let mut row = vec![variant.name.clone(), format!("{}-{}", phase.start, phase.end)];
            match shares {
                Shares::FirstTask => row.extend([format!("{:.2}", spec.shares[0]), pm(phase.robot_fraction[0], 3)]),
                Shares::EveryTask => row.extend(
                    phase
                        .robot_fraction
                        .iter()
                        .zip(&spec.shares)
                        .map(|(&robots, share)| format!("{} ({share:.2})", pm(robots, 3))),
                ),
            }
            row.extend(phase.foraged.iter().map(|&foraged| pm(foraged, 1)));
            row.push(pm(phase.switches, 1));
            if shares == Shares::EveryTask {
                row.push(pm(phase.allocation_error, 3));
            }
            rows.push(row);
        }
        if variant.phases.len() < 2 {
            // One phase is the whole run: a total row would repeat it.
            continue;
        }
        let t = &variant.total;
        let mut row = vec![variant.name.clone(), "total".into()];
        let share_cells = match shares {
            Shares::FirstTask => 2,
            Shares::EveryTask => names.len(),
        };
        row.extend(std::iter::repeat_n(String::new(), share_cells));
        row.extend(t.foraged.iter().map(|&foraged| pm(foraged, 1)));
        row.push(pm(t.switches, 1));
        // The total row has no error: the allocation is measured per phase. Its empty cell is
        // left off, as trailing spaces are.
        rows.push(row);
    }
    let mut out = layout_table(&header, &rows);
    match shares {
        Shares::FirstTask => {
            out.push_str(&format!(
                "\n{} robots: share of robots on {}, mean over the second half of the phase; ± is {}.{}\n",
                names[0],
                names[0],
                interval.meaning(),
                interval.undefined_note(summary)
            ));
            out.push_str(
                "switches: task switches in both directions; foraged and switches are counts within the phase.\n",
            );
        }
        Shares::EveryTask => {
            out.push_str(&format!(
                "\nrobots: share of robots on the task, mean over the second half of the phase, with the phase's demand in brackets; ± is {}.{}\n",
                interval.meaning(),
                interval.undefined_note(summary)
            ));
            out.push_str(
                "foraged: pucks of the task foraged; switches: task switches to every task; both are counts within the phase (the run, for total).\n",
            );
            out.push_str("error: mean over tasks of |robot share − puck share| per step, second half of the phase.\n");
        }
    }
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

    /// A job of two variants over two phases of two steps, from hand-made runs (two runs per
    /// variant, which differ by one red robot and one green puck at the end), so that the
    /// table's bytes depend on nothing but its layout.
    fn made_up_job(tasks: &[&str]) -> (Scenario, forage::experiment::summary::Summary) {
        let mut text = String::from("name = \"made-up\"\nruns = 2\n[world]\nrobots = 4\npucks = 4\n");
        for name in tasks {
            text.push_str(&format!("[[task]]\nname = \"{name}\"\n"));
        }
        let even = vec![format!("{}", 1.0 / tasks.len() as f64); tasks.len()].join(", ");
        text.push_str(&format!("[[phase]]\nsteps = 2\nshares = [{even}]\n[[phase]]\nsteps = 2\nshares = [{even}]\n"));
        text.push_str(
            "[[variant]]\nname = \"F\"\npolicy = \"fixed\"\n[[variant]]\nname = \"Longer name\"\npolicy = \"fixed\"\n",
        );
        let scenario = forage::config::parse(&text, "made up").expect("the made-up scenario parses");
        let run = |extra: u64| {
            let steps = (0..5u64)
                .map(|step| {
                    let mut m = forage::StepMeasures { step, ..Default::default() };
                    m.task_robots[0] = 1 + u32::from(step >= 3) + extra as u32;
                    m.task_robots[1] = 4 - m.task_robots[0];
                    for task in 0..tasks.len() {
                        m.foraged[task] = step * (task as u64 + 1) + if task == 1 { extra } else { 0 };
                        m.puck_share[task] = 1.0 / tasks.len() as f64;
                    }
                    m.switches_to[0] = u64::from(step >= 3);
                    m
                })
                .collect();
            let phases = vec![Default::default(); scenario.phases.len()];
            forage::RunResult { steps, robots: vec![], phases }
        };
        let results = vec![vec![run(0), run(1)], vec![run(1), run(1)]];
        let summary = forage::experiment::summary::summarise(&scenario, &results);
        (scenario, summary)
    }

    /// The two-task table, byte for byte as it has always been laid out: the first task's
    /// target and robot share, then the pucks of each task foraged and the switches, a total
    /// row per variant of more than one phase, and the footer.
    #[test]
    fn the_two_task_table_keeps_its_layout() {
        let (scenario, summary) = made_up_job(&["red", "green"]);
        let want = "\
variant      steps  target red     red robots  foraged red  foraged green   switches
-----------  -----  ----------  -------------  -----------  -------------  ---------
F              0-2        0.50  0.375 ± 0.177    2.0 ± 0.0      4.0 ± 0.0  0.0 ± 0.0
F              2-4        0.50  0.625 ± 0.177    2.0 ± 0.0      4.0 ± 0.0  1.0 ± 0.0
F            total                               4.0 ± 0.0      8.5 ± 0.7  1.0 ± 0.0
Longer name    0-2        0.50  0.500 ± 0.000    2.0 ± 0.0      4.0 ± 0.0  0.0 ± 0.0
Longer name    2-4        0.50  0.750 ± 0.000    2.0 ± 0.0      4.0 ± 0.0  1.0 ± 0.0
Longer name  total                               4.0 ± 0.0      9.0 ± 0.0  1.0 ± 0.0

red robots: share of robots on red, mean over the second half of the phase; ± is the sd over runs.
switches: task switches in both directions; foraged and switches are counts within the phase.
";
        let table = summary_table(&scenario, &summary, Interval::Sd);
        assert_eq!(table, want);
    }

    /// The table of three tasks, byte for byte: every task's robot share beside its demand, the
    /// pucks of each task foraged, the switches and the allocation's error.
    #[test]
    fn the_three_task_table_keeps_its_layout() {
        let (scenario, summary) = made_up_job(&["a", "b", "c"]);
        let want = "\
variant      steps     a robots (demand)     b robots (demand)     c robots (demand)  foraged a  foraged b   foraged c   switches          error
-----------  -----  --------------------  --------------------  --------------------  ---------  ---------  ----------  ---------  -------------
F              0-2  0.375 ± 0.177 (0.33)  0.625 ± 0.177 (0.33)  0.000 ± 0.000 (0.33)  2.0 ± 0.0  4.0 ± 0.0   6.0 ± 0.0  0.0 ± 0.0  0.250 ± 0.039
F              2-4  0.625 ± 0.177 (0.33)  0.375 ± 0.177 (0.33)  0.000 ± 0.000 (0.33)  2.0 ± 0.0  4.0 ± 0.0   6.0 ± 0.0  1.0 ± 0.0  0.250 ± 0.039
F            total                                                                    4.0 ± 0.0  8.5 ± 0.7  12.0 ± 0.0  1.0 ± 0.0
Longer name    0-2  0.500 ± 0.000 (0.33)  0.500 ± 0.000 (0.33)  0.000 ± 0.000 (0.33)  2.0 ± 0.0  4.0 ± 0.0   6.0 ± 0.0  0.0 ± 0.0  0.222 ± 0.000
Longer name    2-4  0.750 ± 0.000 (0.33)  0.250 ± 0.000 (0.33)  0.000 ± 0.000 (0.33)  2.0 ± 0.0  4.0 ± 0.0   6.0 ± 0.0  1.0 ± 0.0  0.278 ± 0.000
Longer name  total                                                                    4.0 ± 0.0  9.0 ± 0.0  12.0 ± 0.0  1.0 ± 0.0

robots: share of robots on the task, mean over the second half of the phase, with the phase's demand in brackets; ± is the sd over runs.
foraged: pucks of the task foraged; switches: task switches to every task; both are counts within the phase (the run, for total).
error: mean over tasks of |robot share − puck share| per step, second half of the phase.
";
        assert_eq!(summary_table(&scenario, &summary, Interval::Sd), want);
    }

    #[test]
    fn the_n_task_table_has_a_total_row_and_every_count_with_its_interval() {
        for (tasks, phases) in [(3, 2), (5, 3), (4, 1)] {
            check(tasks, phases);
        }
    }
}
