//! `timeseries.csv` and `robots.csv`: one row per (variant, run, step) and per (variant, run,
//! robot), in the layout of `forage::experiment::table` (the keys, the measures, and for a
//! swept scenario the sweep columns at the end); `runs.csv`, each run's seed.

use std::fmt::Write as _;
use std::io::Write;

use anyhow::Result;
use rayon::prelude::*;

use forage::experiment::table::{self, ROBOTS_KEYS, TIMESERIES_KEYS};
use forage::model::measure::Field;
use forage::{RunResult, Scenario};

/// Runs whose rows are formatted at once (on the current rayon pool) before they are written in
/// order: enough to keep the workers busy, few enough that their text stays small.
const RUNS_AT_ONCE: usize = 32;

/// Writes the rows of every run of every variant: `rows(run)` gives each row's extra keys
/// after `variant,run` and its record. Each run's rows are formatted into a buffer of their
/// own, several runs at once, and the buffers are written in run order: the same bytes as one
/// writer row by row, since a cell's quoting depends on the cell alone.
fn write_rows<T: Sync, W: Write>(
    w: &mut W,
    scenario: &Scenario,
    results: &[Vec<RunResult>],
    keys: &[&'static str],
    fields: &[Field<T>],
    rows: impl Fn(&RunResult) -> Vec<(Option<usize>, &T)> + Sync,
) -> Result<()> {
    let mut header = ::csv::Writer::from_writer(Vec::new());
    header.write_record(table::columns(keys, fields, scenario))?;
    w.write_all(&header.into_inner().map_err(|e| e.into_error())?)?;
    // A sweep that leaves a variant out has an empty cell.
    let sweeps: Vec<Vec<String>> = scenario
        .variants
        .iter()
        .map(|v| table::sweep_cells(scenario, v).into_iter().map(Option::unwrap_or_default).collect())
        .collect();
    let runs: Vec<(usize, usize, &RunResult)> = results
        .iter()
        .enumerate()
        .flat_map(|(v, runs)| runs.iter().enumerate().map(move |(r, run)| (v, r, run)))
        .collect();
    for batch in runs.chunks(RUNS_AT_ONCE) {
        let texts: Vec<Result<Vec<u8>>> = batch
            .par_iter()
            .map(|&(v, run_idx, run)| {
                let run_number = table::run_number(scenario, run_idx);
                run_rows(&scenario.variants[v].name, run_number, &sweeps[v], fields, &rows(run))
            })
            .collect();
        for text in texts {
            w.write_all(&text?)?;
        }
    }
    Ok(())
}

/// One run's rows as CSV text: `variant,run`, each row's key, its fields, the sweep cells.
fn run_rows<T>(
    variant: &str,
    run_number: u64,
    sweep: &[String],
    fields: &[Field<T>],
    rows: &[(Option<usize>, &T)],
) -> Result<Vec<u8>> {
    let mut csv = ::csv::Writer::from_writer(Vec::new());
    // One cell at a time through one reused buffer: a row allocates nothing (the text is
    // what `FieldKind::text` gives, and the writer quotes a cell as `write_record` would).
    let mut cell = String::new();
    let run_text = run_number.to_string();
    for &(key, record) in rows {
        csv.write_field(variant)?;
        csv.write_field(&run_text)?;
        if let Some(key) = key {
            cell.clear();
            let _ = write!(cell, "{key}");
            csv.write_field(&cell)?;
        }
        for field in fields {
            cell.clear();
            field.kind.write_text(field.read(record), &mut cell);
            csv.write_field(&cell)?;
        }
        for value in sweep {
            csv.write_field(value)?;
        }
        csv.write_record(None::<&[u8]>)?;
    }
    Ok(csv.into_inner().map_err(|e| e.into_error())?)
}

pub fn write_timeseries(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let fields = table::step_fields(scenario);
    write_rows(w, scenario, results, &TIMESERIES_KEYS, &fields, |run| table::timeseries_rows(run).collect())
}

pub fn write_robots(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    let fields = table::robot_fields(scenario);
    write_rows(w, scenario, results, &ROBOTS_KEYS, &fields, |run| table::robots_rows(run).collect())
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
