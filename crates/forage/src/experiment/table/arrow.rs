//! A job's results as Arrow tables: the columns of `timeseries.csv`, `robots.csv` and
//! `phases.csv`, in the
//! same order and with the same values, one record batch per run, in the job's order. Counts
//! of robots are `UInt32`, other counts and the keys `run`, `step` and `robot` are `UInt64`,
//! reals `Float64` (the very bits the simulation computed), names `Utf8`; a sweep column is
//! null where the CSV cell is empty (a sweep that leaves the variant out). The batches share
//! nothing with the results they were built from, so they can be handed to another runtime
//! (Python, a Parquet writer) as they are.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field as Column, Schema, SchemaRef};

use crate::experiment::table::{self, PHASES_KEYS, ROBOTS_KEYS, TIMESERIES_KEYS};
use crate::model::measure::{Field, FieldKind, NEVER, RunResult};
use crate::model::scenario::Scenario;

/// One table: its schema and its batches (one per run, variant by variant, run by run).
#[derive(Clone, Debug)]
pub struct Table {
    /// The columns, named and typed as the module's doc says, in the CSV file's order.
    pub schema: SchemaRef,
    /// The rows, one batch per run, each with `schema`.
    pub batches: Vec<RecordBatch>,
}

impl Table {
    /// The number of rows over every batch.
    pub fn num_rows(&self) -> usize {
        self.batches.iter().map(RecordBatch::num_rows).sum()
    }
}

/// The timeseries table of a job's results `[variant][run]`.
pub fn timeseries(scenario: &Scenario, results: &[Vec<RunResult>]) -> Table {
    let fields = table::step_fields(scenario);
    build(scenario, results, &TIMESERIES_KEYS, &fields, |run| Box::new(table::timeseries_rows(run)))
}

/// The robots table of a job's results `[variant][run]`.
pub fn robots(scenario: &Scenario, results: &[Vec<RunResult>]) -> Table {
    let fields = table::robot_fields(scenario);
    build(scenario, results, &ROBOTS_KEYS, &fields, |run| Box::new(table::robots_rows(run)))
}

/// The phases table of a job's results `[variant][run]`.
pub fn phases(scenario: &Scenario, results: &[Vec<RunResult>]) -> Table {
    let fields = table::phase_fields();
    build(scenario, results, &PHASES_KEYS, &fields, |run| Box::new(table::phases_rows(run)))
}

fn data_type(kind: FieldKind) -> DataType {
    match kind {
        FieldKind::Count32 => DataType::UInt32,
        FieldKind::Count | FieldKind::Step => DataType::UInt64,
        FieldKind::Real => DataType::Float64,
    }
}

/// The schema of a table: the keys (`variant` text, the others counts), the measures, the
/// sweep columns (text, nullable), and the late measures (`Field::late`).
fn schema<T>(keys: &[&'static str], fields: &[Field<T>], scenario: &Scenario) -> SchemaRef {
    let names = table::columns(keys, fields, scenario);
    let n_sweep = names.len() - keys.len() - fields.len();
    let key_types = keys.iter().map(|&k| if k == "variant" { DataType::Utf8 } else { DataType::UInt64 });
    // A step that never happened is a null.
    let (early, late) = table::split_fields(fields);
    let measure_type = |f: &&Field<T>| (data_type(f.kind), f.kind == FieldKind::Step);
    let columns = names
        .into_iter()
        .zip(
            key_types
                .map(|t| (t, false))
                .chain(early.iter().map(measure_type))
                .chain((0..n_sweep).map(|i| (DataType::Utf8, i > 0)))
                .chain(late.iter().map(measure_type)),
        )
        .map(|(name, (data_type, nullable))| Column::new(name, data_type, nullable));
    Arc::new(Schema::new(columns.collect::<Vec<_>>()))
}

fn build<T>(
    scenario: &Scenario,
    results: &[Vec<RunResult>],
    keys: &[&'static str],
    fields: &[Field<T>],
    rows: impl for<'r> Fn(&'r RunResult) -> Box<dyn Iterator<Item = (Option<usize>, &'r T)> + 'r>,
) -> Table {
    let schema = schema(keys, fields, scenario);
    let mut batches = Vec::with_capacity(results.iter().map(Vec::len).sum());
    for (variant, runs) in scenario.variants.iter().zip(results) {
        let sweep = table::sweep_cells(scenario, variant);
        for (run_idx, run) in runs.iter().enumerate() {
            let rows: Vec<(Option<usize>, &T)> = rows(run).collect();
            let n = rows.len();
            let mut columns: Vec<ArrayRef> = Vec::with_capacity(schema.fields().len());
            columns.push(Arc::new(StringArray::from_iter_values(std::iter::repeat_n(variant.name.as_str(), n))));
            columns.push(Arc::new(UInt64Array::from_value(table::run_number(scenario, run_idx), n)));
            if keys.len() > TIMESERIES_KEYS.len() {
                columns.push(Arc::new(UInt64Array::from_iter_values(
                    rows.iter().map(|(key, _)| key.map_or(0, |k| k as u64)),
                )));
            }
            let (early, late) = table::split_fields(fields);
            let measure = |field: &Field<T>| -> ArrayRef {
                let raw = rows.iter().map(|(_, record)| field.read(record));
                match field.kind {
                    FieldKind::Count32 => Arc::new(UInt32Array::from_iter_values(raw.map(|v| v as u32))),
                    FieldKind::Count => Arc::new(UInt64Array::from_iter_values(raw)),
                    FieldKind::Real => Arc::new(Float64Array::from_iter_values(raw.map(f64::from_bits))),
                    FieldKind::Step => Arc::new(UInt64Array::from_iter(raw.map(|v| (v != NEVER).then_some(v)))),
                }
            };
            columns.extend(early.iter().map(|f| measure(f)));
            for cell in &sweep {
                columns.push(Arc::new(StringArray::from(vec![cell.as_deref(); n])));
            }
            columns.extend(late.iter().map(|f| measure(f)));
            // Invariant: the columns were built in the schema's order with its types and lengths.
            let batch = RecordBatch::try_new(schema.clone(), columns).expect("a batch built from its own schema");
            batches.push(batch);
        }
    }
    Table { schema, batches }
}
