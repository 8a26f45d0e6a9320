//! The Python module `granet._core` (feature `python`).
//!
//! Thin wrappers: each converts Python values to the crate's types, calls one core function and
//! converts its errors; the Python package `granet` (in `python/granet/`) builds the friendly
//! API on top. Long computations release the GIL. Errors keep the Rust message and map to a
//! hierarchy under `ValueError`; see [`to_py_err`].

use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use pyo3::{create_exception, intern};

use crate::analysis;
use crate::error::Error;
use crate::output::Report;
use crate::pipeline::Outcome;
use crate::scene::{Scene, DEFAULT_SCENE};

create_exception!(
    granet,
    GranetError,
    PyValueError,
    "Base class of granet's errors (a subclass of ValueError); the message is the Rust one."
);
create_exception!(
    granet,
    ParseError,
    GranetError,
    "The scene cannot be parsed: syntax, a wrong type, an unknown key."
);
create_exception!(
    granet,
    SceneError,
    GranetError,
    "A value of the scene is out of range or inconsistent; the message names the field, particle or edge."
);
create_exception!(
    granet,
    GeometryError,
    SceneError,
    "The geometry is invalid: duplicate centres, self-loops, repeated or crossing explicit edges."
);
create_exception!(
    granet,
    InterpenetrationError,
    SceneError,
    "The wall motions make boundary particles interpenetrate; the message names the edges."
);
create_exception!(
    granet,
    UnsupportedError,
    GranetError,
    "The scene asks for a feature this build of granet does not have."
);
create_exception!(
    granet,
    NumericalError,
    GranetError,
    "A computation failed (for example a singular system): not the input's fault as such."
);

/// Maps a core error to its Python exception, keeping the message. File errors are `OSError`,
/// as Python's own file functions raise. Every exception carries `bad_input`
/// ([`Error::is_bad_input`]), which picks the command line's exit status.
fn to_py_err(error: Error) -> PyErr {
    let bad_input = error.is_bad_input();
    let err = exception_of(error);
    Python::attach(|py| {
        // Setting an attribute on a fresh exception instance cannot fail in practice; if it
        // did, the exception without it is still the right one to raise.
        let _ = err.value(py).setattr(intern!(py, "bad_input"), bad_input);
    });
    err
}

fn exception_of(error: Error) -> PyErr {
    let message = error.to_string();
    match error {
        Error::Parse { .. } => ParseError::new_err(message),
        Error::Io { .. } => PyOSError::new_err(message),
        Error::DuplicateCentre { .. }
        | Error::SelfLoop { .. }
        | Error::RepeatedEdge { .. }
        | Error::CrossingEdges { .. } => GeometryError::new_err(message),
        Error::Interpenetration { .. } => InterpenetrationError::new_err(message),
        Error::Unsupported { .. } => UnsupportedError::new_err(message),
        e if e.is_bad_input() => SceneError::new_err(message),
        _ => NumericalError::new_err(message),
    }
}

fn parse_error(path: &str, message: impl std::fmt::Display) -> PyErr {
    let at = if path.is_empty() { "the scene" } else { path };
    to_py_err(Error::Parse {
        format: "Python data",
        message: format!("{at}: {message}"),
    })
}

fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Converts plain Python data (dicts, lists, tuples, numbers, strings, numpy arrays and scalars)
/// to a TOML value, so that the scene schema is deserialized by the same serde code as a file.
/// TOML has floats for NaN and infinities, so `validate` reports them by field. `None` means
/// "absent": a key whose value is `None` is left out.
fn toml_value(value: &Bound<'_, PyAny>, path: &str) -> PyResult<Option<toml::Value>> {
    if value.is_none() {
        return Ok(None);
    }
    let is_builtin = value.is_instance_of::<PyBool>()
        || value.is_instance_of::<PyInt>()
        || value.is_instance_of::<PyFloat>()
        || value.is_instance_of::<PyString>()
        || value.is_instance_of::<PyDict>()
        || value.is_instance_of::<PyList>()
        || value.is_instance_of::<PyTuple>();
    if !is_builtin && value.hasattr(intern!(value.py(), "tolist"))? {
        // numpy arrays and scalars
        let plain = value.call_method0(intern!(value.py(), "tolist"))?;
        return toml_value(&plain, path);
    }
    let converted = if value.is_instance_of::<PyBool>() {
        toml::Value::Boolean(value.extract::<bool>()?)
    } else if value.is_instance_of::<PyInt>() {
        let i = value
            .extract::<i64>()
            .map_err(|_| parse_error(path, format!("integer {value} is out of range")))?;
        toml::Value::Integer(i)
    } else if value.is_instance_of::<PyFloat>() {
        toml::Value::Float(value.extract::<f64>()?)
    } else if value.is_instance_of::<PyString>() {
        toml::Value::String(value.extract::<String>()?)
    } else if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let key: String = k
                .extract()
                .map_err(|_| parse_error(path, format!("key {k} is not a string")))?;
            if let Some(v) = toml_value(&v, &child(path, &key))? {
                table.insert(key, v);
            }
        }
        toml::Value::Table(table)
    } else if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (k, item) in value.try_iter()?.enumerate() {
            let at = format!("{path}[{k}]");
            match toml_value(&item?, &at)? {
                Some(v) => items.push(v),
                None => return Err(parse_error(&at, "None in a list")),
            }
        }
        toml::Value::Array(items)
    } else {
        let kind = value.get_type().name()?;
        return Err(parse_error(
            path,
            format!("a value of type {kind} is not scene data"),
        ));
    };
    Ok(Some(converted))
}

fn pairs<'py, T: Element + Copy>(py: Python<'py>, rows: &[[T; 2]]) -> Bound<'py, PyArray2<T>> {
    let flat: Vec<T> = rows.iter().flatten().copied().collect();
    Array2::from_shape_vec((rows.len(), 2), flat)
        .expect("rows of two fill an (n, 2) array")
        .into_pyarray(py)
}

/// A validated scene (see the scene file of docs/reference.md). `granet.Scene` wraps it.
#[pyclass(frozen, eq, module = "granet._core", name = "Scene")]
#[derive(Clone, PartialEq)]
pub struct PyScene {
    inner: Scene,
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
    inner: Report,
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

/// Everything a solve computed: the report and the geometry it is about.
#[pyclass(frozen, module = "granet._core", name = "Outcome")]
pub struct PyOutcome {
    inner: Outcome,
}

impl PyOutcome {
    fn contact_column<'py>(
        &self,
        py: Python<'py>,
        field: impl Fn(&crate::output::Contact) -> f64,
    ) -> Option<Bound<'py, PyArray1<f64>>> {
        let contacts = self.inner.report.contacts.as_ref()?;
        let column: Vec<f64> = contacts.iter().map(field).collect();
        Some(column.into_pyarray(py))
    }
}

#[pymethods]
impl PyOutcome {
    /// The result JSON, pretty-printed.
    fn to_json(&self) -> String {
        self.inner.report.to_json()
    }

    /// The short human summary the command line prints.
    fn summary(&self) -> String {
        self.inner.report.summary()
    }

    /// The report without its per-particle and per-contact arrays, as JSON.
    fn meta_json(&self) -> String {
        let r = &self.inner.report;
        serde_json::json!({
            "name": r.name,
            "status": r.status,
            "message": r.message,
            "particles": r.particles,
            "interior": r.interior,
            "edges": r.edges,
            "stages": r.stages,
            "states": r.states,
            "energy": r.energy,
            "solver": r.solver,
            "theorem": r.theorem,
            "hypotheses": r.hypotheses,
            "rigid_clusters": r.rigid_clusters,
            "warnings": r.warnings,
            "path": r.path,
        })
        .to_string()
    }

    /// ``optimal``, ``infeasible``, ``solver_failed`` or ``not_solved``.
    #[getter]
    fn status(&self) -> String {
        self.inner.report.status.word().to_string()
    }

    /// Centres ``x_i``, shape (N, 2).
    #[getter]
    fn centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 2]> = self
            .inner
            .built
            .packing
            .centres
            .iter()
            .map(|c| [c.x, c.y])
            .collect();
        pairs(py, &rows)
    }

    /// Radii ``a_i``, shape (N,).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.built.packing.radii)
    }

    /// The group index of every particle, -1 for interior ones, shape (N,).
    #[getter]
    fn group_of<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let groups: Vec<i64> = self
            .inner
            .built
            .boundary
            .group_of
            .iter()
            .map(|g| g.map_or(-1, |g| g as i64))
            .collect();
        groups.into_pyarray(py)
    }

    /// The names of the boundary groups, in scene order.
    #[getter]
    fn group_names(&self) -> Vec<String> {
        let groups = &self.inner.built.boundary.groups;
        groups.iter().map(|g| g.name.clone()).collect()
    }

    /// The contact graph's edges ``(i, j)``, ``i < j``, in canonical order, shape (E, 2).
    #[getter]
    fn edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let edges = self.inner.built.graph.edges();
        let rows: Vec<[i64; 2]> = edges.iter().map(|&[i, j]| [i as i64, j as i64]).collect();
        pairs(py, &rows)
    }

    /// ``δ_e`` in canonical edge order, shape (E,).
    #[getter]
    fn delta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.built.delta)
    }

    /// Displacements of every particle, shape (N, 2); None when nothing was solved.
    #[getter]
    fn displacements<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let rows = self.inner.report.displacements.as_ref()?;
        Some(pairs(py, rows))
    }

    /// Elongations ``θ_e``, shape (E,); None without a solution.
    #[getter]
    fn elongation<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact_column(py, |c| c.elongation)
    }

    /// Reactions ``μ_e`` in energy units, shape (E,); None without a solution.
    #[getter]
    fn reaction<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact_column(py, |c| c.reaction)
    }

    /// Decision margins in decades, shape (E,); None without a solution.
    #[getter]
    fn margin<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact_column(py, |c| c.margin)
    }

    /// Tangential relative displacements, shape (E,); None without a solution.
    #[getter]
    fn tangential<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.contact_column(py, |c| c.tangential)
    }

    /// ``solid``, ``broken`` or ``undecided`` per contact; None without a solution.
    #[getter]
    fn states(&self) -> Option<Vec<String>> {
        let contacts = self.inner.report.contacts.as_ref()?;
        Some(
            contacts
                .iter()
                .map(|c| c.state.word().to_string())
                .collect(),
        )
    }

    /// The warning of an answer asked to be certified that is not; None otherwise.
    #[getter]
    fn uncertified(&self) -> Option<String> {
        let report = &self.inner.report;
        report
            .solver
            .as_ref()
            .filter(|_| report.status.has_answer())
            .and_then(|s| s.certificate.warning())
    }

    /// ``stuck`` or ``sheared`` per solid contact, None for the others; None without a
    /// solution.
    #[getter]
    fn motions(&self) -> Option<Vec<Option<String>>> {
        let contacts = self.inner.report.contacts.as_ref()?;
        Some(
            contacts
                .iter()
                .map(|c| c.motion.map(|m| m.word().to_string()))
                .collect(),
        )
    }

    /// The picture of the result (see `granet::plot`): a dict of its primitives, which
    /// `granet.plot` renders with matplotlib.
    #[pyo3(signature = (clusters, arrows, arrow_scale, linewidths, log_force=false))]
    fn drawing<'py>(
        &self,
        py: Python<'py>,
        clusters: bool,
        arrows: bool,
        arrow_scale: Option<f64>,
        linewidths: (f64, f64),
        log_force: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let options = crate::plot::PlotOptions {
            clusters,
            arrows,
            arrow_scale,
            linewidths,
            log_force,
        };
        let d = crate::plot::drawing_of(&self.inner, &options);
        let out = PyDict::new(py);
        out.set_item("bounds", d.bounds.to_vec())?;
        let centres: Vec<[f64; 2]> = d.disks.iter().map(|(c, _, _)| *c).collect();
        out.set_item("centres", pairs(py, &centres))?;
        out.set_item(
            "radii",
            d.disks
                .iter()
                .map(|(_, r, _)| *r)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "fills",
            d.disks
                .iter()
                .map(|(_, _, f)| f.clone())
                .collect::<Vec<_>>(),
        )?;
        let flat: Vec<f64> = d
            .segments
            .iter()
            .flat_map(|g| g.ends.iter().flatten().copied())
            .collect();
        let segments = numpy::ndarray::Array3::from_shape_vec((d.segments.len(), 2, 2), flat)
            .expect("two ends of two coordinates per segment");
        out.set_item("segments", segments.into_pyarray(py))?;
        out.set_item(
            "colours",
            d.segments
                .iter()
                .map(|g| g.colour.clone())
                .collect::<Vec<_>>(),
        )?;
        out.set_item(
            "widths",
            d.segments
                .iter()
                .map(|g| g.width)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        let dash = |g: &crate::plot::Segment| match g.dash {
            crate::plot::Dash::Solid => "solid",
            crate::plot::Dash::Dashed => "dashed",
            crate::plot::Dash::Dotted => "dotted",
        };
        out.set_item("dashes", d.segments.iter().map(dash).collect::<Vec<_>>())?;
        out.set_item(
            "shades",
            d.segments
                .iter()
                .map(|g| g.shade.unwrap_or(f64::NAN))
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "clusters",
            d.segments
                .iter()
                .map(|g| g.cluster.map_or(-1, |k| k as i64))
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "rattlers",
            d.rattlers
                .iter()
                .map(|&i| i as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        match &d.arrows {
            Some((a, scale)) => {
                out.set_item("arrows", pairs(py, a))?;
                out.set_item("arrow_scale", *scale)?;
            }
            None => {
                out.set_item("arrows", py.None())?;
                out.set_item("arrow_scale", py.None())?;
            }
        }
        out.set_item("reaction_max", d.reaction_max)?;
        match &d.colour_bar {
            Some(bar) => {
                let entry = PyDict::new(py);
                entry.set_item("low", bar.low)?;
                entry.set_item("high", bar.high)?;
                entry.set_item("log", bar.log)?;
                entry.set_item("label", bar.label.clone())?;
                let (positions, labels): (Vec<f64>, Vec<String>) =
                    bar.ticks.iter().cloned().unzip();
                entry.set_item("positions", positions)?;
                entry.set_item("labels", labels)?;
                out.set_item("colour_bar", entry)?;
            }
            None => out.set_item("colour_bar", py.None())?,
        }
        out.set_item(
            "walls",
            d.segments
                .iter()
                .map(|g| g.wall)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        let legend = PyList::empty(py);
        for entry in &d.legend {
            let mark = match entry.mark {
                crate::plot::Mark::Disk => "disk",
                crate::plot::Mark::Line(crate::plot::Dash::Solid) => "line",
                crate::plot::Mark::Line(crate::plot::Dash::Dashed) => "dashed",
                crate::plot::Mark::Line(crate::plot::Dash::Dotted) => "dotted",
                crate::plot::Mark::Ring => "ring",
                crate::plot::Mark::Arrow => "arrow",
            };
            legend.append((entry.label.clone(), entry.colour.clone(), mark))?;
        }
        out.set_item("legend", legend)?;
        out.set_item("title", d.title)?;
        Ok(out)
    }

    /// The picture of the result as SVG text (what ``granet run --plot FILE.svg`` writes), for
    /// notebooks.
    fn svg(&self, py: Python<'_>) -> String {
        let drawing = crate::plot::drawing_of(&self.inner, &crate::plot::PlotOptions::default());
        py.detach(|| crate::plot::svg(&drawing))
    }

    /// Writes the answer for a viewer into `path`, the format by its extension (as
    /// `granet run --write`); returns the files written. A failure is a `GranetError` (a
    /// `ValueError`) naming the file.
    fn write(&self, path: PathBuf) -> PyResult<Vec<String>> {
        crate::viewers::write_outcome(&self.inner, &path)
            .map(|files| files.iter().map(|f| f.display().to_string()).collect())
            .map_err(|e| GranetError::new_err(e.to_string()))
    }

    /// The order parameter ``ρ(i, k)`` of every particle, NaN where the ball holds no edge.
    fn order_parameter<'py>(
        &self,
        py: Python<'py>,
        k: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let states = self.inner.states.as_ref().ok_or_else(|| {
            GranetError::new_err(format!(
                "order_parameter: no contact states (the run ended {})",
                self.inner.report.status.word()
            ))
        })?;
        let graph = &self.inner.built.graph;
        let rho = py.detach(|| analysis::order_parameter(graph, states, k));
        let values: Vec<f64> = rho.into_iter().map(|r| r.unwrap_or(f64::NAN)).collect();
        Ok(values.into_pyarray(py))
    }
}

/// The cache of Python's logging levels that the core's messages are filtered by (on the Rust
/// side, so that a message nobody listens to does not take the GIL from a solve that released
/// it). It is emptied at the start of every `solve` and `check`, so a level set since the last
/// call holds.
static LOG_LEVELS: std::sync::OnceLock<pyo3_log::ResetHandle> = std::sync::OnceLock::new();

/// Runs `work` on a worker thread while this one, holding the GIL for a moment every 50 ms,
/// looks for a pending signal: Ctrl-C sets `flag`, which the work watches (it ends within an
/// iteration), and the signal's exception (KeyboardInterrupt) is handed back beside the work's
/// result. `None` for the result when the work panicked.
fn interruptibly<T: Send>(
    py: Python<'_>,
    flag: &std::sync::Arc<std::sync::atomic::AtomicBool>,
    work: impl FnOnce() -> T + Send,
) -> (Option<T>, Option<PyErr>) {
    std::thread::scope(|scope| {
        let worker = scope.spawn(work);
        let mut signal = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    flag.store(true, std::sync::atomic::Ordering::Relaxed);
                    signal = Some(e);
                }
            }
        }
        (worker.join().ok(), signal)
    })
}

/// Runs the scene interruptibly ([`interruptibly`]): KeyboardInterrupt on Ctrl-C.
fn solve_interruptibly(py: Python<'_>, scene: &crate::Scene) -> PyResult<crate::Outcome> {
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop = flag.clone();
    match interruptibly(py, &flag, move || {
        crate::run_detailed_until(scene, Some(stop))
    }) {
        (_, Some(signal)) => Err(signal),
        (Some(outcome), None) => outcome.map_err(to_py_err),
        (None, None) => Err(GranetError::new_err(
            "granet's solve panicked; please report the scene",
        )),
    }
}

/// Empties [`LOG_LEVELS`] (called with the GIL held, before the work releases it).
fn refresh_log_levels() {
    if let Some(handle) = LOG_LEVELS.get() {
        handle.reset();
    }
}

/// Runs the `granet` command line on `argv` (the program name first) and returns its exit
/// status; `program` is the command that runs it again, `logging(verbose, progress)` sets
/// Python's `granet` logger to the level `-v` asked for and shows progress when allowed.
#[pyfunction]
fn cli_main(py: Python<'_>, argv: Vec<String>, program: Vec<String>, logging: Py<PyAny>) -> u8 {
    let set_level = |verbose: u8, progress: bool| {
        Python::attach(|py| {
            if let Err(e) = logging.call1(py, (verbose, progress)) {
                e.print(py);
            }
            refresh_log_levels();
        });
    };
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let host = crate::cli::Host {
        program: program.into_iter().map(Into::into).collect(),
        logging: &set_level,
        interrupt: Some(flag.clone()),
        handles_ctrl_c: false,
    };
    // As in `Scene.solve`; the command line reports the interrupt with its exit status 130.
    interruptibly(py, &flag, || crate::cli::main(argv, &host))
        .0
        .unwrap_or(1)
}

/// The `[packing]` and `[[groups]]` of a hex packing in a dilatant shear box, as JSON text: the
/// builder behind `Scene.hex` (see `granet::scene::ShearBox`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn shear_box(
    nx: usize,
    ny: usize,
    radius: f64,
    jitter: f64,
    seed: u64,
    polydispersity: f64,
    shear: f64,
    lift: f64,
) -> String {
    let shear_box = crate::scene::ShearBox {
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
fn settings_of<T: serde::de::DeserializeOwned>(what: &str, json: &str) -> PyResult<T> {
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
fn call_map(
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
fn stress_case(py: Python<'_>, settings: &str, index: usize) -> PyResult<String> {
    let settings: crate::stress::StressSettings = settings_of("stress", settings)?;
    let result = py.detach(|| crate::stress::run_case(&settings, index));
    Ok(serde_json::to_string(&result).expect("case results serialize"))
}

/// Runs the stress campaign `settings` with `map(indices) -> [case JSON]` running its cases;
/// returns the report as JSON, as the table `granet stress` prints, and whether it passed.
#[pyfunction]
fn stress_campaign(
    py: Python<'_>,
    settings: &str,
    map: Py<PyAny>,
) -> PyResult<(String, String, bool)> {
    let settings: crate::stress::StressSettings = settings_of("stress", settings)?;
    let failure = std::sync::Mutex::new(None);
    let run = |cases: &[usize]| -> crate::Result<Vec<crate::stress::CaseResult>> {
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
    let report = py.detach(|| crate::stress::stress_with(&settings, &run));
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
fn fuzz_task(py: Python<'_>, settings: &str, task: &str) -> PyResult<String> {
    let settings: crate::fuzz::FuzzSettings = settings_of("fuzz", settings)?;
    let task: crate::fuzz::Task = settings_of("task", task)?;
    let output = py.detach(|| crate::fuzz::run_task(&settings, &task));
    Ok(serde_json::to_string(&output).expect("task outputs serialize"))
}

/// Runs the fuzz campaign `settings` with `map(phase, [task JSON]) -> [output JSON]` running
/// its tasks on `workers` workers; returns the campaign as JSON and the summary `granet fuzz`
/// prints.
#[pyfunction]
fn fuzz_campaign(
    py: Python<'_>,
    settings: &str,
    workers: usize,
    map: Py<PyAny>,
) -> PyResult<(String, String)> {
    let settings: crate::fuzz::FuzzSettings = settings_of("fuzz", settings)?;
    let failure = std::sync::Mutex::new(None);
    let run =
        |phase: &str, tasks: &[crate::fuzz::Task]| -> crate::Result<Vec<crate::fuzz::TaskOutput>> {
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
    let campaign = py.detach(|| crate::fuzz::campaign_with(&settings, workers.max(1), &run));
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let campaign = campaign.map_err(to_py_err)?;
    Ok((campaign.to_json(false), campaign.summary()))
}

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
