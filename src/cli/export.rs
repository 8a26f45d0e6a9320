//! `granet export`: a scene's assembled, nondimensionalized QP as a NumPy `.npz` archive, for
//! other solvers (the arrays of Python's `Scene.problem()`; `granet.load_problem` reads it).

use std::io;
use std::path::Path;

use npyz::npz::NpzWriter;
use npyz::WriterBuilder;

use crate::model::problem::Export;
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

/// Writes one array of `data` with `shape` into the archive.
fn array<T: npyz::AutoSerialize + Copy>(
    npz: &mut NpzWriter<std::io::BufWriter<std::fs::File>>,
    name: &str,
    data: &[T],
    shape: &[u64],
) -> io::Result<()> {
    npz.array::<T>(name, Default::default())?
        .default_dtype()
        .shape(shape)
        .begin_nd()?
        .extend(data.iter().copied())
}

fn write(export: &Export, path: &Path) -> io::Result<()> {
    let mut npz = NpzWriter::create(path)?;
    let n = |v: &[_]| [v.len() as u64];
    let edges: Vec<i64> = export.edges.iter().flatten().copied().collect();
    array(&mut npz, "rows", &export.rows, &n(&export.rows))?;
    array(&mut npz, "cols", &export.cols, &n(&export.cols))?;
    array(&mut npz, "shape", &export.shape, &[2])?;
    array(&mut npz, "edges", &edges, &[export.edges.len() as u64, 2])?;
    array(&mut npz, "interior", &export.interior, &n(&export.interior))?;
    array(
        &mut npz,
        "values",
        &export.values,
        &[export.values.len() as u64],
    )?;
    array(&mut npz, "a", &export.a, &[export.a.len() as u64])?;
    array(
        &mut npz,
        "delta",
        &export.delta,
        &[export.delta.len() as u64],
    )?;
    for (name, value) in [
        ("kappa", export.kappa),
        ("length_scale", export.length_scale),
        ("d", export.d),
    ] {
        array(&mut npz, name, &[value], &[])?;
    }
    npz.zip_writer().finish()?;
    Ok(())
}
