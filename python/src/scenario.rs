//! Scenarios from Python: a built-in name, a path to a `.toml` file, TOML text, or a dict
//! with the file's structure, parsed and validated by the same code as the CLI's. A problem
//! raises `forage.ScenarioError` with the CLI's message (file, line, column, key, what was
//! expected) and those parts as attributes.

use std::path::{Path, PathBuf};

use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use forage::config::source::{self, Source};
use forage::config::{self, ScenarioError as ParseError};
use forage::experiment::builtin;

create_exception!(
    forage,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be run: the message names the file, line, column and key, and says what was expected."
);

/// A validated scenario, ready to run. `Scenario(text)` parses TOML text,
/// `Scenario.load(name_or_path)` a built-in or a file, `Scenario.from_dict(d)` a dict.
#[pyclass(module = "forage", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    pub inner: forage::Scenario,
}

#[pymethods]
impl Scenario {
    /// Parses TOML text (`origin` names it in messages).
    #[new]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn new(text: &str, origin: &str) -> PyResult<Self> {
        parse(text, origin)
    }

    /// A built-in scenario by name, or the TOML file at a path.
    #[staticmethod]
    fn load(name_or_path: &Bound<'_, PyAny>) -> PyResult<Self> {
        load(name_or_path)
    }

    /// A scenario from a dict with the structure of the TOML file (lists of tables for
    /// `task`, `phase`, `variant`, `sweep`).
    #[staticmethod]
    fn from_dict(data: &Bound<'_, PyDict>) -> PyResult<Self> {
        let table = to_toml_table(data, "")?;
        parse(&toml_text(table)?, "<dict>")
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    #[getter]
    fn runs(&self) -> u64 {
        self.inner.runs
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The task names, in order.
    #[getter]
    fn tasks(&self) -> Vec<String> {
        self.inner.task_names().iter().map(|s| s.to_string()).collect()
    }

    /// The variant names, in job order (a sweep's variants included).
    #[getter]
    fn variants(&self) -> Vec<String> {
        self.inner.variants.iter().map(|v| v.name.clone()).collect()
    }

    /// The fully resolved scenario as TOML, every key spelled out (what `forage show` prints
    /// under its comment, and what a job writes as `scenario.toml`).
    fn to_toml(&self) -> String {
        config::to_toml(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "<forage.Scenario {:?}: {} variants × {} runs, {} tasks>",
            self.inner.name,
            self.inner.variants.len(),
            self.inner.runs,
            self.inner.tasks.len()
        )
    }
}

/// The names of the built-in scenarios with their one-line descriptions.
#[pyfunction]
pub fn scenarios() -> PyResult<Vec<(String, String)>> {
    builtin::names()
        .map(|name| {
            let scenario = builtin::load(name).expect("a listed built-in exists").map_err(to_py)?;
            Ok((name.to_string(), scenario.description))
        })
        .collect()
}

/// The fully resolved TOML of a built-in or a file (`forage show NAME`).
#[pyfunction]
pub fn show(name_or_path: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(config::annotated_toml(&load(name_or_path)?.inner))
}

/// What `forage.run` accepts as a scenario: a `Scenario`, a dict, or a string (a built-in
/// name, a path, or TOML text) or path-like.
pub fn resolve(scenario: &Bound<'_, PyAny>) -> PyResult<forage::Scenario> {
    if let Ok(s) = scenario.cast::<Scenario>() {
        return Ok(s.get().inner.clone());
    }
    if let Ok(d) = scenario.cast::<PyDict>() {
        return Ok(Scenario::from_dict(d)?.inner);
    }
    if let Ok(text) = scenario.cast::<PyString>() {
        let text: String = text.extract()?;
        // TOML text has a line break or an `=`; a name or a path has neither.
        if text.contains(['\n', '=']) {
            return Ok(parse(&text, "<string>")?.inner);
        }
    }
    Ok(load(scenario)?.inner)
}

fn parse(text: &str, origin: &str) -> PyResult<Scenario> {
    config::parse(text, origin).map(|inner| Scenario { inner }).map_err(to_py)
}

/// A built-in or a file, found and parsed by the library as the CLI finds and parses it
/// (`config::source`); only the file is read here.
fn load(name_or_path: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    let path: PathBuf = name_or_path.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "a scenario is a built-in name, a path, TOML text, a dict or a forage.Scenario; got {}",
            name_or_path.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())
        ))
    })?;
    let name = path.to_string_lossy().into_owned();
    let found = source::resolve(&name, |p| Path::new(p).exists())
        .map_err(|unknown| ScenarioError::new_err(unknown.to_string()))?;
    let parsed = match found {
        Source::Builtin { text, .. } => config::parse(text, &found.origin()),
        Source::File(file) => {
            let bytes = std::fs::read(&path)
                .map_err(|e| ScenarioError::new_err(format!("cannot read scenario file {file}: {e}")))?;
            config::parse_bytes(&bytes, file)
        }
    };
    parsed.map(|inner| Scenario { inner }).map_err(to_py)
}

/// The library's error as `forage.ScenarioError`, its parts as attributes.
pub fn to_py(error: ParseError) -> PyErr {
    let err = ScenarioError::new_err(error.to_string());
    Python::attach(|py| {
        let value = err.value(py);
        let _ = value.setattr("origin", error.origin.clone());
        let _ = value.setattr("line", error.line);
        let _ = value.setattr("column", error.column);
        let _ = value.setattr("key", error.key.clone());
        let _ = value.setattr("reason", error.message.clone());
    });
    err
}

fn toml_text(table: toml::Table) -> PyResult<String> {
    toml::to_string(&table).map_err(|e| ScenarioError::new_err(format!("<dict>: cannot be written as TOML: {e}")))
}

fn to_toml_table(data: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (key, value) in data.iter() {
        let key: String = key
            .extract()
            .map_err(|_| ScenarioError::new_err(format!("<dict>: {at}: keys are strings; found {key}")))?;
        let place = if at.is_empty() { key.clone() } else { format!("{at}.{key}") };
        table.insert(key, to_toml_value(&value, &place)?);
    }
    Ok(table)
}

fn to_toml_value(value: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        let n: i64 = value
            .extract()
            .map_err(|_| ScenarioError::new_err(format!("<dict>: `{at}`: {value} does not fit a 64-bit integer")))?;
        return Ok(toml::Value::Integer(n));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract()?));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(to_toml_table(d, at)?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.try_iter()?.collect::<PyResult<_>>()?;
        let values = items
            .iter()
            .enumerate()
            .map(|(i, item)| to_toml_value(item, &format!("{at}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(values));
    }
    Err(ScenarioError::new_err(format!(
        "<dict>: `{at}`: expected a string, number, boolean, list or dict; found {}",
        value.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())
    )))
}
