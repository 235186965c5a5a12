//! A job's results as Arrow tables: the columns of `timeseries.csv` and `robots.csv`, in the
//! same order and with the same values, one record batch per run, in the job's order. Counts
//! of robots are `UInt32`, other counts and the keys `run`, `step` and `robot` are `UInt64`,
//! reals `Float64` (the very bits the simulation computed), names `Utf8`; a sweep column is
//! null where the CSV cell is empty (a sweep that leaves the variant out). The batches share
//! nothing with the results they were built from, so they can be handed to another runtime
//! (Python, a Parquet writer) as they are.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use arrow_schema::{DataType, Field as Column, Schema, SchemaRef};

use crate::experiment::table::{self, ROBOTS_KEYS, TIMESERIES_KEYS};
use crate::model::measure::{Field, FieldKind, RunResult};
use crate::model::scenario::Scenario;

/// One table: its schema and its batches (one per run, variant by variant, run by run).
#[derive(Clone, Debug)]
pub struct Table {
    pub schema: SchemaRef,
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

fn data_type(kind: FieldKind) -> DataType {
    match kind {
        FieldKind::Count32 => DataType::UInt32,
        FieldKind::Count => DataType::UInt64,
        FieldKind::Real => DataType::Float64,
    }
}

/// The schema of a table: the keys (`variant` text, the others counts), the measures, and the
/// sweep columns (text, nullable).
fn schema<T>(keys: &[&'static str], fields: &[Field<T>], scenario: &Scenario) -> SchemaRef {
    let names = table::columns(keys, fields, scenario);
    let n_sweep = names.len() - keys.len() - fields.len();
    let key_types = keys.iter().map(|&k| if k == "variant" { DataType::Utf8 } else { DataType::UInt64 });
    let measure_types = fields.iter().map(|f| data_type(f.kind));
    let columns = names
        .into_iter()
        .zip(key_types.chain(measure_types).map(|t| (t, false)).chain((0..n_sweep).map(|i| (DataType::Utf8, i > 0))))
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
            for field in fields {
                let raw = rows.iter().map(|(_, record)| field.read(record));
                columns.push(match field.kind {
                    FieldKind::Count32 => Arc::new(UInt32Array::from_iter_values(raw.map(|v| v as u32))),
                    FieldKind::Count => Arc::new(UInt64Array::from_iter_values(raw)),
                    FieldKind::Real => Arc::new(Float64Array::from_iter_values(raw.map(f64::from_bits))),
                });
            }
            for cell in &sweep {
                columns.push(Arc::new(StringArray::from(vec![cell.as_deref(); n])));
            }
            // Invariant: the columns were built in the schema's order with its types and lengths.
            let batch = RecordBatch::try_new(schema.clone(), columns).expect("a batch built from its own schema");
            batches.push(batch);
        }
    }
    Table { schema, batches }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::experiment::job;
    use arrow_array::Array;
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};

    fn run(text: &str) -> (Scenario, Vec<Vec<RunResult>>) {
        let scenario = config::parse(text, "t.toml").unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let results = job::run_all(&scenario, &pool);
        (scenario, results)
    }

    #[test]
    fn the_tables_hold_every_value_of_the_results_in_the_csv_order() {
        let (scenario, results) =
            run("runs = 2\nfirst_run = 3\n[world]\nrobots = 6\npucks = 9\n[[phase]]\nsteps = 30\nred_fraction = 0.4\n");
        let ts = timeseries(&scenario, &results);
        let fields = table::step_fields(&scenario);
        let names: Vec<&str> = ts.schema.fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(names, table::columns(&TIMESERIES_KEYS, &fields, &scenario));
        assert_eq!(ts.batches.len(), scenario.variants.len() * 2);
        assert_eq!(ts.num_rows(), scenario.variants.len() * 2 * 31);
        let mut batches = ts.batches.iter();
        for (variant, runs) in scenario.variants.iter().zip(&results) {
            for (run_idx, run) in runs.iter().enumerate() {
                let batch = batches.next().unwrap();
                assert!(batch.column(0).as_string::<i32>().iter().all(|v| v == Some(variant.name.as_str())));
                assert_eq!(batch.column(1).as_primitive::<UInt64Type>().value(0), 3 + run_idx as u64);
                for (col, field) in fields.iter().enumerate() {
                    let column = batch.column(2 + col);
                    for (row, m) in run.steps.iter().enumerate() {
                        let raw = match field.kind {
                            FieldKind::Count32 => u64::from(column.as_primitive::<UInt32Type>().value(row)),
                            FieldKind::Count => column.as_primitive::<UInt64Type>().value(row),
                            FieldKind::Real => column.as_primitive::<Float64Type>().value(row).to_bits(),
                        };
                        assert_eq!(raw, field.read(m), "{} at row {row}", field.name);
                    }
                }
            }
        }
        let robots = robots(&scenario, &results);
        assert_eq!(robots.num_rows(), scenario.variants.len() * 2 * 6);
        let robot_idx = robots.batches[0].column(2).as_primitive::<UInt64Type>();
        assert_eq!(robot_idx.values().to_vec(), (0..6).collect::<Vec<u64>>());
    }

    #[test]
    fn a_sweep_adds_its_columns_with_nulls_where_it_does_not_apply() {
        let (scenario, results) =
            run("runs = 1\n[world]\nrobots = 4\npucks = 6\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n\
             [[variant]]\npolicy = \"history1\"\n[[variant]]\npolicy = \"fixed\"\n\
             [sweep]\nkey = \"history_length\"\nvalues = [3, 4]\n");
        let ts = timeseries(&scenario, &results);
        let n = ts.schema.fields().len();
        assert_eq!(ts.schema.field(n - 2).name(), "base_variant");
        assert_eq!(ts.schema.field(n - 1).name(), "sweep_value");
        let values: Vec<Option<String>> = ts
            .batches
            .iter()
            .map(|b| b.column(n - 1).as_string::<i32>().iter().next().unwrap().map(String::from))
            .collect();
        assert_eq!(values, [Some("3".into()), Some("4".into()), None]);
        assert_eq!(ts.batches[2].column(n - 1).null_count(), 6);
    }
}
