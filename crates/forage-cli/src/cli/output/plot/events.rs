//! `fig-events`, drawn for a job in which some variant has events (robots removed, failing,
//! added or restored): per variant, the share of the *active* robots on the first task (red,
//! with two tasks) over time against that task's puck share, with each of the variant's events
//! marked by a vertical line in the colour of its kind. `fig-ratio` divides by the whole swarm,
//! as it always has; this figure divides by the robots present and working at each step.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use forage::experiment::summary::robot_share;
use forage::{RunResult, Scenario};

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::{Dash, TARGET, VariantStyle};
use super::{Series, draw_band, draw_line};

const TARGET_DASH: Dash = Dash::Dashed { on: 8, off: 5 };
const BAND_GREY: RGBColor = RGBColor(150, 150, 150);
/// The colours of the events' lines, by kind: robots leaving or failing, robots arriving.
const REMOVE: RGBColor = RGBColor(200, 30, 30);
const FAIL: RGBColor = RGBColor(120, 60, 160);
const ARRIVE: RGBColor = RGBColor(30, 120, 200);

struct VariantEvents {
    name: String,
    style: VariantStyle,
    share: Series,
    puck_share: Series,
    /// Each event's step and kind.
    events: Vec<(f64, &'static str)>,
}

pub(super) struct EventsData {
    scenario: String,
    first_task: String,
    runs: usize,
    variants: Vec<VariantEvents>,
    total_steps: f64,
}

impl EventsData {
    /// The figure's data, or `None` when no variant has an event.
    pub(super) fn new(scenario: &Scenario, results: &[Vec<RunResult>], styles: &[VariantStyle]) -> Option<EventsData> {
        if scenario.variants.iter().all(|v| v.events.is_empty()) {
            return None;
        }
        let (total_steps, stride) = super::time_axis(scenario);
        let variants = scenario
            .variants
            .iter()
            .zip(results)
            .zip(styles)
            .map(|((variant, runs), &style)| {
                let robots = variant.world.robots;
                VariantEvents {
                    name: variant.name.clone(),
                    style,
                    share: Series::of(runs, stride, |m| robot_share(m, 0, robots)),
                    puck_share: Series::of(runs, stride, |m| m.puck_share[0]),
                    events: variant.events.iter().map(|e| (e.step as f64, e.kind.key())).collect(),
                }
            })
            .collect();
        let first_task = if scenario.tasks.len() == 2 { "red".to_string() } else { "task a".to_string() };
        Some(EventsData {
            scenario: scenario.name.clone(),
            first_task,
            runs: results.first().map_or(0, Vec::len),
            variants,
            total_steps: total_steps as f64,
        })
    }
}

fn kind_colour(kind: &str) -> RGBColor {
    match kind {
        "restore" | "add" => ARRIVE,
        "fail" => FAIL,
        _ => REMOVE,
    }
}

fn entries(data: &EventsData) -> Vec<LegendEntry> {
    let mut entries: Vec<LegendEntry> = data.variants.iter().map(|v| LegendEntry::line(&v.name, v.style)).collect();
    entries.push(LegendEntry::reference(
        format!("{} puck share (the demand)", data.first_task),
        TARGET,
        2,
        TARGET_DASH,
    ));
    let kinds: Vec<&str> = ["remove", "fail", "add", "restore"]
        .into_iter()
        .filter(|k| data.variants.iter().any(|v| v.events.iter().any(|(_, e)| e == k)))
        .collect();
    for kind in kinds {
        entries.push(LegendEntry::reference(format!("event: {kind}"), kind_colour(kind), 2, Dash::Solid));
    }
    entries.push(LegendEntry::swatch("± 1 sd over runs", BAND_GREY));
    entries
}

pub(super) fn layout(data: &EventsData) -> Layout {
    super::variant_panels(data.variants.len(), 300, &entries(data))
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &EventsData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title =
        format!("{}: share of the active robots on {}, per variant, with its events", data.scenario, data.first_task);
    let subtitle = format!(
        "line: mean over {} runs of the robots on {} / the robots present and not failed; band: ± 1 sd over runs; vertical lines: events",
        data.runs, data.first_task
    );
    layout::draw_title(root, layout, &title, &[subtitle])?;
    for (v, rect) in data.variants.iter().zip(&layout.panels) {
        let area = layout::area(root, *rect);
        let y_label = format!("on {} / active robots (share)", data.first_task);
        let mut chart = super::share_chart(&area, drawn, &v.name, data.total_steps, &y_label)?;
        draw_band(&mut chart, &v.share, v.style.colour)?;
        for &(step, kind) in &v.events {
            draw_line(&mut chart, vec![(step, 0.0), (step, 1.0)], kind_colour(kind), 2, Dash::Solid)?;
        }
        draw_line(&mut chart, v.puck_share.points(), TARGET, 2, TARGET_DASH)?;
        draw_line(&mut chart, v.share.points(), v.style.colour, 2, v.style.dash)?;
    }
    layout::draw_legend(root, layout, &entries(data), drawn)
}
