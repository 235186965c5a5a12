//! `forage.run`: a job on the library's runner, the one the CLI uses, so a job run from
//! Python gives the CLI's numbers bit for bit. The interpreter is released while the job
//! runs (so Python policies can be called from the workers); the calling thread meanwhile
//! checks for Ctrl-C, which stops the job and raises `KeyboardInterrupt`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use forage::experiment::job::{self, JobHooks, JobOutcome};
use forage::experiment::summary;
use forage::experiment::table::arrow;
use forage::policy::BuiltinPolicy;

use crate::policy::{JobPolicy, PyPolicy};
use crate::scenario::{self, Scenario};
use crate::table::Table;

/// A finished job: its resolved scenario, the three tables, and the summary.
#[pyclass(module = "forage", name = "Result", frozen)]
pub struct JobResult {
    #[pyo3(get)]
    scenario: Py<Scenario>,
    #[pyo3(get)]
    timeseries: Py<Table>,
    #[pyo3(get)]
    robots: Py<Table>,
    /// A row per variant, run and phase: the division-of-labour indices within the phase.
    #[pyo3(get)]
    phases: Py<Table>,
    /// `summary.json`'s structure, as Python dicts and lists.
    #[pyo3(get)]
    summary: Py<PyAny>,
    /// The text of `summary.json`, byte for byte what the CLI writes.
    #[pyo3(get)]
    summary_json: String,
}

#[pymethods]
impl JobResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let scenario = &self.scenario.borrow(py).inner;
        format!(
            "<forage.Result {:?}: {} variants × {} runs, seed {}>",
            scenario.name,
            scenario.variants.len(),
            scenario.runs,
            scenario.seed
        )
    }
}

/// Stops the job on Ctrl-C or when a Python policy raised.
struct Hooks<'a> {
    interrupted: &'a AtomicBool,
    policies: &'a [Option<PyPolicy>],
}

impl JobHooks for Hooks<'_> {
    type Error = std::convert::Infallible;

    fn keep_going(&self) -> bool {
        !self.interrupted.load(Ordering::Relaxed) && !self.policies.iter().flatten().any(PyPolicy::failed)
    }
}

/// Runs a scenario's job on the command line's runner, so its numbers are `forage run`'s bit
/// for bit, and returns a `forage.Result`.
///
/// Arguments:
///     scenario: a built-in name (`forage.scenarios()` lists them), a path to a .toml file,
///         TOML text, a dict with the file's structure, or a `forage.Scenario`.
///     runs: runs per variant, overriding the scenario's (1 to 1,000,000).
///     seed: the job's seed, overriding the scenario's (0 to 2**63 - 1).
///     threads: worker threads (default: one per core; the results do not depend on it).
///     policies: variant name -> an object with `decide(self, observation) -> task index`
///         that decides for that variant instead of its built-in policy (a swept variant's
///         base name stands for all the variants swept from it).
///
/// Returns: a `forage.Result`: `.timeseries`, `.robots` and `.phases` (Arrow tables with the
/// CSV files' columns), `.summary` (summary.json as dicts), `.summary_json` (its text), `.scenario`.
///
/// Raises: `forage.ScenarioError` (a `ValueError`) for a scenario that cannot run, with its
/// line, column and key; `ValueError` for a bad `runs`, `seed`, `threads` or policy name;
/// `KeyboardInterrupt` on Ctrl-C; and whatever a Python policy's `decide` raised.
#[pyfunction]
#[pyo3(signature = (scenario, runs = None, seed = None, threads = None, policies = None))]
pub fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    runs: Option<u64>,
    seed: Option<u64>,
    threads: Option<u64>,
    policies: Option<&Bound<'_, PyDict>>,
) -> PyResult<JobResult> {
    let mut scenario = scenario::resolve(scenario)?;
    // The same bounds as the CLI's `--runs`, `--seed` and `--threads`, from the library.
    if let Some(runs) = runs {
        job::set_runs(&mut scenario, runs).map_err(|e| PyValueError::new_err(format!("runs = {runs}: {e}")))?;
    }
    if let Some(seed) = seed {
        job::set_seed(&mut scenario, seed).map_err(|e| PyValueError::new_err(format!("seed = {seed}: {e}")))?;
    }
    let threads = match threads {
        Some(n) => job::check_threads(n).map_err(|e| PyValueError::new_err(format!("threads = {n}: {e}")))?,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let py_policies = python_policies(&scenario, policies)?;
    let mut pool = rayon::ThreadPoolBuilder::new().num_threads(threads);
    if py_policies.iter().any(Option::is_some) {
        pool = pool.start_handler(|_| thread_state::keep()).exit_handler(|_| thread_state::drop());
    }
    let pool =
        pool.build().map_err(|e| PyValueError::new_err(format!("cannot start {threads} worker threads: {e}")))?;

    let interrupted = AtomicBool::new(false);
    let hooks = Hooks { interrupted: &interrupted, policies: &py_policies };
    let units = job::units(&scenario);
    let outcome: JobOutcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel();
            let worker = scope.spawn(|| {
                // The sender is moved in, the rest borrowed.
                let done = done;
                let policy_of = |variant_idx: usize| match &py_policies[variant_idx] {
                    Some(policy) => JobPolicy::Python(policy),
                    None => JobPolicy::Builtin(BuiltinPolicy::for_variant(&scenario.variants[variant_idx])),
                };
                let Ok(outcome) = job::run_units_with(&scenario, &units, &pool, None, &hooks, &policy_of);
                let _ = done.send(());
                outcome
            });
            // Signals reach Python on this thread only: look for Ctrl-C while the job runs.
            while let Err(mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(Duration::from_millis(100)) {
                if Python::attach(|py| py.check_signals()).is_err() {
                    interrupted.store(true, Ordering::Relaxed);
                }
            }
            worker.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    });

    if let Some(err) = py_policies.iter().flatten().find_map(PyPolicy::take_error) {
        return Err(err);
    }
    if interrupted.load(Ordering::Relaxed) {
        return Err(PyKeyboardInterrupt::new_err(format!(
            "the job was stopped after {} of {} runs; nothing was kept",
            outcome.finished(),
            units.len()
        )));
    }
    // Invariant: a job that nothing stopped finished every unit.
    let results = outcome.complete().expect("a job that was not stopped finished every run");
    let results = job::by_variant(&scenario, results);
    let summary = summary::summarise(&scenario, &results);
    let summary_json = summary::to_json(&summary);
    let summary_object = py.import("json")?.call_method1("loads", (&summary_json,))?.unbind();
    let timeseries = Table { table: arrow::timeseries(&scenario, &results), name: "timeseries" };
    let robots = Table { table: arrow::robots(&scenario, &results), name: "robots" };
    let phases = Table { table: arrow::phases(&scenario, &results), name: "phases" };
    Ok(JobResult {
        scenario: Py::new(py, Scenario { inner: scenario })?,
        timeseries: Py::new(py, timeseries)?,
        robots: Py::new(py, robots)?,
        phases: Py::new(py, phases)?,
        summary: summary_object,
        summary_json,
    })
}

/// Each variant's Python policy, if `policies` names it: by the variant's own name, or by the
/// name of the base variant it was swept from, which stands for all the variants swept from
/// it (a variant's own name wins over its base's). A name that is neither is an error.
fn python_policies(
    scenario: &forage::Scenario,
    policies: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Option<PyPolicy>>> {
    let mut out: Vec<Option<PyPolicy>> = scenario.variants.iter().map(|_| None).collect();
    let Some(policies) = policies else { return Ok(out) };
    let n_tasks = scenario.tasks.len();
    let mut by_base: Vec<(String, Bound<'_, PyAny>)> = Vec::new();
    for (name, object) in policies.iter() {
        let name: String = name.extract().map_err(|_| PyValueError::new_err("policies: the keys are variant names"))?;
        if let Some(variant_idx) = scenario.variants.iter().position(|v| v.name == name) {
            out[variant_idx] = Some(PyPolicy::new(&object, &name, n_tasks)?);
        } else if scenario.variants.iter().any(|v| base_of(v) == Some(name.as_str())) {
            by_base.push((name, object));
        } else {
            return Err(PyValueError::new_err(unknown_variant(scenario, &name)));
        }
    }
    // After every exact name, so that a variant named itself keeps its own policy.
    for (name, object) in &by_base {
        for (variant, slot) in scenario.variants.iter().zip(out.iter_mut()) {
            if slot.is_none() && base_of(variant) == Some(name.as_str()) {
                *slot = Some(PyPolicy::new(object, name, n_tasks)?);
            }
        }
    }
    Ok(out)
}

/// The name of the base variant `variant` was swept from, if a sweep applies to it.
fn base_of(variant: &forage::model::scenario::Variant) -> Option<&str> {
    variant.sweep.as_ref().map(|point| point.base.as_str())
}

/// The error of a `policies` key that names no variant: the valid names, the variants' own and,
/// in a swept scenario, their bases'.
fn unknown_variant(scenario: &forage::Scenario, name: &str) -> String {
    let names: Vec<&str> = scenario.variants.iter().map(|v| v.name.as_str()).collect();
    let mut bases: Vec<&str> = Vec::new();
    for base in scenario.variants.iter().filter_map(base_of) {
        if !bases.contains(&base) {
            bases.push(base);
        }
    }
    let mut message = format!("policies: the scenario has no variant `{name}`; its variants are: {}", names.join(", "));
    if !bases.is_empty() {
        message += &format!("; or the base of swept variants, for all of them: {}", bases.join(", "));
    }
    message
}

/// A Python thread state for each worker of a job with Python policies, made when the worker
/// starts and dropped when it exits. Without it every decision would create and destroy one
/// (attaching a thread Python does not know makes a thread state, detaching it again frees
/// it), which costs several times the decision itself.
mod thread_state {
    use std::cell::Cell;

    use pyo3::ffi;

    thread_local! {
        static KEPT: Cell<Option<(ffi::PyGILState_STATE, *mut ffi::PyThreadState)>> = const { Cell::new(None) };
    }

    /// Makes this thread's thread state and releases the interpreter, keeping the state.
    pub fn keep() {
        // SAFETY: the interpreter is initialised (a job runs from Python), and this pairs with
        // `drop` on the same thread: Ensure makes the state and takes the interpreter,
        // SaveThread gives the interpreter back and keeps the state.
        let kept = unsafe {
            let gil = ffi::PyGILState_Ensure();
            (gil, ffi::PyEval_SaveThread())
        };
        KEPT.with(|k| k.set(Some(kept)));
    }

    /// Takes the interpreter back on this thread and frees its thread state.
    pub fn drop() {
        if let Some((gil, state)) = KEPT.with(Cell::take) {
            // SAFETY: `state` is this thread's, saved by `keep`; RestoreThread takes the
            // interpreter with it and Release frees the state Ensure made.
            unsafe {
                ffi::PyEval_RestoreThread(state);
                ffi::PyGILState_Release(gil);
            }
        }
    }
}
