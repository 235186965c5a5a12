//! `fig-sweep-grid`: for a grid of sweeps (two or more `[[sweep]]` tables), the allocation
//! error and the task switches of every point as heatmaps over the first two sweeps' values,
//! one row of two panels per base variant (and per combination of the later sweeps' values),
//! each panel with a colour scale beside it. Each measure has one scale over every row, so
//! that rows compare by colour; each cell also prints its mean and sd. The scale runs from
//! light yellow (low) to dark blue (high) through grey, without the tasks' red and green. The
//! switches' scale is logarithmic when they span a factor of ten or more (fig6's stochastic
//! optimum switches some sixty times as often as History2), so that the rows below the
//! largest still show their own gradient.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use forage::experiment::summary::{Stat, Summary};
use forage::{RunResult, Scenario};

use super::layout::{self, Drawn, Layout, Rect};
use super::{font, plot_error};

/// At most this many rows (base variants × combinations of the later sweeps) are drawn.
const MAX_ROWS: usize = 12;

/// The width of each panel's colour scale, labels included.
const SCALE_WIDTH: i32 = 120;

/// The colour scale, low to high: cividis (Nuñez et al. 2018) reversed, its yellow end made
/// paler so that black text reads on it; its lightness changes evenly and it reads alike to
/// colour-blind eyes.
const SCALE: [RGBColor; 5] = [
    RGBColor(253, 231, 112),
    RGBColor(188, 175, 111),
    RGBColor(124, 123, 120),
    RGBColor(61, 77, 110),
    RGBColor(0, 34, 78),
];

/// A measure's colour scale: the range of its cell means, linear or logarithmic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Scale {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Scale {
    /// The scale over values from `lo` to `hi`: logarithmic if asked and both are positive
    /// and a factor of ten or more apart; a single value gets a range around it.
    fn over((lo, hi): (f64, f64), log_if_wide: bool) -> Scale {
        if log_if_wide && lo > 0.0 && hi >= 10.0 * lo {
            return Scale { lo, hi, log: true };
        }
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5 * lo.abs().max(1e-3), hi + 0.5 * hi.abs().max(1e-3)) };
        Scale { lo, hi, log: false }
    }

    /// Where `value` falls on the scale, 0 at `lo` and 1 at `hi`.
    pub fn position(&self, value: f64) -> f64 {
        if self.log {
            (value / self.lo).ln() / (self.hi / self.lo).ln()
        } else {
            (value - self.lo) / (self.hi - self.lo)
        }
    }

    /// The value at position `t`.
    fn value_at(&self, t: f64) -> f64 {
        if self.log { self.lo * (self.hi / self.lo).powf(t) } else { self.lo + (self.hi - self.lo) * t }
    }
}

/// The scale's colour at `t` in [0, 1], linear between its stops.
fn scale_colour(t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let position = t * (SCALE.len() - 1) as f64;
    let idx = (position.floor() as usize).min(SCALE.len() - 2);
    let f = position - idx as f64;
    let (RGBColor(r0, g0, b0), RGBColor(r1, g1, b1)) = (SCALE[idx], SCALE[idx + 1]);
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(r0, r1), mix(g0, g1), mix(b0, b1))
}

/// One of the first two sweeps as an axis: its name and the labels of its values.
struct Axis {
    name: String,
    values: Vec<String>,
}

/// One heatmap row: a base variant at one combination of the later sweeps' values.
struct Row {
    title: String,
    /// Whether the first and the second sweep apply to the base (a sweep over a key its policy
    /// lacks leaves it one cell wide along that axis).
    swept: [bool; 2],
    cells: Vec<Cell>,
}

struct Cell {
    /// The value indices along the first and the second sweep (0 along a sweep that does not apply).
    at: [usize; 2],
    /// Over runs, of each run's error (`sweep::run_error`) and of its switches.
    measures: [Stat; 2],
}

pub(super) struct GridData {
    scenario: String,
    runs: usize,
    axes: [Axis; 2],
    many_tasks: bool,
    rows: Vec<Row>,
    /// How many rows the grid has, of which the first `MAX_ROWS` are drawn.
    all_rows: usize,
    /// Per measure (error, switches), the colour scale over every drawn row's cells.
    scales: [Scale; 2],
}

impl GridData {
    /// The figure's data, for a scenario with two or more sweeps.
    pub(super) fn new(scenario: &Scenario, results: &[Vec<RunResult>], summary: &Summary) -> Option<GridData> {
        if scenario.sweeps.len() < 2 {
            return None;
        }
        let axes = [0, 1].map(|idx| {
            let sweep = &scenario.sweeps[idx];
            let name =
                if sweep.label == sweep.key { sweep.key.clone() } else { format!("{} ({})", sweep.label, sweep.key) };
            Axis { name, values: sweep.values.iter().map(ToString::to_string).collect() }
        });
        // Rows by base and the later sweeps' values, in job order.
        let mut keys: Vec<(String, Vec<usize>)> = Vec::new();
        let mut rows: Vec<Row> = Vec::new();
        for ((variant, runs), vs) in scenario.variants.iter().zip(results).zip(&summary.variants) {
            let Some(point) = variant.sweep.as_ref() else { continue };
            let along = [0, 1].map(|sweep| point.coords.iter().find(|c| c.sweep == sweep).map(|c| c.value_idx));
            if along.iter().all(Option::is_none) {
                continue;
            }
            let later: Vec<&forage::model::scenario::SweepCoord> =
                point.coords.iter().filter(|c| c.sweep >= 2).collect();
            let key = (point.base.clone(), later.iter().map(|c| c.value_idx).collect::<Vec<_>>());
            let row_idx = keys.iter().position(|k| *k == key).unwrap_or_else(|| {
                let mut title = point.base.clone();
                for c in &later {
                    title.push_str(&format!(" {}={}", scenario.sweeps[c.sweep].label, c.value));
                }
                keys.push(key);
                rows.push(Row { title, swept: along.map(|a| a.is_some()), cells: Vec::new() });
                keys.len() - 1
            });
            let error = Stat::of(runs.iter().map(|r| super::sweep::run_error(variant, r)));
            rows[row_idx].cells.push(Cell { at: along.map(|a| a.unwrap_or(0)), measures: [error, vs.total.switches] });
        }
        if rows.is_empty() {
            return None;
        }
        let all_rows = rows.len();
        rows.truncate(MAX_ROWS);
        let scales = [0, 1].map(|m| {
            let means = rows.iter().flat_map(|r| r.cells.iter().map(move |c| c.measures[m].mean));
            let range = means.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
            Scale::over(range, m == 1)
        });
        Some(GridData {
            scenario: scenario.name.clone(),
            runs: results.first().map_or(0, Vec::len),
            axes,
            many_tasks: scenario.tasks.len() > 2,
            rows,
            all_rows,
            scales,
        })
    }

    fn subtitle(&self) -> Vec<String> {
        let mut lines = vec![
            format!(
                "cells: mean over {} runs (± 1 sd over runs below it), one colour scale per measure for every row; x: {}, y: {}",
                self.runs, self.axes[0].name, self.axes[1].name
            ),
            String::from(if self.many_tasks {
                "error of a run = mean over phases and tasks of |robot share over the phase's second half − puck share over the phase|; switches: in every direction, per run"
            } else {
                "error of a run = mean over phases of |red-robot share over the phase's second half − red puck share over the phase|; switches: in both directions, per run"
            }),
        ];
        if self.scales[1].log {
            lines.push(String::from("switches: on a logarithmic colour scale (they span a factor of ten or more)"));
        }
        if self.all_rows > self.rows.len() {
            lines.push(format!(
                "the first {} of {} rows (base variants × the later sweeps' values)",
                self.rows.len(),
                self.all_rows
            ));
        }
        lines
    }
}

pub(super) fn layout(data: &GridData) -> Layout {
    // Cells about 34 pixels high where that fits, so that a mean and its sd fit in two lines.
    let height = (34 * data.axes[1].values.len() as u32 + 140).clamp(300, 640);
    layout::grid(1500, data.subtitle().len(), (data.rows.len(), 2), height, &[])
}

/// The label of the `idx`-th value of `axis`, at a tick on an integer position.
fn tick_label(axis: &Axis, swept: bool, x: f64) -> String {
    if (x - x.round()).abs() > 1e-6 || x < -0.5 {
        return String::new();
    }
    if !swept {
        return String::from("(not swept)");
    }
    axis.values.get(x.round() as usize).cloned().unwrap_or_default()
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &GridData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!(
        "{}: allocation error and switches over {} and {}",
        data.scenario, data.axes[0].name, data.axes[1].name
    );
    layout::draw_title(root, layout, &title, &data.subtitle())?;
    let error_caption = if data.many_tasks { "allocation error" } else { "error of the red-robot share" };
    let measures = [(error_caption, "error (share)", 3usize), ("task switches per run", "switches (count)", 0usize)];
    let mut rects = layout.panels.iter();
    for row in &data.rows {
        for (m, (caption, unit, decimals)) in measures.iter().enumerate() {
            let Some(&rect) = rects.next() else { return Ok(()) };
            let scale = data.scales[m];
            let heat = Rect { x1: rect.x1 - SCALE_WIDTH, ..rect };
            let bar = Rect { x0: rect.x1 - SCALE_WIDTH, ..rect };
            draw_heatmap(root, heat, data, row, m, (&format!("{}: {caption}", row.title), *decimals), scale, drawn)?;
            draw_scale(root, bar, unit, *decimals, scale, drawn)?;
        }
    }
    Ok(())
}

/// One heatmap: the cells of `row` for measure `m`, coloured on `scale`.
#[allow(clippy::too_many_arguments)]
fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rect: Rect,
    data: &GridData,
    row: &Row,
    m: usize,
    (caption, decimals): (&str, usize),
    scale: Scale,
    drawn: &mut Drawn,
) -> Result<()> {
    let area = layout::area(root, rect);
    let n = [0, 1].map(|a| if row.swept[a] { data.axes[a].values.len() } else { 1 });
    let letter = layout::letter(drawn.letters.len());
    let mut chart = ChartBuilder::on(&area)
        .caption(format!("({letter}) {caption}"), font(16))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..(n[0] as f64 - 0.5), -0.5..(n[1] as f64 - 0.5))
        .map_err(plot_error)?;
    let (x_axis, y_axis) = (&data.axes[0], &data.axes[1]);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(n[0])
        .y_labels(n[1])
        .x_desc(x_axis.name.as_str())
        .y_desc(y_axis.name.as_str())
        .x_label_formatter(&|x| tick_label(x_axis, row.swept[0], *x))
        .y_label_formatter(&|y| tick_label(y_axis, row.swept[1], *y))
        .label_style(font(12))
        .axis_desc_style(font(13))
        .draw()
        .map_err(plot_error)?;
    drawn.chart(chart.plotting_area(), letter);
    let panel = drawn.plotting.len() - 1;
    let cell_px = {
        let (x, y) = chart.plotting_area().get_pixel_range();
        ((x.end - x.start) / n[0] as i32, (y.end - y.start) / n[1] as i32)
    };
    for cell in &row.cells {
        let stat = cell.measures[m];
        let colour = scale_colour(scale.position(stat.mean));
        let (x, y) = (cell.at[0] as f64, cell.at[1] as f64);
        chart
            .draw_series(std::iter::once(Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], colour.filled())))
            .map_err(plot_error)?;
        let centre = chart.backend_coord(&(x, y));
        drawn.cells.push((panel, stat.mean, centre));
        // Dark text on the light end of the scale, white on the dark end.
        let RGBColor(r, g, b) = colour;
        let ink = if u32::from(r) + u32::from(g) + u32::from(b) > 380 { BLACK } else { WHITE };
        let text = |size: u32| font(size).color(&ink).pos(Pos::new(HPos::Center, VPos::Center));
        let wide_enough = cell_px.0 >= 8 * (decimals as i32 + 4);
        if !wide_enough || cell_px.1 < 16 {
            continue;
        }
        let two_lines = cell_px.1 >= 34;
        let (cx, cy) = centre;
        let mean_y = if two_lines { cy - 7 } else { cy };
        root.draw(&Text::new(format!("{:.*}", decimals, stat.mean), (cx, mean_y), text(12))).map_err(plot_error)?;
        if two_lines {
            root.draw(&Text::new(format!("± {:.*}", decimals, stat.sd), (cx, cy + 8), text(10))).map_err(plot_error)?;
        }
    }
    Ok(())
}

/// A vertical colour bar of `scale` in `rect`, its low end at the bottom, with five ticks
/// evenly spaced along the bar (so, on a logarithmic scale, at evenly spaced ratios).
fn draw_scale<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rect: Rect,
    unit: &str,
    decimals: usize,
    scale: Scale,
    drawn: &mut Drawn,
) -> Result<()> {
    let area = layout::area(root, rect);
    let mut chart = ChartBuilder::on(&area)
        .margin_top(44)
        .margin_bottom(54)
        .margin_right(58)
        .margin_left(8)
        .right_y_label_area_size(0)
        .y_label_area_size(0)
        .x_label_area_size(0)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(plot_error)?;
    // The bar's own axis is the position on the scale, 0 to 1.
    const STEPS: usize = 64;
    chart
        .draw_series((0..STEPS).map(|k| {
            let (t0, t1) = (k as f64 / STEPS as f64, (k + 1) as f64 / STEPS as f64);
            Rectangle::new([(0.0, t0), (1.0, t1)], scale_colour((k as f64 + 0.5) / STEPS as f64).filled())
        }))
        .map_err(plot_error)?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    drawn.scales.push(Rect { x0: px.start, y0: py.start, x1: px.end, y1: py.end });
    root.draw(&Rectangle::new([(px.start, py.start), (px.end, py.end)], RGBColor(120, 120, 120)))
        .map_err(plot_error)?;
    // Five ticks: the ends and three between, on the right of the bar.
    for k in 0..5 {
        let value = scale.value_at(k as f64 / 4.0);
        let y = py.end - ((py.end - py.start) as f64 * k as f64 / 4.0).round() as i32;
        root.draw(&PathElement::new(vec![(px.end, y), (px.end + 4, y)], BLACK.stroke_width(1))).map_err(plot_error)?;
        root.draw(&Text::new(format!("{value:.decimals$}"), (px.end + 6, y - 6), font(11))).map_err(plot_error)?;
    }
    let label_style = font(11).pos(Pos::new(HPos::Left, VPos::Top));
    root.draw(&Text::new(unit.to_string(), (rect.x0 + 4, py.end + 10), label_style)).map_err(plot_error)?;
    Ok(())
}
