//! `granet export`: a scene's assembled, nondimensionalized QP as a NumPy `.npz` archive, for
//! other solvers (the arrays of Python's `Scene.problem()`; `granet.load_problem` reads it);
//! with `--steps`, each load-path step's problem beside granet's answer to it.

use std::io;
use std::path::Path;

use npyz::npz::NpzWriter;
use npyz::WriterBuilder;

use crate::model::problem::Export;
use crate::model::scene::Geometry;
use crate::pipeline::load_path::{self, PathSettings, StepSolved};
use crate::solver::{Settings, Solution};
use crate::{Built, Error, Scene};

/// Builds and assembles `scene` and writes its problem to `path`; returns the problem.
pub fn export(scene: &Scene, path: &Path) -> Result<Export, Error> {
    let built = Built::new(scene)?;
    let problem = built.assemble(scene);
    let export = problem.export(&built.graph, &built.boundary);
    write(&export, None, path).map_err(|e| io_error(path, &e))?;
    Ok(export)
}

fn io_error(path: &Path, e: &io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Walks the load path of `scene` (`[effects] geometry = "updated"`) and writes each step's
/// problem, linearized at that step's geometry, to `dir/stepKKK.npz` with granet's answer
/// (`z` the step's increment, `theta`, `lambda`, and `solid`, 1 for a certified solid row,
/// 0 for a broken one, all -1 when the step is not certified); returns the files written.
pub fn export_steps(scene: &Scene, dir: &Path) -> Result<Vec<std::path::PathBuf>, Error> {
    if scene.effects.geometry != Geometry::Updated {
        return Err(Error::field(
            "effects.geometry",
            "--steps exports the steps of a load path: the scene needs geometry = \"updated\"",
        ));
    }
    scene.validate()?;
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    let built = Built::new(scene)?;
    let settings = Settings::for_run(&scene.solve, None);
    let fractions = load_path::even_fractions(scene.effects.steps);
    let mut written = Vec::new();
    let mut observe = |step: StepSolved<'_>| {
        let path = dir.join(format!("step{:03}.npz", step.step));
        let export = step.problem.export(step.graph, step.boundary);
        write(&export, Some(step.solution), &path).map_err(|e| io_error(&path, &e))?;
        written.push(path);
        Ok(())
    };
    load_path::walk_observed(
        scene,
        &built,
        &settings,
        &fractions,
        &PathSettings::default(),
        &mut observe,
    )?;
    Ok(written)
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

fn write(export: &Export, answer: Option<&Solution>, path: &Path) -> io::Result<()> {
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
    if let Some(solution) = answer {
        for (name, values) in [
            ("z", &solution.z),
            ("theta", &solution.theta),
            ("lambda", &solution.lambda),
        ] {
            array(&mut npz, name, values, &[values.len() as u64])?;
        }
        let solid: Vec<i8> = match &solution.solid {
            Some(solid) => solid.iter().map(|&s| i8::from(s)).collect(),
            None => vec![-1; solution.theta.len()],
        };
        array(&mut npz, "solid", &solid, &[solid.len() as u64])?;
    }
    npz.zip_writer().finish()?;
    Ok(())
}
