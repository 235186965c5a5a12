//! The job runtime of every command that runs simulations (`run`, `run --shard`, `reproduce`,
//! `bench`): the worker pool, the progress bar, and [`run_units`], which runs a job's units
//! through the library's runner with the unit store as its memory and Ctrl-C as its stop.
//!
//! Every finished unit is saved to the store at once, so an interrupted job loses no finished
//! run and `--resume` runs only the others; a stopped job is an [`Interrupted`] error whose
//! message says what was kept and how to go on.

pub mod guard;
pub mod interrupt;
pub mod shard;
pub mod shared;
pub mod store;

use std::io::IsTerminal;
use std::path::Path;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use forage::experiment::job::{self, JobHooks, RecordUnit, Unit};
use forage::record::Recording;
use forage::{RunResult, Scenario};

use crate::cli::{UsageError, count};
use interrupt::Interrupted;

pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| {
        UsageError(format!("cannot start {}: {e}", count(threads as u64, "worker thread", "worker threads")))
    })?)
}

pub fn default_threads(requested: Option<u64>) -> usize {
    match requested {
        Some(t) => t as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// A progress bar over `total` runs on stderr, hidden when stderr is not a terminal.
pub fn progress_bar(total: u64, message: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    // Invariant: the template is a literal that indicatif accepts.
    let style =
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .expect("valid progress template")
            .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(message.to_string());
    bar
}

/// Makes `store` ready for a job: a new, empty store, or with `resume` the store of the same
/// scenario left by an interrupted job (a store of another scenario is refused). Returns how
/// many units a resumed store already holds, `None` when the store is new.
pub fn open_store(store: &Path, scenario: &Scenario, resume: bool, quiet: bool) -> Result<Option<usize>> {
    if !resume {
        store::create(store, scenario)?;
        return Ok(None);
    }
    let hash = store::scenario_hash(scenario);
    match store::stored_hash(store) {
        None => {
            if !quiet {
                eprintln!("nothing to resume in {} (no unit store); running every run", store.display());
            }
            store::create(store, scenario)?;
            Ok(None)
        }
        Some(stored) if stored == hash => Ok(Some(store::finished(store).len())),
        Some(stored) => Err(UsageError(format!(
            "cannot resume: {} holds runs of another scenario (hash {stored}; this one is {hash}): the scenario \
             file, --runs or --seed changed since; run without --resume to start over, or compare with the \
             scenario it holds, {}",
            store.display(),
            store.join(store::SCENARIO_FILE).display()
        ))
        .into()),
    }
}

/// The unit store as the library runner's memory: units found there are not run again, every
/// unit finished is saved there, and Ctrl-C stops the job. `made_elsewhere` hands over the runs
/// another job of the same command already made (`shared::SharedRuns`); they are neither run
/// nor saved.
struct StoreHooks<'a> {
    store: &'a Path,
    progress: &'a ProgressBar,
    made_elsewhere: &'a MadeElsewhere<'a>,
}

/// The result of a unit if another job already made the same run.
pub type MadeElsewhere<'a> = dyn Fn(Unit) -> Option<RunResult> + Sync + 'a;

impl JobHooks for StoreHooks<'_> {
    type Error = anyhow::Error;

    fn keep_going(&self) -> bool {
        interrupt::keep_going()
    }

    fn stored(&self, unit: Unit) -> Option<RunResult> {
        (self.made_elsewhere)(unit).or_else(|| store::load(self.store, unit))
    }

    fn finished(&self, unit: Unit, result: &RunResult, was_stored: bool) -> Result<()> {
        if !was_stored {
            store::save(self.store, unit, result)?;
        }
        self.progress.inc(1);
        Ok(())
    }
}

/// Runs `units` of `scenario` on `pool`, kept in the unit store `store` as they finish (and
/// taken from it when already there, or from `made_elsewhere` when another job of the command
/// made the same run), recording `record` if asked. Returns every result in unit order, or an
/// [`Interrupted`] error after Ctrl-C saying that `resume_hint` goes on.
#[allow(clippy::too_many_arguments)]
pub fn run_units(
    scenario: &Scenario,
    units: &[Unit],
    store: &Path,
    pool: &rayon::ThreadPool,
    progress: &ProgressBar,
    record: Option<RecordUnit>,
    resume_hint: &str,
    made_elsewhere: Option<&MadeElsewhere<'_>>,
) -> Result<(Vec<RunResult>, Option<Recording>)> {
    let made_elsewhere = made_elsewhere.unwrap_or(&|_| None);
    let hooks = StoreHooks { store, progress, made_elsewhere };
    let outcome = job::run_units(scenario, units, pool, record, &hooks)?;
    let finished = outcome.finished();
    let recording = outcome.recording;
    match outcome.results.into_iter().collect::<Option<Vec<RunResult>>>() {
        Some(results) if !interrupt::requested() => Ok((results, recording)),
        _ => Err(Interrupted(format!(
            "interrupted: {finished} of {} of `{}` {} kept in {}; no summary.json was written; {resume_hint}",
            count(units.len() as u64, "run", "runs"),
            scenario.name,
            if finished == 1 { "is" } else { "are" },
            store.display(),
        ))
        .into()),
    }
}
