//! Reading a finished output folder back: the resolved scenario and the per-step and
//! per-robot results, so that figures and reports can be redrawn without rerunning.

use std::path::Path;

use anyhow::{Context, Result, bail};

use forage::model::measure::{self, Field, PhaseIndices};
use forage::{RunResult, Scenario, config};

use super::{PHASES_FILE, ROBOTS_FILE, SCENARIO_FILE, SUMMARY_FILE, TIMESERIES_FILE};
use crate::cli::UsageError;

/// Whether a folder must hold `phases.csv`, the last table to come: `forage reproduce --resume`
/// needs every measure (it rewrites the summary), `forage plot` only what the figures draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phases {
    /// Refuse a folder without it.
    Required,
    /// Without it, each run's phases are made up: a variant of one phase gets the whole run's
    /// indices, which are that phase's, and the phases of a longer schedule get NaN, which no
    /// figure draws.
    Optional,
}

/// The scenario and results of the finished job in `dir`, results indexed [variant][run].
/// Every measure is read back by its column name, so the results are those the job wrote and
/// its summary can be recomputed from them, bit for bit.
pub fn load_job(dir: &Path, phases: Phases) -> Result<(Scenario, Vec<Vec<RunResult>>)> {
    super::expect_folder(dir, "plot")?;
    if !dir.join(SUMMARY_FILE).is_file() {
        return Err(UsageError(format!(
            "{} holds no finished job (no {SUMMARY_FILE}); run `forage run` with `--out {}` first",
            dir.display(),
            dir.display()
        ))
        .into());
    }
    if !dir.join(TIMESERIES_FILE).is_file() && dir.join(super::TIMESERIES_PARQUET_FILE).is_file() {
        return Err(UsageError(format!(
            "{} holds its tables as Parquet only (`--format parquet`); forage reads a job back from \
             its CSV files, so rerun it with `--format csv,parquet`",
            dir.display()
        ))
        .into());
    }
    let scenario_path = dir.join(SCENARIO_FILE);
    let text =
        std::fs::read_to_string(&scenario_path).with_context(|| format!("cannot read {}", scenario_path.display()))?;
    let scenario = config::parse(&text, &scenario_path.display().to_string())?;
    let runs = scenario.runs as usize;
    let mut results: Vec<Vec<RunResult>> = scenario
        .variants
        .iter()
        .map(|v| {
            (0..runs)
                .map(|_| RunResult {
                    steps: Vec::with_capacity(v.total_steps() as usize + 1),
                    robots: Vec::new(),
                    phases: Vec::new(),
                })
                .collect()
        })
        .collect();
    let names = scenario.task_names();
    let (step_fields, robot_fields) = (measure::step_fields(&names), measure::robot_fields(&names));
    for_each_row(&dir.join(TIMESERIES_FILE), &scenario, &mut results, 2, &step_fields, |result, m| {
        result.steps.push(m)
    })?;
    for_each_row(&dir.join(ROBOTS_FILE), &scenario, &mut results, 3, &robot_fields, |result, t| result.robots.push(t))?;
    let phases_path = dir.join(PHASES_FILE);
    if phases_path.is_file() {
        for_each_row(&phases_path, &scenario, &mut results, 3, &measure::phase_fields(), |result, p| {
            result.phases.push(p)
        })?;
    } else if phases == Phases::Optional {
        let unknown = forage::experiment::dol::Indices {
            robots_to_tasks: f64::NAN,
            tasks_to_robots: f64::NAN,
            symmetric: f64::NAN,
            specialisation_f: f64::NAN,
        };
        for (variant, runs) in scenario.variants.iter().zip(&mut results) {
            let bounds = variant.phase_bounds();
            for run in runs {
                let indices = if bounds.len() == 1 {
                    forage::experiment::dol::of_run(&run.robots, variant.n_tasks())
                } else {
                    unknown
                };
                run.phases = bounds.iter().map(|&(start, end)| PhaseIndices { start, end, indices }).collect();
            }
        }
    } else {
        return Err(UsageError(format!(
            "{} has no {PHASES_FILE}: it was written by an older forage, before the division-of-labour indices \
             of each phase; run the job again",
            dir.display()
        ))
        .into());
    }
    for (variant, runs) in scenario.variants.iter().zip(&results) {
        for (run_idx, run) in runs.iter().enumerate() {
            if run.steps.len() as u64 != variant.total_steps() + 1
                || run.robots.len() != variant.robot_slots()
                || run.phases.len() != variant.phases.len()
            {
                bail!("{}: variant {:?} run {run_idx} is incomplete", dir.display(), variant.name);
            }
        }
    }
    Ok((scenario, results))
}

/// One CSV row, whose errors name the file, the line and the column.
struct Row<'a> {
    path: &'a Path,
    line: usize,
    record: &'a csv::StringRecord,
}

impl Row<'_> {
    fn field(&self, i: usize) -> &str {
        self.record.get(i).unwrap_or("")
    }

    fn count(&self, i: usize) -> Result<u64> {
        self.field(i)
            .parse()
            .with_context(|| format!("{}:{}: column {} is not a count", self.path.display(), self.line, i + 1))
    }
}

/// Reads the CSV file at `path`, whose rows start with `variant,run` and `n_keys` key columns
/// in all, and hands each row's record of `fields` (found by column name) to `push` with the
/// result of its run.
fn for_each_row<T: Default>(
    path: &Path,
    scenario: &Scenario,
    results: &mut [Vec<RunResult>],
    n_keys: usize,
    fields: &[Field<T>],
    mut push: impl FnMut(&mut RunResult, T),
) -> Result<()> {
    let mut reader = csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let header = reader.headers().with_context(|| format!("{}: bad CSV header", path.display()))?.clone();
    let positions: Vec<usize> = fields
        .iter()
        .map(|f| {
            header.iter().skip(n_keys).position(|c| c == f.name).map(|i| i + n_keys).with_context(|| {
                format!(
                    "{}: no column `{}` (the file was written by another version of forage)",
                    path.display(),
                    f.name
                )
            })
        })
        .collect::<Result<_>>()?;
    for (idx, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: bad CSV", path.display()))?;
        // Line 1 is the header.
        let row = Row { path, line: idx + 2, record: &record };
        let Some(v) = scenario.variants.iter().position(|v| v.name == row.field(0)) else {
            bail!("{}:{}: unknown variant {:?}", path.display(), row.line, row.field(0))
        };
        let run = row.count(1)?;
        let slot = run.checked_sub(scenario.first_run).and_then(|r| usize::try_from(r).ok());
        let Some(result) = slot.and_then(|r| results[v].get_mut(r)) else {
            bail!("{}:{}: run {run} out of range", path.display(), row.line)
        };
        let mut value = T::default();
        for (field, &column) in fields.iter().zip(&positions) {
            let raw = field.kind.parse(row.field(column)).with_context(|| {
                format!(
                    "{}:{}: column {} ({}) is not a {}",
                    path.display(),
                    row.line,
                    column + 1,
                    field.name,
                    match field.kind {
                        forage::model::measure::FieldKind::Real => "number",
                        forage::model::measure::FieldKind::Step => "step (or empty)",
                        _ => "count",
                    }
                )
            })?;
            field.write(&mut value, raw);
        }
        push(result, value);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::output::write_job;

    /// A finished folder read back gives the job's results exactly, so its summary.json is
    /// recomputed byte for byte (the energy included, which needs `moving_steps`, and each
    /// phase's division-of-labour indices, which need `phases.csv`), for a plain scenario, a
    /// sweep, and robots that join and leave.
    #[test]
    fn a_folder_read_back_recomputes_summary_json_byte_for_byte() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let texts = [
            "runs = 2\n[energy]\nmove_cost = 0.5\ngrip_cost = 3.0\nswitch_cost = 2.0\n[[phase]]\nsteps = 60\nred_fraction = 0.3\n\
             [[phase]]\nsteps = 40\nred_fraction = 0.8\n",
            "runs = 2\n[[phase]]\nsteps = 50\nred_fraction = 0.3\n[sweep]\nkey = \"history_length\"\nvalues = [2, 5]\n",
            // Robots that join: the robots table has a row for every slot.
            "runs = 2\n[[phase]]\nsteps = 50\nred_fraction = 0.3\n[[phase]]\nsteps = 50\nred_fraction = 0.6\n\
             [[event]]\nstep = 30\nadd = 3\n[[event]]\nstep = 60\nremove = 4\n",
        ];
        for text in texts {
            let scenario = config::parse(text, "t").unwrap();
            let results = forage::experiment::job::run_all(&scenario, &pool);
            let tmp = tempfile::tempdir().unwrap();
            write_job(tmp.path(), &scenario, &results, crate::cli::output::Formats::CSV, &[], &|| true)
                .unwrap()
                .unwrap();
            let (loaded_scenario, loaded) = load_job(tmp.path(), Phases::Required).unwrap();
            assert_eq!(loaded, results);
            let summary = forage::experiment::summary::summarise(&loaded_scenario, &loaded);
            let again = forage::experiment::summary::to_json(&summary);
            assert_eq!(again, std::fs::read_to_string(tmp.path().join(SUMMARY_FILE)).unwrap());
        }
    }

    /// A folder written before phases.csv: `forage plot` reads it, with the whole run's indices
    /// for a variant of one phase (exactly what the job computed) and NaN for longer schedules;
    /// `reproduce --resume` refuses it, and so runs the experiment again.
    #[test]
    fn a_folder_without_phases_csv_is_plotted_but_not_resumed() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let text = "runs = 2\n[[phase]]\nsteps = 60\nred_fraction = 0.3\n[[variant]]\nname = \"one\"\npolicy = \"history1\"\n\
                    [[variant]]\nname = \"two\"\npolicy = \"history1\"\n[[variant.phase]]\nsteps = 30\nred_fraction = 0.3\n\
                    [[variant.phase]]\nsteps = 30\nred_fraction = 0.7\n";
        let scenario = config::parse(text, "t").unwrap();
        let results = forage::experiment::job::run_all(&scenario, &pool);
        let tmp = tempfile::tempdir().unwrap();
        write_job(tmp.path(), &scenario, &results, crate::cli::output::Formats::CSV, &[], &|| true).unwrap().unwrap();
        std::fs::remove_file(tmp.path().join(PHASES_FILE)).unwrap();
        assert!(load_job(tmp.path(), Phases::Required).is_err());
        let (_, loaded) = load_job(tmp.path(), Phases::Optional).unwrap();
        assert_eq!(loaded[0], results[0], "one phase: the whole run's indices are the phase's");
        for (got, want) in loaded[1].iter().zip(&results[1]) {
            assert_eq!((&got.steps, &got.robots), (&want.steps, &want.robots));
            assert_eq!(got.phases.len(), 2);
            assert!(got.phases.iter().all(|p| p.indices.symmetric.is_nan()));
        }
    }
}
