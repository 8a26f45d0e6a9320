//! `granet bench certify`: what the certificate costs against the interior point alone, in one
//! process and one run, on hex and disordered shear boxes: each scene solved by the interior
//! point at the default tolerance (`exact = false`, 1e-8), then certified (`exact = true`),
//! then certified in `K` load steps whose later steps start from the previous answer. Seeds
//! vary the packing.

use crate::solver::{Method, Status};
use crate::{Error, Report};
use serde::Serialize;

use super::table::{fixed, left, right, sci, Column, TextTable};

/// One solve.
#[derive(Debug, Clone, Serialize)]
pub struct Solve {
    /// Seconds of the stage `solve`.
    pub seconds: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Factorizations of the certification (certified solves).
    pub factorizations: usize,
    /// The certificate's `ε` (certified solves).
    pub epsilon: Option<f64>,
    /// Whether the answer is verified.
    pub verified: bool,
    /// Contacts left undecided.
    pub undecided: usize,
    /// How the solve ended (`infeasible` rows have no certificate to measure).
    pub status: Status,
}

/// One scene.
#[derive(Debug, Clone, Serialize)]
pub struct CertifyRow {
    /// `hex` or `disordered`.
    pub scene: String,
    /// The packing's seed.
    pub seed: u64,
    /// Particles.
    pub particles: usize,
    /// The interior point alone.
    pub interior_point: Solve,
    /// Certified, cold.
    pub certified: Solve,
    /// `certified.seconds / interior_point.seconds`.
    pub ratio: f64,
    /// The load steps, certified: the first cold, the others warm.
    pub steps: Vec<Solve>,
}

fn solve_of(report: &Report) -> Solve {
    let solver = report.solver.as_ref();
    let certificate = solver
        .map(|s| &s.certificate)
        .filter(|_| solver.is_some_and(|s| s.name == Method::Exact));
    Solve {
        seconds: report.stage_seconds("solve").unwrap_or(f64::NAN),
        iterations: solver.map_or(0, |s| s.iterations),
        factorizations: certificate.map_or(0, |c| c.factorizations),
        epsilon: certificate.map(|c| c.epsilon),
        verified: certificate.is_some_and(|c| c.verified),
        undecided: report.states.map_or(0, |s| s.undecided),
        status: report.status,
    }
}

/// Runs the bench.
pub fn certify(sizes: &[usize], seeds: &[u64], steps: usize) -> Result<Vec<CertifyRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in super::bench::KINDS {
            for &seed in seeds {
                let mut scene = super::bench::shear_box(kind, n);
                // The default tolerance: the interior point alone stops there.
                scene.solve.tolerance = crate::model::scene::SolveSettings::default().tolerance;
                if let Some(crate::model::scene::Generator::Hex { seed: s, .. }) =
                    scene.packing.generator.as_mut()
                {
                    *s = seed;
                }
                scene.solve.exact = false;
                // A seed whose walls make boundary disks interpenetrate is no scene: skipped.
                let first = match crate::run(&scene) {
                    Ok(report) => report,
                    Err(e) => {
                        eprintln!("{kind} N = {n} seed {seed}: skipped ({e})");
                        continue;
                    }
                };
                let particles = first.particles;
                let alone = solve_of(&first);
                scene.solve.exact = true;
                let certified = solve_of(&crate::run(&scene)?);
                let stepped = if steps > 1 {
                    scene.effects.steps = steps;
                    let report = crate::run(&scene)?;
                    report
                        .steps
                        .unwrap_or_default()
                        .iter()
                        .map(|s| Solve {
                            seconds: s.seconds,
                            iterations: s.iterations,
                            factorizations: s.factorizations.unwrap_or(0),
                            epsilon: s.epsilon,
                            verified: s.verified.unwrap_or(false),
                            undecided: 0,
                            status: s.status,
                        })
                        .collect()
                } else {
                    Vec::new()
                };
                eprintln!(
                    "{kind} N = {particles} seed {seed}: {:.2} s alone, {:.2} s certified",
                    alone.seconds, certified.seconds
                );
                rows.push(CertifyRow {
                    scene: kind.into(),
                    seed,
                    particles,
                    ratio: certified.seconds / alone.seconds,
                    interior_point: alone,
                    certified,
                    steps: stepped,
                });
            }
        }
    }
    Ok(rows)
}

/// The rows as text: per scene the interior point alone, certified, and each load step.
pub fn format_rows(rows: &[CertifyRow]) -> String {
    let mut table = TextTable::new(
        "scene       N        seed  solve        status      seconds  IPM it  factorizations  ε        verified  undecided  × alone",
        &COLUMNS,
    );
    for r in rows {
        let mut line = |what: &str, s: &Solve, ratio: Option<f64>| {
            table.row([
                r.scene.clone(),
                r.particles.to_string(),
                r.seed.to_string(),
                what.to_string(),
                s.status.to_string(),
                fixed(s.seconds, 3),
                s.iterations.to_string(),
                s.factorizations.to_string(),
                s.epsilon.map_or("-".to_string(), |e| sci(e, 1)),
                s.verified.to_string(),
                s.undecided.to_string(),
                ratio.map_or(String::new(), |x| fixed(x, 2)),
            ]);
        };
        line("alone", &r.interior_point, None);
        line("certified", &r.certified, Some(r.ratio));
        for (k, s) in r.steps.iter().enumerate() {
            let what = if k == 0 {
                "step 1".to_string()
            } else {
                format!("step {} warm", k + 1)
            };
            line(&what, s, None);
        }
    }
    table.finish()
}

/// The table's columns: scene, N, seed, solve, status (its word as it is, unpadded), seconds,
/// IPM it, factorizations, ε, verified, undecided, × alone.
const COLUMNS: [Column; 12] = [
    left(10),
    left(7),
    right(4),
    left(11),
    left(0),
    right(7),
    right(6),
    right(14),
    left(7),
    right(8),
    right(9),
    left(0),
];
