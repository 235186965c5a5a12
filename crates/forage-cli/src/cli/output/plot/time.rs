//! The time-series figures: `fig-foraging` (six panels, every variant in each) and
//! `fig-ratio` (one panel per variant: its red-robot share against the demand).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{Dash, MEAN_FIELD, TARGET};
use super::{Chart, FigureData, Series, VariantSeries, chart, draw_band, draw_line, draw_phase_lines, nice_max};

const TARGET_DASH: Dash = Dash::Dashed { on: 8, off: 5 };
/// A variant's own demand line, when variants face different demands: thin and dotted, in the
/// variant's colour, so that it reads as a reference and not as a second measure.
const OWN_TARGET_DASH: Dash = Dash::Dashed { on: 2, off: 3 };
const MEAN_FIELD_DASH: Dash = Dash::Dashed { on: 3, off: 3 };
const BAND_GREY: RGBColor = RGBColor(150, 150, 150);
const PHASE_GREY: RGBColor = RGBColor(170, 170, 170);

fn time_format(x: &f64) -> String {
    format!("{x:.0}")
}

/// The entries every time-series legend ends with: the demand, the band, the demand changes.
fn reference_entries(data: &FigureData) -> Vec<LegendEntry> {
    let mut entries = vec![if data.shared_target {
        LegendEntry::reference("red puck share (the demand)", TARGET, 2, TARGET_DASH)
    } else {
        LegendEntry::reference(
            "red puck share (the demand), dotted in each variant's colour",
            TARGET,
            1,
            OWN_TARGET_DASH,
        )
    }];
    entries.push(LegendEntry::swatch("± 1 sd over runs", BAND_GREY));
    if data.phase_starts.len() > 1 {
        entries.push(LegendEntry::reference("demand change", PHASE_GREY, 1, Dash::Dashed { on: 6, off: 4 }));
    }
    entries
}

fn foraging_entries(data: &FigureData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data.variants.iter().map(|v| LegendEntry::line(&v.name, v.style)).collect();
    entries.extend(reference_entries(data));
    entries
}

pub(super) fn foraging_layout(data: &FigureData) -> Layout {
    layout::grid(1500, 1, (2, 3), 400, &foraging_entries(data))
}

fn subtitle(data: &FigureData) -> String {
    format!("lines: mean over {} runs; bands: ± 1 sd over runs; vertical dashed lines: demand changes", data.runs)
}

pub(super) fn draw_foraging<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &FigureData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: foraging and task allocation over time", data.scenario);
    layout::draw_title(root, layout, &title, &[subtitle(data)])?;
    let max_of = |pick: &dyn Fn(&VariantSeries) -> &Series| {
        nice_max(data.variants.iter().map(|v| pick(v).max()).fold(0.0, f64::max))
    };
    let foraged_max = max_of(&|v| &v.foraged[0]).max(max_of(&|v| &v.foraged[1]));
    let switches_max = max_of(&|v| &v.switches[0]).max(max_of(&|v| &v.switches[1]));
    type Pick = fn(&VariantSeries) -> &Series;
    let panels: [(&str, &str, f64, Pick, bool); 6] = [
        (
            "foraged red pucks, cumulative",
            "red pucks foraged since step 0 (count)",
            foraged_max,
            |v| &v.foraged[0],
            false,
        ),
        (
            "foraged green pucks, cumulative",
            "green pucks foraged since step 0 (count)",
            foraged_max,
            |v| &v.foraged[1],
            false,
        ),
        ("share of robots on red, and the demand", "robots on red / all robots (share)", 1.0, |v| &v.red_robots, true),
        (
            "task switches to red, cumulative",
            "switches to red since step 0 (count)",
            switches_max,
            |v| &v.switches[0],
            false,
        ),
        (
            "task switches to green, cumulative",
            "switches to green since step 0 (count)",
            switches_max,
            |v| &v.switches[1],
            false,
        ),
        (
            "red share of foraged pucks, cumulative",
            "red / all pucks foraged since step 0 (share)",
            1.0,
            |v| &v.foraged_red_share,
            true,
        ),
    ];
    for ((caption, y_label, y_max, pick, target), rect) in panels.iter().zip(&layout.panels) {
        let area = layout::area(root, *rect);
        let y_format = super::number_format(*y_max);
        let mut chart = chart(
            &area,
            drawn,
            caption,
            (0.0..data.total_steps, 0.0..*y_max),
            ("time (steps)", y_label),
            &time_format,
            &y_format,
            (40, 62),
        )?;
        for v in &data.variants {
            draw_band(&mut chart, pick(v), v.style.colour)?;
        }
        draw_phase_lines(&mut chart, &data.phase_starts, *y_max)?;
        if *target {
            draw_targets(&mut chart, data)?;
        }
        for v in &data.variants {
            draw_line(&mut chart, pick(v).points(), v.style.colour, 2, v.style.dash)?;
        }
    }
    layout::draw_legend(root, layout, &foraging_entries(data), drawn)
}

/// The demand: one grey line when every variant faces the same (the mean over variants of
/// the red puck share), else each variant's own in its colour.
fn draw_targets<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, data: &FigureData) -> Result<()> {
    if data.shared_target {
        let first = &data.variants[0].puck_fraction;
        let n = data.variants.len() as f64;
        let mean: Vec<(f64, f64)> = first
            .steps
            .iter()
            .enumerate()
            .map(|(idx, &x)| (x, data.variants.iter().map(|v| v.puck_fraction.mean[idx]).sum::<f64>() / n))
            .collect();
        return draw_line(chart, mean, TARGET, 2, TARGET_DASH);
    }
    for v in &data.variants {
        draw_line(chart, v.puck_fraction.points(), v.style.colour, 1, OWN_TARGET_DASH)?;
    }
    Ok(())
}

fn ratio_entries(data: &FigureData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data.variants.iter().map(|v| LegendEntry::line(&v.name, v.style)).collect();
    entries.push(LegendEntry::reference("red puck share (the demand)", TARGET, 2, TARGET_DASH));
    if data.variants.iter().any(|v| !v.prediction.is_empty()) {
        entries.push(LegendEntry::reference("mean-field steady state (History1)", MEAN_FIELD, 3, MEAN_FIELD_DASH));
    }
    entries.push(LegendEntry::swatch("± 1 sd over runs", BAND_GREY));
    entries
}

pub(super) fn ratio_layout(data: &FigureData) -> Layout {
    super::variant_panels(data.variants.len(), 300, &ratio_entries(data))
}

pub(super) fn draw_ratio<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &FigureData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: share of robots on red against the demand, per variant", data.scenario);
    let subtitle = format!(
        "line: mean over {} runs; band: ± 1 sd over runs; grey dashed: red puck share; black dotted: mean-field prediction",
        data.runs
    );
    layout::draw_title(root, layout, &title, &[subtitle])?;
    for (v, rect) in data.variants.iter().zip(&layout.panels) {
        let area = layout::area(root, *rect);
        let y_label =
            if v.has_events { "robots on red / active robots (share)" } else { "robots on red / all robots (share)" };
        let mut chart = super::share_chart(&area, drawn, &v.name, data.total_steps, y_label)?;
        draw_band(&mut chart, &v.red_robots, v.style.colour)?;
        draw_phase_lines(&mut chart, &data.phase_starts, 1.0)?;
        draw_line(&mut chart, v.puck_fraction.points(), TARGET, 2, TARGET_DASH)?;
        draw_line(&mut chart, v.red_robots.points(), v.style.colour, 2, v.style.dash)?;
        // The prediction goes on top, dotted, so that neither it nor the measured line hides the other.
        for &(start, end, share) in &v.prediction {
            draw_line(&mut chart, vec![(start, share), (end, share)], MEAN_FIELD, 3, MEAN_FIELD_DASH)?;
        }
    }
    layout::draw_legend(root, layout, &ratio_entries(data), drawn)
}
