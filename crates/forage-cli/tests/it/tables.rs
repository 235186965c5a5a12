//! The Arrow tables of a job's results (feature `arrow`): every value of the results in the
//! CSV files' column order, run by run, and a sweep's columns with nulls where it does not
//! apply. Run by `.ci/run` with `cargo test --release --features parquet`.

use arrow_array::Array;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt32Type, UInt64Type};
use forage::config;
use forage::experiment::job;
use forage::experiment::table::arrow::{robots, timeseries};
use forage::experiment::table::{self, TIMESERIES_KEYS};
use forage::model::measure::{FieldKind, RunResult};
use forage::model::scenario::Scenario;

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
            for field in &fields {
                let column = batch.column_by_name(&field.name).unwrap();
                for (row, m) in run.steps.iter().enumerate() {
                    let raw = match field.kind {
                        FieldKind::Count32 => u64::from(column.as_primitive::<UInt32Type>().value(row)),
                        FieldKind::Count => column.as_primitive::<UInt64Type>().value(row),
                        FieldKind::Real => column.as_primitive::<Float64Type>().value(row).to_bits(),
                        FieldKind::Step if column.is_null(row) => forage::model::measure::NEVER,
                        FieldKind::Step => column.as_primitive::<UInt64Type>().value(row),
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
    // The sweep columns, then the columns that came with events.
    let n = ts.schema.fields().len();
    assert_eq!(ts.schema.field(n - 3).name(), "base_variant");
    assert_eq!(ts.schema.field(n - 2).name(), "sweep_value");
    assert_eq!(ts.schema.field(n - 1).name(), "active_robots");
    let values: Vec<Option<String>> = ts
        .batches
        .iter()
        .map(|b| b.column(n - 2).as_string::<i32>().iter().next().unwrap().map(String::from))
        .collect();
    assert_eq!(values, [Some("3".into()), Some("4".into()), None]);
    assert_eq!(ts.batches[2].column(n - 2).null_count(), 6);
}
