//! Fixtures shared by the integration tests: functions that return whole scenes (Clarabel's
//! `tests/basic_qp.rs` style), an independent KKT check, and small comparison helpers.
//!
//! Nothing here calls granet's internals to compute an expected answer: the KKT check and the
//! dense solves work from the particle positions, the edge list and the reported displacements
//! and reactions only.
#![allow(dead_code)]

use std::path::PathBuf;

use granet::scene::{ContactRule, ContactsSpec, Delta, Generator, GroupSpec, PackingSpec};
use granet::solver::{Method, Status};
use granet::State;
use granet::{Outcome, Report, Scene};
use nalgebra::{DMatrix, DVector};

/// `sqrt(3) / 2`, the row height of a unit triangular lattice.
pub const H: f64 = 0.866_025_403_784_438_6;

/// A scene with given particles `[x, y, r]`, explicit edges and groups; `d`, `delta` as given,
/// both effects on, solver tolerance 1e-10, contacts and theorem reported.
pub fn explicit_scene(
    particles: Vec<[f64; 3]>,
    edges: Vec<[usize; 2]>,
    groups: Vec<GroupSpec>,
    d: f64,
    delta: Delta,
) -> Scene {
    let mut scene =
        granet::unstable::checks::construct::explicit_scene(particles, edges, groups, d, delta);
    scene.solve.tolerance = 1e-10;
    scene
}

/// A group of `ids` that translates by `c` and does not rotate.
pub fn translated(name: &str, ids: Vec<usize>, c: [f64; 2]) -> GroupSpec {
    GroupSpec {
        name: Some(name.to_string()),
        particles: Some(ids),
        side: None,
        translate: c,
        rotate: 0.0,
        about: Some([0.0, 0.0]),
    }
}

/// A group of `ids` with the rigid motion `u = c + alpha K (x - about)`.
pub fn rigid(name: &str, ids: Vec<usize>, c: [f64; 2], alpha: f64, about: [f64; 2]) -> GroupSpec {
    GroupSpec {
        name: Some(name.to_string()),
        particles: Some(ids),
        side: None,
        translate: c,
        rotate: alpha,
        about: Some(about),
    }
}

/// One group per listed particle, each translated by `motion(x_i)`: any (also non-rigid)
/// prescribed boundary field.
pub fn one_group_each(
    particles: &[[f64; 3]],
    ids: &[usize],
    motion: impl Fn([f64; 2]) -> [f64; 2],
) -> Vec<GroupSpec> {
    ids.iter()
        .map(|&i| {
            translated(
                &format!("b{i}"),
                vec![i],
                motion([particles[i][0], particles[i][1]]),
            )
        })
        .collect()
}

/// `(cos(deg), sin(deg))`.
pub fn dir(deg: f64) -> [f64; 2] {
    let a = deg.to_radians();
    [a.cos(), a.sin()]
}

/// Fixture (a): disk 0 at the origin in a hexagonal ring of six disks of radius 1/2 at unit
/// distance, disk `k` (1..=6) at angle `60 (k - 1)` degrees. Edges: the six spokes `(0, k)` and
/// the six ring edges. Canonical edge order: `(0,1) .. (0,6), (1,2), (1,6), (2,3), (3,4),
/// (4,5), (5,6)`.
pub fn hex_ring_particles() -> Vec<[f64; 3]> {
    let mut p = vec![[0.0, 0.0, 0.5]];
    for k in 0..6 {
        let [x, y] = dir(60.0 * k as f64);
        p.push([x, y, 0.5]);
    }
    p
}

/// The twelve edges of [`hex_ring_particles`].
pub fn hex_ring_edges() -> Vec<[usize; 2]> {
    let mut e: Vec<[usize; 2]> = (1..=6).map(|k| [0, k]).collect();
    e.extend([[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 1]]);
    e
}

/// The hex ring with the ring disks moved by `motion` (one group each).
pub fn hex_ring_scene(d: f64, delta: Delta, motion: impl Fn([f64; 2]) -> [f64; 2]) -> Scene {
    let p = hex_ring_particles();
    let groups = one_group_each(&p, &[1, 2, 3, 4, 5, 6], motion);
    explicit_scene(p, hex_ring_edges(), groups, d, delta)
}

/// Fixture (b): disk 0 at the origin inside a triangle of disks 1, 2, 3 at unit distance, at
/// angles 90, 210, 330 degrees. Edges: three spokes and three sides (length sqrt 3), canonical
/// order `(0,1), (0,2), (0,3), (1,2), (1,3), (2,3)`.
pub fn triangle_particles() -> Vec<[f64; 3]> {
    let mut p = vec![[0.0, 0.0, 0.5]];
    for deg in [90.0, 210.0, 330.0] {
        let [x, y] = dir(deg);
        p.push([x, y, 0.5]);
    }
    p
}

/// The triangle with the corner disks moved by `motion` (one group each).
pub fn triangle_scene(d: f64, delta: Delta, motion: impl Fn([f64; 2]) -> [f64; 2]) -> Scene {
    let p = triangle_particles();
    let groups = one_group_each(&p, &[1, 2, 3], motion);
    let edges = vec![[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];
    explicit_scene(p, edges, groups, d, delta)
}

/// Fixture (c): two interior disks 0 = (-1/2, 0) and 1 = (1/2, 0) of a unit triangular
/// lattice, surrounded by their eight lattice neighbours 2..=9:
/// `2 = (-3/2, 0), 3 = (-1, h), 4 = (0, h), 5 = (1, h), 6 = (3/2, 0), 7 = (1, -h),
/// 8 = (0, -h), 9 = (-1, -h)`, `h = sqrt(3)/2`. Every edge has unit length.
pub fn pair_particles() -> Vec<[f64; 3]> {
    vec![
        [-0.5, 0.0, 0.5],
        [0.5, 0.0, 0.5],
        [-1.5, 0.0, 0.5],
        [-1.0, H, 0.5],
        [0.0, H, 0.5],
        [1.0, H, 0.5],
        [1.5, 0.0, 0.5],
        [1.0, -H, 0.5],
        [0.0, -H, 0.5],
        [-1.0, -H, 0.5],
    ]
}

/// The 19 edges of [`pair_particles`] in canonical order: 11 with an interior end, then the 8
/// around the ring.
pub fn pair_edges() -> Vec<[usize; 2]> {
    vec![
        [0, 1],
        [0, 2],
        [0, 3],
        [0, 4],
        [0, 8],
        [0, 9],
        [1, 4],
        [1, 5],
        [1, 6],
        [1, 7],
        [1, 8],
        [2, 3],
        [2, 9],
        [3, 4],
        [4, 5],
        [5, 6],
        [6, 7],
        [7, 8],
        [8, 9],
    ]
}

/// The pair scene with the ring disks moved by `motion` (one group each).
pub fn pair_scene(d: f64, delta: Delta, motion: impl Fn([f64; 2]) -> [f64; 2]) -> Scene {
    let p = pair_particles();
    let groups = one_group_each(&p, &[2, 3, 4, 5, 6, 7, 8, 9], motion);
    explicit_scene(p, pair_edges(), groups, d, delta)
}

/// An interior disk squeezed between two walls that move toward each other: disk 1 at the
/// origin, walls 0 = (-1, 0) moving by (+eps, 0) and 2 = (1, 0) moving by (-eps, 0), two fixed
/// disks 3 = (0, 1), 4 = (0, -1); edges (0,1), (1,2), (1,3), (1,4) only, so that no edge joins
/// two boundary disks. `u_1x >= eps` and `u_1x <= -eps` at once: the constraint set is empty.
pub fn squeeze_scene(eps: f64) -> Scene {
    let p = vec![
        [-1.0, 0.0, 0.5],
        [0.0, 0.0, 0.5],
        [1.0, 0.0, 0.5],
        [0.0, 1.0, 0.5],
        [0.0, -1.0, 0.5],
    ];
    let groups = vec![
        translated("left", vec![0], [eps, 0.0]),
        translated("right", vec![2], [-eps, 0.0]),
        translated("fixed", vec![3, 4], [0.0, 0.0]),
    ];
    explicit_scene(
        p,
        vec![[0, 1], [1, 2], [1, 3], [1, 4]],
        groups,
        1.0,
        Delta::Constant(0.75),
    )
}

/// The default shear box (`Scene::default_scene()`) with a smaller `nx` by `ny` hex packing,
/// at solver tolerance 1e-10.
pub fn small_box(nx: usize, ny: usize) -> Scene {
    let mut scene = Scene::default_scene();
    match &mut scene.packing.generator {
        Some(Generator::Hex { nx: x, ny: y, .. }) => {
            *x = nx;
            *y = ny;
        }
        other => panic!("the default scene is no longer a hex packing: {other:?}"),
    }
    scene.solve.tolerance = 1e-10;
    scene.validate().expect("the small box is valid");
    scene
}

/// [`small_box`] with the hex generator's seed, jitter and polydispersity set.
pub fn small_box_variant(
    nx: usize,
    ny: usize,
    seed: u64,
    jitter: f64,
    polydispersity: f64,
) -> Scene {
    let mut scene = small_box(nx, ny);
    if let Some(Generator::Hex {
        jitter: j,
        seed: s,
        polydispersity: p,
        ..
    }) = &mut scene.packing.generator
    {
        *j = jitter;
        *s = seed;
        *p = polydispersity;
    }
    scene.validate().expect("a valid box");
    scene
}

/// Asserts that an exact-mode outcome is verified, has KKT residuals <= 1e-9 and decides every
/// contact; returns the states.
pub fn assert_verified_and_decided(outcome: &Outcome, label: &str) -> Vec<State> {
    let certificate = &outcome.report.solver.as_ref().unwrap().certificate;
    assert!(certificate.verified, "{label}: {certificate:?}");
    assert_kkt(outcome, 1e-9);
    let states = states_of(&outcome.report);
    assert!(
        states
            .iter()
            .all(|&s| matches!(s, State::Solid | State::Broken | State::InGroup)),
        "{label}: undecided contacts left"
    );
    states
}

/// The same scene with everything made explicit: particle list, explicit edges (the built
/// contact graph), each group as a particle list with its `about`, `delta` as a list in
/// canonical edge order. Transformations of the geometry then cannot change the graph.
pub fn to_explicit(scene: &Scene) -> Scene {
    let built = granet::Built::new(scene).expect("the scene builds");
    let particles: Vec<[f64; 3]> = built
        .packing
        .centres
        .iter()
        .zip(&built.packing.radii)
        .map(|(c, &r)| [c.x, c.y, r])
        .collect();
    let groups = built
        .boundary
        .groups
        .iter()
        .map(|g| GroupSpec {
            name: Some(g.name.clone()),
            particles: Some(g.members.clone()),
            side: None,
            translate: [g.translate.x, g.translate.y],
            rotate: g.rotate,
            about: Some([g.about.x, g.about.y]),
        })
        .collect();
    let mut out = scene.clone();
    out.packing = PackingSpec {
        particles: Some(particles),
        generator: None,
    };
    out.contacts = ContactsSpec {
        rule: ContactRule::Explicit,
        tolerance: scene.contacts.tolerance,
        edges: Some(built.graph.edges().to_vec()),
    };
    out.groups = groups;
    out.model.delta = Delta::List(built.delta.clone());
    out
}

/// The reference scenes' directory, `tests/data/reference` (its README says where the answers
/// come from).
pub fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

/// The reference scenes with their results, by name.
pub fn reference_scenes() -> Vec<(String, Scene, serde_json::Value)> {
    let dir = reference_dir();
    let mut out = Vec::new();
    for name in ["ref-box-small", "ref-box-rotated", "ref-box-bigd"] {
        let scene = Scene::from_file(dir.join(format!("{name}.json")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let text = std::fs::read_to_string(dir.join(format!("{name}.result.json")))
            .unwrap_or_else(|e| panic!("{name}.result.json: {e}"));
        let result: serde_json::Value = serde_json::from_str(&text).expect("result JSON");
        out.push((name.to_string(), scene, result));
    }
    out
}

/// Runs a scene and returns everything; panics with the error message.
pub fn solve(scene: &Scene) -> Outcome {
    granet::run_detailed(scene).unwrap_or_else(|e| panic!("run failed: {e}"))
}

/// The wall-motion scale: the largest prescribed displacement, or the mean radius when every
/// wall is at rest (granet's convention, recomputed here from the scene's groups).
pub fn wall_scale(outcome: &Outcome) -> f64 {
    let b = &outcome.built.boundary;
    let w = (0..outcome.built.packing.len())
        .filter(|&i| b.is_boundary(i))
        .map(|i| b.prescribed[i].norm())
        .fold(0.0, f64::max);
    if w > 0.0 {
        w
    } else {
        outcome.built.packing.mean_radius()
    }
}

/// `q_e` of every edge, from the centres.
pub fn directions(outcome: &Outcome) -> Vec<[f64; 2]> {
    let c = &outcome.built.packing.centres;
    outcome
        .built
        .graph
        .edges()
        .iter()
        .map(|&[i, j]| {
            let (dx, dy) = (c[j].x - c[i].x, c[j].y - c[i].y);
            let l = dx.hypot(dy);
            [dx / l, dy / l]
        })
        .collect()
}

/// The elongations `(u_j - u_i) . q_e` from the reported displacements.
pub fn elongations_from_u(outcome: &Outcome) -> Vec<f64> {
    let u = outcome
        .report
        .displacements
        .as_ref()
        .expect("displacements");
    let q = directions(outcome);
    outcome
        .built
        .graph
        .edges()
        .iter()
        .zip(&q)
        .map(|(&[i, j], q)| (u[j][0] - u[i][0]) * q[0] + (u[j][1] - u[i][1]) * q[1])
        .collect()
}

/// KKT residuals recomputed from the report alone, all relative and unit-free.
#[derive(Debug, Clone, Copy)]
pub struct Kkt {
    /// `max(0, -min θ_e) / s`, `s` the larger of the wall-motion scale and `|θ|_∞`.
    pub primal: f64,
    /// `max_i |Σ_{e ∋ i} (d⁻³(θ_e - d_e) - μ_e) q_{i→j}| / F`, `F` the largest single term.
    pub dual: f64,
    /// `max_e θ_e μ_e / (s F)`.
    pub complementarity: f64,
    /// `max_e |θ_e - elongation_e| / s`: the reported elongations match the displacements.
    pub consistency: f64,
}

/// Recomputes the KKT residuals of a solved run from the reported displacements and reactions
/// (docs/model.md: `Σ_{e ∋ i} (θ_e - d δ_e - λ_e) q_{i→j} = 0` with `μ = d⁻³ λ`).
pub fn kkt(outcome: &Outcome) -> Kkt {
    let report = &outcome.report;
    let built = &outcome.built;
    let contacts = report.contacts.as_ref().expect("contacts are reported");
    let theta = elongations_from_u(outcome);
    let q = directions(outcome);
    let s = wall_scale(outcome);
    let d = report_d(outcome);
    let prestress = outcome.problem.as_ref().expect("a problem").prestress;
    let target: Vec<f64> = built
        .delta
        .iter()
        .map(|&x| if prestress { d * x } else { 0.0 })
        .collect();
    let edges = built.graph.edges();
    let mut force = vec![0.0; edges.len()];
    let mut largest = 0.0f64;
    for (e, &[i, j]) in edges.iter().enumerate() {
        let b = &built.boundary;
        if b.is_boundary(i) && b.is_boundary(j) {
            continue;
        }
        let spring = (theta[e] - target[e]) / d.powi(3);
        force[e] = spring - contacts[e].reaction;
        largest = largest.max(spring.abs()).max(contacts[e].reaction.abs());
    }
    let mut dual = 0.0f64;
    for &i in &built.boundary.interior {
        let mut g = [0.0, 0.0];
        for &(_, e) in built.graph.incident(i) {
            // q_{i→j} = q_e when i is the smaller end, -q_e otherwise.
            let sign = if edges[e][0] == i { 1.0 } else { -1.0 };
            g[0] += force[e] * sign * q[e][0];
            g[1] += force[e] * sign * q[e][1];
        }
        dual = dual.max(g[0].abs()).max(g[1].abs());
    }
    let norm = if largest > 0.0 { largest } else { 1.0 };
    // Lengths relative to the wall-motion scale, or to θ itself when it grows beyond it.
    let s = theta.iter().fold(s, |m, t| m.max(t.abs()));
    let mut complementarity = 0.0f64;
    let mut primal = 0.0f64;
    let mut consistency = 0.0f64;
    for (e, c) in contacts.iter().enumerate() {
        primal = primal.max(-theta[e] / s);
        complementarity = complementarity.max((theta[e] * c.reaction).abs() / (s * norm));
        consistency = consistency.max((theta[e] - c.elongation).abs() / s);
        assert!(c.reaction >= 0.0, "negative reaction on edge {e}");
    }
    Kkt {
        primal,
        dual: dual / norm,
        complementarity,
        consistency,
    }
}

/// `d` of the scene that produced the outcome.
fn report_d(outcome: &Outcome) -> f64 {
    outcome.problem.as_ref().expect("a problem").d
}

/// Asserts that a solved run passes the KKT check recomputed here, with each residual below
/// `tol` (and the report's own residuals below `tol` as well).
pub fn assert_kkt(outcome: &Outcome, tol: f64) {
    assert_eq!(
        outcome.report.status,
        Status::Optimal,
        "{:?}",
        outcome.report.message
    );
    let u = u_of(&outcome.report);
    let g = prescribed(outcome);
    for (i, gi) in g.iter().enumerate() {
        if let Some(gi) = gi {
            let err = (u[i][0] - gi[0]).abs().max((u[i][1] - gi[1]).abs());
            assert!(
                err <= 1e-13 * wall_scale(outcome),
                "boundary particle {i}: u = {:?}, the rigid motion gives {gi:?}",
                u[i]
            );
        }
    }
    let k = kkt(outcome);
    assert!(k.consistency <= 1e-9, "elongations do not match u: {k:?}");
    let constrained = outcome.problem.is_some()
        && outcome.report.solver.as_ref().unwrap().name != Method::Cholesky;
    // Without impenetrability there is no sign constraint: only stationarity is a residual.
    assert!(!constrained || k.primal <= tol, "primal residual: {k:?}");
    assert!(k.dual <= tol, "stationarity residual: {k:?}");
    assert!(k.complementarity <= tol, "complementarity residual: {k:?}");
    let own = outcome.report.solver.as_ref().expect("solver report").kkt;
    assert!(own.primal <= tol, "reported primal residual {own:?}");
    assert!(own.dual <= tol, "reported dual residual {own:?}");
    assert!(
        own.complementarity <= tol,
        "reported complementarity {own:?}"
    );
}

/// The reported displacements as a flat vector.
pub fn u_of(report: &Report) -> Vec<[f64; 2]> {
    report.displacements.clone().expect("displacements")
}

/// The state a word of the result JSON names.
pub fn state(word: &str) -> State {
    serde_json::from_value(serde_json::Value::String(word.into()))
        .unwrap_or_else(|_| panic!("{word:?} is not a contact state"))
}

/// The reported states in canonical order.
pub fn states_of(report: &Report) -> Vec<State> {
    report
        .contacts
        .as_ref()
        .expect("contacts")
        .iter()
        .map(|c| c.state)
        .collect()
}

/// `max_i |a_i - b_i|` over 2-vectors.
pub fn max_diff2(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).abs().max((x[1] - y[1]).abs()))
        .fold(0.0, f64::max)
}

/// `max_i |a_i - b_i|`.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Asserts that two state lists never disagree on a decided pair: `solid` vs `broken` is a
/// contradiction, `undecided` against anything is allowed.
pub fn assert_states_compatible(a: &[State], b: &[State], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: contact counts differ");
    for (e, (&x, &y)) in a.iter().zip(b).enumerate() {
        let clash = matches!(
            (x, y),
            (State::Solid, State::Broken) | (State::Broken, State::Solid)
        );
        assert!(
            !clash,
            "{what}: contact {e} is {x} in one run and {y} in the other"
        );
    }
}

/// Asserts that two certified outcomes of the same scene decide every contact alike, except
/// those whose elongation in the outcome that calls it broken is at most `tol` of the wall
/// scale: within the certificate's backward error such a contact may be either.
pub fn assert_states_agree_beyond(a: &Outcome, b: &Outcome, tol: f64, what: &str) {
    let (ca, cb) = (
        a.report.contacts.as_ref().expect("contacts"),
        b.report.contacts.as_ref().expect("contacts"),
    );
    assert_eq!(ca.len(), cb.len(), "{what}: contact counts differ");
    let w = wall_scale(a);
    for (e, (x, y)) in ca.iter().zip(cb).enumerate() {
        if x.state != y.state {
            let open = if x.state == State::Broken { x } else { y };
            assert!(
                open.elongation <= tol * w,
                "{what}: contact {e} is {} in one and {} in the other (elongation {:e})",
                x.state,
                y.state,
                open.elongation
            );
        }
    }
}

/// The dense rigidity data of an outcome, recomputed from positions and edges: `R` (rows: the
/// edges with an interior end, columns `2k, 2k+1` for interior particle `k`), `a`, the target
/// `d δ` on those rows, and the edge id of each row.
pub struct Dense {
    /// `R`.
    pub r: DMatrix<f64>,
    /// `a` on the rows.
    pub a: DVector<f64>,
    /// `d_e` on the rows.
    pub target: DVector<f64>,
    /// The edge of each row.
    pub edge: Vec<usize>,
    /// The interior particle of each pair of columns.
    pub interior: Vec<usize>,
}

/// The prescribed displacement of every boundary particle, `c + alpha K (x - x*)` recomputed
/// from the groups (`None` for interior particles).
pub fn prescribed(outcome: &Outcome) -> Vec<Option<[f64; 2]>> {
    let built = &outcome.built;
    let centres = &built.packing.centres;
    let mut g = vec![None; built.packing.len()];
    for group in &built.boundary.groups {
        for &i in &group.members {
            let (dx, dy) = (centres[i].x - group.about.x, centres[i].y - group.about.y);
            // K = [[0, 1], [-1, 0]].
            g[i] = Some([
                group.translate.x + group.rotate * dy,
                group.translate.y - group.rotate * dx,
            ]);
        }
    }
    g
}

/// Assembles [`Dense`] from the geometry of `outcome` (its own prescribed displacements,
/// recomputed from the groups' rigid motions).
pub fn dense(outcome: &Outcome) -> Dense {
    let built = &outcome.built;
    let b = &built.boundary;
    let n = built.packing.len();
    let mut column = vec![None; n];
    let mut interior = Vec::new();
    let g: Vec<[f64; 2]> = prescribed(outcome)
        .into_iter()
        .map(|g| g.unwrap_or([0.0, 0.0]))
        .collect();
    for (i, col) in column.iter_mut().enumerate() {
        if !b.is_boundary(i) {
            *col = Some(interior.len());
            interior.push(i);
        }
    }
    let q = directions(outcome);
    let prestress = outcome.problem.as_ref().expect("a problem").prestress;
    let d = report_d(outcome);
    let mut rows = Vec::new();
    for (e, &[i, j]) in built.graph.edges().iter().enumerate() {
        if column[i].is_some() || column[j].is_some() {
            rows.push((e, i, j));
        }
    }
    let m = rows.len();
    let mut r = DMatrix::zeros(m, 2 * interior.len());
    let mut a = DVector::zeros(m);
    let mut target = DVector::zeros(m);
    let mut edge = Vec::with_capacity(m);
    for (row, &(e, i, j)) in rows.iter().enumerate() {
        if let Some(k) = column[i] {
            r[(row, 2 * k)] = -q[e][0];
            r[(row, 2 * k + 1)] = -q[e][1];
        }
        if let Some(k) = column[j] {
            r[(row, 2 * k)] = q[e][0];
            r[(row, 2 * k + 1)] = q[e][1];
        }
        a[row] = (g[j][0] - g[i][0]) * q[e][0] + (g[j][1] - g[i][1]) * q[e][1];
        target[row] = if prestress { d * built.delta[e] } else { 0.0 };
        edge.push(e);
    }
    Dense {
        r,
        a,
        target,
        edge,
        interior,
    }
}

/// The unconstrained minimizer `argmin |R z + a - d δ|` by a dense SVD least-squares solve.
pub fn dense_least_squares(dense: &Dense) -> DVector<f64> {
    let rhs = &dense.target - &dense.a;
    dense
        .r
        .clone()
        .svd(true, true)
        .solve(&rhs, 1e-12)
        .expect("SVD solve")
}

/// Whether the dense `R` has full column rank (relative singular-value cut `1e-9`).
pub fn full_column_rank(dense: &Dense) -> bool {
    let n = dense.r.ncols();
    if n == 0 {
        return true;
    }
    if dense.r.nrows() < n {
        return false;
    }
    let sv = dense.r.singular_values();
    let max = sv.max();
    sv.iter().all(|&s| s > 1e-9 * max)
}

/// The rank of the rows of the dense `R` whose contacts are reported solid, and their count:
/// the certificate's active set recomputed from the geometry (relative singular-value cut
/// `1e-9`).
pub fn solid_rows_rank(outcome: &Outcome) -> (usize, usize) {
    let dense = dense(outcome);
    let states = states_of(&outcome.report);
    let rows: Vec<usize> = (0..dense.edge.len())
        .filter(|&row| states[dense.edge[row]] == State::Solid)
        .collect();
    if rows.is_empty() {
        return (0, 0);
    }
    let solid = dense.r.select_rows(rows.iter());
    let sv = solid.singular_values();
    let max = sv.max();
    let rank = sv.iter().filter(|&&s| s > 1e-9 * max).count();
    (rank, rows.len())
}

/// Runs the `granet` binary with `args` (tests built with the `cli` feature).
#[cfg(feature = "cli")]
pub fn granet(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_granet"))
        .args(args)
        .output()
        .expect("the granet binary runs")
}
