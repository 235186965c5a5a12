//! `timeseries.csv`, `robots.csv` and `phases.csv`: one row per (variant, run, step), per
//! (variant, run, robot) and per (variant, run, phase), in the layout of `forage::experiment::table` (the keys, the measures, and for a
//! swept scenario the sweep columns at the end), as its `csv` module writes them; `runs.csv`,
//! each run's seed.

use std::io::Write;

use anyhow::Result;
use rayon::prelude::*;

use forage::experiment::table::csv as table_csv;
use forage::{RunResult, Scenario};

/// Runs whose rows are formatted at once (on the current rayon pool) before they are written in
/// order: enough to keep the workers busy, few enough that their text stays small.
const RUNS_AT_ONCE: usize = 32;

/// Writes `header` and the rows of every run of every variant that `rows` appends (the
/// library's `push_timeseries_rows` or `push_robots_rows`). Each run's rows are formatted into a
/// buffer of their own, several runs at once on the current pool, and the buffers are written in
/// run order: the same bytes as one writer row by row, since a cell's quoting depends on the
/// cell alone.
fn write_rows<W: Write>(
    w: &mut W,
    scenario: &Scenario,
    results: &[Vec<RunResult>],
    header: String,
    rows: impl Fn(&mut String, &Scenario, usize, usize, &RunResult) + Sync,
) -> Result<()> {
    w.write_all(header.as_bytes())?;
    let runs: Vec<(usize, usize, &RunResult)> = results
        .iter()
        .enumerate()
        .flat_map(|(v, runs)| runs.iter().enumerate().map(move |(r, run)| (v, r, run)))
        .collect();
    for batch in runs.chunks(RUNS_AT_ONCE) {
        let texts: Vec<String> = batch
            .par_iter()
            .map(|&(v, run_idx, run)| {
                let mut text = String::new();
                rows(&mut text, scenario, v, run_idx, run);
                text
            })
            .collect();
        for text in texts {
            w.write_all(text.as_bytes())?;
        }
    }
    Ok(())
}

pub fn write_timeseries(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    write_rows(w, scenario, results, table_csv::timeseries_header(scenario), table_csv::push_timeseries_rows)
}

pub fn write_robots(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    write_rows(w, scenario, results, table_csv::robots_header(scenario), table_csv::push_robots_rows)
}

pub fn write_phases(w: &mut impl Write, scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    write_rows(w, scenario, results, table_csv::phases_header(scenario), table_csv::push_phases_rows)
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

#[cfg(test)]
mod tests {
    proptest::proptest! {
        /// The library's CSV cells are the `csv` crate's, for any text: the files the command
        /// line wrote through that crate keep their bytes.
        #[test]
        fn the_library_quotes_cells_as_the_csv_crate_does(cells in proptest::collection::vec("[a-z ,\"\r\n0-9.=()ß-]{0,12}", 2..6)) {
            let mut ours = String::new();
            for (k, cell) in cells.iter().enumerate() {
                if k > 0 {
                    ours.push(',');
                }
                forage::experiment::table::csv::push_cell(&mut ours, cell);
            }
            ours.push('\n');
            let mut theirs = ::csv::Writer::from_writer(Vec::new());
            theirs.write_record(&cells).unwrap();
            proptest::prop_assert_eq!(ours.into_bytes(), theirs.into_inner().unwrap());
        }
    }
}
