//! `Outcome`: everything a solve computed, as numpy arrays and JSON.

use std::path::PathBuf;

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::analysis;
use crate::report::output::Outcome;

use super::errors::GranetError;
use super::values::pairs;

/// Everything a solve computed: the report and the geometry it is about.
#[pyclass(frozen, module = "granet._core", name = "Outcome")]
pub struct PyOutcome {
    pub(super) inner: Outcome,
}

impl PyOutcome {
    fn contact_column<'py>(
        &self,
        py: Python<'py>,
        field: impl Fn(&crate::report::output::Contact) -> f64,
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
        let mut meta = serde_json::to_value(&self.inner.report).expect("reports serialize");
        if let Some(map) = meta.as_object_mut() {
            for bulky in ["displacements", "contacts", "order_parameter"] {
                map.remove(bulky);
            }
        }
        meta.to_string()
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

    /// The steps of ``[outputs] path_frames``: one dict a step with ``step``, ``fraction``,
    /// ``centres`` (N, 2), ``edges`` (E, 2) and ``states`` (E contact-state words).
    fn path_frames<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for f in &self.inner.path_frames {
            let frame = PyDict::new(py);
            frame.set_item("step", f.step)?;
            frame.set_item("fraction", f.fraction)?;
            let centres: Vec<[f64; 2]> = f.centres.iter().map(|c| [c.x, c.y]).collect();
            frame.set_item("centres", pairs(py, &centres))?;
            let edges: Vec<[i64; 2]> = f.edges.iter().map(|&[i, j]| [i as i64, j as i64]).collect();
            frame.set_item("edges", pairs(py, &edges))?;
            let words: Vec<&str> = f.states.iter().map(|s| s.word()).collect();
            frame.set_item("states", words)?;
            out.append(frame)?;
        }
        Ok(out)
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
        let options = crate::report::plot::PlotOptions {
            clusters,
            arrows,
            arrow_scale,
            linewidths,
            log_force,
        };
        let d = crate::report::plot::drawing_of(&self.inner, &options);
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
        set_segments(py, &out, &d.segments)?;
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
            Some(bar) => out.set_item("colour_bar", colour_bar(py, bar)?)?,
            None => out.set_item("colour_bar", py.None())?,
        }
        out.set_item("legend", legend(py, &d.legend)?)?;
        out.set_item("title", d.title)?;
        Ok(out)
    }

    /// The picture of the result as SVG text (what ``granet run --plot FILE.svg`` writes), for
    /// notebooks.
    fn svg(&self, py: Python<'_>) -> String {
        let drawing = crate::report::plot::drawing_of(
            &self.inner,
            &crate::report::plot::PlotOptions::default(),
        );
        py.detach(|| crate::report::plot::svg(&drawing))
    }

    /// Writes the answer for a viewer into `path`, the format by its extension (as
    /// `granet run --write`); returns the files written. A failure is a `GranetError` (a
    /// `ValueError`) naming the file.
    fn write(&self, path: PathBuf) -> PyResult<Vec<String>> {
        crate::report::viewers::write_outcome(&self.inner, &path)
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

/// The per-segment arrays of a drawing into `out`: `segments` (S, 2, 2), `colours`, `widths`,
/// `dashes`, `shades`, `clusters` and `walls`.
fn set_segments(
    py: Python<'_>,
    out: &Bound<'_, PyDict>,
    segments: &[crate::report::plot::Segment],
) -> PyResult<()> {
    use crate::report::plot::Dash;
    let flat: Vec<f64> = segments
        .iter()
        .flat_map(|g| g.ends.iter().flatten().copied())
        .collect();
    let ends = numpy::ndarray::Array3::from_shape_vec((segments.len(), 2, 2), flat)
        .expect("two ends of two coordinates per segment");
    out.set_item("segments", ends.into_pyarray(py))?;
    let colours: Vec<String> = segments.iter().map(|g| g.colour.clone()).collect();
    out.set_item("colours", colours)?;
    let widths: Vec<f64> = segments.iter().map(|g| g.width).collect();
    out.set_item("widths", widths.into_pyarray(py))?;
    let dashes: Vec<&str> = segments
        .iter()
        .map(|g| match g.dash {
            Dash::Solid => "solid",
            Dash::Dashed => "dashed",
            Dash::Dotted => "dotted",
        })
        .collect();
    out.set_item("dashes", dashes)?;
    let shades: Vec<f64> = segments
        .iter()
        .map(|g| g.shade.unwrap_or(f64::NAN))
        .collect();
    out.set_item("shades", shades.into_pyarray(py))?;
    let clusters: Vec<i64> = segments
        .iter()
        .map(|g| g.cluster.map_or(-1, |k| k as i64))
        .collect();
    out.set_item("clusters", clusters.into_pyarray(py))?;
    let walls: Vec<bool> = segments.iter().map(|g| g.wall).collect();
    out.set_item("walls", walls.into_pyarray(py))?;
    Ok(())
}

/// A drawing's colour bar as a dict: `low`, `high`, `log`, `label`, tick `positions` and
/// `labels`.
fn colour_bar<'py>(
    py: Python<'py>,
    bar: &crate::report::plot::ColourBar,
) -> PyResult<Bound<'py, PyDict>> {
    let entry = PyDict::new(py);
    entry.set_item("low", bar.low)?;
    entry.set_item("high", bar.high)?;
    entry.set_item("log", bar.log)?;
    entry.set_item("label", bar.label.clone())?;
    let (positions, labels): (Vec<f64>, Vec<String>) = bar.ticks.iter().cloned().unzip();
    entry.set_item("positions", positions)?;
    entry.set_item("labels", labels)?;
    Ok(entry)
}

/// A drawing's legend as a list of `(label, colour, mark)`.
fn legend<'py>(
    py: Python<'py>,
    entries: &[crate::report::plot::Legend],
) -> PyResult<Bound<'py, PyList>> {
    use crate::report::plot::{Dash, Mark};
    let legend = PyList::empty(py);
    for entry in entries {
        let mark = match entry.mark {
            Mark::Disk => "disk",
            Mark::Line(Dash::Solid) => "line",
            Mark::Line(Dash::Dashed) => "dashed",
            Mark::Line(Dash::Dotted) => "dotted",
            Mark::Ring => "ring",
            Mark::Arrow => "arrow",
        };
        legend.append((entry.label.clone(), entry.colour.clone(), mark))?;
    }
    Ok(legend)
}
