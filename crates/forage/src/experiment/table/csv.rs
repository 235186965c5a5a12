//! The result tables as CSV text, cell by cell as the command line's `timeseries.csv`,
//! `robots.csv` and `phases.csv` hold them: the text of each measure (`FieldKind::write_text`), cells joined by
//! commas, a cell quoted (its quotes doubled) when it holds a comma, a quote or a line break,
//! rows ended by `\n`. The command line writes its files through these functions, and so does
//! the WebAssembly module, so a run's rows are the same bytes wherever they were made.

use std::fmt::Write as _;

use super::{
    PHASES_KEYS, ROBOTS_KEYS, TIMESERIES_KEYS, columns, phase_fields, phases_rows, robot_fields, robots_rows,
    run_number, split_fields, step_fields, sweep_cells,
};
use crate::model::measure::{Field, RunResult};
use crate::model::scenario::Scenario;

/// Appends `text` to `out` as one CSV cell.
pub fn push_cell(out: &mut String, text: &str) {
    if text.bytes().any(|b| matches!(b, b',' | b'"' | b'\r' | b'\n')) {
        out.push('"');
        for c in text.chars() {
            if c == '"' {
                out.push('"');
            }
            out.push(c);
        }
        out.push('"');
    } else {
        out.push_str(text);
    }
}

/// A row of cells, with its line end.
fn push_row<'c>(out: &mut String, cells: impl IntoIterator<Item = &'c str>) {
    for (k, cell) in cells.into_iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        push_cell(out, cell);
    }
    out.push('\n');
}

/// The header of `timeseries.csv` for `scenario`.
pub fn timeseries_header(scenario: &Scenario) -> String {
    header(&columns(&TIMESERIES_KEYS, &step_fields(scenario), scenario))
}

/// The header of `robots.csv` for `scenario`.
pub fn robots_header(scenario: &Scenario) -> String {
    header(&columns(&ROBOTS_KEYS, &robot_fields(scenario), scenario))
}

/// The header of `phases.csv` for `scenario`.
pub fn phases_header(scenario: &Scenario) -> String {
    header(&columns(&PHASES_KEYS, &phase_fields(), scenario))
}

fn header(columns: &[String]) -> String {
    let mut out = String::new();
    push_row(&mut out, columns.iter().map(String::as_str));
    out
}

/// The rows of `timeseries.csv` of run `run_idx` (counted from the job's first run) of variant
/// `variant_idx`, appended to `out`.
pub fn push_timeseries_rows(
    out: &mut String,
    scenario: &Scenario,
    variant_idx: usize,
    run_idx: usize,
    run: &RunResult,
) {
    let rows: Vec<_> = super::timeseries_rows(run).collect();
    push_rows(out, scenario, variant_idx, run_idx, &step_fields(scenario), &rows);
}

/// The rows of `robots.csv` of run `run_idx` of variant `variant_idx`, appended to `out`.
pub fn push_robots_rows(out: &mut String, scenario: &Scenario, variant_idx: usize, run_idx: usize, run: &RunResult) {
    let rows: Vec<_> = robots_rows(run).collect();
    push_rows(out, scenario, variant_idx, run_idx, &robot_fields(scenario), &rows);
}

/// The rows of `phases.csv` of run `run_idx` of variant `variant_idx`, appended to `out`.
pub fn push_phases_rows(out: &mut String, scenario: &Scenario, variant_idx: usize, run_idx: usize, run: &RunResult) {
    let rows: Vec<_> = phases_rows(run).collect();
    push_rows(out, scenario, variant_idx, run_idx, &phase_fields(), &rows);
}

/// One run's rows: `variant,run`, each row's key (a robot's index), its fields, the sweep cells
/// (empty for a sweep that leaves the variant out).
fn push_rows<T>(
    out: &mut String,
    scenario: &Scenario,
    variant_idx: usize,
    run_idx: usize,
    fields: &[Field<T>],
    rows: &[(Option<usize>, &T)],
) {
    let variant = &scenario.variants[variant_idx];
    let sweep: Vec<String> = sweep_cells(scenario, variant).into_iter().map(Option::unwrap_or_default).collect();
    let run_text = run_number(scenario, run_idx).to_string();
    let (early, late) = split_fields(fields);
    // One cell at a time through one reused buffer, so that a row allocates nothing.
    let mut cell = String::new();
    for &(key, record) in rows {
        push_cell(out, &variant.name);
        out.push(',');
        out.push_str(&run_text);
        if let Some(key) = key {
            let _ = write!(out, ",{key}");
        }
        for field in &early {
            cell.clear();
            field.kind.write_text(field.read(record), &mut cell);
            out.push(',');
            push_cell(out, &cell);
        }
        for value in &sweep {
            out.push(',');
            push_cell(out, value);
        }
        for field in &late {
            cell.clear();
            field.kind.write_text(field.read(record), &mut cell);
            out.push(',');
            push_cell(out, &cell);
        }
        out.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cells are quoted exactly when a reader would otherwise split or end them.
    #[test]
    fn cells_are_quoted_when_they_must_be() {
        let check = |text: &str, want: &str| {
            let mut out = String::new();
            push_cell(&mut out, text);
            assert_eq!(out, want, "{text:?}");
        };
        check("History1", "History1");
        check("0.3", "0.3");
        check("", "");
        check("a,b", "\"a,b\"");
        check("say \"hi\"", "\"say \"\"hi\"\"\"");
        check("two\nlines", "\"two\nlines\"");
        check("cr\r", "\"cr\r\"");
        check("L = 5 (ß)", "L = 5 (ß)");
    }
}
