//! The figures of a scenario with more than two tasks, drawn instead of the red/green ones:
//! - `fig-tasks`: one panel per variant, one solid line per task for the share of robots on it
//!   and a dashed line in the same colour for its share of the pucks (the demand);
//! - `fig-foraging`: the N-task counterpart of the two-task figure, one panel per task for the
//!   pucks of that task foraged and one per task for the switches to it, cumulative, with one
//!   line per variant in the variant's colour, so that variants are compared on one axis as in
//!   the two-task figure (each task's own mix over time is `fig-tasks`'s).
//!
//! Every line is a mean over runs with a band of ± 1 sd. `TaskData` also holds the per-robot
//! tallies that `robots::draw_tasks` draws as `fig-robots`.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use forage::experiment::summary::Stat;
use forage::model::measure::robot_share;
use forage::{RunResult, Scenario};

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{Dash, VariantStyle};
use super::{Series, chart, draw_band, draw_line, draw_phase_lines, nice_max};

const DEMAND_DASH: Dash = Dash::Dashed { on: 6, off: 4 };
const BAND_GREY: RGBColor = RGBColor(150, 150, 150);
const PHASE_GREY: RGBColor = RGBColor(170, 170, 170);

/// Per variant: the series over time of every task, and the per-robot tallies.
pub(super) struct TaskVariant {
    pub name: String,
    pub style: VariantStyle,
    /// Per task, the share of the active robots on it (all the robots, without events).
    on_task: Vec<Series>,
    /// Whether the variant has robot events, so that its robots are not all active throughout.
    has_events: bool,
    /// Per task, its share of the pucks.
    demand: Vec<Series>,
    /// Per task, the pucks of it foraged since step 0.
    foraged: Vec<Series>,
    /// Per task, the switches to it since step 0.
    switches: Vec<Series>,
    /// Per robot, over runs.
    pub robots: Vec<RobotStats>,
}

/// One robot's tallies over the runs of a variant: per task, and in total (the sd of a total
/// is that of the per-run totals, not a sum of the tasks' sds).
pub(super) struct RobotStats {
    pub foraged: Vec<Stat>,
    pub switches: Vec<Stat>,
    pub foraged_total: Stat,
    pub switches_total: Stat,
}

pub(super) struct TaskData {
    pub scenario: String,
    pub runs: usize,
    pub tasks: Vec<(String, RGBColor)>,
    pub variants: Vec<TaskVariant>,
    /// The variants `fig-robots` draws, by index (`super::robot_rows`).
    pub robot_rows: Vec<usize>,
    phase_starts: Vec<f64>,
    total_steps: f64,
}

impl TaskData {
    pub(super) fn new(scenario: &Scenario, results: &[Vec<RunResult>], styles: &[VariantStyle]) -> TaskData {
        let (total_steps, stride) = super::time_axis(scenario);
        let n_tasks = scenario.tasks.len();
        let variants = scenario
            .variants
            .iter()
            .zip(results)
            .zip(styles)
            .map(|((variant, runs), &style)| {
                let robots = variant.world.robots;
                let per_task = |f: &dyn Fn(&forage::StepMeasures, usize) -> f64| -> Vec<Series> {
                    (0..n_tasks).map(|t| Series::of(runs, stride, |m| f(m, t))).collect()
                };
                TaskVariant {
                    name: variant.name.clone(),
                    style,
                    on_task: per_task(&|m, t| robot_share(m, t, robots)),
                    has_events: !variant.events.is_empty(),
                    demand: per_task(&|m, t| m.puck_share[t]),
                    foraged: per_task(&|m, t| m.foraged[t] as f64),
                    switches: per_task(&|m, t| m.switches_to[t] as f64),
                    robots: robot_stats(runs, variant.world.robots, n_tasks),
                }
            })
            .collect();
        let first = &scenario.variants[0];
        let same_phases = scenario.variants.iter().all(|v| v.phases == first.phases);
        let phase_starts =
            if same_phases { first.phase_bounds().iter().map(|&(_, end)| end as f64).collect() } else { Vec::new() };
        TaskData {
            scenario: scenario.name.clone(),
            runs: results.first().map_or(0, Vec::len),
            tasks: scenario
                .tasks
                .iter()
                .map(|t| (t.name.clone(), RGBColor(t.colour.0, t.colour.1, t.colour.2)))
                .collect(),
            variants,
            robot_rows: super::robot_rows(scenario),
            phase_starts,
            total_steps: total_steps as f64,
        }
    }
}

fn robot_stats(runs: &[RunResult], n_robots: usize, n_tasks: usize) -> Vec<RobotStats> {
    (0..n_robots)
        .map(|robot_idx| {
            let of =
                |f: &dyn Fn(&forage::RobotTally) -> u64| Stat::of(runs.iter().map(|r| f(&r.robots[robot_idx]) as f64));
            RobotStats {
                foraged: (0..n_tasks).map(|t| of(&|tally| tally.foraged[t])).collect(),
                switches: (0..n_tasks).map(|t| of(&|tally| tally.switches_to[t])).collect(),
                foraged_total: of(&|tally| tally.foraged[..n_tasks].iter().sum()),
                switches_total: of(&|tally| tally.switches_to[..n_tasks].iter().sum()),
            }
        })
        .collect()
}

fn time_format(x: &f64) -> String {
    format!("{x:.0}")
}

fn entries(data: &TaskData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data
        .tasks
        .iter()
        .map(|(name, colour)| {
            LegendEntry::line(format!("robots on {name}"), VariantStyle { colour: *colour, dash: Dash::Solid })
        })
        .collect();
    entries.push(LegendEntry::reference(
        "dashed, in the task's colour: its puck share (the demand)",
        RGBColor(90, 90, 90),
        1,
        DEMAND_DASH,
    ));
    entries.push(LegendEntry::swatch("± 1 sd over runs", BAND_GREY));
    entries
}

pub(super) fn layout(data: &TaskData) -> Layout {
    super::variant_panels(data.variants.len(), 320, &entries(data))
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &TaskData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: share of robots on each task against its demand, per variant", data.scenario);
    let subtitle = format!(
        "solid: robots on the task, mean over {} runs, band ± 1 sd; dashed: the task's puck share; grey dashed verticals: demand changes",
        data.runs
    );
    layout::draw_title(root, layout, &title, &[subtitle])?;
    for (v, rect) in data.variants.iter().zip(&layout.panels) {
        let area = layout::area(root, *rect);
        let y_label = if v.has_events {
            "robots on the task / active robots (share)"
        } else {
            "robots on the task / all robots (share)"
        };
        let mut chart = super::share_chart(&area, drawn, &v.name, data.total_steps, y_label)?;
        for (series, (_, colour)) in v.on_task.iter().zip(&data.tasks) {
            draw_band(&mut chart, series, *colour)?;
        }
        draw_phase_lines(&mut chart, &data.phase_starts, 1.0)?;
        for ((robots, pucks), (_, colour)) in v.on_task.iter().zip(&v.demand).zip(&data.tasks) {
            draw_line(&mut chart, pucks.points(), *colour, 1, DEMAND_DASH)?;
            draw_line(&mut chart, robots.points(), *colour, 2, Dash::Solid)?;
        }
    }
    layout::draw_legend(root, layout, &entries(data), drawn)
}

fn foraging_entries(data: &TaskData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data.variants.iter().map(|v| LegendEntry::line(&v.name, v.style)).collect();
    entries.push(LegendEntry::swatch("± 1 sd over runs", BAND_GREY));
    if data.phase_starts.len() > 1 {
        entries.push(LegendEntry::reference("demand change", PHASE_GREY, 1, Dash::Dashed { on: 6, off: 4 }));
    }
    entries
}

/// The panels of each measure fill rows of at most four, as evenly as they can (five tasks:
/// three and two), foraged above switches, so that task t sits in the same column in both.
fn foraging_grid(n_tasks: usize) -> (usize, usize) {
    let rows = n_tasks.div_ceil(4).max(1);
    (rows, n_tasks.div_ceil(rows).max(1))
}

pub(super) fn foraging_layout(data: &TaskData) -> Layout {
    let (rows, cols) = foraging_grid(data.tasks.len());
    layout::grid(1500, 1, (2 * rows, cols), 400, &foraging_entries(data))
}

pub(super) fn draw_foraging<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &TaskData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: foraging and task switches over time, per task", data.scenario);
    let subtitle = format!(
        "lines: mean over {} runs; bands: ± 1 sd over runs; vertical dashed lines: demand changes; robots on each task: fig-tasks",
        data.runs
    );
    layout::draw_title(root, layout, &title, &[subtitle])?;
    let n_tasks = data.tasks.len();
    let (rows, cols) = foraging_grid(n_tasks);
    // One scale for every task of a measure, so that tasks compare by height.
    let max_of = |pick: &dyn Fn(&TaskVariant) -> &Vec<Series>| {
        nice_max(data.variants.iter().flat_map(|v| pick(v).iter().map(Series::max)).fold(0.0, f64::max))
    };
    type Pick = fn(&TaskVariant) -> &Vec<Series>;
    let measures: [(Pick, f64, &str, &str); 2] = [
        (
            |v| &v.foraged,
            max_of(&|v| &v.foraged),
            "pucks foraged, cumulative",
            "pucks of {} foraged since step 0 (count)",
        ),
        (
            |v| &v.switches,
            max_of(&|v| &v.switches),
            "switches to it, cumulative",
            "switches to {} since step 0 (count)",
        ),
    ];
    for (measure_idx, (pick, y_max, caption, y_label)) in measures.iter().enumerate() {
        for (task_idx, (task, _)) in data.tasks.iter().enumerate() {
            let Some(rect) = layout.panels.get(measure_idx * rows * cols + task_idx) else { continue };
            let area = layout::area(root, *rect);
            let y_format = super::number_format(*y_max);
            let mut chart = chart(
                &area,
                drawn,
                &format!("task {task}: {caption}"),
                (0.0..data.total_steps, 0.0..*y_max),
                ("time (steps)", &y_label.replace("{}", task)),
                &time_format,
                &y_format,
                (40, 62),
            )?;
            for v in &data.variants {
                draw_band(&mut chart, &pick(v)[task_idx], v.style.colour)?;
            }
            draw_phase_lines(&mut chart, &data.phase_starts, *y_max)?;
            for v in &data.variants {
                draw_line(&mut chart, pick(v)[task_idx].points(), v.style.colour, 2, v.style.dash)?;
            }
        }
    }
    debug_assert!(n_tasks <= rows * cols);
    layout::draw_legend(root, layout, &foraging_entries(data), drawn)
}
