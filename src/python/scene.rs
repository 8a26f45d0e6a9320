//! `Scene` and `Report`: a scene to check or solve, and the report of a run.

use std::path::PathBuf;

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::Error;
use crate::model::scene::Scene;
use crate::report::output::Report;

use super::errors::{parse_error, to_py_err};
use super::outcome::PyOutcome;
use super::run::{refresh_log_levels, solve_interruptibly};
use super::values::{pairs, toml_value};

/// A validated scene (see the scene file of docs/reference.md). `granet.Scene` wraps it.
#[pyclass(frozen, eq, module = "granet._core", name = "Scene")]
#[derive(Clone, PartialEq)]
pub struct PyScene {
    pub(super) inner: Scene,
}

#[pymethods]
impl PyScene {
    /// Reads a scene file: JSON when the name ends in ``.json``, TOML otherwise.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Scene::from_file(path)
            .map(|inner| Self { inner })
            .map_err(to_py_err)
    }

    /// Parses TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Scene::from_toml_str(text)
            .map(|inner| Self { inner })
            .map_err(to_py_err)
    }

    /// Parses JSON text (the same schema as TOML).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Scene::from_json_str(text)
            .map(|inner| Self { inner })
            .map_err(to_py_err)
    }

    /// Builds a scene from plain Python data in the schema of the scene file.
    #[staticmethod]
    fn from_data(data: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = toml_value(data, "")?.ok_or_else(|| parse_error("", "None is not a scene"))?;
        let inner: Scene = value.try_into().map_err(|e: toml::de::Error| {
            // The error's display ends with "in `key.path`" when it knows where it happened.
            let text = e.to_string();
            match text.trim_end().rsplit_once("\nin `") {
                Some((message, keys)) => parse_error(keys.trim_end_matches('`'), message.trim()),
                None => parse_error("", text.trim()),
            }
        })?;
        inner.validate().map_err(to_py_err)?;
        Ok(Self { inner })
    }

    /// The embedded default scene (a dilatant shear box).
    #[staticmethod]
    fn default() -> Self {
        Self {
            inner: Scene::default_scene(),
        }
    }

    /// A scene that satisfies every hypothesis of the paper by construction.
    #[staticmethod]
    #[pyo3(signature = (nx, ny, radius=0.5, jitter=0.05, seed=0, d=1e4))]
    fn regular(
        nx: usize,
        ny: usize,
        radius: f64,
        jitter: f64,
        seed: u64,
        d: f64,
    ) -> PyResult<Self> {
        crate::checks::construct::regular_scene(nx, ny, radius, jitter, seed, d)
            .map(|inner| Self { inner })
            .map_err(to_py_err)
    }

    /// The scene as TOML text (what ``from_toml`` reads).
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// The scene as JSON text (what ``from_json`` reads).
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.inner).expect("scenes serialize")
    }

    /// The scene's name, if any.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.name.clone()
    }

    /// The assembled, nondimensionalized problem `min 1/2 κ|θ|² - δ·θ`, `θ = R z + a >= 0`
    /// (lengths in units of `length_scale`): `R` as triplets (`rows`, `cols`, `values`), `a`
    /// and `delta` per row, `kappa`, `length_scale`, `d`, the edge `(i, j)` of each row and the
    /// particle of each pair of columns.
    fn problem<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let built = crate::Built::new(&self.inner).map_err(to_py_err)?;
        let problem = built.assemble(&self.inner);
        let export = problem.export(&built.graph, &built.boundary);
        let out = PyDict::new(py);
        out.set_item("rows", export.rows.into_pyarray(py))?;
        out.set_item("cols", export.cols.into_pyarray(py))?;
        out.set_item("values", export.values.into_pyarray(py))?;
        out.set_item("shape", (export.shape[0], export.shape[1]))?;
        out.set_item("a", export.a.into_pyarray(py))?;
        out.set_item("delta", export.delta.into_pyarray(py))?;
        out.set_item("kappa", export.kappa)?;
        out.set_item("length_scale", export.length_scale)?;
        out.set_item("d", export.d)?;
        out.set_item("edges", pairs(py, &export.edges))?;
        out.set_item("interior", export.interior.into_pyarray(py))?;
        Ok(out)
    }

    /// The hypotheses only (stages ``build`` and ``checks``); the GIL is released.
    fn check(&self, py: Python<'_>) -> PyResult<PyReport> {
        let scene = &self.inner;
        refresh_log_levels();
        py.detach(|| crate::check(scene))
            .map(|inner| PyReport { inner })
            .map_err(to_py_err)
    }

    /// Runs every stage the scene calls for (as the command line does), the given settings
    /// overriding ``[solve]`` and ``outputs.contacts`` (a `solver` without `exact` runs that
    /// interior point alone); the GIL is released.
    #[pyo3(signature = (tolerance=None, exact=None, contacts=None, solver=None, time_limit=None))]
    fn solve(
        &self,
        py: Python<'_>,
        tolerance: Option<f64>,
        exact: Option<bool>,
        contacts: Option<bool>,
        solver: Option<&str>,
        time_limit: Option<f64>,
    ) -> PyResult<PyOutcome> {
        let mut scene = self.inner.clone();
        let solver = match solver {
            // The names of `[solve] solver`, from the one serde definition of `Solver`.
            Some(name) => Some(
                serde_json::from_value(serde_json::Value::from(name)).map_err(|_| {
                    to_py_err(Error::Field {
                        field: "solve.solver".into(),
                        message: format!(
                            "unknown solver {name:?}: use \"auto\", \"clarabel\" or \"ipm\""
                        ),
                    })
                })?,
            ),
            None => None,
        };
        if let Some(t) = tolerance {
            scene.solve.tolerance = t;
        }
        if let Some(t) = time_limit {
            scene.solve.time_limit = t;
        }
        scene.solve.choose(exact, solver);
        if let Some(c) = contacts {
            scene.outputs.contacts = c;
        }
        refresh_log_levels();
        solve_interruptibly(py, &scene).map(|inner| PyOutcome { inner })
    }

    fn __repr__(&self) -> String {
        match &self.inner.name {
            Some(name) => format!("Scene(name={name:?})"),
            None => "Scene()".to_string(),
        }
    }
}

/// The report of a run or a check (the result JSON).
#[pyclass(frozen, module = "granet._core", name = "Report")]
pub struct PyReport {
    pub(super) inner: Report,
}

#[pymethods]
impl PyReport {
    /// The result JSON, pretty-printed.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The short human summary the command line prints.
    fn summary(&self) -> String {
        self.inner.summary()
    }

    /// ``optimal``, ``infeasible``, ``solver_failed`` or ``not_solved``.
    #[getter]
    fn status(&self) -> String {
        self.inner.status.word().to_string()
    }
}
