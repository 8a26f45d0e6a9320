//! `granet bench warm`: what the exact mode costs against one factor-and-solve, cold and warm.
//!
//! For hex and disordered shear boxes of the requested sizes, in this process: a cold exact
//! solve of the whole motion, then the pipeline with `[effects] steps = K` and exact mode, whose
//! steps after the first start from the previous step's answer; and the unit, the median of six
//! numeric Cholesky factorizations of `RᵀR` plus one solve, three before the solves and three
//! after (the symbolic analysis done before, as every factorization of the exact mode reuses
//! it). Every time is also given as a multiple of
//! the factor-and-solve, measured in the same run: the targets of issue #6 are those ratios
//! (≤ 6 cold, ≤ 3 warm).

use std::time::Instant;

use granet::normal::Factorizer;
use granet::{exact, Built, Error};
use serde::Serialize;

/// One solve: seconds, numeric factorizations, verification, and the ratio of its seconds to
/// the factor-and-solve.
#[derive(Debug, Clone, Serialize)]
pub struct Solve {
    /// Seconds of the solve.
    pub seconds: f64,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Whether the answer is verified.
    pub verified: bool,
    /// `seconds` over the scene's factor-and-solve seconds.
    pub ratio: f64,
}

/// One scene.
#[derive(Debug, Clone, Serialize)]
pub struct WarmRow {
    /// `hex` or `disordered`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Unknowns `2n`.
    pub unknowns: usize,
    /// Median seconds of one numeric factorization of `RᵀR` and one solve (six of them, three
    /// before the solves and three after).
    pub factor_solve_seconds: f64,
    /// The exact mode on the whole motion, cold.
    pub cold: Solve,
    /// The load steps of `[effects] steps = K`: the first cold, the others warm.
    pub steps: Vec<Solve>,
}

fn numerical(stage: String) -> impl Fn(String) -> Error {
    move |message| Error::Numerical {
        stage: stage.clone(),
        message,
    }
}

/// Runs the bench with `steps` load steps.
pub fn warm(sizes: &[usize], steps: usize) -> Result<Vec<WarmRow>, Error> {
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in ["hex", "disordered"] {
            let mut scene = super::bench::shear_box(kind, n);
            scene.solve.exact = true;
            let built = Built::new(&scene)?;
            let problem = built.assemble(&scene);
            let failed = numerical(format!("bench warm, {kind} N = {n}"));
            let weights = vec![1.0; problem.rows.len()];
            let b: Vec<f64> = (0..problem.unknowns())
                .map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0)
                .collect();
            let mut factorizer = Factorizer::new(&problem);
            factorizer.factor_shifted(&weights, 0.0).map_err(&failed)?;
            let mut times = Vec::new();
            let mut time_unit = |times: &mut Vec<f64>| -> Result<(), Error> {
                for _ in 0..3 {
                    let started = Instant::now();
                    let factor = factorizer.factor_shifted(&weights, 0.0).map_err(&failed)?;
                    std::hint::black_box(factor.solve(&b));
                    times.push(started.elapsed().as_secs_f64());
                    factorizer.recycle(factor);
                }
                Ok(())
            };
            time_unit(&mut times)?;
            let started = Instant::now();
            let answer = exact::solve(&problem, None);
            let cold = (
                started.elapsed().as_secs_f64(),
                answer.certificate.factorizations,
                answer.certificate.verified,
            );
            scene.effects.steps = steps;
            let report = granet::run(&scene)?;
            // Timed again after the solves: this machine's speed drifts within a run (the
            // same unit measured 0.023 and 0.040 s in two runs a minute apart), and the
            // median of both sets is less at the mercy of one moment.
            time_unit(&mut times)?;
            times.sort_by(f64::total_cmp);
            let unit = times[times.len() / 2];
            let solve = |(seconds, factorizations, verified): (f64, usize, bool)| Solve {
                seconds,
                factorizations,
                verified,
                ratio: seconds / unit,
            };
            let cold = solve(cold);
            let steps = report
                .steps
                .unwrap_or_default()
                .iter()
                .map(|s| {
                    solve((
                        s.seconds,
                        s.factorizations.unwrap_or(0),
                        s.verified.unwrap_or(false),
                    ))
                })
                .collect();
            rows.push(WarmRow {
                scene: kind.into(),
                particles: problem.particles,
                unknowns: problem.unknowns(),
                factor_solve_seconds: unit,
                cold,
                steps,
            });
        }
    }
    Ok(rows)
}

/// The rows as text: one line per solve.
pub fn format_rows(rows: &[WarmRow]) -> String {
    let mut out = String::from(
        "scene       N        solve      seconds  factorizations  verified  × factor-and-solve\n",
    );
    for r in rows {
        let line = |out: &mut String, what: &str, s: &Solve| {
            out.push_str(&format!(
                "{:<10}  {:<7}  {:<9}  {:>7.3}  {:>14}  {:>8}  {:>8.1}\n",
                r.scene, r.particles, what, s.seconds, s.factorizations, s.verified, s.ratio
            ));
        };
        out.push_str(&format!(
            "{:<10}  {:<7}  {:<9}  {:>7.3}  (the unit)\n",
            r.scene, r.particles, "factor+1", r.factor_solve_seconds
        ));
        line(&mut out, "cold", &r.cold);
        for (k, s) in r.steps.iter().enumerate() {
            let what = if k == 0 {
                "step 1".to_string()
            } else {
                format!("step {} w", k + 1)
            };
            line(&mut out, &what, s);
        }
    }
    out
}
