//! `fig-sweep`: for a numeric sweep, each measure of every base variant against the swept
//! value, with the mean-field error of History1 where it applies.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use forage::Scenario;
use forage::experiment::summary::{Stat, Summary};

use super::*;

/// A numeric sweep's measures per base variant, against the swept value.
pub(super) struct SweepData {
    label: String,
    bases: Vec<(String, RGBColor, Vec<SweepPointStats>)>,
}

struct SweepPointStats {
    value: f64,
    /// Mean over phases of |red-robot share − red puck share| (second half of each phase).
    error: Stat,
    /// The mean-field prediction of that error, for History1.
    predicted_error: Option<f64>,
    switches: Stat,
    foraged: Stat,
    wandering: Stat,
}

impl SweepData {
    pub(super) fn new(scenario: &Scenario, summary: &Summary) -> Option<SweepData> {
        // One sweep: a grid's variants have no single value to plot against.
        let [sweep] = scenario.sweeps.as_slice() else { return None };
        if sweep.values.iter().any(|v| v.as_f64().is_none()) {
            return None;
        }
        let mut bases: Vec<(String, RGBColor, Vec<SweepPointStats>)> = Vec::new();
        for (variant, vs) in scenario.variants.iter().zip(&summary.variants) {
            // A variant the sweep leaves out (its policy lacks the key) has no point to draw.
            let Some(point) = variant.sweep.as_ref() else { continue };
            if bases.last().is_none_or(|(name, _, _)| name != &point.base) {
                let (r, g, b) = Palette99::pick(bases.len()).rgb();
                let colour = match point.base.as_str() {
                    "History1" => RGBColor(31, 90, 200),
                    "History2" => RGBColor(20, 150, 60),
                    "Ratio" => RGBColor(210, 40, 40),
                    _ => RGBColor(r, g, b),
                };
                bases.push((point.base.clone(), colour, Vec::new()));
            }
            let n_phases = vs.phases.len() as f64;
            let error_mean =
                vs.phases.iter().map(|p| (p.red_robot_fraction.mean - p.red_puck_fraction.mean).abs()).sum::<f64>()
                    / n_phases;
            let error_sd = vs.phases.iter().map(|p| p.red_robot_fraction.sd).sum::<f64>() / n_phases;
            let predicted = prediction(variant);
            let predicted_error = (!predicted.is_empty()).then(|| {
                predicted
                    .iter()
                    .zip(&variant.phases)
                    .map(|(&(_, _, share), phase)| (share - phase.red_fraction).abs())
                    .sum::<f64>()
                    / n_phases
            });
            let total = &vs.total;
            let foraged = Stat::from_moments(
                total.foraged_red.mean + total.foraged_green.mean,
                (total.foraged_red.sd.powi(2) + total.foraged_green.sd.powi(2)).sqrt(),
                summary.runs as usize,
            );
            let stats = SweepPointStats {
                value: point.value_of(0)?.as_f64()?,
                error: Stat::from_moments(error_mean, error_sd, summary.runs as usize),
                predicted_error,
                switches: total.switches,
                foraged,
                wandering: total.wandering_steps,
            };
            bases.last_mut()?.2.push(stats);
        }
        Some(SweepData { label: sweep.label.clone(), bases })
    }
}

pub(super) fn draw_sweep<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &SweepData) -> Result<()> {
    let panels = root.split_evenly((2, 2));
    type Measure = (&'static str, &'static str, fn(&SweepPointStats) -> Stat);
    let measures: [Measure; 4] = [
        ("error of the red-robot share", "|red robots − red pucks| (mean over phases)", |p| p.error),
        ("task switches", "switches per run", |p| p.switches),
        ("pucks foraged", "pucks per run", |p| p.foraged),
        ("wandering steps", "robot-steps per run", |p| p.wandering),
    ];
    let values: Vec<f64> = data.bases.iter().flat_map(|(_, _, pts)| pts.iter().map(|p| p.value)).collect();
    let (x_min, x_max) = values.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let pad = ((x_max - x_min) * 0.05).max(0.5 * (x_max - x_min).abs().max(1e-9) / 10.0).max(1e-6);
    for (panel_idx, (title, y_label, pick)) in measures.iter().enumerate() {
        let y_max = nice_max(
            data.bases
                .iter()
                .flat_map(|(_, _, pts)| {
                    pts.iter().map(|p| {
                        let s = pick(p);
                        (s.mean + s.sd).max(p.predicted_error.unwrap_or(0.0))
                    })
                })
                .fold(0.0, f64::max),
        );
        let mut chart = ChartBuilder::on(&panels[panel_idx])
            .caption(*title, font(18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(65)
            .build_cartesian_2d((x_min - pad)..(x_max + pad), 0.0..y_max)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc(data.label.as_str())
            .y_desc(*y_label)
            .y_label_formatter(&|y| if y_max > 5.0 { format!("{y:.0}") } else { format!("{y:.2}") })
            .label_style(font(13))
            .axis_desc_style(font(14))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot_error)?;
        for (name, colour, points) in &data.bases {
            let colour = *colour;
            chart
                .draw_series(points.iter().map(|p| {
                    let s = pick(p);
                    ErrorBar::new_vertical(
                        p.value,
                        (s.mean - s.sd).max(0.0),
                        s.mean,
                        s.mean + s.sd,
                        colour.stroke_width(1),
                        8,
                    )
                }))
                .map_err(plot_error)?;
            chart
                .draw_series(LineSeries::new(points.iter().map(|p| (p.value, pick(p).mean)), colour.stroke_width(2)))
                .map_err(plot_error)?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3)));
            if panel_idx == 0 && points.iter().all(|p| p.predicted_error.is_some()) {
                let predicted = points.iter().map(|p| (p.value, p.predicted_error.unwrap_or(0.0)));
                chart
                    .draw_series(DashedLineSeries::new(predicted, 3, 4, colour.mix(0.7).stroke_width(2)))
                    .map_err(plot_error)?
                    .label(format!("{name}, mean-field"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.mix(0.5).stroke_width(2)));
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
