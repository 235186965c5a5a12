//! The figures of a finished job, drawn with plotters to SVG and PNG (pure Rust; the font is
//! compiled in). Every time series is a mean over runs with a band of ± one standard
//! deviation over runs; demand changes are vertical dashed lines; every panel is lettered and
//! the legend sits in a strip below the panels, never over data:
//! - `fig-foraging`: cumulative foraged red and green, cumulative switches to red and to
//!   green, the red-robot share and the cumulative red share of foraged pucks, both against
//!   the demand (the paper's Figs. 3, 6, 12); with more than two tasks, the pucks foraged and
//!   the switches to each task (`tasks`);
//! - `fig-ratio`: the red-robot share of each variant against the red puck share, with the
//!   mean-field prediction for History1 (Figs. 5, 8a, 9a, 10a); two tasks only;
//! - `fig-robots`: per-robot pucks and switches (Fig. 4), by task;
//! - `fig-sweep`: for a numeric sweep, each measure against the swept value (Figs. 7, 8, 11);
//! - `fig-sweep-grid`: for a grid of sweeps, the allocation error and the switches as heatmaps
//!   over the first two sweeps' values;
//! - `fig-tasks`, when a scenario has more than two tasks: each variant's share of robots on
//!   every task against that task's demand;
//! - `fig-specialisation`, when some variant's thresholds adapt or its stimulus is its own:
//!   specialists, the spread of the robots' time on the first task and saturated thresholds
//!   over time;
//! - `fig-events`, when some variant has events: the share of the active robots on the first
//!   task over time, per variant, with its events marked (`events`).
//!
//! The tasks' colours belong to the tasks only; each variant's colour and dash pattern come
//! from `style::assign_styles`, once per job, so a variant looks the same in every figure.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use forage::experiment::meanfield;
use forage::experiment::summary::{Stat, Summary};
use forage::model::measure::robot_share;
use forage::model::scenario::{PolicySpec, ThresholdScheme, Weights};
use forage::{RunResult, Scenario, StepMeasures, Variant};

use super::Staged;

mod events;
mod layout;
mod robots;
mod specialisation;
pub use specialisation::mean_windows;
mod style;
mod sweep;
mod sweep_grid;
mod tasks;
#[cfg(test)]
mod tests;
mod time;

use layout::Drawn;
use style::{Dash, VariantStyle};
use sweep::SweepData;

const FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
const FONT_NAME: &str = "sans-serif";

/// At most this many points per time series are drawn.
const MAX_POINTS: u64 = 400;

/// Draws every figure for `scenario` into `staged`, the job's files waiting to be put in place.
///
/// The images are drawn at once on the current rayon pool (the job's, which the caller
/// installs): each is a pure function of the job's results, written to its own file.
pub fn draw_all(staged: &mut Staged, scenario: &Scenario, results: &[Vec<RunResult>], summary: &Summary) -> Result<()> {
    register_font();
    let figures = figures(scenario, results, summary);
    // Every figure as SVG, then PNG, registered in that order (the order they are put in place).
    let images: Vec<(&Figure, Format, PathBuf, &str)> = figures
        .iter()
        .flat_map(|(name, figure)| [(figure, Format::Svg, *name), (figure, Format::Png, *name)])
        .map(|(figure, format, name)| (figure, format, staged.path_keeping_extension(name, format.extension()), name))
        .collect();
    images
        .par_iter()
        .map(|(figure, format, path, name)| {
            // Named by the file it becomes, not by its temporary name.
            let file = path.with_file_name(format!("{name}.{}", format.extension()));
            draw_image(figure, *format, path).with_context(|| format!("cannot write {}", file.display()))
        })
        .collect()
}

/// The two image formats every figure is drawn in.
#[derive(Clone, Copy)]
enum Format {
    Svg,
    Png,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// The figures of a job, by file name, in the order they are drawn.
fn figures(scenario: &Scenario, results: &[Vec<RunResult>], summary: &Summary) -> Vec<(&'static str, Figure)> {
    let styles = style::assign_styles(scenario);
    let mut figures = Vec::new();
    let robots_fit = scenario.variants.iter().all(|v| v.world.robots <= 100);
    // Two tasks keep figures of their own rather than the N-task ones drawn for two: their
    // panels are the paper's (red and green foraged and switched to side by side, the red-robot
    // share against the demand with the mean field, the red share of the pucks foraged), their
    // captions and colours are red's and green's, and their bytes are what every two-task job
    // has drawn (`tests/it/two_tasks.rs` keeps their digests). The N-task figures have one
    // panel per task and per measure, with the tasks' own colours; drawing two tasks through
    // them would change every byte of fig-foraging and fig-robots and drop fig-ratio. So
    // `FigureData` holds the two tasks' series (`[0, 1]`), and is built only here, for two.
    if scenario.tasks.len() > 2 {
        let data = Arc::new(tasks::TaskData::new(scenario, results, &styles));
        figures.push(("fig-tasks", Figure::Tasks(data.clone())));
        figures.push(("fig-foraging", Figure::TaskForaging(data.clone())));
        if robots_fit {
            figures.push(("fig-robots", Figure::TaskRobots(data)));
        }
    } else {
        let data = Arc::new(FigureData::new(scenario, results, &styles));
        figures.push(("fig-foraging", Figure::Foraging(data.clone())));
        figures.push(("fig-ratio", Figure::Ratio(data.clone())));
        if robots_fit {
            figures.push(("fig-robots", Figure::Robots(data)));
        }
    }
    if let Some(sweep) = SweepData::new(scenario, results, summary, &styles) {
        figures.push(("fig-sweep", Figure::Sweep(sweep)));
    }
    if let Some(grid) = sweep_grid::GridData::new(scenario, results, summary) {
        figures.push(("fig-sweep-grid", Figure::SweepGrid(grid)));
    }
    if let Some(data) = specialisation::SpecialisationData::new(scenario, &styles) {
        figures.push(("fig-specialisation", Figure::Specialisation(data)));
    }
    if let Some(data) = events::EventsData::new(scenario, results, &styles) {
        figures.push(("fig-events", Figure::Events(data)));
    }
    figures
}

/// The figures, drawn the same way on any backend; the time-series figures share their data.
enum Figure {
    Foraging(Arc<FigureData>),
    Ratio(Arc<FigureData>),
    Robots(Arc<FigureData>),
    Sweep(SweepData),
    SweepGrid(sweep_grid::GridData),
    Tasks(Arc<tasks::TaskData>),
    TaskForaging(Arc<tasks::TaskData>),
    TaskRobots(Arc<tasks::TaskData>),
    Specialisation(specialisation::SpecialisationData),
    Events(events::EventsData),
}

impl Figure {
    /// The figure's layout; its size is the image's.
    fn layout(&self) -> layout::Layout {
        match self {
            Figure::Foraging(data) => time::foraging_layout(data),
            Figure::Ratio(data) => time::ratio_layout(data),
            Figure::Robots(data) => robots::layout(data),
            Figure::Sweep(data) => sweep::layout(data),
            Figure::SweepGrid(data) => sweep_grid::layout(data),
            Figure::Tasks(data) => tasks::layout(data),
            Figure::TaskForaging(data) => tasks::foraging_layout(data),
            Figure::TaskRobots(data) => robots::layout_tasks(data),
            Figure::Specialisation(data) => specialisation::layout(data),
            Figure::Events(data) => events::layout(data),
        }
    }

    /// Draws the figure as `layout` says; returns what went where.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, layout: &layout::Layout) -> Result<Drawn> {
        let mut drawn = Drawn::default();
        match self {
            Figure::Foraging(data) => time::draw_foraging(root, layout, data, &mut drawn)?,
            Figure::Ratio(data) => time::draw_ratio(root, layout, data, &mut drawn)?,
            Figure::Robots(data) => robots::draw(root, layout, data, &mut drawn)?,
            Figure::Sweep(data) => sweep::draw(root, layout, data, &mut drawn)?,
            Figure::SweepGrid(data) => sweep_grid::draw(root, layout, data, &mut drawn)?,
            Figure::Tasks(data) => tasks::draw(root, layout, data, &mut drawn)?,
            Figure::TaskForaging(data) => tasks::draw_foraging(root, layout, data, &mut drawn)?,
            Figure::TaskRobots(data) => robots::draw_tasks(root, layout, data, &mut drawn)?,
            Figure::Specialisation(data) => specialisation::draw(root, layout, data, &mut drawn)?,
            Figure::Events(data) => events::draw(root, layout, data, &mut drawn)?,
        }
        Ok(drawn)
    }
}

fn register_font() {
    // Registering twice is harmless; a font that fails to load leaves plotters' own fallback,
    // which only affects how text looks.
    let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT);
}

fn plot_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    match os_error(&e) {
        Some(io) => anyhow::Error::new(io),
        None => anyhow!("drawing failed: {e:?}"),
    }
}

/// The operating system's error inside a plotters error (a full disk, a folder where the file
/// belongs), which plotters' error types do not give out (no `source`; only their Debug text
/// holds its code), so that a message says "No space left on device (os error 28)".
fn os_error<E: std::fmt::Debug>(e: &E) -> Option<std::io::Error> {
    let text = format!("{e:?}");
    let (_, after) = text.split_once("Os { code: ")?;
    let code = after.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()?;
    Some(std::io::Error::from_raw_os_error(code))
}

/// Draws one figure into `path` (a temporary name in the job's staged files) as `format`.
fn draw_image(figure: &Figure, format: Format, path: &PathBuf) -> Result<()> {
    let layout = figure.layout();
    match format {
        Format::Svg => {
            let root = SVGBackend::new(path, layout.size).into_drawing_area();
            root.fill(&WHITE).map_err(plot_error)?;
            figure.draw(&root, &layout)?;
            root.present().map_err(plot_error)?;
        }
        Format::Png => {
            let root = BitMapBackend::new(path, layout.size).into_drawing_area();
            root.fill(&WHITE).map_err(plot_error)?;
            figure.draw(&root, &layout)?;
            root.present().map_err(plot_error)?;
        }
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
        Series::where_defined(runs, stride, |m| Some(f(m)))
    }

    /// As `of`, for a measure that is undefined at some steps (`None`): the series starts at
    /// the first step where it is defined in every run, and skips any later step where it is not.
    fn where_defined(runs: &[RunResult], stride: usize, f: impl Fn(&StepMeasures) -> Option<f64>) -> Series {
        let n_steps = runs.first().map_or(0, |r| r.steps.len());
        let mut series = Series { steps: Vec::new(), mean: Vec::new(), sd: Vec::new() };
        let mut step_idx = runs.iter().map(|r| r.steps.iter().position(|m| f(m).is_some()).unwrap_or(n_steps)).max();
        while let Some(idx) = step_idx.filter(|&i| i < n_steps) {
            let values: Option<Vec<f64>> = runs.iter().map(|r| f(&r.steps[idx])).collect();
            if let Some(values) = values {
                let stat = Stat::of(values);
                series.steps.push(idx as f64);
                series.mean.push(stat.mean);
                series.sd.push(stat.sd);
            }
            // The last step is always drawn, so that every series reaches the end of the axis.
            let next = if idx + stride >= n_steps && idx + 1 < n_steps { n_steps - 1 } else { idx + stride };
            step_idx = Some(next);
        }
        series
    }

    fn max(&self) -> f64 {
        self.mean.iter().zip(&self.sd).map(|(m, s)| m + s).fold(0.0, f64::max)
    }

    fn points(&self) -> impl Iterator<Item = (f64, f64)> + Clone + '_ {
        self.steps.iter().copied().zip(self.mean.iter().copied())
    }
}

/// One variant's series for the two-task figures: red (task 0) and green (task 1), the only
/// tasks of a scenario `FigureData` is built for.
struct VariantSeries {
    name: String,
    style: VariantStyle,
    /// The share of the active robots on red (all the robots, without events).
    red_robots: Series,
    /// Whether the variant has robot events, so that its robots are not all active throughout.
    has_events: bool,
    puck_fraction: Series,
    /// Cumulative pucks foraged, red then green.
    foraged: [Series; 2],
    /// Cumulative switches to red, then to green.
    switches: [Series; 2],
    /// The red share of all pucks foraged since step 0, from the first step every run has one.
    foraged_red_share: Series,
    /// Mean-field steady state for each phase, as (start, end, share), for History1 variants.
    prediction: Vec<(f64, f64, f64)>,
    /// Per robot: mean and sd over runs of foraged red, foraged green, switches to red, to green.
    robots: Vec<[Stat; 4]>,
}

struct FigureData {
    scenario: String,
    runs: usize,
    variants: Vec<VariantSeries>,
    /// The variants `fig-robots` draws, by index (`robot_rows`).
    robot_rows: Vec<usize>,
    phase_starts: Vec<f64>,
    /// Whether every variant faces the same demand, so that one target line serves them all.
    shared_target: bool,
    total_steps: f64,
}

impl FigureData {
    /// The series of a two-task job. Invariant: the scenario has two tasks (`figures` builds
    /// the N-task data for more).
    fn new(scenario: &Scenario, results: &[Vec<RunResult>], styles: &[VariantStyle]) -> FigureData {
        assert_eq!(scenario.tasks.len(), 2, "the red and green figures are for two tasks");
        let (total_steps, stride) = time_axis(scenario);
        let variants = scenario
            .variants
            .iter()
            .zip(results)
            .zip(styles)
            .map(|((variant, runs), &style)| {
                let robots = variant.world.robots;
                let share = |m: &StepMeasures| {
                    let total = m.foraged_total();
                    (total > 0).then(|| m.foraged[0] as f64 / total as f64)
                };
                VariantSeries {
                    name: variant.name.clone(),
                    style,
                    red_robots: Series::of(runs, stride, |m| robot_share(m, 0, robots)),
                    has_events: !variant.events.is_empty(),
                    puck_fraction: Series::of(runs, stride, |m| m.puck_share[0]),
                    foraged: [0, 1].map(|c| Series::of(runs, stride, |m| m.foraged[c] as f64)),
                    switches: [0, 1].map(|c| Series::of(runs, stride, |m| m.switches_to[c] as f64)),
                    foraged_red_share: Series::where_defined(runs, stride, share),
                    prediction: prediction(variant),
                    robots: robot_stats(runs, variant.world.robots),
                }
            })
            .collect();
        // Demand changes are marked where every variant has them; variants with schedules of
        // their own get none, rather than lines in the wrong place.
        let first = &scenario.variants[0];
        let same_phases = scenario.variants.iter().all(|v| v.phases == first.phases);
        let phase_starts =
            if same_phases { first.phase_bounds().iter().map(|&(_, end)| end as f64).collect() } else { Vec::new() };
        // Without regeneration the puck share follows what each variant's robots eat.
        let shared_target = same_phases && scenario.variants.iter().all(|v| v.world.regenerate);
        FigureData {
            scenario: scenario.name.clone(),
            runs: results.first().map_or(0, Vec::len),
            variants,
            robot_rows: robot_rows(scenario),
            phase_starts,
            shared_target,
            total_steps: total_steps as f64,
        }
    }
}

/// The variants `fig-robots` draws, by index in job order: every variant of a job without a
/// sweep; in a swept job, the first and the last variant of each base (its first and last
/// swept values, or the first and last point of a grid) and every variant no sweep applies to.
fn robot_rows(scenario: &Scenario) -> Vec<usize> {
    let bases: Vec<Option<&str>> =
        scenario.variants.iter().map(|v| v.sweep.as_ref().map(|p| p.base.as_str())).collect();
    (0..bases.len())
        .filter(|&idx| match bases[idx] {
            None => true,
            Some(_) => {
                let first = bases.iter().position(|b| *b == bases[idx]) == Some(idx);
                let last = bases.iter().rposition(|b| *b == bases[idx]) == Some(idx);
                first || last
            }
        })
        .collect()
}

/// The mean-field steady state per phase, for History1 with uniform weights and even
/// thresholds on two tasks (the model of `meanfield` is the two-task one).
fn prediction(variant: &Variant) -> Vec<(f64, f64, f64)> {
    let applies = matches!(variant.policy, PolicySpec::History1 { weights: Weights::Uniform })
        && variant.thresholds == ThresholdScheme::Even
        && variant.n_tasks() == 2
        && variant.world.regenerate;
    if !applies {
        return Vec::new();
    }
    variant
        .phase_bounds()
        .iter()
        .zip(&variant.phases)
        .map(|(&(start, end), phase)| {
            let share =
                meanfield::history1_red_share(phase.red_fraction(), variant.world.robots, variant.history_length);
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

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// Builds a lettered chart on `area` with the plain mesh every figure uses, and notes its
/// plotting area in `drawn`.
#[allow(clippy::too_many_arguments)]
fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    drawn: &mut Drawn,
    caption: &str,
    (x_range, y_range): (std::ops::Range<f64>, std::ops::Range<f64>),
    (x_label, y_label): (&str, &str),
    x_format: &dyn Fn(&f64) -> String,
    y_format: &dyn Fn(&f64) -> String,
    label_areas: (u32, u32),
) -> Result<Chart<'a, DB>> {
    let letter = layout::letter(drawn.letters.len());
    let mut chart = ChartBuilder::on(area)
        .caption(format!("({letter}) {caption}"), font(16))
        .margin(12)
        .x_label_area_size(label_areas.0)
        .y_label_area_size(label_areas.1)
        .build_cartesian_2d(x_range, y_range)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(x_format)
        .y_label_formatter(y_format)
        .label_style(font(12))
        .axis_desc_style(font(13))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(plot_error)?;
    drawn.chart(chart.plotting_area(), letter);
    Ok(chart)
}

/// The time axis of the figures over time: the longest of the variants' schedules (at least one
/// step), and the stride between the steps drawn on it, so that a line has fewer than twice
/// `MAX_POINTS` points.
fn time_axis(scenario: &Scenario) -> (u64, usize) {
    let total_steps = scenario.variants.iter().map(|v| v.total_steps()).max().unwrap_or(1).max(1);
    (total_steps, (total_steps / MAX_POINTS).max(1) as usize)
}

/// The layout of a figure of one panel per variant (fig-ratio, fig-tasks, fig-events): up to
/// three columns of 500 px, the figure at least 1000 px wide, one subtitle line, panels
/// `panel_height` px high.
fn variant_panels(n_variants: usize, panel_height: u32, entries: &[layout::LegendEntry]) -> layout::Layout {
    let cols = n_variants.clamp(1, 3);
    layout::grid((500 * cols as u32).max(1000), 1, (n_variants.div_ceil(cols), cols), panel_height, entries)
}

/// A variant's panel of a share over the run's steps (0 to 1 against time), captioned `name`.
fn share_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    drawn: &mut Drawn,
    name: &str,
    total_steps: f64,
    y_label: &str,
) -> Result<Chart<'a, DB>> {
    let time_format = |x: &f64| format!("{x:.0}");
    let y_format = number_format(1.0);
    chart(area, drawn, name, (0.0..total_steps, 0.0..1.0), ("time (steps)", y_label), &time_format, &y_format, (36, 56))
}

/// Draws `points` as a line of `colour`, `width` and `dash`.
fn draw_line<DB: DrawingBackend, I>(
    chart: &mut Chart<'_, DB>,
    points: I,
    colour: RGBColor,
    width: u32,
    dash: Dash,
) -> Result<()>
where
    I: IntoIterator<Item = (f64, f64)>,
    I::IntoIter: Clone,
{
    let style = colour.stroke_width(width);
    match dash {
        Dash::Solid => chart.draw_series(LineSeries::new(points, style)).map(|_| ()),
        Dash::Dashed { on, off } => chart.draw_series(DashedLineSeries::new(points, on, off, style)).map(|_| ()),
    }
    .map_err(plot_error)
}

fn draw_phase_lines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, starts: &[f64], y_max: f64) -> Result<()> {
    // The end of the last phase is the axis itself.
    for &x in starts.iter().take(starts.len().saturating_sub(1)) {
        chart
            .draw_series(DashedLineSeries::new(vec![(x, 0.0), (x, y_max)], 6, 4, BLACK.mix(0.3).stroke_width(1)))
            .map_err(plot_error)?;
    }
    Ok(())
}

/// The ± 1 sd band of `series`, cut at 0 because none of the measures can be negative.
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

/// Tick labels: whole numbers on axes that reach past 5, one decimal on shares, two below.
fn number_format(max: f64) -> impl Fn(&f64) -> String {
    move |v: &f64| {
        if max > 5.0 {
            format!("{v:.0}")
        } else if max >= 0.9 {
            format!("{v:.1}")
        } else {
            format!("{v:.2}")
        }
    }
}
