//! Policies written in Python. A Python object with a `decide(self, observation) -> int`
//! method replaces the built-in policy of a variant: the simulation calls it, with the
//! interpreter attached, at each of a robot's decisions (one every `vision_period_steps`
//! moving steps), and takes the task index it returns.
//!
//! The robot's thresholds, history and observation clock stay the simulation's, set up by the
//! variant's keys as for the built-in it replaces, so a Python policy sees exactly what the
//! built-in would. Per-robot state lives in `observation.state` (kept for that robot from one
//! decision to the next), never on the policy object, which every run of the job shares.
//! Randomness comes from `observation.uniform()`, the robot's own stream, so runs stay pure
//! functions of (scenario, seed).
//!
//! A Python exception inside `decide` (or a returned value that is not a task index) is kept,
//! the robot keeps its task, and the job stops at the next step: `forage.run` then raises that
//! exception with its traceback.

use std::fmt;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;

use forage::model::scenario::{MAX_TASKS, TaskIdx};
use forage::policy::{BuiltinMemory, BuiltinPolicy, Observation as Seen, Policy};
use forage::rng::{self, Rng};

/// What a Python policy's `decide` is given. Its lists are copies: changing them changes
/// nothing in the simulation.
#[pyclass(module = "forage", name = "Observation")]
pub struct Observation {
    #[pyo3(get)]
    robot: usize,
    /// The task the robot holds now (an index into the scenario's tasks).
    #[pyo3(get)]
    task: usize,
    #[pyo3(get)]
    n_tasks: usize,
    thresholds: Vec<f64>,
    history: Vec<u8>,
    pucks_seen: Vec<u8>,
    robots_seen: Vec<u8>,
    puck_share: Vec<f64>,
    /// The robot's state between decisions: None at its first, then what the policy left.
    #[pyo3(get, set)]
    state: Py<PyAny>,
    /// The robot's random stream, lent for the call only.
    rng: Option<Rng>,
}

#[pymethods]
impl Observation {
    /// θ for each task.
    #[getter]
    fn thresholds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, &self.thresholds)
    }

    /// The robot's puck history, oldest first, this observation's pucks included: task indices.
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, &self.history)
    }

    /// The tasks (colours) of the pucks in view now, nearest last.
    #[getter]
    fn pucks_seen<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, &self.pucks_seen)
    }

    /// The tasks of the robots in view now, nearest last (empty unless the policy sets
    /// `sees_robots = True`).
    #[getter]
    fn robots_seen<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, &self.robots_seen)
    }

    /// The true share of the arena's pucks of each task: global knowledge, for baselines.
    #[getter]
    fn puck_share<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, &self.puck_share)
    }

    /// A uniform number in [0, 1) from the robot's own random stream.
    fn uniform(&mut self) -> PyResult<f64> {
        let rng = self.rng.as_mut().ok_or_else(|| {
            PyRuntimeError::new_err(
                "an observation's random stream can be used only inside the decide call it was given to",
            )
        })?;
        Ok(rng::uniform(rng))
    }

    fn __repr__(&self) -> String {
        format!(
            "<forage.Observation robot {} on task {} with {} pucks in its history>",
            self.robot,
            self.task,
            self.history.len()
        )
    }
}

/// A robot's state for a Python policy: the object its last decision left in
/// `observation.state`, if any.
#[derive(Default)]
pub struct RobotState(Option<Py<PyAny>>);

impl Clone for RobotState {
    fn clone(&self) -> Self {
        match &self.0 {
            None => RobotState(None),
            Some(object) => Python::attach(|py| RobotState(Some(object.clone_ref(py)))),
        }
    }
}

impl fmt::Debug for RobotState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() { "RobotState(Some(..))" } else { "RobotState(None)" })
    }
}

/// A policy object from Python, with the first error it raised.
pub struct PyPolicy {
    decide: Py<PyAny>,
    sees_robots: bool,
    n_tasks: usize,
    error: Mutex<Option<PyErr>>,
    failed: AtomicBool,
}

impl PyPolicy {
    /// `object`'s `decide` method, checked to be there; `sees_robots` is read once.
    pub fn new(object: &Bound<'_, PyAny>, variant: &str, n_tasks: usize) -> PyResult<PyPolicy> {
        let decide = object.getattr("decide").map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "the policy given for variant `{variant}` has no `decide(self, observation)` method"
            ))
        })?;
        if !decide.is_callable() {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "the policy given for variant `{variant}`: `decide` is not callable"
            )));
        }
        let sees_robots = match object.getattr("sees_robots") {
            Ok(v) => v.is_truthy()?,
            Err(_) => false,
        };
        Ok(PyPolicy {
            decide: decide.unbind(),
            sees_robots,
            n_tasks,
            error: Mutex::new(None),
            failed: AtomicBool::new(false),
        })
    }

    /// Whether a decision raised; the job's hooks stop it then.
    pub fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    /// The first error raised, taken.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    fn fail(&self, err: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(|e| e.into_inner());
        if slot.is_none() {
            *slot = Some(err);
        }
        self.failed.store(true, Ordering::Relaxed);
    }

    fn call(&self, py: Python<'_>, state: &mut RobotState, seen: &Seen<'_>, rng: &mut Rng) -> PyResult<TaskIdx> {
        let to_u8 = |tasks: &[TaskIdx]| tasks.iter().map(|t| t.0).collect::<Vec<u8>>();
        // The robot's stream is lent to the observation for the call and always taken back.
        let lent = std::mem::replace(rng, Rng::new(0));
        let observation = Observation {
            robot: seen.robot_idx,
            task: seen.task.index(),
            n_tasks: self.n_tasks,
            thresholds: seen.thresholds.to_vec(),
            history: seen.history.iter().map(|t| t.0).collect(),
            pucks_seen: to_u8(seen.pucks_seen),
            robots_seen: to_u8(seen.robots_seen),
            puck_share: seen.puck_share.to_vec(),
            state: state.0.take().unwrap_or_else(|| py.None()),
            rng: Some(lent),
        };
        let observation = Bound::new(py, observation)?;
        let returned = self.decide.bind(py).call1((&observation,));
        let mut back = observation.borrow_mut();
        *rng = back.rng.take().expect("the observation holds the lent stream until now");
        let kept = std::mem::replace(&mut back.state, py.None());
        state.0 = if kept.is_none(py) { None } else { Some(kept) };
        drop(back);
        let task: i64 = returned?.extract().map_err(|_| {
            PyValueError::new_err(format!("decide must return a task index, an int in 0..{}", self.n_tasks))
        })?;
        if !(0..self.n_tasks as i64).contains(&task) {
            return Err(PyValueError::new_err(format!(
                "decide returned {task}; expected a task index in 0..{} (the scenario has {} tasks)",
                self.n_tasks, self.n_tasks
            )));
        }
        Ok(TaskIdx(task as u8))
    }
}

impl Policy for PyPolicy {
    type Memory = RobotState;

    fn memory(&self, _history_length: usize) -> RobotState {
        RobotState(None)
    }

    fn decide(&self, state: &mut RobotState, seen: &Seen<'_>, rng: &mut Rng) -> TaskIdx {
        if self.failed() {
            return seen.task;
        }
        Python::attach(|py| match self.call(py, state, seen, rng) {
            Ok(task) => task,
            Err(err) => {
                self.fail(err);
                seen.task
            }
        })
    }

    fn sees_robots(&self) -> bool {
        self.sees_robots
    }
}

/// The policy of one variant of a job run from Python: its built-in, or a Python object.
pub enum JobPolicy<'p> {
    Builtin(BuiltinPolicy),
    Python(&'p PyPolicy),
}

/// The memory of a [`JobPolicy`]'s robot.
#[derive(Clone, Debug)]
pub enum JobMemory {
    Builtin(BuiltinMemory),
    Python(RobotState),
}

impl Policy for JobPolicy<'_> {
    type Memory = JobMemory;

    fn memory(&self, history_length: usize) -> JobMemory {
        match self {
            JobPolicy::Builtin(p) => JobMemory::Builtin(p.memory(history_length)),
            JobPolicy::Python(p) => JobMemory::Python(p.memory(history_length)),
        }
    }

    fn decide(&self, memory: &mut JobMemory, seen: &Seen<'_>, rng: &mut Rng) -> TaskIdx {
        match (self, memory) {
            (JobPolicy::Builtin(p), JobMemory::Builtin(m)) => p.decide(m, seen, rng),
            (JobPolicy::Python(p), JobMemory::Python(m)) => p.decide(m, seen, rng),
            // Invariant: the simulation makes every robot's memory with the policy it runs.
            _ => unreachable!("a policy was given the memory of another"),
        }
    }

    fn sees_robots(&self) -> bool {
        match self {
            JobPolicy::Builtin(p) => p.sees_robots(),
            JobPolicy::Python(p) => p.sees_robots(),
        }
    }

    fn memory_heap_bytes(&self, memory: &JobMemory) -> usize {
        match (self, memory) {
            (JobPolicy::Builtin(p), JobMemory::Builtin(m)) => p.memory_heap_bytes(m),
            _ => 0,
        }
    }

    fn stimuli<'m>(&self, memory: &'m JobMemory) -> Option<&'m [f64; MAX_TASKS]> {
        match (self, memory) {
            (JobPolicy::Builtin(p), JobMemory::Builtin(m)) => p.stimuli(m),
            _ => None,
        }
    }
}
