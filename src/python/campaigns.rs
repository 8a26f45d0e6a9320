//! Campaigns driven from Python: the shear-box builder, stress and fuzz campaigns whose cases
//! a Python map (dask, a process pool) runs.

use pyo3::prelude::*;

use crate::error::Error;

use super::errors::to_py_err;

/// The `[packing]` and `[[groups]]` of a hex packing in a dilatant shear box, as JSON text: the
/// builder behind `Scene.hex` (see `granet::scene::ShearBox`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(super) fn shear_box(
    nx: usize,
    ny: usize,
    radius: f64,
    jitter: f64,
    seed: u64,
    polydispersity: f64,
    shear: f64,
    lift: f64,
) -> String {
    let shear_box = crate::model::scene::ShearBox {
        nx,
        ny,
        radius,
        jitter,
        seed,
        polydispersity,
        shear,
        lift,
    };
    serde_json::json!({"packing": shear_box.packing(), "groups": shear_box.groups()}).to_string()
}

/// Parses campaign settings given as JSON (missing keys take their defaults).
pub(super) fn settings_of<T: serde::de::DeserializeOwned>(what: &str, json: &str) -> PyResult<T> {
    serde_json::from_str(json).map_err(|e| {
        let message = format!("{what}: {e}");
        to_py_err(Error::Field {
            field: what.into(),
            message,
        })
    })
}

/// Calls a Python `map` from a campaign's orchestration (with the GIL); a Python error is kept
/// in `failure` and raised when the campaign returns.
pub(super) fn call_map(
    map: &Py<PyAny>,
    args: impl for<'py> pyo3::call::PyCallArgs<'py>,
    failure: &std::sync::Mutex<Option<PyErr>>,
) -> crate::Result<Vec<String>> {
    Python::attach(|py| {
        map.call1(py, args)
            .and_then(|out| out.extract::<Vec<String>>(py))
    })
    .map_err(|e| {
        *failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
        Error::Field {
            field: "map".into(),
            message: "the campaign's map failed".into(),
        }
    })
}

/// Runs case `index` of the stress campaign `settings` (JSON of `StressSettings`); returns the
/// case's result as JSON. The GIL is released.
#[pyfunction]
pub(super) fn stress_case(py: Python<'_>, settings: &str, index: usize) -> PyResult<String> {
    let settings: crate::campaigns::stress::StressSettings = settings_of("stress", settings)?;
    let result = py.detach(|| crate::campaigns::stress::run_case(&settings, index));
    Ok(serde_json::to_string(&result).expect("case results serialize"))
}

/// Runs the stress campaign `settings` with `map(indices) -> [case JSON]` running its cases;
/// returns the report as JSON, as the table `granet stress` prints, and whether it passed.
#[pyfunction]
pub(super) fn stress_campaign(
    py: Python<'_>,
    settings: &str,
    map: Py<PyAny>,
) -> PyResult<(String, String, bool)> {
    let settings: crate::campaigns::stress::StressSettings = settings_of("stress", settings)?;
    let failure = std::sync::Mutex::new(None);
    let run = |cases: &[usize]| -> crate::Result<Vec<crate::campaigns::stress::CaseResult>> {
        let texts = call_map(&map, (cases.to_vec(),), &failure)?;
        texts
            .iter()
            .map(|t| {
                serde_json::from_str(t).map_err(|e| Error::Field {
                    field: "map".into(),
                    message: format!("a case result that does not parse: {e}"),
                })
            })
            .collect()
    };
    let report = py.detach(|| crate::campaigns::stress::stress_with(&settings, &run));
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let report = report.map_err(to_py_err)?;
    let json = serde_json::to_string_pretty(&report).expect("stress reports serialize");
    Ok((json, report.table(), report.passed()))
}

/// Runs one task (JSON of `granet::fuzz::Task`) of the fuzz campaign `settings` (JSON of
/// `FuzzSettings`); returns its output as JSON. The GIL is released.
#[pyfunction]
pub(super) fn fuzz_task(py: Python<'_>, settings: &str, task: &str) -> PyResult<String> {
    let settings: crate::campaigns::fuzz::FuzzSettings = settings_of("fuzz", settings)?;
    let task: crate::campaigns::fuzz::Task = settings_of("task", task)?;
    let output = py.detach(|| crate::campaigns::fuzz::run_task(&settings, &task));
    Ok(serde_json::to_string(&output).expect("task outputs serialize"))
}

/// Runs the fuzz campaign `settings` with `map(phase, [task JSON]) -> [output JSON]` running
/// its tasks on `workers` workers; returns the campaign as JSON and the summary `granet fuzz`
/// prints.
#[pyfunction]
pub(super) fn fuzz_campaign(
    py: Python<'_>,
    settings: &str,
    workers: usize,
    map: Py<PyAny>,
) -> PyResult<(String, String)> {
    let settings: crate::campaigns::fuzz::FuzzSettings = settings_of("fuzz", settings)?;
    let failure = std::sync::Mutex::new(None);
    let run = |phase: &str,
               tasks: &[crate::campaigns::fuzz::Task]|
     -> crate::Result<Vec<crate::campaigns::fuzz::TaskOutput>> {
        let tasks: Vec<String> = tasks
            .iter()
            .map(|t| serde_json::to_string(t).expect("tasks serialize"))
            .collect();
        let texts = call_map(&map, (phase.to_string(), tasks), &failure)?;
        texts
            .iter()
            .map(|t| {
                serde_json::from_str(t).map_err(|e| Error::Field {
                    field: "map".into(),
                    message: format!("a task output that does not parse: {e}"),
                })
            })
            .collect()
    };
    let campaign =
        py.detach(|| crate::campaigns::fuzz::campaign_with(&settings, workers.max(1), &run));
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let campaign = campaign.map_err(to_py_err)?;
    Ok((campaign.to_json(false), campaign.summary()))
}
