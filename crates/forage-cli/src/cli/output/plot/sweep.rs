//! `fig-sweep`: for a numeric sweep, each measure of every base variant against the swept
//! value, with the mean-field error of History1 where it applies and depends on the swept
//! value. A base variant's line takes its palette colour; each point takes its swept variant's
//! colour, as in the other figures.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use forage::experiment::summary::{Stat, Summary, phase_shares};
use forage::{RunResult, Scenario, Variant};

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{self, Dash, MEAN_FIELD, VariantStyle};
use super::{chart, draw_line, nice_max, plot_error, prediction};

const MEAN_FIELD_DASH: Dash = Dash::Dashed { on: 3, off: 3 };

/// A numeric sweep's measures per base variant, against the swept value.
pub(super) struct SweepData {
    scenario: String,
    runs: usize,
    /// The swept key as the x axis names it.
    axis: String,
    /// Whether the scenario has more than two tasks, so that the error is the allocation's.
    many_tasks: bool,
    bases: Vec<Base>,
    /// The mean-field error of the bases whose prediction is left out because it is the same
    /// at every swept value (the mean field does not take the swept key), by base name.
    flat_predictions: Vec<(String, f64)>,
}

struct Base {
    name: String,
    style: VariantStyle,
    points: Vec<SweepPointStats>,
}

struct SweepPointStats {
    /// The swept variant's name and style, the same as in the job's other figures.
    variant: String,
    style: VariantStyle,
    value: f64,
    /// Over runs, of each run's mean over phases of |red-robot share − red puck share| (see `run_error`).
    error: Stat,
    /// The mean-field prediction of that error, for History1.
    predicted_error: Option<f64>,
    /// What the mean field is a function of: each phase's red share, the robots and L.
    mean_field_inputs: (Vec<f64>, usize, usize),
    switches: Stat,
    foraged: Stat,
    wandering: Stat,
}

/// One run's error: the mean over phases of |the red-robot share averaged over the second
/// half of the phase − the red puck share averaged over the phase|, with the phase halves of
/// `summary.json` (so the absolute value is taken per run, before averaging over runs). With
/// more than two tasks, the mean over tasks of the same difference for each task (for two
/// tasks both differences are the red one, so the two definitions agree).
pub(super) fn run_error(variant: &Variant, run: &RunResult) -> f64 {
    let bounds = variant.phase_bounds();
    let n_tasks = variant.n_tasks();
    let per_phase = bounds.iter().map(|&(start, end)| {
        let shares = phase_shares(&run.steps, variant.world.robots, n_tasks, start, end);
        if n_tasks == 2 {
            (shares.red_robot() - shares.red_puck()).abs()
        } else {
            (0..n_tasks).map(|t| (shares.robot[t] - shares.puck[t]).abs()).sum::<f64>() / n_tasks as f64
        }
    });
    per_phase.sum::<f64>() / bounds.len().max(1) as f64
}

impl SweepData {
    pub(super) fn new(
        scenario: &Scenario,
        results: &[Vec<RunResult>],
        summary: &Summary,
        styles: &[VariantStyle],
    ) -> Option<SweepData> {
        // One sweep: a grid's variants have no single value to plot against.
        let [sweep] = scenario.sweeps.as_slice() else { return None };
        if sweep.values.iter().any(|v| v.as_f64().is_none()) {
            return None;
        }
        let palette = style::variant_palette(scenario);
        let mut bases: Vec<Base> = Vec::new();
        for (((variant, vs), runs), &variant_style) in
            scenario.variants.iter().zip(&summary.variants).zip(results).zip(styles)
        {
            // A variant the sweep leaves out (its policy lacks the key) has no point to draw.
            let Some(point) = variant.sweep.as_ref() else { continue };
            if !bases.iter().any(|b| b.name == point.base) {
                // The same order of first appearance as `style::assign_styles`.
                let style = style::base_style(&palette, bases.len());
                bases.push(Base { name: point.base.clone(), style, points: Vec::new() });
            }
            let n_phases = variant.phases.len() as f64;
            let predicted = prediction(variant);
            let predicted_error = (!predicted.is_empty()).then(|| {
                predicted
                    .iter()
                    .zip(&variant.phases)
                    .map(|(&(_, _, share), phase)| (share - phase.red_fraction()).abs())
                    .sum::<f64>()
                    / n_phases
            });
            let stats = SweepPointStats {
                variant: variant.name.clone(),
                style: variant_style,
                value: point.value_of(0)?.as_f64()?,
                error: Stat::of(runs.iter().map(|r| run_error(variant, r))),
                predicted_error,
                mean_field_inputs: (
                    variant.phases.iter().map(|p| p.red_fraction()).collect(),
                    variant.world.robots,
                    variant.history_length,
                ),
                switches: vs.total.switches,
                // Per run, so that the sd is that of the total and not a sum of two sds.
                foraged: Stat::of(runs.iter().map(|r| r.last().foraged_total() as f64)),
                wandering: vs.total.wandering_steps,
            };
            bases.iter_mut().find(|b| b.name == point.base)?.points.push(stats);
        }
        let axis =
            if sweep.label == sweep.key { sweep.key.clone() } else { format!("{} ({})", sweep.label, sweep.key) };
        // A prediction that the swept key does not enter is one value at every point (the mean
        // field has no clock, so a vision-period sweep leaves it where it is): it says nothing
        // about the sweep, and is left out, named in the subtitle.
        let mut flat_predictions = Vec::new();
        for base in &mut bases {
            let first = base.points.first().map(|p| &p.mean_field_inputs);
            let flat = base.points.len() > 1 && base.points.iter().all(|p| Some(&p.mean_field_inputs) == first);
            if let (true, Some(predicted)) = (flat, base.points.first().and_then(|p| p.predicted_error)) {
                flat_predictions.push((base.name.clone(), predicted));
                base.points.iter_mut().for_each(|p| p.predicted_error = None);
            }
        }
        let runs = results.first().map_or(0, Vec::len);
        Some(SweepData {
            scenario: scenario.name.clone(),
            runs,
            axis,
            many_tasks: scenario.tasks.len() > 2,
            bases,
            flat_predictions,
        })
    }

    /// The subtitle: what points and bars are, how the error is defined, and which mean-field
    /// predictions are left out and what they are.
    fn subtitle(&self) -> Vec<String> {
        let mut lines = vec![
            format!(
                "points: mean over {} runs; bars: ± 1 sd over runs, cut at 0 where a bar meets the axis without a cap (no measure is negative)",
                self.runs
            ),
            String::from(if self.many_tasks {
                "(a) error of a run = mean over phases and tasks of |robot share over the phase's second half − puck share over the phase|; points average it over runs"
            } else {
                "(a) error of a run = mean over phases of |red-robot share over the phase's second half − red puck share over the phase|; points average it over runs"
            }),
        ];
        if !self.flat_predictions.is_empty() {
            let values: Vec<String> =
                self.flat_predictions.iter().map(|(name, error)| format!("{error:.4} for {name}")).collect();
            lines.push(format!(
                "no mean-field line: the mean field does not depend on {}; it predicts the same error at every value, {}",
                self.axis,
                values.join(", ")
            ));
        }
        lines
    }

    pub(super) fn has_prediction(&self) -> bool {
        self.bases.iter().any(|b| b.points.iter().all(|p| p.predicted_error.is_some()))
    }
}

fn entries(data: &SweepData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data
        .bases
        .iter()
        .map(|b| LegendEntry::line(format!("{} (points light → dark as the value rises)", b.name), b.style))
        .collect();
    if data.has_prediction() {
        entries.push(LegendEntry::reference(
            "mean-field prediction of the error (History1)",
            MEAN_FIELD,
            3,
            MEAN_FIELD_DASH,
        ));
    }
    entries
}

pub(super) fn layout(data: &SweepData) -> Layout {
    layout::grid(1500, data.subtitle().len(), (2, 2), 470, &entries(data))
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &SweepData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: each measure against {}", data.scenario, data.axis);
    layout::draw_title(root, layout, &title, &data.subtitle())?;
    type Measure = (&'static str, &'static str, fn(&SweepPointStats) -> Stat);
    let error: (&str, &str) = if data.many_tasks {
        ("allocation error", "mean over runs of mean over phases and tasks |robot − puck|")
    } else {
        ("error of the red-robot share", "mean over runs of mean over phases |robot − puck red|")
    };
    let measures: [Measure; 4] = [
        (error.0, error.1, |p| p.error),
        ("task switches", "switches per run (count)", |p| p.switches),
        ("pucks foraged", "pucks per run (count)", |p| p.foraged),
        ("wandering", "robot-steps wandering per run (count)", |p| p.wandering),
    ];
    let values: Vec<f64> = data.bases.iter().flat_map(|b| b.points.iter().map(|p| p.value)).collect();
    let (x_min, x_max) = values.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let span = x_max - x_min;
    let pad = if span > 0.0 { span * 0.05 } else { x_max.abs().max(1.0) * 0.1 };
    // Ticks fall between swept values too, so a tick shows its own decimals (up to two).
    let x_format = |x: &f64| {
        let text = format!("{x:.2}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    for (panel_idx, ((caption, y_label, pick), rect)) in measures.iter().zip(&layout.panels).enumerate() {
        let is_error = panel_idx == 0;
        let y_max = nice_max(
            data.bases
                .iter()
                .flat_map(|b| b.points.iter())
                .map(|p| {
                    let s = pick(p);
                    let predicted = if is_error { p.predicted_error.unwrap_or(0.0) } else { 0.0 };
                    (s.mean + s.sd).max(predicted)
                })
                .fold(0.0, f64::max),
        );
        let area = layout::area(root, *rect);
        let y_format = super::number_format(y_max);
        let mut chart = chart(
            &area,
            drawn,
            caption,
            ((x_min - pad)..(x_max + pad), 0.0..y_max),
            (&data.axis, y_label),
            &x_format,
            &y_format,
            (42, 66),
        )?;
        let cap = (x_max - x_min + 2.0 * pad) * 0.006;
        for base in &data.bases {
            draw_line(
                &mut chart,
                base.points.iter().map(|p| (p.value, pick(p).mean)),
                base.style.colour,
                2,
                base.style.dash,
            )?;
            for p in &base.points {
                let s = pick(p);
                let (lo, hi) = ((s.mean - s.sd).max(0.0), s.mean + s.sd);
                let style = p.style.colour.stroke_width(1);
                let mut bar = vec![PathElement::new(vec![(p.value, lo), (p.value, hi)], style)];
                bar.push(PathElement::new(vec![(p.value - cap, hi), (p.value + cap, hi)], style));
                if s.mean - s.sd >= 0.0 {
                    bar.push(PathElement::new(vec![(p.value - cap, lo), (p.value + cap, lo)], style));
                }
                chart.draw_series(bar).map_err(plot_error)?;
                chart
                    .draw_series(std::iter::once(Circle::new((p.value, s.mean), 4, p.style.colour.filled())))
                    .map_err(plot_error)?;
                if is_error {
                    drawn.markers.push((p.variant.clone(), chart.backend_coord(&(p.value, s.mean))));
                }
            }
            if is_error && base.points.iter().all(|p| p.predicted_error.is_some()) {
                let predicted = base.points.iter().map(|p| (p.value, p.predicted_error.unwrap_or(0.0)));
                draw_line(&mut chart, predicted, MEAN_FIELD, 3, MEAN_FIELD_DASH)?;
            }
        }
    }
    layout::draw_legend(root, layout, &entries(data), drawn)
}
