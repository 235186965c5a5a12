//! `fig-tasks`, the figure of a scenario with more than two tasks: one panel per variant, one
//! solid line per task for the share of robots on it and a dashed line in the same colour for
//! its share of the pucks (the demand), each a mean over runs.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use forage::{RunResult, Scenario};

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{Dash, VariantStyle};
use super::{MAX_POINTS, Series, chart, draw_band, draw_line, draw_phase_lines};

const DEMAND_DASH: Dash = Dash::Dashed { on: 6, off: 4 };

/// Per variant, per task: the robot share and the puck share over time.
pub(super) struct TaskData {
    scenario: String,
    runs: usize,
    tasks: Vec<(String, RGBColor)>,
    /// (variant name, robot share per task, puck share per task).
    variants: Vec<(String, Vec<Series>, Vec<Series>)>,
    phase_starts: Vec<f64>,
    total_steps: f64,
}

impl TaskData {
    pub(super) fn new(scenario: &Scenario, results: &[Vec<RunResult>]) -> TaskData {
        let total_steps = scenario.variants.iter().map(|v| v.total_steps()).max().unwrap_or(1).max(1);
        let stride = (total_steps / MAX_POINTS).max(1) as usize;
        let n_tasks = scenario.tasks.len();
        let variants = scenario
            .variants
            .iter()
            .zip(results)
            .map(|(variant, runs)| {
                let robots = variant.world.robots as f64;
                let on_task =
                    (0..n_tasks).map(|t| Series::of(runs, stride, |m| f64::from(m.task_robots[t]) / robots)).collect();
                let demand = (0..n_tasks).map(|t| Series::of(runs, stride, |m| m.puck_share[t])).collect();
                (variant.name.clone(), on_task, demand)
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
            phase_starts,
            total_steps: total_steps as f64,
        }
    }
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
    entries.push(LegendEntry::swatch("± 1 sd over runs", RGBColor(150, 150, 150)));
    entries
}

fn grid(data: &TaskData) -> (usize, usize) {
    let cols = data.variants.len().clamp(1, 3);
    (data.variants.len().div_ceil(cols), cols)
}

pub(super) fn layout(data: &TaskData) -> Layout {
    let (rows, cols) = grid(data);
    layout::grid((500 * cols as u32).max(1000), 1, (rows, cols), 320, &entries(data))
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
    for ((name, on_task, demand), rect) in data.variants.iter().zip(&layout.panels) {
        let area = layout::area(root, *rect);
        let y_format = super::number_format(1.0);
        let mut chart = chart(
            &area,
            drawn,
            name,
            (0.0..data.total_steps, 0.0..1.0),
            ("time (steps)", "robots on the task / all robots (share)"),
            &|x: &f64| format!("{x:.0}"),
            &y_format,
            (36, 56),
        )?;
        for (series, (_, colour)) in on_task.iter().zip(&data.tasks) {
            draw_band(&mut chart, series, *colour)?;
        }
        draw_phase_lines(&mut chart, &data.phase_starts, 1.0)?;
        for ((robots, pucks), (_, colour)) in on_task.iter().zip(demand).zip(&data.tasks) {
            draw_line(&mut chart, pucks.points(), *colour, 1, DEMAND_DASH)?;
            draw_line(&mut chart, robots.points(), *colour, 2, Dash::Solid)?;
        }
    }
    layout::draw_legend(root, layout, &entries(data), drawn)
}
