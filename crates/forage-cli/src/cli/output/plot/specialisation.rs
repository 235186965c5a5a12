//! `fig-specialisation`, drawn for a job in which some variant's thresholds adapt or whose
//! stimulus is its own: per variant over windows of the run, the share of robots that spent at
//! least 95 % of the window on one task, the spread over robots of their time on the first task
//! (red, with two tasks; the figure names it), and the share of robots with a threshold at 0.
//! The windows come from `experiment::specialisation`, which runs the job's runs again,
//! observed (the same seeds give the same steps).

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use rayon::prelude::*;

use forage::experiment::specialisation::{self, Window};
use forage::rng::RunSeed;
use forage::{Scenario, Variant};

use super::layout::{self, Drawn, Layout, LegendEntry};
use super::style::VariantStyle;
use super::{chart, draw_line};

/// Windows per run: enough to show a drift, few enough that each holds many decisions.
const WINDOWS: u64 = 12;

/// At most this many robot-steps per variant are run again for the figure.
const MAX_ROBOT_STEPS: u64 = 50_000_000;

pub(super) struct SpecialisationData {
    scenario: String,
    runs: u64,
    /// The task whose share the spread is of (`Window::spread`: the first task's), as the
    /// figure names it: `red` with two tasks, `task a` with more, as the other N-task figures do.
    first_task: String,
    variants: Vec<(String, VariantStyle, Vec<Window>)>,
    total_steps: f64,
}

/// `specialisation::mean_windows`, its runs spread over the current rayon pool (the job's, when
/// the caller installed it): the same windows, averaged in run order.
pub fn mean_windows(scenario: &Scenario, variant: &Variant, window_steps: u64) -> Vec<Window> {
    let runs: Vec<Vec<Window>> = (scenario.first_run..scenario.first_run + scenario.runs)
        .into_par_iter()
        .map(|run_idx| {
            specialisation::windows(scenario, variant, RunSeed::for_run(scenario.seed, run_idx), window_steps)
        })
        .collect();
    specialisation::mean_of(&runs)
}

impl SpecialisationData {
    /// The figure's data, or `None` when no variant adapts its thresholds or keeps its own
    /// stimulus, or when running the job again would cost too much.
    pub(super) fn new(scenario: &Scenario, styles: &[VariantStyle]) -> Option<SpecialisationData> {
        let adapts = scenario
            .variants
            .iter()
            .any(|v| v.rule.adapt.is_some() || v.rule.stimulus != forage::model::scenario::Stimulus::Demand);
        let cost = |v: &forage::Variant| v.total_steps() * v.world.robots as u64 * scenario.runs;
        if !adapts || scenario.variants.iter().any(|v| cost(v) > MAX_ROBOT_STEPS) {
            return None;
        }
        let (total_steps, _) = super::time_axis(scenario);
        let variants = scenario
            .variants
            .par_iter()
            .zip(styles)
            .map(|(v, &style)| {
                let window = v.total_steps().div_ceil(WINDOWS).max(1);
                (v.name.clone(), style, mean_windows(scenario, v, window))
            })
            .collect();
        Some(SpecialisationData {
            scenario: scenario.name.clone(),
            runs: scenario.runs,
            first_task: if scenario.tasks.len() > 2 {
                format!("task {}", scenario.tasks[0].name)
            } else {
                scenario.tasks[0].name.clone()
            },
            variants,
            total_steps: total_steps as f64,
        })
    }
}

fn entries(data: &SpecialisationData) -> Vec<LegendEntry> {
    data.variants.iter().map(|(name, style, _)| LegendEntry::line(name, *style)).collect()
}

pub(super) fn layout(data: &SpecialisationData) -> Layout {
    layout::grid(1500, 1, (1, 3), 400, &entries(data))
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    layout: &Layout,
    data: &SpecialisationData,
    drawn: &mut Drawn,
) -> Result<()> {
    let title = format!("{}: specialisation over time, in windows of each run", data.scenario);
    let subtitle = format!("each point: one window, mean over {} runs; x: the window's last step", data.runs);
    layout::draw_title(root, layout, &title, &[subtitle])?;
    type Pick = fn(&Window) -> f64;
    let task = &data.first_task;
    let panels: [(String, String, Pick); 3] = [
        ("robots ≥ 95 % of the window on one task".into(), "specialists / all robots (share)".into(), |w| {
            w.specialists
        }),
        (
            format!("spread over robots of their time on {task}"),
            format!("sd over robots of the share on {task}"),
            |w| w.spread,
        ),
        ("robots with a threshold at 0".into(), "saturated robots / all robots (share)".into(), |w| w.saturated),
    ];
    for ((caption, y_label, pick), rect) in panels.iter().zip(&layout.panels) {
        let area = layout::area(root, *rect);
        let y_format = super::number_format(1.0);
        let mut chart = chart(
            &area,
            drawn,
            caption,
            (0.0..data.total_steps, 0.0..1.0),
            ("time (steps)", y_label.as_str()),
            &|x: &f64| format!("{x:.0}"),
            &y_format,
            (40, 62),
        )?;
        for (_, style, windows) in &data.variants {
            let points: Vec<(f64, f64)> = windows.iter().map(|w| (w.end as f64, pick(w))).collect();
            draw_line(&mut chart, points, style.colour, 2, style.dash)?;
        }
    }
    layout::draw_legend(root, layout, &entries(data), drawn)
}
