//! `timeseries.parquet`, `robots.parquet` and `phases.parquet`: the tables of the CSV files of
//! those names, with
//! the same columns and values (`forage::experiment::table::arrow`), one row group per run,
//! Snappy-compressed. Built only with the cargo feature `parquet`.

use std::io::Write;

use anyhow::{Context, Result};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use forage::experiment::table::arrow::{self, Table};
use forage::{RunResult, Scenario};

pub fn write_timeseries(w: &mut (impl Write + Send), scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    write(w, &arrow::timeseries(scenario, results))
}

pub fn write_robots(w: &mut (impl Write + Send), scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    write(w, &arrow::robots(scenario, results))
}

pub fn write_phases(w: &mut (impl Write + Send), scenario: &Scenario, results: &[Vec<RunResult>]) -> Result<()> {
    write(w, &arrow::phases(scenario, results))
}

fn write(w: &mut (impl Write + Send), table: &Table) -> Result<()> {
    let properties = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
    let mut writer =
        ArrowWriter::try_new(w, table.schema.clone(), Some(properties)).context("cannot start a Parquet file")?;
    for batch in &table.batches {
        writer.write(batch).context("cannot write a Parquet row group")?;
        // One row group per run, so a reader can take runs one at a time.
        writer.flush().context("cannot write a Parquet row group")?;
    }
    writer.close().context("cannot finish a Parquet file")?;
    Ok(())
}
