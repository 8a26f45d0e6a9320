//! `granet bench accuracy`: what accuracy costs in time.
//!
//! For hex and disordered shear boxes of the requested sizes, every solver at every tolerance
//! runs in a child process (`granet run SCENE --out RESULT`), so that each row's peak memory is
//! its own; the rows are compared with the reference answer of the scene: the certified answer
//! when it verifies, else clarabel at tolerance 1e-12 (the row says which).

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::analysis::State;
use crate::model::scene::Solver;
use crate::{Error, Report, Scene};
use serde::Serialize;

use super::table::{fixed, left, right, sci, Column, TextTable};

/// One solve of the table.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// `hex` or `disordered`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Contacts.
    pub contacts: usize,
    /// `clarabel`, `ipm` or `certified`.
    pub method: String,
    /// The tolerance asked for (`null` for the certified solve).
    pub tolerance: Option<f64>,
    /// Seconds of the `solve` stage.
    pub seconds: f64,
    /// Seconds of the whole child process (build, assembly, output, JSON).
    pub process_seconds: f64,
    /// Interior-point iterations (clarabel's for clarabel).
    pub iterations: u32,
    /// Numeric factorizations of the certification (the certified solve).
    pub factorizations: Option<usize>,
    /// The largest KKT residual granet computes from the returned point (relative).
    pub kkt: f64,
    /// `max_e |θ_e - θ_e^ref|` over the wall-motion scale.
    pub elongation_error: f64,
    /// Contacts solid in one and broken in the other (undecided ones are not counted here).
    pub misclassified: usize,
    /// Contacts the row leaves undecided.
    pub undecided: usize,
    /// Whether the row carries a verified certificate.
    pub verified: bool,
    /// What the row is compared with: `certified` or `clarabel 1e-12`.
    pub reference: String,
    /// Peak resident memory of the child process, bytes.
    pub peak_memory_bytes: Option<u64>,
    /// The run's status.
    pub status: String,
}

/// The whole table.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    /// The rows, scene by scene.
    pub rows: Vec<Row>,
    /// Seconds of the whole benchmark.
    pub seconds: f64,
}

/// The tolerances of the interior-point rows.
pub const TOLERANCES: [f64; 6] = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12];

/// The scene kinds of the table, each a [`shear_box`].
pub const KINDS: [&str; 2] = ["hex", "disordered"];

/// A dilatant shear box of about `n` particles: `hex` (jitter 0.05) or `disordered` (jitter
/// 0.2, radii ±20 %).
pub fn shear_box(kind: &str, n: usize) -> Scene {
    let side = ((n as f64).sqrt().round() as usize).max(4);
    let (jitter, poly) = if kind == "hex" {
        (0.05, 0.0)
    } else {
        (0.2, 0.2)
    };
    let mut scene = Scene::shear_box(side, 7, jitter, poly);
    scene.name = Some(format!("{kind}-{}", side * side));
    scene.outputs.order_parameter.clear();
    scene.outputs.theorem = false;
    scene
}

struct Child {
    report: Report,
    process_seconds: f64,
}

fn run_child(program: &[OsString], scene: &Scene, dir: &Path, tag: &str) -> Result<Child, Error> {
    let scene_path = dir.join(format!("{tag}.toml"));
    let out_path = dir.join(format!("{tag}.json"));
    let io = |path: &Path, e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    std::fs::write(&scene_path, scene.to_toml_string()).map_err(|e| io(&scene_path, e))?;
    let started = Instant::now();
    let (exe, first_args) = program.split_first().ok_or_else(|| Error::Io {
        path: "granet".into(),
        message: "no program to run".into(),
    })?;
    let output = Command::new(exe)
        .args(first_args)
        .arg("run")
        .arg(&scene_path)
        .arg("--out")
        .arg(&out_path)
        .output()
        .map_err(|e| io(Path::new(exe), e))?;
    let process_seconds = started.elapsed().as_secs_f64();
    if output.status.code() == Some(2) {
        return Err(Error::Io {
            path: scene_path.display().to_string(),
            message: String::from_utf8_lossy(&output.stderr).into_owned(),
        });
    }
    let text = std::fs::read_to_string(&out_path).map_err(|e| io(&out_path, e))?;
    let report: Report = serde_json::from_str(&text).map_err(|e| Error::Io {
        path: out_path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(Child {
        report,
        process_seconds,
    })
}

fn variant(base: &Scene, method: &str, tolerance: Option<f64>) -> Scene {
    let mut scene = base.clone();
    scene.solve.exact = method == "certified";
    // The rows name the solver that answers; `auto` is not a row of its own.
    scene.solve.solver = if method == "ipm" {
        Solver::Ipm
    } else {
        Solver::Clarabel
    };
    if let Some(t) = tolerance {
        scene.solve.tolerance = t;
    }
    scene
}

fn elongations(report: &Report) -> Vec<f64> {
    report
        .contacts
        .as_ref()
        .map(|c| c.iter().map(|c| c.elongation).collect())
        .unwrap_or_default()
}

fn states(report: &Report) -> Vec<State> {
    report
        .contacts
        .as_ref()
        .map(|c| c.iter().map(|c| c.state).collect())
        .unwrap_or_default()
}

fn row(
    kind: &str,
    method: &str,
    tolerance: Option<f64>,
    child: &Child,
    reference: &Report,
    reference_name: &str,
) -> Row {
    let report = &child.report;
    let solver = report.solver.as_ref();
    let scale = solver.map_or(1.0, |s| s.length_scale);
    let (ours, theirs) = (elongations(report), elongations(reference));
    let error = if ours.len() == theirs.len() && !ours.is_empty() {
        ours.iter()
            .zip(&theirs)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale
    } else {
        f64::INFINITY
    };
    let (a, b) = (states(report), states(reference));
    let misclassified = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| {
            matches!(
                (x, y),
                (State::Solid, State::Broken) | (State::Broken, State::Solid)
            )
        })
        .count();
    let certificate = solver.map(|s| &s.certificate);
    Row {
        scene: kind.to_string(),
        particles: report.particles,
        contacts: report.edges,
        method: method.to_string(),
        tolerance,
        seconds: report.stage_seconds("solve").unwrap_or(f64::NAN),
        process_seconds: child.process_seconds,
        iterations: solver.map_or(0, |s| s.iterations),
        factorizations: certificate.map(|c| c.factorizations),
        kkt: solver.map_or(f64::NAN, |s| {
            s.kkt.primal.max(s.kkt.dual).max(s.kkt.complementarity)
        }),
        elongation_error: error,
        misclassified,
        undecided: report.states.map_or(0, |s| s.undecided),
        verified: certificate.is_some_and(|c| c.verified),
        reference: reference_name.to_string(),
        peak_memory_bytes: report.peak_memory_bytes,
        status: report.status.word().to_string(),
    }
}

/// Runs the table for `sizes` and the scene kinds `scenes` (`hex`, `disordered`), printing
/// progress to stderr.
pub fn accuracy(
    program: &[OsString],
    sizes: &[usize],
    methods: &[String],
    scenes: &[String],
) -> Result<Table, Error> {
    let started = Instant::now();
    let dir: PathBuf = std::env::temp_dir().join(format!("granet-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut rows = Vec::new();
    for &n in sizes {
        for kind in scenes.iter().map(String::as_str) {
            let base = shear_box(kind, n);
            let tag = |m: &str, t: Option<f64>| {
                format!(
                    "{kind}-{n}-{m}-{}",
                    t.map_or("x".into(), |t| format!("{t:e}"))
                )
            };
            eprintln!("granet bench: {kind} N = {n}: reference");
            let certified = run_child(
                program,
                &variant(&base, "certified", None),
                &dir,
                &tag("certified", None),
            )?;
            let verified = certified
                .report
                .solver
                .as_ref()
                .is_some_and(|s| s.certificate.verified);
            let (reference, reference_name) = if verified {
                (certified.report.clone(), "certified")
            } else {
                let tight = variant(&base, "clarabel", Some(1e-12));
                let child = run_child(program, &tight, &dir, &tag("reference", Some(1e-12)))?;
                (child.report, "clarabel 1e-12 (not certified)")
            };
            if methods.iter().any(|m| m == "certified") {
                rows.push(row(
                    kind,
                    "certified",
                    None,
                    &certified,
                    &reference,
                    reference_name,
                ));
            }
            for method in methods.iter().filter(|m| *m != "certified") {
                for t in TOLERANCES {
                    eprintln!("granet bench: {kind} N = {n}: {method} at {t:e}");
                    let child = run_child(
                        program,
                        &variant(&base, method, Some(t)),
                        &dir,
                        &tag(method, Some(t)),
                    )?;
                    rows.push(row(
                        kind,
                        method,
                        Some(t),
                        &child,
                        &reference,
                        reference_name,
                    ));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(Table {
        rows,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// The table as text: one line per row, then each scene's reference and the total seconds.
pub fn format_table(table: &Table) -> String {
    let mut text = TextTable::new(
        "scene       N       method    tolerance  seconds  iters  facts  kkt      elong.err  miscl.  undec.  verified  peak MB",
        &COLUMNS,
    );
    for r in &table.rows {
        text.row([
            r.scene.clone(),
            r.particles.to_string(),
            r.method.clone(),
            r.tolerance.map_or("-".into(), |t| sci(t, 0)),
            fixed(r.seconds, 3),
            r.iterations.to_string(),
            r.factorizations.map_or("-".into(), |f| f.to_string()),
            sci(r.kkt, 1),
            sci(r.elongation_error, 1),
            r.misclassified.to_string(),
            r.undecided.to_string(),
            r.verified.to_string(),
            r.peak_memory_bytes
                .map_or("-".into(), |b| fixed(b as f64 / 1048576.0, 0)),
        ]);
    }
    let mut seen: Vec<(String, usize)> = Vec::new();
    for r in &table.rows {
        if !seen.contains(&(r.scene.clone(), r.particles)) {
            seen.push((r.scene.clone(), r.particles));
            text.line(&format!(
                "reference of {} N = {}: {}",
                r.scene, r.particles, r.reference
            ));
        }
    }
    text.line(&format!("{:.1} s in all", table.seconds));
    text.finish()
}

/// The table's columns: scene, N, method, tolerance, seconds, iters, facts, kkt, elong.err,
/// miscl., undec., verified, peak MB.
const COLUMNS: [Column; 13] = [
    left(10),
    left(6),
    left(8),
    right(9),
    right(7),
    right(5),
    right(5),
    right(7),
    right(9),
    right(6),
    right(6),
    left(8),
    right(7),
];

/// Seconds against elongation error, log-log, one colour per method: an SVG.
pub fn plot_svg(table: &Table) -> String {
    let (w, h, m) = (640.0, 420.0, 60.0);
    let pts: Vec<(&Row, f64, f64)> = table
        .rows
        .iter()
        .filter(|r| r.seconds > 0.0 && r.seconds.is_finite() && r.elongation_error.is_finite())
        .map(|r| {
            (
                r,
                r.seconds.log10(),
                r.elongation_error.clamp(1e-17, 1e3).log10(),
            )
        })
        .collect();
    if pts.is_empty() {
        return String::from(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"/>\n",
        );
    }
    let (xmin, xmax) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let (ymin, ymax) = (
        -17.0f64,
        pts.iter().fold(-16.0f64, |a, p| a.max(p.2)).ceil(),
    );
    let (xmin, xmax) = (xmin.floor(), xmax.ceil().max(xmin.floor() + 1.0));
    let sx = |x: f64| m + (x - xmin) / (xmax - xmin) * (w - 2.0 * m);
    let sy = |y: f64| h - m - (y - ymin) / (ymax - ymin) * (h - 2.0 * m);
    let colour = |method: &str| match method {
        "clarabel" => "#1f77b4",
        "ipm" => "#ff7f0e",
        _ => "#2ca02c",
    };
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    svg.push_str(&format!(
        "<line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n<line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>\n",
        h - m,
        w - m,
        h - m,
        h - m
    ));
    let mut x = xmin;
    while x <= xmax + 1e-9 {
        svg.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">1e{x}</text>\n",
            sx(x),
            h - m + 18.0
        ));
        x += 1.0;
    }
    let mut y = ymin;
    while y <= ymax + 1e-9 {
        svg.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">1e{y}</text>\n",
            m - 6.0,
            sy(y) + 4.0
        ));
        y += 3.0;
    }
    svg.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">solve seconds</text>\n<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">max elongation error / wall scale (1e-17: equal to the reference)</text>\n",
        w / 2.0,
        h - 16.0,
        h / 2.0,
        h / 2.0
    ));
    for (r, x, y) in &pts {
        let shape = if r.scene == "hex" { "circle" } else { "rect" };
        let (cx, cy) = (sx(*x), sy(*y));
        if shape == "circle" {
            svg.push_str(&format!(
                "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"4\" fill=\"{}\"><title>{} {} N={} tol {:?}</title></circle>\n",
                colour(&r.method),
                r.scene,
                r.method,
                r.particles,
                r.tolerance
            ));
        } else {
            svg.push_str(&format!(
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\" fill=\"{}\"><title>{} {} N={} tol {:?}</title></rect>\n",
                cx - 4.0,
                cy - 4.0,
                colour(&r.method),
                r.scene,
                r.method,
                r.particles,
                r.tolerance
            ));
        }
    }
    for (k, (name, c)) in [
        ("clarabel", "#1f77b4"),
        ("ipm", "#ff7f0e"),
        ("certified", "#2ca02c"),
    ]
    .iter()
    .enumerate()
    {
        let y = m + 16.0 * k as f64;
        svg.push_str(&format!(
            "<circle cx=\"{}\" cy=\"{y}\" r=\"4\" fill=\"{c}\"/><text x=\"{}\" y=\"{}\">{name}</text>\n",
            w - m - 90.0,
            w - m - 80.0,
            y + 4.0
        ));
    }
    svg.push_str(&format!(
        "<text x=\"{}\" y=\"{}\">circles hex, squares disordered</text>\n</svg>\n",
        w - m - 200.0,
        m + 56.0
    ));
    svg
}
