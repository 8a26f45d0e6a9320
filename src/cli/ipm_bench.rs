//! `granet bench ipm`: the interior point's iterations and factorizations under variants of its
//! start, a continuation in `d` and proximal terms, alone and certified, on hex and disordered
//! shear boxes.

use std::time::Instant;

use serde::Serialize;

use crate::solver::settings::{Settings, SolveMethod, Start};
use crate::solver::{self, Status};
use crate::unstable::solver::ipm::{self, Iterate, Targets};
use crate::unstable::solver::normal::Factorizer;
use crate::{Built, Error, Scene};

/// One variant of the interior point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variant {
    /// The defaults.
    Baseline,
    /// Mehrotra's start.
    Mehrotra,
    /// The scaled start with this scale.
    Scale(f64),
    /// `d` ramped up by a decade a step over this many steps, each from the one before.
    Continuation(u32),
    /// The proximal term on the multipliers with this `ρ` towards `λ̄ = 0`.
    Dual(f64),
    /// The same with `λ̄` the current iterate.
    DualMoving(f64),
    /// The primal proximal term with this `ρ_x / κ`, `z̄` the current iterate.
    Primal(f64),
}

impl Variant {
    /// Reads `baseline`, `mehrotra`, `scale=X`, `continuation=K`, `dual=ρ`, `dual-moving=ρ`,
    /// `primal=ρ_x/κ`.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let bad = || Error::Field {
            field: "--variants".into(),
            message: format!("`{text}` is not a variant"),
        };
        let (name, value) = match text.split_once('=') {
            Some((n, v)) => (n, Some(v.parse::<f64>().map_err(|_| bad())?)),
            None => (text, None),
        };
        let positive = |v: Option<f64>| v.filter(|v| v.is_finite() && *v > 0.0).ok_or_else(bad);
        Ok(match name {
            "baseline" => Variant::Baseline,
            "mehrotra" => Variant::Mehrotra,
            "scale" => Variant::Scale(positive(value)?),
            "continuation" => Variant::Continuation(positive(value)?.clamp(1.0, 10.0) as u32),
            "dual" => Variant::Dual(positive(value)?),
            "dual-moving" => Variant::DualMoving(positive(value)?),
            "primal" => Variant::Primal(positive(value)?),
            _ => return Err(bad()),
        })
    }

    fn name(&self) -> String {
        match self {
            Variant::Baseline => "baseline".into(),
            Variant::Mehrotra => "mehrotra".into(),
            Variant::Scale(v) => format!("scale={v}"),
            Variant::Continuation(k) => format!("continuation={k}"),
            Variant::Dual(v) => format!("dual={v:e}"),
            Variant::DualMoving(v) => format!("dual-moving={v:e}"),
            Variant::Primal(v) => format!("primal={v}"),
        }
    }

    fn apply(&self, settings: &mut Settings) {
        let ipm = &mut settings.ipm;
        match *self {
            Variant::Baseline | Variant::Continuation(_) => {}
            Variant::Mehrotra => ipm.start = Start::Mehrotra,
            Variant::Scale(v) => ipm.start = Start::Scaled(v),
            Variant::Dual(v) => ipm.regularization = v,
            Variant::DualMoving(v) => {
                ipm.regularization = v;
                ipm.moving_reference = true;
            }
            Variant::Primal(v) => ipm.primal_regularization = v,
        }
    }
}

/// One solve.
#[derive(Debug, Clone, Serialize)]
pub struct IpmRow {
    /// The variant.
    pub variant: String,
    /// `hex` or `disordered`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// `alone` (`exact = false`) or `certified`.
    pub route: String,
    /// Interior-point iterations (every step of a continuation).
    pub iterations: u32,
    /// Numeric factorizations of the solve.
    pub factorizations: usize,
    /// Seconds of the solve.
    pub seconds: f64,
    /// `converged`, `verified`, or what else it ended as.
    pub outcome: String,
}

/// The continuation: the interior point on `d / 10^(K-1)`, …, `d / 10` to a gap of 1e-3, each
/// from the iterate the step before left, then on `d` to the tolerance.
fn continuation(
    scene: &Scene,
    built: &Built,
    settings: &Settings,
    steps: u32,
) -> (u32, usize, String) {
    let target = built.assemble(scene);
    let mut factorizer = Factorizer::new(&target);
    factorizer.pin_free_directions();
    let mut point: Option<Iterate> = None;
    let mut iterations = 0;
    let mut end = String::new();
    for k in (0..steps).rev() {
        let mut step = scene.clone();
        step.model.d = scene.model.d / 10f64.powi(k as i32);
        let problem = built.assemble(&step);
        let targets = if k == 0 {
            Targets::to(settings.tolerance)
        } else {
            Targets {
                gap: 1e-3,
                residual: 1e-3,
                feasible: None,
            }
        };
        let mut current = point
            .take()
            .unwrap_or_else(|| Iterate::cold(&problem, &settings.ipm, &mut factorizer));
        let run = ipm::run(
            &problem,
            &mut current,
            None,
            &settings.ipm,
            targets,
            &settings.stop,
            &mut factorizer,
        );
        iterations += run.iterations;
        log::info!(
            "continuation: d = {:.1e}, {} iterations",
            step.model.d,
            run.iterations
        );
        end = run.end.to_string();
        point = Some(current);
    }
    (iterations, factorizer.count, end)
}

/// Runs the bench: every variant on each box, alone and (but the continuation, or with `alone`)
/// certified.
pub fn ipm(sizes: &[usize], variants: &[Variant], alone: bool) -> Result<Vec<IpmRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in super::bench::KINDS {
            let mut scene = super::bench::shear_box(kind, n);
            scene.solve.tolerance = 1e-8;
            let built = Built::new(&scene)?;
            let problem = built.assemble(&scene);
            for variant in variants {
                for certified in [false, true] {
                    if certified && (alone || matches!(variant, Variant::Continuation(_))) {
                        continue;
                    }
                    scene.solve.exact = certified;
                    let mut settings = Settings::from_scene(&scene.solve);
                    if !certified {
                        settings.method = SolveMethod::InteriorPoint;
                    }
                    variant.apply(&mut settings);
                    let started = Instant::now();
                    let (iterations, factorizations, outcome) = match variant {
                        Variant::Continuation(k) => continuation(&scene, &built, &settings, *k),
                        _ => {
                            let mut factorizer = Factorizer::new(&problem);
                            let solution =
                                solver::solve(&problem, &settings, None, &mut factorizer);
                            let outcome = match &solution.certificate {
                                Some(c) if c.verified => "verified".to_string(),
                                Some(c) => format!("not verified, ε {:.1e}", c.epsilon),
                                None if solution.status == Status::Optimal => {
                                    let k = &solution.kkt;
                                    format!(
                                        "converged, KKT {:.1e}",
                                        k.primal.max(k.dual).max(k.complementarity)
                                    )
                                }
                                None => solution.detail.clone(),
                            };
                            (solution.iterations, factorizer.count, outcome)
                        }
                    };
                    let seconds = started.elapsed().as_secs_f64();
                    let route = if certified { "certified" } else { "alone" };
                    eprintln!(
                        "{} {kind} N = {} {route}: {iterations} iterations, {factorizations} \
                         factorizations, {seconds:.2} s, {outcome}",
                        variant.name(),
                        problem.particles
                    );
                    rows.push(IpmRow {
                        variant: variant.name(),
                        scene: kind.into(),
                        particles: problem.particles,
                        route: route.into(),
                        iterations,
                        factorizations,
                        seconds,
                        outcome,
                    });
                }
            }
        }
    }
    Ok(rows)
}

/// The rows as text.
pub fn format_rows(rows: &[IpmRow]) -> String {
    let mut out = String::from(
        "variant             scene       N        route      IPM it  factor.  seconds  outcome\n",
    );
    for r in rows {
        out.push_str(&format!(
            "{:<18}  {:<10}  {:<7}  {:<9}  {:>6}  {:>7}  {:>7.2}  {}\n",
            r.variant,
            r.scene,
            r.particles,
            r.route,
            r.iterations,
            r.factorizations,
            r.seconds,
            r.outcome
        ));
    }
    out
}
