//! `fig-robots`: per robot, the pucks each forages and the switches each makes, one row of
//! four panels per variant (the paper's Fig. 4). Bars take the colour of their task.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{Dash, TASK_GREEN, TASK_RED};
use super::{FigureData, chart, nice_max, plot_error};

const BAR_SD: RGBColor = RGBColor(60, 60, 60);

fn entries() -> Vec<LegendEntry> {
    vec![
        LegendEntry::swatch("red task (foraged red, switches to red)", TASK_RED),
        LegendEntry::swatch("green task (foraged green, switches to green)", TASK_GREEN),
        LegendEntry::reference("error bar: ± 1 sd over runs", BAR_SD, 1, Dash::Solid),
    ]
}

pub(super) fn layout(data: &FigureData) -> Layout {
    layout::grid(1500, 1, (data.variants.len(), 4), 260, &entries())
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &FigureData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: pucks and switches per robot over the whole run", data.scenario);
    let subtitle = format!(
        "bars: mean over {} runs; error bars: ± 1 sd over runs; robot 0 has the lowest red threshold",
        data.runs
    );
    layout::draw_title(root, layout, &title, &[subtitle])?;
    let measures = [
        ("foraged red", "red pucks (count)"),
        ("foraged green", "green pucks (count)"),
        ("switches to red", "switches (count)"),
        ("switches to green", "switches (count)"),
    ];
    let mut rects = layout.panels.iter();
    for v in &data.variants {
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
