//! `timeseries.csv` and `robots.csv`: one row per (variant, run, step) and per (variant, run,
//! robot), in the layout of `forage::experiment::table` (the keys, the measures, and for a
//! swept scenario the sweep columns at the end); `runs.csv`, each run's seed.

use std::io::Write;

use anyhow::Result;

use forage::experiment::table::{self, ROBOTS_KEYS, TIMESERIES_KEYS};
use forage::model::measure::Field;
use forage::{RunResult, Scenario};

/// Writes the rows of every run of every variant: `rows(run)` gives each row's extra keys
/// after `variant,run` and its record.
fn write_rows<T, W: Write>(
    w: &mut W,
    scenario: &Scenario,
    results: &[Vec<RunResult>],
    keys: &[&'static str],
    fields: &[Field<T>],
    rows: impl for<'r> Fn(&'r RunResult) -> Box<dyn Iterator<Item = (Option<usize>, &'r T)> + 'r>,
) -> Result<()> {
    let mut csv = ::csv::Writer::from_writer(w);
    csv.write_record(table::columns(keys, fields, scenario))?;
    let mut cells: Vec<String> = Vec::new();
    for (variant, runs) in scenario.variants.iter().zip(results) {
        // A sweep that leaves a variant out has an empty cell.
        let sweep: Vec<String> =
            table::sweep_cells(scenario, variant).into_iter().map(Option::unwrap_or_default).collect();
        for (run_idx, run) in runs.iter().enumerate() {
            for (key, record) in rows(run) {
                cells.clear();
                cells.push(variant.name.clone());
                cells.push(table::run_number(scenario, run_idx).to_string());
                cells.extend(key.map(|k| k.to_string()));
                cells.extend(fields.iter().map(|f| f.kind.text(f.read(record))));
                cells.extend(sweep.iter().cloned());
                csv.write_record(&cells)?;
            }
        }
    }
    csv.flush()?;
    Ok(())
}

pub fn write_timeseries(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let fields = table::step_fields(scenario);
    write_rows(w, scenario, results, &TIMESERIES_KEYS, &fields, |run| Box::new(table::timeseries_rows(run)))
}

pub fn write_robots(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let fields = table::robot_fields(scenario);
    write_rows(w, scenario, results, &ROBOTS_KEYS, &fields, |run| Box::new(table::robots_rows(run)))
}

/// `runs.csv`: one row per run of every variant with the seed its random streams derive from
/// (`RunSeed::for_run(job seed, run)`; run r of every variant shares it), so that any run can
/// be named and rerun alone (`forage run SCENARIO --only VARIANT:RUN`).
pub fn write_runs(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let mut csv = ::csv::Writer::from_writer(w);
    csv.write_record(["variant", "run", "seed"])?;
    for (variant, runs) in scenario.variants.iter().zip(results) {
        for run_idx in (0..runs.len() as u64).map(|r| scenario.first_run + r) {
            let seed = forage::rng::RunSeed::for_run(scenario.seed, run_idx);
            csv.write_record([variant.name.clone(), run_idx.to_string(), seed.0.to_string()])?;
        }
    }
    csv.flush()?;
    Ok(())
}
