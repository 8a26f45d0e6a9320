//! The Python module `granet._core` (feature `python`).
//!
//! Thin wrappers: each converts Python values to the crate's types, calls one core function and
//! converts its errors; the Python package `granet` (in `python/granet/`) builds the friendly
//! API on top. Long computations release the GIL. Errors keep the Rust message and map to a
//! hierarchy under `ValueError`. One file per concern: `errors`, `values` (Python values as
//! TOML, pairs as arrays), `scene`, `outcome`, `run` (the command line, interruptible solves)
//! and `campaigns`.

use pyo3::prelude::*;

use crate::model::scene::DEFAULT_SCENE;

mod campaigns;
mod errors;
mod outcome;
mod run;
mod scene;
mod values;

use campaigns::{fuzz_campaign, fuzz_task, shear_box, stress_campaign, stress_case};
use errors::{
    GeometryError, GranetError, InterpenetrationError, NumericalError, ParseError, SceneError,
    UnsupportedError,
};
use outcome::PyOutcome;
use run::{cli_main, LOG_LEVELS};
use scene::{PyReport, PyScene};

/// The compiled core of the `granet` Python package.
#[pymodule]
#[pyo3(name = "_core")]
fn core_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // The core's progress messages go to Python's `logging`, under the logger `granet` (the
    // module path: `granet.ipm`, `granet.exact`, ...). Another logger already installed keeps
    // its place.
    if let Ok(handle) = pyo3_log::Logger::new(py, pyo3_log::Caching::LoggersAndLevels)?.install() {
        let _ = LOG_LEVELS.set(handle);
    }
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_SCENE", DEFAULT_SCENE)?;
    m.add("RESULT_SCHEMA", crate::report::output::result_schema())?;
    m.add_function(wrap_pyfunction!(cli_main, m)?)?;
    m.add_function(wrap_pyfunction!(shear_box, m)?)?;
    m.add_function(wrap_pyfunction!(stress_case, m)?)?;
    m.add_function(wrap_pyfunction!(stress_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(fuzz_task, m)?)?;
    m.add_function(wrap_pyfunction!(fuzz_campaign, m)?)?;
    m.add_class::<PyScene>()?;
    m.add_class::<PyReport>()?;
    m.add_class::<PyOutcome>()?;
    m.add("GranetError", py.get_type::<GranetError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("GeometryError", py.get_type::<GeometryError>())?;
    m.add(
        "InterpenetrationError",
        py.get_type::<InterpenetrationError>(),
    )?;
    m.add("UnsupportedError", py.get_type::<UnsupportedError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    Ok(())
}
