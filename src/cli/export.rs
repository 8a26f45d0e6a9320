//! `granet export`: a scene's assembled, nondimensionalized QP as a NumPy `.npz` archive, for
//! other solvers (the arrays of Python's `Scene.problem()`; `granet.load_problem` reads it).

use std::io;
use std::path::Path;

use npyz::npz::NpzWriter;
use npyz::WriterBuilder;

use crate::problem::Export;
use crate::{Built, Error, Scene};

/// Builds and assembles `scene` and writes its problem to `path`; returns the problem.
pub fn export(scene: &Scene, path: &Path) -> Result<Export, Error> {
    let built = Built::new(scene)?;
    let problem = built.assemble(scene);
    let export = problem.export(&built.graph, &built.boundary);
    write(&export, path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(export)
}

fn write(export: &Export, path: &Path) -> io::Result<()> {
    let mut npz = NpzWriter::create(path)?;
    let mut vector_i64 = |name: &str, data: &[i64], shape: &[u64]| -> io::Result<()> {
        npz.array::<i64>(name, Default::default())?
            .default_dtype()
            .shape(shape)
            .begin_nd()?
            .extend(data.iter().copied())
    };
    let n = |v: usize| v as u64;
    vector_i64("rows", &export.rows, &[n(export.rows.len())])?;
    vector_i64("cols", &export.cols, &[n(export.cols.len())])?;
    vector_i64("shape", &export.shape, &[2])?;
    let edges: Vec<i64> = export.edges.iter().flatten().copied().collect();
    vector_i64("edges", &edges, &[n(export.edges.len()), 2])?;
    vector_i64("interior", &export.interior, &[n(export.interior.len())])?;
    let mut vector_f64 = |name: &str, data: &[f64], shape: &[u64]| -> io::Result<()> {
        npz.array::<f64>(name, Default::default())?
            .default_dtype()
            .shape(shape)
            .begin_nd()?
            .extend(data.iter().copied())
    };
    vector_f64("values", &export.values, &[n(export.values.len())])?;
    vector_f64("a", &export.a, &[n(export.a.len())])?;
    vector_f64("delta", &export.delta, &[n(export.delta.len())])?;
    vector_f64("kappa", &[export.kappa], &[])?;
    vector_f64("length_scale", &[export.length_scale], &[])?;
    vector_f64("d", &[export.d], &[])?;
    npz.zip_writer().finish()?;
    Ok(())
}
