//! `granet bench path`: a load path with the geometry updated (`[effects] geometry =
//! "updated"`), the same path with every step started cold, and as many cold certified solves
//! of the linear problem of the same box, one at each fraction of the wall motion, each with
//! its own symbolic analysis.

use serde::Serialize;

use crate::scene::Geometry;
use crate::solver::settings::Settings;
use crate::solver::{self, Status};
use crate::unstable::load_path;
use crate::unstable::solver::normal::Factorizer;
use crate::{Built, Error};

/// One box.
#[derive(Debug, Clone, Serialize)]
pub struct PathRow {
    /// Particles.
    pub particles: usize,
    /// Load steps.
    pub steps: usize,
    /// Seconds of the whole path.
    pub path_seconds: f64,
    /// Interior-point iterations a step, on average.
    pub path_iterations: f64,
    /// Factorizations of the certification a step, on average.
    pub path_factorizations: f64,
    /// Steps whose normal matrix kept the previous step's symbolic analysis.
    pub symbolic_reused: usize,
    /// Contacts made and lost along the path.
    pub made: usize,
    /// See `made`.
    pub lost: usize,
    /// Steps certified.
    pub path_certified: usize,
    /// Seconds of the same path with every step started cold.
    pub cold_path_seconds: f64,
    /// Factorizations of the certification a step of that path, on average.
    pub cold_path_factorizations: f64,
    /// Its steps certified.
    pub cold_path_certified: usize,
    /// Seconds of the cold solves, all together.
    pub cold_seconds: f64,
    /// Interior-point iterations a cold solve, on average.
    pub cold_iterations: f64,
    /// Factorizations of the certification a cold solve, on average.
    pub cold_factorizations: f64,
    /// Cold solves certified.
    pub cold_certified: usize,
}

/// Runs the bench on the hex shear box of about each size.
pub fn path(sizes: &[usize], steps: usize) -> Result<Vec<PathRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        let mut scene = super::bench::shear_box("hex", n);
        scene.effects.geometry = Geometry::Updated;
        scene.effects.steps = steps;
        scene.validate()?;
        let built = Built::new(&scene)?;
        let settings = Settings::from_scene(&scene.solve);
        let fractions = load_path::even_fractions(steps);
        let started = std::time::Instant::now();
        let walk = load_path::walk(&scene, &built, &settings, &fractions)?;
        let path_seconds = started.elapsed().as_secs_f64();
        let k = walk.steps.len().max(1) as f64;
        let mean = |f: &dyn Fn(&crate::output::LoadStep) -> f64| -> f64 {
            walk.steps.iter().map(f).sum::<f64>() / k
        };
        let started = std::time::Instant::now();
        let cold_walk = load_path::walk_with(
            &scene,
            &built,
            &settings,
            &fractions,
            &load_path::PathSettings { warm_start: false },
        )?;
        let cold_path_seconds = started.elapsed().as_secs_f64();
        let problem = built.assemble(&scene);
        let (mut cold_seconds, mut cold_iterations, mut cold_factorizations) = (0.0, 0.0, 0.0);
        let mut cold_certified = 0;
        for &f in &fractions {
            let step = problem.with_motion_fraction(f);
            let started = std::time::Instant::now();
            let s = solver::solve(&step, &settings, None, &mut Factorizer::new(&step));
            cold_seconds += started.elapsed().as_secs_f64();
            cold_iterations += s.iterations as f64;
            let c = s.certificate.as_ref();
            cold_factorizations += c.map_or(0, |c| c.factorizations) as f64;
            cold_certified +=
                usize::from(s.status == Status::Optimal && c.is_some_and(|c| c.verified));
        }
        let m = fractions.len() as f64;
        eprintln!(
            "N = {}: path {path_seconds:.1} s, {} cold solves {cold_seconds:.1} s",
            built.packing.len(),
            fractions.len()
        );
        rows.push(PathRow {
            particles: built.packing.len(),
            steps,
            path_seconds,
            path_iterations: mean(&|s| s.iterations as f64),
            path_factorizations: mean(&|s| s.factorizations.unwrap_or(0) as f64),
            symbolic_reused: walk.path.iter().filter(|p| p.symbolic_reused).count(),
            made: walk.path.iter().map(|p| p.made).sum(),
            lost: walk.path.iter().map(|p| p.lost).sum(),
            path_certified: walk.path.iter().filter(|p| p.certified).count(),
            cold_path_seconds,
            cold_path_factorizations: cold_walk
                .steps
                .iter()
                .map(|s| s.factorizations.unwrap_or(0) as f64)
                .sum::<f64>()
                / k,
            cold_path_certified: cold_walk.path.iter().filter(|p| p.certified).count(),
            cold_seconds,
            cold_iterations: cold_iterations / m,
            cold_factorizations: cold_factorizations / m,
            cold_certified,
        });
    }
    Ok(rows)
}

/// The rows as text.
pub fn format_rows(rows: &[PathRow]) -> String {
    let mut out = String::from(
        "N        steps  path s  s/step  IPM it/step  fact./step  symbolic kept  made  lost  certified  | no warm start: s/step  fact./step  certified  | cold solves: s/solve  IPM it/solve  fact./solve  certified\n",
    );
    for r in rows {
        out.push_str(&format!(
            "{:<7}  {:>5}  {:>6.1}  {:>6.3}  {:>11.1}  {:>10.1}  {:>13}  {:>4}  {:>4}  {:>9}  | {:>21.3}  {:>10.1}  {:>9}  | {:>20.3}  {:>12.1}  {:>11.1}  {:>9}\n",
            r.particles,
            r.steps,
            r.path_seconds,
            r.path_seconds / r.steps as f64,
            r.path_iterations,
            r.path_factorizations,
            r.symbolic_reused,
            r.made,
            r.lost,
            r.path_certified,
            r.cold_path_seconds / r.steps as f64,
            r.cold_path_factorizations,
            r.cold_path_certified,
            r.cold_seconds / r.steps as f64,
            r.cold_iterations,
            r.cold_factorizations,
            r.cold_certified
        ));
    }
    out
}
