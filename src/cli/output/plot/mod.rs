//! The figures of a finished job, drawn with plotters to SVG and PNG (pure Rust; the font is
//! compiled in). Every figure shows means over runs with a band of ± one standard deviation,
//! the demand phases as vertical lines, labelled axes and a legend:
//! - `fig-foraging`: cumulative foraged red and green, switches to red and to green, the
//!   red-robot share and the foraged red share over time (the paper's Figs. 3, 6, 12);
//! - `fig-ratio`: the red-robot share of each variant against the red puck share, with the
//!   mean-field prediction for History1 (Figs. 5, 8a, 9a, 10a);
//! - `fig-robots`: per-robot pucks and switches (Fig. 4);
//! - `fig-sweep`: for a numeric sweep, each measure against the swept value (Figs. 7, 8, 11).

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use forage::experiment::meanfield;
use forage::experiment::summary::{Stat, Summary};
use forage::model::scenario::{PolicySpec, ThresholdScheme, Weights};
use forage::{RunResult, Scenario, StepMeasures, Variant};

use super::Staged;

mod sweep;

use sweep::{SweepData, draw_sweep};

const FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
const FONT_NAME: &str = "sans-serif";

/// At most this many points per time series are drawn.
const MAX_POINTS: u64 = 400;

/// Draws every figure for `scenario` into `staged`, the job's files waiting to be put in place.
pub fn draw_all(staged: &mut Staged, scenario: &Scenario, results: &[Vec<RunResult>], summary: &Summary) -> Result<()> {
    register_font();
    let data = FigureData::new(scenario, results);
    draw_both(staged, "fig-foraging", (1500, 900), &Figure::Foraging(&data))?;
    let cols = data.variants.len().clamp(1, 3);
    let rows = data.variants.len().div_ceil(cols);
    draw_both(staged, "fig-ratio", (500 * cols as u32, 320 * rows as u32 + 40), &Figure::Ratio(&data, cols))?;
    if scenario.variants.iter().all(|v| v.world.robots <= 100) {
        let height = 260 * data.variants.len() as u32 + 40;
        draw_both(staged, "fig-robots", (1500, height), &Figure::Robots(&data))?;
    }
    if let Some(sweep) = SweepData::new(scenario, summary) {
        draw_both(staged, "fig-sweep", (1500, 900), &Figure::Sweep(&sweep))?;
    }
    Ok(())
}

/// The figures, drawn the same way on any backend.
enum Figure<'a> {
    Foraging(&'a FigureData),
    Ratio(&'a FigureData, usize),
    Robots(&'a FigureData),
    Sweep(&'a SweepData),
}

impl Figure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        match self {
            Figure::Foraging(data) => draw_foraging(area, data),
            Figure::Ratio(data, cols) => draw_ratio(area, data, *cols),
            Figure::Robots(data) => draw_robots(area, data),
            Figure::Sweep(data) => draw_sweep(area, data),
        }
    }
}

fn register_font() {
    // Registering twice is harmless; a font that fails to load leaves plotters' own fallback,
    // which only affects how text looks.
    let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT);
}

fn plot_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Draws one figure to `NAME.svg` and `NAME.png`, each under its temporary name in `staged`.
fn draw_both(staged: &mut Staged, name: &str, size: (u32, u32), figure: &Figure<'_>) -> Result<()> {
    let svg_temp = staged.path(&format!("{name}.svg"));
    {
        let root = SVGBackend::new(&svg_temp, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        figure.draw(&root)?;
        root.present().map_err(plot_error)?;
    }
    let png_temp = staged.path(&format!("{name}.png"));
    {
        let root = BitMapBackend::new(&png_temp, size).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        figure.draw(&root)?;
        root.present().map_err(plot_error)?;
    }
    Ok(())
}

/// A measure over time: mean and sd over runs at every `stride`-th step.
struct Series {
    steps: Vec<f64>,
    mean: Vec<f64>,
    sd: Vec<f64>,
}

impl Series {
    fn of(runs: &[RunResult], stride: usize, f: impl Fn(&StepMeasures) -> f64) -> Series {
        let n_steps = runs.first().map_or(0, |r| r.steps.len());
        let mut series = Series { steps: Vec::new(), mean: Vec::new(), sd: Vec::new() };
        let mut step_idx = 0;
        while step_idx < n_steps {
            let stat = Stat::of(runs.iter().map(|r| f(&r.steps[step_idx])));
            series.steps.push(step_idx as f64);
            series.mean.push(stat.mean);
            series.sd.push(stat.sd);
            step_idx +=
                if step_idx + stride >= n_steps && step_idx + 1 < n_steps { n_steps - 1 - step_idx } else { stride };
        }
        series
    }

    fn max(&self) -> f64 {
        self.mean.iter().zip(&self.sd).map(|(m, s)| m + s).fold(0.0, f64::max)
    }
}

struct VariantSeries {
    name: String,
    colour: RGBColor,
    red_robots: Series,
    puck_fraction: Series,
    foraged: [Series; 2],
    switches: [Series; 2],
    foraged_red_share: Series,
    /// Mean-field steady state for each phase, as (start, end, share), for History1 variants.
    prediction: Vec<(f64, f64, f64)>,
    /// Per robot: mean and sd over runs of foraged red, foraged green, switches to red, to green.
    robots: Vec<[Stat; 4]>,
}

struct FigureData {
    variants: Vec<VariantSeries>,
    phase_starts: Vec<f64>,
    total_steps: f64,
}

/// The paper's colours for its three methods, and a palette for the rest.
fn colour_for(variant: &Variant, idx: usize, n: usize) -> RGBColor {
    let base = variant.sweep.as_ref().map_or(variant.name.as_str(), |p| p.base.as_str());
    if variant.sweep.is_none() && n <= 3 {
        match base {
            "History1" => return RGBColor(31, 90, 200),
            "History2" => return RGBColor(20, 150, 60),
            "Ratio" => return RGBColor(210, 40, 40),
            "Stochastic" => return RGBColor(140, 60, 170),
            _ => {}
        }
    }
    let (r, g, b) = Palette99::pick(idx).rgb();
    RGBColor(r, g, b)
}

impl FigureData {
    fn new(scenario: &Scenario, results: &[Vec<RunResult>]) -> FigureData {
        let total_steps = scenario.variants.iter().map(|v| v.total_steps()).max().unwrap_or(1).max(1);
        let stride = (total_steps / MAX_POINTS).max(1) as usize;
        let n = scenario.variants.len();
        let variants = scenario
            .variants
            .iter()
            .zip(results)
            .enumerate()
            .map(|(idx, (variant, runs))| {
                let robots = variant.world.robots as f64;
                let share = |m: &StepMeasures| {
                    let total = m.foraged_total();
                    if total == 0 { 0.0 } else { m.foraged[0] as f64 / total as f64 }
                };
                VariantSeries {
                    name: variant.name.clone(),
                    colour: colour_for(variant, idx, n),
                    red_robots: Series::of(runs, stride, |m| f64::from(m.red_robots) / robots),
                    puck_fraction: Series::of(runs, stride, |m| m.red_puck_fraction),
                    foraged: [0, 1].map(|c| Series::of(runs, stride, |m| m.foraged[c] as f64)),
                    switches: [0, 1].map(|c| Series::of(runs, stride, |m| m.switches_to[c] as f64)),
                    foraged_red_share: Series::of(runs, stride, share),
                    prediction: prediction(variant),
                    robots: robot_stats(runs, variant.world.robots),
                }
            })
            .collect();
        // Demand changes are marked where every variant has them; variants with schedules of
        // their own get none, rather than lines in the wrong place.
        let first = &scenario.variants[0].phases;
        let phase_starts = if scenario.variants.iter().all(|v| &v.phases == first) {
            scenario.variants[0].phase_bounds().iter().map(|&(_, end)| end as f64).collect()
        } else {
            Vec::new()
        };
        FigureData { variants, phase_starts, total_steps: total_steps as f64 }
    }
}

/// The mean-field steady state per phase, for History1 with uniform weights and even thresholds.
fn prediction(variant: &Variant) -> Vec<(f64, f64, f64)> {
    let applies = matches!(variant.policy, PolicySpec::History1 { weights: Weights::Uniform })
        && variant.thresholds == ThresholdScheme::Even
        && variant.world.regenerate;
    if !applies {
        return Vec::new();
    }
    variant
        .phase_bounds()
        .iter()
        .zip(&variant.phases)
        .map(|(&(start, end), phase)| {
            let share = meanfield::history1_red_share(phase.red_fraction, variant.world.robots, variant.history_length);
            (start as f64, end as f64, share)
        })
        .collect()
}

fn robot_stats(runs: &[RunResult], n_robots: usize) -> Vec<[Stat; 4]> {
    (0..n_robots)
        .map(|robot_idx| {
            let of =
                |f: &dyn Fn(&forage::RobotTally) -> u64| Stat::of(runs.iter().map(|r| f(&r.robots[robot_idx]) as f64));
            [of(&|t| t.foraged[0]), of(&|t| t.foraged[1]), of(&|t| t.switches_to[0]), of(&|t| t.switches_to[1])]
        })
        .collect()
}

fn font(size: u32) -> TextStyle<'static> {
    (FONT_NAME, size).into_font().into()
}

/// Draws the time-series panel `title` with a line and band per variant.
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    data: &FigureData,
    title: &str,
    y_label: &str,
    y_max: f64,
    pick: &dyn Fn(&VariantSeries) -> &Series,
    legend: bool,
) -> Result<()> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, font(18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..data.total_steps, 0.0..y_max)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("time step")
        .y_desc(y_label)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| if y_max > 5.0 { format!("{y:.0}") } else { format!("{y:.1}") })
        .label_style(font(13))
        .axis_desc_style(font(14))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(plot_error)?;
    draw_phase_lines(&mut chart, &data.phase_starts, y_max)?;
    for v in &data.variants {
        draw_band(&mut chart, pick(v), v.colour)?;
    }
    for v in &data.variants {
        let series = pick(v);
        let colour = v.colour;
        chart
            .draw_series(LineSeries::new(
                series.steps.iter().copied().zip(series.mean.iter().copied()),
                colour.stroke_width(2),
            ))
            .map_err(plot_error)?
            .label(v.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    if legend {
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}

/// The legend every figure uses, at `position`.
fn draw_legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>, position: SeriesLabelPosition) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(font(12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(plot_error)?;
    Ok(())
}

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

fn draw_phase_lines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, starts: &[f64], y_max: f64) -> Result<()> {
    // The end of the last phase is the axis itself.
    for &x in starts.iter().take(starts.len().saturating_sub(1)) {
        chart
            .draw_series(DashedLineSeries::new(vec![(x, 0.0), (x, y_max)], 6, 4, BLACK.mix(0.35).stroke_width(1)))
            .map_err(plot_error)?;
    }
    Ok(())
}

fn draw_band<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, series: &Series, colour: RGBColor) -> Result<()> {
    let upper = series.steps.iter().zip(series.mean.iter().zip(&series.sd)).map(|(&x, (&m, &s))| (x, m + s));
    let lower =
        series.steps.iter().zip(series.mean.iter().zip(&series.sd)).rev().map(|(&x, (&m, &s))| (x, (m - s).max(0.0)));
    let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
    chart.draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.15).filled()))).map_err(plot_error)?;
    Ok(())
}

fn nice_max(value: f64) -> f64 {
    if value <= 0.0 { 1.0 } else { value * 1.08 }
}

fn draw_foraging<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &FigureData) -> Result<()> {
    let panels = root.split_evenly((2, 3));
    let max_of = |pick: &dyn Fn(&VariantSeries) -> &Series| {
        nice_max(data.variants.iter().map(|v| pick(v).max()).fold(0.0, f64::max))
    };
    let foraged_max = max_of(&|v| &v.foraged[0]).max(max_of(&|v| &v.foraged[1]));
    let switches_max = max_of(&|v| &v.switches[0]).max(max_of(&|v| &v.switches[1]));
    time_panel(&panels[0], data, "(a) foraged red pucks", "pucks (cumulative)", foraged_max, &|v| &v.foraged[0], true)?;
    time_panel(
        &panels[1],
        data,
        "(b) foraged green pucks",
        "pucks (cumulative)",
        foraged_max,
        &|v| &v.foraged[1],
        false,
    )?;
    time_panel(&panels[2], data, "red-robot share", "share of robots on red", 1.0, &|v| &v.red_robots, false)?;
    time_panel(
        &panels[3],
        data,
        "(c) task switches to red",
        "switches (cumulative)",
        switches_max,
        &|v| &v.switches[0],
        false,
    )?;
    time_panel(
        &panels[4],
        data,
        "(d) task switches to green",
        "switches (cumulative)",
        switches_max,
        &|v| &v.switches[1],
        false,
    )?;
    time_panel(
        &panels[5],
        data,
        "red share of pucks foraged",
        "foraged red / all foraged",
        1.0,
        &|v| &v.foraged_red_share,
        false,
    )?;
    Ok(())
}

fn draw_ratio<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &FigureData, cols: usize) -> Result<()> {
    let (title_area, body) = root.split_vertically(40);
    title_area
        .draw_text(
            "Share of robots on red (line, ± sd band) against the red puck share (dashed); dotted: mean-field prediction (History1)",
            &font(15),
            (12, 12),
        )
        .map_err(plot_error)?;
    let rows = data.variants.len().div_ceil(cols);
    let panels = body.split_evenly((rows, cols));
    for (panel, v) in panels.iter().zip(&data.variants) {
        let mut chart = ChartBuilder::on(panel)
            .caption(&v.name, font(16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..data.total_steps, 0.0..1.0)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("time step")
            .y_desc("red share")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(font(12))
            .axis_desc_style(font(13))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot_error)?;
        draw_phase_lines(&mut chart, &data.phase_starts, 1.0)?;
        draw_band(&mut chart, &v.red_robots, v.colour)?;
        let steps = v.puck_fraction.steps.iter().copied();
        chart
            .draw_series(DashedLineSeries::new(
                steps.zip(v.puck_fraction.mean.iter().copied()),
                8,
                5,
                BLACK.stroke_width(2),
            ))
            .map_err(plot_error)?;
        for &(start, end, share) in &v.prediction {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(start, share), (end, share)],
                    2,
                    4,
                    RGBColor(230, 130, 0).stroke_width(3),
                ))
                .map_err(plot_error)?;
        }
        let line = v.red_robots.steps.iter().copied().zip(v.red_robots.mean.iter().copied());
        chart.draw_series(LineSeries::new(line, v.colour.stroke_width(2))).map_err(plot_error)?;
    }
    Ok(())
}

fn draw_robots<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &FigureData) -> Result<()> {
    let (title_area, body) = root.split_vertically(40);
    title_area
        .draw_text("Per robot, mean over runs ± sd (robot 0 has the lowest red threshold)", &font(15), (12, 12))
        .map_err(plot_error)?;
    let rows = body.split_evenly((data.variants.len(), 4));
    let titles = ["foraged red", "foraged green", "switches to red", "switches to green"];
    for (v_idx, v) in data.variants.iter().enumerate() {
        for (measure, title) in titles.iter().enumerate() {
            let panel = &rows[v_idx * 4 + measure];
            let y_max = nice_max(v.robots.iter().map(|s| s[measure].mean + s[measure].sd).fold(0.0, f64::max));
            let n = v.robots.len();
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("{}: {title}", v.name), font(14))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(45)
                .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..y_max)
                .map_err(plot_error)?;
            chart
                .configure_mesh()
                .x_desc("robot")
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| format!("{y:.0}"))
                .label_style(font(11))
                .axis_desc_style(font(12))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(plot_error)?;
            let colour = if measure % 2 == 0 { RGBColor(200, 50, 50) } else { RGBColor(40, 150, 60) };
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
                    ErrorBar::new_vertical(x, (m - sd).max(0.0), m, m + sd, BLACK.mix(0.6).stroke_width(1), 6)
                }))
                .map_err(plot_error)?;
        }
    }
    Ok(())
}
