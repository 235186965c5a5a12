//! The tables of a job's results: `timeseries` (a row per variant, run and step), `robots` (a
//! row per variant, run and robot) and `phases` (a row per variant, run and phase, with the
//! division of labour within the phase). This module owns their layout: the key
//! columns, the measures of `model::measure` for the scenario's tasks, and the sweep columns
//! a swept scenario adds at the end. The CSV writer of the binary and the Arrow tables
//! (`arrow`, behind the cargo feature of that name) are both built from it, so the two carry
//! the same columns in the same order.

#[cfg(feature = "arrow")]
pub mod arrow;
pub mod csv;

use crate::model::measure::{self, Field, PhaseIndices, RobotTally, RunResult, StepMeasures};
use crate::model::scenario::{Scenario, Variant};

/// The key columns of `timeseries`, before the measures: a row per variant, run and step.
pub const TIMESERIES_KEYS: [&str; 2] = ["variant", "run"];
/// The key columns of `robots`, before the measures: a row per variant, run and robot.
pub const ROBOTS_KEYS: [&str; 3] = ["variant", "run", "robot"];
/// The key columns of `phases`, before the measures: a row per variant, run and phase (from 0).
pub const PHASES_KEYS: [&str; 3] = ["variant", "run", "phase"];

/// The columns a swept scenario adds at the end of both tables: the base variant and the
/// value of the first sweep; a grid adds `sweep_value_I` for sweep I (from 1) after them.
pub const SWEEP_COLUMNS: [&str; 2] = ["base_variant", "sweep_value"];

/// Every column of a table: its keys, its measures, the sweep columns when there is a sweep,
/// and then the measures that came with events ([`Field::late`]).
pub fn columns<T>(keys: &[&'static str], fields: &[Field<T>], scenario: &Scenario) -> Vec<String> {
    let mut columns: Vec<String> = keys.iter().map(|k| k.to_string()).collect();
    columns.extend(fields.iter().filter(|f| !f.late).map(|f| f.name.to_string()));
    if !scenario.sweeps.is_empty() {
        columns.extend(SWEEP_COLUMNS.map(String::from));
        columns.extend((1..scenario.sweeps.len()).map(|i| format!("sweep_value_{i}")));
    }
    columns.extend(fields.iter().filter(|f| f.late).map(|f| f.name.to_string()));
    columns
}

/// The measures in the order of a table's columns: those written before the sweep columns,
/// then the late ones.
pub fn split_fields<T>(fields: &[Field<T>]) -> (Vec<&Field<T>>, Vec<&Field<T>>) {
    fields.iter().partition(|f| !f.late)
}

/// The timeseries measures of `scenario`'s tasks.
pub fn step_fields(scenario: &Scenario) -> Vec<Field<StepMeasures>> {
    measure::step_fields(&scenario.task_names())
}

/// The robots table's measures of `scenario`'s tasks.
pub fn robot_fields(scenario: &Scenario) -> Vec<Field<RobotTally>> {
    measure::robot_fields(&scenario.task_names())
}

/// The phases table's measures (the same for any tasks).
pub fn phase_fields() -> Vec<Field<PhaseIndices>> {
    measure::phase_fields()
}

/// A variant's values for the sweep columns (the base variant's name, then one value per
/// sweep), or nothing when the scenario has no sweep. A variant that a sweep leaves out (its
/// policy lacks the key) has `None` for it, and one that no sweep applies to is its own base.
pub fn sweep_cells(scenario: &Scenario, variant: &Variant) -> Vec<Option<String>> {
    if scenario.sweeps.is_empty() {
        return Vec::new();
    }
    let point = variant.sweep.as_ref();
    let mut cells = vec![Some(point.map_or_else(|| variant.name.clone(), |p| p.base.clone()))];
    cells.extend((0..scenario.sweeps.len()).map(|i| point.and_then(|p| p.value_of(i)).map(|v| v.to_string())));
    cells
}

/// The number a run is known by in the tables: its index in the job, counted from the
/// scenario's `first_run`.
pub fn run_number(scenario: &Scenario, run_idx: usize) -> u64 {
    scenario.first_run + run_idx as u64
}

/// The rows of one run in the timeseries table: one per step, step 0 first.
pub fn timeseries_rows(run: &RunResult) -> impl Iterator<Item = (Option<usize>, &StepMeasures)> {
    run.steps.iter().map(|m| (None, m))
}

/// The rows of one run in the robots table: one per robot with its index.
pub fn robots_rows(run: &RunResult) -> impl Iterator<Item = (Option<usize>, &RobotTally)> {
    run.robots.iter().enumerate().map(|(robot_idx, t)| (Some(robot_idx), t))
}

/// The rows of one run in the phases table: one per phase with its index.
pub fn phases_rows(run: &RunResult) -> impl Iterator<Item = (Option<usize>, &PhaseIndices)> {
    run.phases.iter().enumerate().map(|(phase_idx, p)| (Some(phase_idx), p))
}
