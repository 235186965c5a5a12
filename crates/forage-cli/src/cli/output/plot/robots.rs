//! `fig-robots`: per robot, the pucks each forages and the switches each makes (the paper's
//! Fig. 4). Bars take the colour of their task. With two tasks, one row of four panels per
//! variant (foraged red, foraged green, switches to red, to green); with more, one row of two
//! panels per variant, each robot's bar stacked from its tasks in task order. A swept job
//! draws each base variant at the first and the last of its swept values only: every swept
//! value would make fig11 108 panels, and the two ends show what the sweep changes.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{Dash, TASK_GREEN, TASK_RED};
use super::tasks::TaskData;
use super::{FigureData, chart, nice_max, plot_error};

const BAR_SD: RGBColor = RGBColor(60, 60, 60);

/// The second subtitle line of a swept job's figure, which draws only some of its variants.
const SWEPT_NOTE: &str = "a swept job: each base variant at the first and the last of its swept values";

fn entries() -> Vec<LegendEntry> {
    vec![
        LegendEntry::swatch("red task (foraged red, switches to red)", TASK_RED),
        LegendEntry::swatch("green task (foraged green, switches to green)", TASK_GREEN),
        LegendEntry::reference("error bar: ± 1 sd over runs", BAR_SD, 1, Dash::Solid),
    ]
}

/// The subtitle: what bars and error bars are, and, for a swept job whose variants are not all
/// drawn, which are.
fn subtitle(first_line: String, swept: bool) -> Vec<String> {
    let mut lines = vec![first_line];
    if swept {
        lines.push(SWEPT_NOTE.to_string());
    }
    lines
}

pub(super) fn layout(data: &FigureData) -> Layout {
    let lines = 1 + usize::from(data.robot_rows.len() < data.variants.len());
    layout::grid(1500, lines, (data.robot_rows.len(), 4), 260, &entries())
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &FigureData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: pucks and switches per robot over the whole run", data.scenario);
    let first_line = format!(
        "bars: mean over {} runs; error bars: ± 1 sd over runs; robot 0 has the lowest red threshold",
        data.runs
    );
    let swept = data.robot_rows.len() < data.variants.len();
    layout::draw_title(root, layout, &title, &subtitle(first_line, swept))?;
    let measures = [
        ("foraged red", "red pucks (count)"),
        ("foraged green", "green pucks (count)"),
        ("switches to red", "switches (count)"),
        ("switches to green", "switches (count)"),
    ];
    let mut rects = layout.panels.iter();
    for v in data.robot_rows.iter().map(|&idx| &data.variants[idx]) {
        for (measure, (title, y_label)) in measures.iter().enumerate() {
            let Some(rect) = rects.next() else { return Ok(()) };
            let area = layout::area(root, *rect);
            let y_max = nice_max(v.robots.iter().map(|s| s[measure].mean + s[measure].sd).fold(0.0, f64::max));
            let n = v.robots.len();
            let y_format = super::number_format(y_max);
            let mut chart = chart(
                &area,
                drawn,
                &format!("{}: {title}", v.name),
                (-0.5..(n as f64 - 0.5), 0.0..y_max),
                ("robot (index)", y_label),
                &|x| format!("{x:.0}"),
                &y_format,
                (34, 50),
            )?;
            let colour = if measure % 2 == 0 { TASK_RED } else { TASK_GREEN };
            chart
                .draw_series(v.robots.iter().enumerate().map(|(robot_idx, s)| {
                    let x = robot_idx as f64;
                    Rectangle::new([(x - 0.35, 0.0), (x + 0.35, s[measure].mean)], colour.mix(0.8).filled())
                }))
                .map_err(plot_error)?;
            chart
                .draw_series(v.robots.iter().enumerate().map(|(robot_idx, s)| {
                    let x = robot_idx as f64;
                    let (m, sd) = (s[measure].mean, s[measure].sd);
                    ErrorBar::new_vertical(x, (m - sd).max(0.0), m, m + sd, BAR_SD.stroke_width(1), 6)
                }))
                .map_err(plot_error)?;
        }
    }
    layout::draw_legend(root, layout, &entries(), drawn)
}

fn task_entries(data: &TaskData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data
        .tasks
        .iter()
        .map(|(name, colour)| LegendEntry::swatch(format!("task {name} (foraged, switches to it)"), *colour))
        .collect();
    entries.push(LegendEntry::reference("error bar: ± 1 sd over runs of the robot's total", BAR_SD, 1, Dash::Solid));
    entries
}

pub(super) fn layout_tasks(data: &TaskData) -> Layout {
    let lines = 1 + usize::from(data.robot_rows.len() < data.variants.len());
    layout::grid(1500, lines, (data.robot_rows.len(), 2), 260, &task_entries(data))
}

/// `fig-robots` with more than two tasks: per variant, each robot's pucks foraged and its
/// switches, as bars stacked from the tasks' shares in task order (the first task at the
/// bottom), so that a specialist shows as a bar of one colour.
pub(super) fn draw_tasks<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &TaskData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: pucks and switches per robot over the whole run, by task", data.scenario);
    let first_line = format!(
        "bars: mean over {} runs, stacked by task (the first task at the bottom); error bars: ± 1 sd over runs of the robot's total",
        data.runs
    );
    let swept = data.robot_rows.len() < data.variants.len();
    layout::draw_title(root, layout, &title, &subtitle(first_line, swept))?;
    type Pick =
        fn(&super::tasks::RobotStats) -> (&[forage::experiment::summary::Stat], forage::experiment::summary::Stat);
    let measures: [(&str, &str, Pick); 2] = [
        ("pucks foraged", "pucks (count)", |s| (&s.foraged, s.foraged_total)),
        ("switches", "switches to the task (count)", |s| (&s.switches, s.switches_total)),
    ];
    let mut rects = layout.panels.iter();
    for v in data.robot_rows.iter().map(|&idx| &data.variants[idx]) {
        for (title, y_label, pick) in &measures {
            let Some(rect) = rects.next() else { return Ok(()) };
            let area = layout::area(root, *rect);
            let y_max = nice_max(
                v.robots
                    .iter()
                    .map(|s| {
                        let (parts, total) = pick(s);
                        (total.mean + total.sd).max(parts.iter().map(|p| p.mean).sum())
                    })
                    .fold(0.0, f64::max),
            );
            let n = v.robots.len();
            let y_format = super::number_format(y_max);
            let mut chart = chart(
                &area,
                drawn,
                &format!("{}: {title}", v.name),
                (-0.5..(n as f64 - 0.5), 0.0..y_max),
                ("robot (index)", y_label),
                &|x| format!("{x:.0}"),
                &y_format,
                (34, 50),
            )?;
            let mut bars = Vec::new();
            for (robot_idx, s) in v.robots.iter().enumerate() {
                let x = robot_idx as f64;
                let mut bottom = 0.0;
                for (part, (_, colour)) in pick(s).0.iter().zip(&data.tasks) {
                    let top = bottom + part.mean;
                    if top > bottom {
                        bars.push(Rectangle::new([(x - 0.35, bottom), (x + 0.35, top)], colour.mix(0.8).filled()));
                    }
                    bottom = top;
                }
            }
            chart.draw_series(bars).map_err(plot_error)?;
            chart
                .draw_series(v.robots.iter().enumerate().map(|(robot_idx, s)| {
                    let x = robot_idx as f64;
                    let total = pick(s).1;
                    let (m, sd) = (total.mean, total.sd);
                    ErrorBar::new_vertical(x, (m - sd).max(0.0), m, m + sd, BAR_SD.stroke_width(1), 6)
                }))
                .map_err(plot_error)?;
        }
    }
    layout::draw_legend(root, layout, &task_entries(data), drawn)
}
