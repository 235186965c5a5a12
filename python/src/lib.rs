//! forage from Python: the extension module `forage._forage`, which the pure-Python package
//! `forage` (python/forage/__init__.py) wraps. It owns only the crossing between the two
//! runtimes: scenarios in (a built-in name, a file, TOML text or a dict), a job run on the same
//! library runner as the CLI, results out as Arrow tables and the summary's JSON, and policies
//! written in Python called from the simulation.

mod job;
mod policy;
mod scenario;
mod table;

use pyo3::prelude::*;

/// The extension module. `forage/__init__.py` re-exports what users call.
#[pymodule]
fn _forage(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<scenario::ScenarioError>())?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<table::Table>()?;
    m.add_class::<job::JobResult>()?;
    m.add_class::<policy::Observation>()?;
    m.add_function(wrap_pyfunction!(scenario::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::show, m)?)?;
    m.add_function(wrap_pyfunction!(job::run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
