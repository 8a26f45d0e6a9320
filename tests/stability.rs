//! Hard cases stay numerically stable: scales, degeneracies and sizes.
//!
//! Every case goes through [`check_case`], which asserts
//! - the status (`optimal`, or the right error for bad input);
//! - the KKT residuals, both granet's own (`solver.kkt`) and the ones recomputed in
//!   `tests/common` from the reported displacements and reactions alone;
//! - that a perturbation of every input (centres, radii, wall motions, centres of rotation, `d`,
//!   `δ`) by 1e-12 relative changes no contact state, except contacts that one of the two runs
//!   reports `undecided` (the margins of those are printed);
//! - that the certified route, where it verifies its certificate, never contradicts a decided
//!   interior-point state;
//! - the invariances of the core issue: a rigid motion plus a change of unit (every length and
//!   `d` times `k`) multiplies `u` and `θ` by `k` (after rotating back) and keeps the states.
//!
//! The slow cases (N = 10⁵, the full d × length-scale sweep) are `#[ignore]`d:
//! `cargo test --release --all-features --test stability -- --ignored` (docs/stability.md has
//! the running time).

use granet::solver::Status;
use granet::State;
mod common;

use common::*;
use granet::scene::{ContactRule, Delta, Generator};
use granet::{Error, Outcome, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Relative size of the input perturbation.
const PERTURBATION: f64 = 1e-12;

/// Agreement asked of `u` and `θ` between transformed runs, in wall-motion scales.
const AGREE: f64 = 1e-6;

/// What a case is expected to give.
#[derive(Clone, Copy)]
struct Expect {
    /// The bound on every KKT residual (granet's and the recomputed ones).
    kkt: f64,
    /// Run the certified route as a referee.
    referee: bool,
    /// Check the rigid-motion-and-unit invariance.
    invariance: bool,
    /// The certified route must verify its certificate (false where it is known not to).
    verifies: bool,
}

impl Default for Expect {
    fn default() -> Self {
        Expect {
            kkt: 1e-7,
            referee: true,
            invariance: true,
            verifies: true,
        }
    }
}

/// The default shear box, `nx` by `ny`, made explicit (particle list, explicit edges, δ list)
/// so that perturbed and transformed copies keep the contact graph; solver tolerance 1e-10.
fn explicit_box(nx: usize, ny: usize) -> Scene {
    let mut scene = to_explicit(&small_box(nx, ny));
    scene.solve.tolerance = 1e-10;
    scene
}

/// A hex box with the given generator parameters and the default walls, made explicit.
fn hex_box(nx: usize, ny: usize, jitter: f64, polydispersity: f64, seed: u64) -> Scene {
    explicit_box_of(&small_box_variant(nx, ny, seed, jitter, polydispersity))
}

fn explicit_box_of(scene: &Scene) -> Scene {
    let mut s = to_explicit(scene);
    s.solve.tolerance = 1e-10;
    s
}

fn particles_mut(scene: &mut Scene) -> &mut Vec<[f64; 3]> {
    scene
        .packing
        .particles
        .as_mut()
        .expect("explicit particles")
}

/// Every input multiplied by `1 + rel ξ`, `ξ` uniform in [-1, 1] (δ clamped to [1/2, 1]).
fn perturb(scene: &Scene, rel: f64, seed: u64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut f = move || 1.0 + rel * (2.0 * rng.random::<f64>() - 1.0);
    let mut s = scene.clone();
    for p in particles_mut(&mut s) {
        for x in p.iter_mut() {
            *x *= f();
        }
    }
    for g in &mut s.groups {
        g.translate = [g.translate[0] * f(), g.translate[1] * f()];
        g.rotate *= f();
        if let Some(a) = g.about {
            g.about = Some([a[0] * f(), a[1] * f()]);
        }
    }
    s.model.d *= f();
    if let Delta::List(list) = &mut s.model.delta {
        for x in list.iter_mut() {
            *x = (*x * f()).clamp(0.5, 1.0);
        }
    }
    s
}

fn rot(phi: f64, v: [f64; 2]) -> [f64; 2] {
    let (c, s) = (phi.cos(), phi.sin());
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// Rotates by `phi`, then translates by `v` times the mean radius (so in units of the scene),
/// then multiplies every length and `d` by `k`.
fn transform(scene: &Scene, phi: f64, v: [f64; 2], k: f64) -> Scene {
    let mut s = scene.clone();
    let list = scene
        .packing
        .particles
        .as_ref()
        .expect("explicit particles");
    let unit = list.iter().map(|p| p[2]).sum::<f64>() / list.len() as f64;
    let v = [v[0] * unit, v[1] * unit];
    let map = |p: [f64; 2]| {
        let [x, y] = rot(phi, p);
        [(x + v[0]) * k, (y + v[1]) * k]
    };
    for p in particles_mut(&mut s) {
        let [x, y] = map([p[0], p[1]]);
        *p = [x, y, p[2] * k];
    }
    for g in &mut s.groups {
        g.about = Some(map(g.about.expect("explicit about")));
        let [x, y] = rot(phi, g.translate);
        g.translate = [x * k, y * k];
    }
    s.model.d *= k;
    s
}

/// Relabels particle `i` as `n - 1 - i`: particles, groups, edges (given in scrambled order)
/// and the δ list (in the new canonical order).
fn reverse_labels(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    let old = scene
        .packing
        .particles
        .as_ref()
        .expect("explicit particles");
    let n = old.len();
    let perm = |i: usize| n - 1 - i;
    s.packing.particles = Some(old.iter().rev().copied().collect());
    for g in &mut s.groups {
        for id in g.particles.as_mut().expect("explicit groups") {
            *id = perm(*id);
        }
    }
    let edges = scene.contacts.edges.clone().expect("explicit edges");
    // A constant δ needs no reordering; a list follows its edges.
    let delta: Vec<f64> = match &scene.model.delta {
        Delta::List(list) => list.clone(),
        Delta::Constant(v) => vec![*v; edges.len()],
        other => panic!("relabelling needs a δ list or a constant, not {other:?}"),
    };
    let mut mapped: Vec<([usize; 2], f64)> = edges
        .iter()
        .zip(&delta)
        .map(|(&[i, j], &x)| ([perm(i).min(perm(j)), perm(i).max(perm(j))], x))
        .collect();
    s.contacts.edges = Some(mapped.iter().map(|m| [m.0[1], m.0[0]]).collect());
    mapped.sort_by_key(|m| m.0);
    if let Delta::List(_) = scene.model.delta {
        s.model.delta = Delta::List(mapped.iter().map(|m| m.1).collect());
    }
    s
}

/// The relabelled run against the base: `u` and every contact's elongation and state, matched
/// by the pair it joins.
fn assert_relabelled(base: &Outcome, other: &Outcome, what: &str) {
    let n = base.built.packing.len();
    let s = u_of(&base.report)
        .iter()
        .fold(wall_scale(base), |m, u| m.max(u[0].abs()).max(u[1].abs()));
    let u1 = u_of(&other.report);
    let back: Vec<[f64; 2]> = (0..n).map(|i| u1[n - 1 - i]).collect();
    let du = max_diff2(&u_of(&base.report), &back);
    assert!(du <= AGREE * s, "{what}: u differs by {du:e}");
    let by_pair: std::collections::HashMap<(usize, usize), &granet::output::Contact> =
        contacts(other).iter().map(|c| ((c.i, c.j), c)).collect();
    for c in contacts(base) {
        let (a, b) = (n - 1 - c.j, n - 1 - c.i);
        let o = by_pair[&(a, b)];
        assert!(
            (o.elongation - c.elongation).abs() <= AGREE * s,
            "{what}: contact ({}, {}) elongation {} vs {}",
            c.i,
            c.j,
            c.elongation,
            o.elongation
        );
        let clash = (c.state == State::Solid && o.state == State::Broken)
            || (c.state == State::Broken && o.state == State::Solid);
        assert!(
            !clash,
            "{what}: contact ({}, {}) {} vs {}",
            c.i, c.j, c.state, o.state
        );
    }
}

fn contacts(out: &Outcome) -> &[granet::output::Contact] {
    out.report.contacts.as_deref().expect("contacts")
}

/// Asserts that no contact changed between solid and broken; a change involving `undecided`
/// is allowed and printed with both margins. Returns the number of changed contacts.
fn assert_stable(base: &Outcome, other: &Outcome, what: &str) -> usize {
    let (a, b) = (contacts(base), contacts(other));
    assert_eq!(a.len(), b.len(), "{what}: contact counts differ");
    let mut changed = 0;
    for (e, (x, y)) in a.iter().zip(b).enumerate() {
        if x.state != y.state {
            changed += 1;
            assert!(
                x.state == State::Undecided || y.state == State::Undecided,
                "{what}: contact {e} ({}, {}) is {} (margin {:.2}) and {} (margin {:.2}) \
                 without either run calling it undecided",
                x.i,
                x.j,
                x.state,
                x.margin,
                y.state,
                y.margin
            );
            // The report's undecided contact must be one its own rule leaves open: a margin
            // inside (-1, 1) decades, or a gap below 10√τ wall scales.
            let (und, run) = if x.state == State::Undecided {
                (x, base)
            } else {
                (y, other)
            };
            let solver = run.report.solver.as_ref().unwrap();
            let gap = und.elongation / solver.length_scale;
            assert!(
                und.margin.abs() < 1.0 || gap < 10.0 * solver.tolerance.sqrt(),
                "{what}: contact {e} undecided with margin {} and gap {gap:e}",
                und.margin
            );
            eprintln!(
                "{what}: contact {e} ({}, {}) {} (margin {:.2}) -> {} (margin {:.2})",
                x.i, x.j, x.state, x.margin, y.state, y.margin
            );
        }
    }
    changed
}

/// Runs the certified route; when its certificate verifies, asserts that every decided state of the
/// interior-point run agrees with it. Returns whether it verified.
fn referee(scene: &Scene, base: &Outcome, what: &str) -> bool {
    let mut exact = scene.clone();
    exact.solve.exact = true;
    let out = solve(&exact);
    if out.report.status != Status::Optimal {
        return false;
    }
    let certificate = &out.report.solver.as_ref().unwrap().certificate;
    if !certificate.verified {
        eprintln!("{what}: the certified route did not verify: {certificate:?}");
        return false;
    }
    assert_kkt(&out, 1e-9);
    for (e, (x, y)) in contacts(base).iter().zip(contacts(&out)).enumerate() {
        assert!(
            matches!(y.state, State::Solid | State::Broken | State::InGroup),
            "{what}: a verified certificate left contact {e} {}",
            y.state
        );
        assert!(
            x.state == State::Undecided || x.state == y.state,
            "{what}: contact {e} ({}, {}) is {} (margin {:.2}) but the verified certificate says {}",
            x.i,
            x.j,
            x.state,
            x.margin,
            y.state
        );
    }
    true
}

/// `u`, `θ` and the states of `other` (the scene transformed by `(phi, v, k)`) against `base`.
fn assert_transformed(base: &Outcome, other: &Outcome, phi: f64, k: f64, what: &str) {
    // Relative to the wall-motion scale, or to u itself where a near-mechanism makes it larger.
    let s = u_of(&base.report)
        .iter()
        .fold(wall_scale(base), |m, u| m.max(u[0].abs()).max(u[1].abs()));
    let back: Vec<[f64; 2]> = u_of(&other.report)
        .into_iter()
        .map(|u| rot(-phi, [u[0] / k, u[1] / k]))
        .collect();
    let du = max_diff2(&u_of(&base.report), &back);
    eprintln!("{what}: u agrees to {:.1e} of the wall scale", du / s);
    assert!(du <= AGREE * s, "{what}: u differs by {du:e} (scale {s:e})");
    let t0: Vec<f64> = contacts(base).iter().map(|c| c.elongation).collect();
    let t1: Vec<f64> = contacts(other).iter().map(|c| c.elongation / k).collect();
    let dt = max_diff(&t0, &t1);
    assert!(dt <= AGREE * s, "{what}: θ differs by {dt:e} (scale {s:e})");
    assert_stable(base, other, what);
}

/// The checks every case goes through; returns the base run.
fn check_case(what: &str, scene: &Scene, expect: Expect) -> Outcome {
    if let Ok(dir) = std::env::var("GRANET_STABILITY_DUMP") {
        let name: String = what
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        std::fs::write(format!("{dir}/{name}.toml"), scene.to_toml_string()).expect("dump");
    }
    let base = solve(scene);
    eprintln!(
        "{what}: solver {}",
        base.report.solver.as_ref().unwrap().status
    );
    assert_kkt(&base, expect.kkt);
    let states = base.report.states.unwrap();
    eprintln!(
        "{what}: {} solid, {} broken, {} undecided of {}; kkt {:?}",
        states.solid,
        states.broken,
        states.undecided,
        base.report.edges,
        base.report.solver.as_ref().unwrap().kkt
    );
    for seed in [1, 2] {
        let other = solve(&perturb(scene, PERTURBATION, seed));
        eprintln!(
            "{what}, perturbed (seed {seed}): {} {:?}",
            other.report.solver.as_ref().unwrap().status,
            other.report.solver.as_ref().unwrap().kkt
        );
        assert_kkt(&other, expect.kkt);
        assert_stable(&base, &other, &format!("{what}, perturbed (seed {seed})"));
    }
    if expect.referee {
        let verified = referee(scene, &base, what);
        assert!(
            verified || !expect.verifies,
            "{what}: the certified route did not verify"
        );
    }
    if expect.invariance {
        for (phi, v, k) in [(0.7, [3.0, -2.0], 1e3), (-2.1, [-0.25, 40.0], 1e-3)] {
            let other = solve(&transform(scene, phi, v, k));
            eprintln!(
                "{what}, transformed ({phi}, {k:e}): {} {:?}",
                other.report.solver.as_ref().unwrap().status,
                other.report.solver.as_ref().unwrap().kkt
            );
            assert_kkt(&other, expect.kkt);
            assert_transformed(
                &base,
                &other,
                phi,
                k,
                &format!("{what}, rotated by {phi}, translated, scaled by {k:e}"),
            );
        }
        let other = solve(&reverse_labels(scene));
        assert_kkt(&other, expect.kkt);
        assert_relabelled(&base, &other, &format!("{what}, relabelled"));
    }
    base
}

/// Multiplies every wall translation by `k`.
fn scale_walls(scene: &Scene, k: f64) -> Scene {
    let mut s = scene.clone();
    for g in &mut s.groups {
        g.translate = [g.translate[0] * k, g.translate[1] * k];
        g.rotate *= k;
    }
    s
}

#[test]
fn d_from_1e_minus_3_to_1e12() {
    let scene = explicit_box(8, 8);
    for d in [1e-3, 1.0, 1e4, 1e8, 1e12] {
        let mut s = scene.clone();
        s.model.d = d;
        // The certified route verifies every d here, κ = s/d ≈ 70 at d = 1e-3 included.
        check_case(&format!("d = {d:e}"), &s, Expect::default());
    }
}

/// d far outside the physical range: as d → 0 the answer tends to the one without pre-stress,
/// as d → ∞ to the LP limit; both ends must solve, in few iterations, with a finite energy
/// (d = 1e-30 was declared infeasible before the objective was divided by max(1, s/d), d =
/// 5e-324 gave κ = NaN, and the energy was NaN beyond d ≈ 1e154).
#[test]
fn d_at_the_extremes() {
    let scene = explicit_box(8, 8);
    let run_d = |d: f64| {
        let mut s = scene.clone();
        s.model.d = d;
        let out = solve(&s);
        assert_kkt(&out, 1e-7);
        let solver = out.report.solver.as_ref().unwrap();
        assert!(
            solver.iterations <= 100,
            "d = {d:e}: {} iterations",
            solver.iterations
        );
        // Q = 1/2 d⁻³ Σ (θ - dδ)² is representable over this whole range of d.
        let q = out.report.energy.unwrap();
        assert!(q.is_finite() && q > 0.0, "d = {d:e}: energy {q:e}");
        out
    };
    let mut without = scene.clone();
    without.effects.prestress = false;
    let without = solve(&without);
    assert_kkt(&without, 1e-7);
    // The smallest positive double: s/d overflows, the scaling must not.
    let mut tiniest = scene.clone();
    tiniest.model.d = 5e-324;
    let out = solve(&tiniest);
    assert_kkt(&out, 1e-7);
    assert_transformed(&without, &out, 0.0, 1.0, "d = 5e-324 against no pre-stress");
    for d in [1e-30, 1e-15] {
        let out = run_d(d);
        assert_transformed(
            &without,
            &out,
            0.0,
            1.0,
            &format!("d = {d:e} against no pre-stress"),
        );
    }
    let big = run_d(1e20);
    for d in [1e50, 1e300] {
        assert_transformed(
            &big,
            &run_d(d),
            0.0,
            1.0,
            &format!("d = {d:e} against 1e20"),
        );
    }
    check_case(
        "d = 1e-30",
        &{
            let mut s = scene.clone();
            s.model.d = 1e-30;
            s
        },
        Expect::default(),
    );
}

/// Every length (x, r, c, x*, and d with them) times 1e-9 and 1e9: u and θ scale, the states
/// are equal.
#[test]
fn every_length_times_1e_minus_9_and_1e9() {
    let scene = explicit_box(8, 8);
    let base = solve(&scene);
    for k in [1e-9, 1e9] {
        let scaled = transform(&scene, 0.0, [0.0, 0.0], k);
        let what = format!("lengths times {k:e}");
        let out = check_case(&what, &scaled, Expect::default());
        assert_transformed(&base, &out, 0.0, k, &what);
        assert_eq!(states_of(&base.report), states_of(&out.report), "{what}");
    }
}

/// Wall motions of 1e-10 of a spacing. With `d` scaled alike the answer is the default one
/// times the factor (the model is linear in (walls, d) jointly).
#[test]
fn wall_motions_of_1e_minus_10_of_a_spacing() {
    let scene = explicit_box(8, 8);
    // The top wall of the default box moves by (0.05, 0.05); the spacing is 1.
    let k = 1e-10 / 0.05;
    let tiny = scale_walls(&scene, k);
    check_case(
        "walls at 1e-10 of a spacing, d = 1e4",
        &tiny,
        Expect::default(),
    );
    let mut joint = tiny.clone();
    joint.model.d *= k;
    let out = check_case("walls at 1e-10, d scaled alike", &joint, Expect::default());
    let base = solve(&scene);
    let s = wall_scale(&base);
    let du = max_diff2(
        &u_of(&base.report),
        &u_of(&out.report)
            .into_iter()
            .map(|u| [u[0] / k, u[1] / k])
            .collect::<Vec<_>>(),
    );
    assert!(
        du <= AGREE * s,
        "walls and d times {k:e}: u differs by {du:e}"
    );
    assert_stable(&base, &out, "walls and d scaled");
}

/// Zero wall motion, exactly: no interior motion keeps every contact from shortening except
/// none, so u = 0 and every contact is solid (stuck).
#[test]
fn zero_wall_motion() {
    let scene = scale_walls(&explicit_box(8, 8), 0.0);
    let out = check_case(
        "zero wall motion",
        &scene,
        Expect {
            // u = 0 is a fixed point of every rigid motion and every unit.
            invariance: true,
            ..Expect::default()
        },
    );
    let r = out.built.packing.mean_radius();
    for (i, u) in u_of(&out.report).iter().enumerate() {
        assert!(
            u[0].abs().max(u[1].abs()) <= 1e-8 * r,
            "particle {i}: u = {u:?}"
        );
    }
    for c in contacts(&out).iter().filter(|c| c.state != State::InGroup) {
        assert_eq!(c.state, State::Solid, "contact ({}, {})", c.i, c.j);
        assert_eq!(c.motion, Some(granet::unstable::analysis::Motion::Stuck));
    }
    assert_eq!(out.report.solver.as_ref().unwrap().length_scale, r);
}

/// Every group translated by the same c: u = c everywhere, every contact between two groups or
/// with an interior end solid and stuck.
#[test]
fn every_group_translated_by_the_same_c() {
    let mut scene = explicit_box(8, 8);
    let c = [0.031, -0.017];
    for g in &mut scene.groups {
        g.translate = c;
        g.rotate = 0.0;
    }
    let out = check_case("u = c everywhere", &scene, Expect::default());
    let norm = c[0].hypot(c[1]);
    for (i, u) in u_of(&out.report).iter().enumerate() {
        let err = (u[0] - c[0]).abs().max((u[1] - c[1]).abs());
        assert!(err <= 1e-8 * norm, "particle {i}: u = {u:?}, c = {c:?}");
    }
    for cnt in contacts(&out).iter().filter(|c| c.state != State::InGroup) {
        assert_eq!(cnt.state, State::Solid, "contact ({}, {})", cnt.i, cnt.j);
        assert_eq!(cnt.motion, Some(granet::unstable::analysis::Motion::Stuck));
    }
}

/// Every group turned by the same infinitesimal rotation about the same point: u is that rigid
/// motion everywhere, every contact solid and sheared. Edges inside one group have `a_e = 0`
/// exactly; edges between groups shortened by rounding only are accepted (and reported).
#[test]
fn every_group_rotated_alike() {
    for (alpha, about) in [(1e-3, [3.0, 2.0]), (1e-6, [1e5, -1e5])] {
        let mut scene = explicit_box(8, 8);
        for g in &mut scene.groups {
            g.translate = [0.0, 0.0];
            g.rotate = alpha;
            g.about = Some(about);
        }
        let what = format!("rigid rotation {alpha:e} about {about:?}");
        let out = check_case(&what, &scene, Expect::default());
        for c in contacts(&out).iter().filter(|c| c.state != State::InGroup) {
            assert_eq!(c.state, State::Solid, "{what}: contact ({}, {})", c.i, c.j);
        }
        let centres = &out.built.packing.centres;
        for (i, u) in u_of(&out.report).iter().enumerate() {
            // u = α K (x - x*), K = [[0, 1], [-1, 0]].
            let want = [
                alpha * (centres[i].y - about[1]),
                -alpha * (centres[i].x - about[0]),
            ];
            let err = (u[0] - want[0]).abs().max((u[1] - want[1]).abs());
            assert!(
                err <= 1e-8 * wall_scale(&out),
                "{what}: particle {i}: {u:?} vs {want:?}"
            );
        }
        // No warning names an edge inside one group.
        let b = &out.built.boundary;
        for &[i, j] in out.built.graph.edges() {
            if b.group_of[i].is_some() && b.group_of[i] == b.group_of[j] {
                for w in &out.report.warnings {
                    assert!(!w.contains(&format!("({i}, {j}) by")), "{what}: {w}");
                }
            }
        }
    }
}

/// Uniform δ on a perfect lattice: `v_i = 0` at every interior vertex, so the generic
/// pre-stress hypothesis of Theorem 5.1 is reported false; the solve is still fine.
#[test]
fn uniform_delta_on_a_perfect_lattice() {
    let mut scene = hex_box(8, 8, 0.0, 0.0, 0);
    scene.model.delta = Delta::Constant(0.75);
    // The walls leave no strictly feasible point here (some contacts are at θ = 0 for every
    // admissible motion), so the optimal multipliers are unbounded along a self-stress: on the
    // rotated copies granet's interior point diverges and `auto` falls back to clarabel. The
    // invariance check compares one solver with itself, so this case asks for clarabel.
    scene.solve.solver = granet::scene::Solver::Clarabel;
    scene.solve.exact = false;
    scene.outputs.hypotheses = true;
    let out = check_case("uniform δ, perfect lattice", &scene, Expect::default());
    let h = out.report.hypotheses.as_ref().unwrap();
    assert_eq!(
        h["generic_prestress"].holds,
        Some(false),
        "{}",
        h["generic_prestress"].detail
    );
    let theorem = out.report.theorem.as_ref().unwrap();
    eprintln!(
        "perfect lattice: theorem holds {:?}, {} violations, {} undecided",
        theorem.holds,
        theorem.violations.len(),
        theorem.undecided.len()
    );
    // Without its generic-pre-stress hypothesis the conclusion fails here: interior disks
    // left with collinear solid contacts only (along the lattice rows).
    assert_eq!(theorem.holds, Some(false));
    assert!(!theorem.violations.is_empty());
}

/// Moves interior particle `p` onto the line through two of its neighbours `l` and `r`, offset
/// by `offset` times their distance to one side: the contacts p–l and p–r become nearly
/// collinear (the angle between the lines is about `4 offset` for p at the midpoint).
fn squeeze_onto_line(scene: &mut Scene, p: usize, l: usize, r: usize, offset: f64) -> f64 {
    let pts = particles_mut(scene);
    let (a, b) = ([pts[l][0], pts[l][1]], [pts[r][0], pts[r][1]]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    let n = [-dy / len, dx / len];
    let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    pts[p][0] = mid[0] + offset * len * n[0];
    pts[p][1] = mid[1] + offset * len * n[1];
    // The angle between the directions p→l and r→p.
    let (u, v) = (
        [pts[p][0] - a[0], pts[p][1] - a[1]],
        [b[0] - pts[p][0], b[1] - pts[p][1]],
    );
    let cross = u[0] * v[1] - u[1] * v[0];
    (cross / (u[0].hypot(u[1]) * v[0].hypot(v[1]))).asin().abs()
}

/// Near-collinear contacts: an interior disk of the 8 × 8 box on the line of its left and right
/// neighbours (the same row, not adjacent to each other), the angle down to 1e-8 rad.
#[test]
fn near_collinear_contacts() {
    let base = hex_box(8, 8, 0.05, 0.0, 0);
    // Row 3, column 3: neighbours 26 and 28 in the same row (ids row * 8 + column).
    let (p, l, r) = (27, 26, 28);
    for offset in [1e-3, 1e-5, 1e-7, 1e-9 / 4.0] {
        let mut scene = base.clone();
        let angle = squeeze_onto_line(&mut scene, p, l, r, offset);
        let edges = scene.contacts.edges.clone().unwrap();
        assert!(edges.contains(&[l, p]) && edges.contains(&[p, r]));
        let out = check_case(
            &format!("near-collinear, angle {angle:.1e} rad"),
            &scene,
            Expect::default(),
        );
        let theorem = out.report.theorem.as_ref().unwrap();
        assert!(
            !theorem.violations.contains(&p),
            "angle {angle:e}: particle {p} reported violating although its contacts are \
             not collinear at the tolerance {}",
            theorem.collinearity_tolerance
        );
    }
}

/// Sliver triangles: an interior disk moved to within `h` of the edge joining two adjacent
/// neighbours (a triangle of height `h` on a unit base), `h` down to 1e-7.
#[test]
fn sliver_triangles() {
    let base = hex_box(8, 8, 0.05, 0.0, 0);
    // Particle 27 (row 3, column 3) and its neighbours 35, 36 in row 4 (odd rows shifted
    // right), adjacent to each other.
    let (p, l, r) = (27, 36, 35);
    for h in [1e-2, 1e-4, 1e-7] {
        let mut scene = base.clone();
        let edges = scene.contacts.edges.clone().unwrap();
        assert!(edges.contains(&[p, l]) && edges.contains(&[p, r]) && edges.contains(&[r, l]));
        squeeze_onto_line(&mut scene, p, l, r, h);
        // At h = 1e-7 the sliver disk has a near-mechanism (u ≈ 8e4 wall scales) and its two
        // nearly collinear contacts carry λ̃ ~ 1/h: computing Rᵀλ̃ alone rounds at ~1e-9 of
        // its terms, and the best answers (clarabel's; granet's interior point stalls there and
        // `auto` falls back) have stationarity residuals 1e-8 to 2e-7 relative to
        // `max(1, |Rᵀκθ̃|, |Rᵀδ̃|, |Rᵀλ̃|)`. (Measured relative to |λ̃|∞, as the residuals
        // once were, an active-set solve "verified" an answer here that differed from clarabel's at
        // one contact; relative to the data it does not verify, and neither answer is
        // certified.) So the bound is 1e-6 at h = 1e-7 and the referee is not asked there.
        check_case(
            &format!("sliver, height {h:e}"),
            &scene,
            Expect {
                referee: h > 1e-6,
                kkt: if h > 1e-6 { 1e-7 } else { 1e-6 },
                ..Expect::default()
            },
        );
    }
}

/// The sliver of height 1e-7 on the certified route: the returned answer is the best the route found,
/// with residuals at the sliver's rounding level; a verified certificate decides every
/// contact, an unverified one says why and by how much it missed.
#[test]
fn sliver_certified_route_reports_what_it_verified() {
    let mut scene = hex_box(8, 8, 0.05, 0.0, 0);
    squeeze_onto_line(&mut scene, 27, 36, 35, 1e-7);
    scene.solve.exact = true;
    let out = solve(&scene);
    assert_eq!(out.report.status, Status::Optimal);
    assert_kkt(&out, 1e-6);
    let certificate = &out.report.solver.as_ref().unwrap().certificate;
    if certificate.verified {
        assert!(states_of(&out.report)
            .iter()
            .all(|&s| matches!(s, State::Solid | State::Broken | State::InGroup)));
    } else {
        assert!(certificate.reason.is_some(), "{certificate:?}");
        assert!(
            certificate.epsilon > certificate.tolerance,
            "{certificate:?}"
        );
    }
}

/// The same sliver in two load steps: the second step starts from the first one's answer;
/// verified, every contact is decided; not verified, the certificate says why, and the step's
/// phases show the interior point ran once after the warm projection.
#[test]
fn sliver_in_load_steps_runs_the_cold_route_once_per_step() {
    let mut scene = hex_box(8, 8, 0.05, 0.0, 0);
    squeeze_onto_line(&mut scene, 27, 36, 35, 1e-7);
    scene.solve.exact = true;
    scene.effects.steps = 2;
    let out = solve(&scene);
    assert_eq!(out.report.status, Status::Optimal);
    assert_kkt(&out, 1e-6);
    let certificate = &out.report.solver.as_ref().unwrap().certificate;
    if certificate.verified {
        assert_verified_and_decided(&out, "sliver in two load steps");
    } else {
        assert!(certificate.reason.is_some(), "{certificate:?}");
        let phases = &out.report.solver.as_ref().unwrap().phases;
        let cold_starts = phases
            .iter()
            .filter(|p| p.kind == granet::solver::PhaseKind::InteriorPoint)
            .count();
        assert!(cold_starts >= 1, "{phases:?}");
    }
}

/// Radius ratios 1:1000: radii only enter the scale fallback, A3, the touching rule and the
/// new-contact check, all of which must stay finite and consistent.
#[test]
fn radius_ratios_1_to_1000() {
    // Log-uniform radii over three decades, the extremes included.
    let mut scene = hex_box(8, 8, 0.05, 0.0, 4);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for (i, p) in particles_mut(&mut scene).iter_mut().enumerate() {
        p[2] = 0.5
            * match i {
                0 => 1.0,
                1 => 1e-3,
                _ => 10f64.powf(-3.0 * rng.random::<f64>()),
            };
    }
    scene.outputs.hypotheses = true;
    let radii: Vec<f64> = scene
        .packing
        .particles
        .as_ref()
        .unwrap()
        .iter()
        .map(|p| p[2])
        .collect();
    let ratio = radii.iter().copied().fold(0.0, f64::max)
        / radii.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((ratio - 1000.0).abs() < 1e-6, "ratio {ratio}");
    check_case(
        &format!("radius ratio {ratio:.0}"),
        &scene,
        Expect::default(),
    );
    // Alternating radii 1 and 1e-3, at rest: the length scale is the mean radius.
    let mut alternating = hex_box(8, 8, 0.05, 0.0, 4);
    for (i, p) in particles_mut(&mut alternating).iter_mut().enumerate() {
        p[2] = if i % 2 == 0 { 1.0 } else { 1e-3 };
    }
    alternating.outputs.hypotheses = true;
    check_case("radii 1 and 1e-3", &alternating, Expect::default());
    let at_rest = scale_walls(&alternating, 0.0);
    let out = check_case("radii 1 and 1e-3, at rest", &at_rest, Expect::default());
    assert!((out.report.solver.as_ref().unwrap().length_scale - 0.5005).abs() < 1e-12);
}

/// Jitter up to 0.2 of a spacing, Delaunay contacts.
#[test]
fn jitter_up_to_a_fifth_of_a_spacing() {
    for (jitter, seed) in [(0.1, 1), (0.2, 2), (0.2, 3), (0.2, 5)] {
        let mut generated = small_box(8, 8);
        if let Some(Generator::Hex {
            jitter: j,
            seed: s,
            polydispersity: p,
            ..
        }) = &mut generated.packing.generator
        {
            (*j, *s, *p) = (jitter, seed, 0.1);
        }
        // With this much jitter the rigid walls of the default box can shorten a corner
        // contact between two walls: the right answer is then the error naming it.
        if let Err(e) = granet::Built::new(&generated) {
            let Error::Interpenetration { edges, .. } = &e else {
                panic!("jitter {jitter}, seed {seed}: {e}");
            };
            for &(i, j, a) in edges {
                assert!(a < -1e-6, "({i}, {j}) shortened by only {a:e}");
                assert!(e.to_string().contains(&format!("({i}, {j})")), "{e}");
            }
            eprintln!("jitter {jitter}, seed {seed}: {e}");
            continue;
        }
        let scene = explicit_box_of(&generated);
        check_case(
            &format!("jitter {jitter}, seed {seed}"),
            &scene,
            Expect::default(),
        );
    }
}

/// The hex ring (disk 0 inside six wall disks, one group each), with ring disk 2 moved so that
/// the walls shorten ring edge (1, 2) by `shortening` times the wall-motion scale, and ring
/// disk 5 moved away by the full scale.
fn ring_shortened(shortening: f64) -> Scene {
    let p = hex_ring_particles();
    let q = {
        let (dx, dy) = (p[2][0] - p[1][0], p[2][1] - p[1][1]);
        let l = dx.hypot(dy);
        [dx / l, dy / l]
    };
    // -q⊥ keeps edge (2, 3) long; -shortening q shortens (1, 2).
    let g2 = [q[1] - shortening * q[0], -q[0] - shortening * q[1]];
    let mut groups = Vec::new();
    for i in 1..=6 {
        let c = match i {
            2 => g2,
            _ => [0.0, 0.0],
        };
        groups.push(translated(&format!("b{i}"), vec![i], c));
    }
    explicit_scene(p, hex_ring_edges(), groups, 1.0, Delta::Constant(0.75))
}

/// Walls that shorten a boundary edge by 1e-15 relative: the boundary-feasibility tolerance
/// accepts it as zero and the result says so; 1e-9 relative is rejected, naming the edge.
#[test]
fn walls_shortening_a_boundary_edge_by_1e_minus_15() {
    let scene = ring_shortened(1e-15);
    let out = check_case("ring edge shortened by 1e-15", &scene, Expect::default());
    let warnings = &out.report.warnings;
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("boundary feasibility tolerance") && warnings[0].contains("(1, 2)"),
        "{warnings:?}"
    );
    let json = out.report.to_json();
    assert!(json.contains("\"warnings\""));
    let edge = contacts(&out)
        .iter()
        .find(|c| (c.i, c.j) == (1, 2))
        .unwrap();
    assert!(
        edge.elongation < 0.0 && edge.elongation > -1e-14,
        "{edge:?}"
    );
    assert_eq!(edge.state, State::Solid, "{edge:?}");
    assert!(edge.margin < 0.0);
    // Exactly at rest on that edge: no warning.
    let clean = solve(&ring_shortened(0.0));
    assert!(
        clean.report.warnings.is_empty(),
        "{:?}",
        clean.report.warnings
    );
    // 1e-9 of the wall motion is no rounding: bad input naming the edge.
    for rel in [1e-9, 1e-6] {
        match granet::run(&ring_shortened(rel)) {
            Err(e @ Error::Interpenetration { .. }) => {
                let message = e.to_string();
                assert!(message.contains("(1, 2)"), "{message}");
                assert!(e.is_bad_input());
            }
            other => {
                panic!("shortening {rel:e}: expected an interpenetration error, got {other:?}")
            }
        }
    }
    // The same decision after a change of unit and a rigid motion of the plane.
    for (phi, v, k) in [(0.3, [2.0, -2.0], 1e9), (2.0, [0.5, 0.5], 1e-9)] {
        // Rounding of the moved scene decides the sign of a 1e-15 shortening, and so whether
        // there is a warning; never whether the scene is accepted or the edge is solid.
        let moved = solve(&transform(&scene, phi, v, k));
        assert!(moved.report.warnings.len() <= 1);
        let edge = contacts(&moved)
            .iter()
            .find(|c| (c.i, c.j) == (1, 2))
            .unwrap();
        assert_eq!(edge.state, State::Solid, "{edge:?}");
        assert!(granet::run(&transform(&ring_shortened(1e-9), phi, v, k)).is_err());
    }
    // A million edge lengths from the origin, 1e-12 relative of a centre is 1e-6 of an edge
    // length, and the direction of the edge only that precise: a 1e-9 shortening is then within
    // what the inputs determine, accepted as zero and reported.
    let far = transform(&ring_shortened(1e-9), 0.0, [2e6, 0.0], 1.0);
    let out = solve(&far);
    assert_eq!(out.report.warnings.len(), 1, "{:?}", out.report.warnings);
    assert!(granet::run(&transform(&ring_shortened(1e-4), 0.0, [2e6, 0.0], 1.0)).is_err());
}

/// Centres so close that the direction of their contact is rounding: bad input naming the
/// contact, never a panic or a meaningless state.
#[test]
fn nearly_coincident_centres_are_rejected() {
    let p = vec![
        [1e6, 0.0, 0.5],
        [1e6 + 1e-6, 0.0, 0.5],
        [1e6, 1.0, 0.5],
        [1e6 + 1.0, 1.0, 0.5],
    ];
    let scene = explicit_scene(
        p,
        vec![[0, 1], [0, 2], [1, 3], [2, 3], [1, 2]],
        vec![translated("wall", vec![2, 3], [0.0, 0.1])],
        1.0,
        Delta::Constant(0.75),
    );
    match granet::run(&scene) {
        Err(e @ Error::DegenerateEdge { .. }) => {
            assert!(e.to_string().contains("contact (0, 1)"), "{e}");
            assert!(e.is_bad_input());
        }
        other => panic!("expected a degenerate-edge error, got {other:?}"),
    }
}

/// N = 10⁵: the default shear box at 316 × 316.
#[test]
#[ignore = "slow: cargo test --release --all-features --test stability -- --ignored"]
fn n_1e5() {
    let mut scene = small_box(316, 316);
    scene.solve.tolerance = 1e-8;
    scene.contacts.rule = ContactRule::Delaunay;
    let out = solve(&scene);
    assert_kkt(&out, 1e-6);
    let states = out.report.states.unwrap();
    eprintln!(
        "N = 1e5: {} solid, {} broken, {} undecided of {}, kkt {:?}, stages {:?}",
        states.solid,
        states.broken,
        states.undecided,
        out.report.edges,
        out.report.solver.as_ref().unwrap().kkt,
        out.report.stages
    );
    let explicit = explicit_box_of(&scene);
    let mut perturbed = perturb(&explicit, PERTURBATION, 1);
    perturbed.solve.tolerance = 1e-8;
    let other = solve(&perturbed);
    assert_kkt(&other, 1e-6);
    let changed = assert_stable(&out, &other, "N = 1e5, perturbed");
    eprintln!("N = 1e5: {changed} contacts changed state under the perturbation (each undecided in one run)");
}

/// The full sweep: every d against every unit of length on a 12 × 12 box.
#[test]
#[ignore = "slow: cargo test --release --all-features --test stability -- --ignored"]
fn sweep_d_and_length_scale() {
    let scene = explicit_box(12, 12);
    let mut verified = 0;
    for d in [1e-3, 1.0, 1e4, 1e8, 1e12] {
        for k in [1e-9, 1e-3, 1.0, 1e3, 1e9] {
            let mut s = transform(&scene, 0.0, [0.0, 0.0], k);
            s.model.d = d * k;
            let what = format!("d = {d:e}, lengths times {k:e}");
            // The referee below runs the certified route; every one of the 25 must verify.
            let expect = Expect {
                referee: false,
                ..Expect::default()
            };
            let base = check_case(&what, &s, expect);
            if referee(&s, &base, &what) {
                verified += 1;
            }
        }
    }
    eprintln!("sweep: the certified route verified {verified} of 25");
    assert!(
        verified == 25,
        "the certified route verified only {verified} of 25"
    );
}

/// `granet stress`: the table, the JSON with the same counts, and a case's scene that
/// `granet run` replays.
#[cfg(feature = "cli")]
#[test]
fn stress_command_counts_and_replays() {
    use std::process::Command;
    let granet = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_granet"))
            .args(args)
            .output()
            .expect("the granet binary runs")
    };
    let out = granet(&["stress", "--cases", "8", "--seed", "5", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let counted = json["crashes"].as_u64().unwrap()
        + json["errors"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum::<u64>()
        + json["statuses"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum::<u64>();
    assert_eq!(counted, 8, "{json}");
    assert_eq!(json["crashes"], 0);
    let table = granet(&["stress", "--cases", "8", "--seed", "5"]);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("crashes (panics)") && text.contains("undecided contacts"),
        "{text}"
    );
    assert!(text.contains(&format!(
        "undecided contacts                 {} of",
        json["undecided_total"]
    )));
    let scene = granet(&["stress", "--seed", "5", "--scene", "3"]);
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("stress-5-3.toml");
    std::fs::write(&path, &scene.stdout).unwrap();
    let run = granet(&["run", path.to_str().unwrap(), "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).expect("result JSON");
    assert_eq!(report["name"], "stress-5-3");
}

/// The touching rule over a range of coordinates that its grid cannot index (extent / cell
/// beyond 2⁶³, here a lone disk far away): the right contacts, no overflow.
#[test]
fn touching_rule_with_extreme_extent() {
    let scene = granet::Scene::from_toml_str(
        r#"
        [packing]
        particles = [[0, 0, 1e-3], [2e-3, 0, 1e-3], [1e-3, 1.7e-3, 1e-3], [1e20, 0, 1e-3], [-1e20, 1e20, 1e-3]]
        [contacts]
        rule = "touching"
        tolerance = 1e-6
        [[groups]]
        particles = [0, 1, 3]
        translate = [0.0, 1e-4]
        "#,
    )
    .expect("a valid scene");
    let built = granet::Built::new(&scene).expect("the graph builds");
    assert_eq!(built.graph.edges(), &[[0, 1], [0, 2], [1, 2]]);
}

/// An `infeasible` status comes with clarabel's Farkas certificate, and granet checks it: on
/// the squeezed disk (walls closing in from both sides) it proves the constraint set empty, at
/// any unit of length; a vector that is no certificate is rejected.
#[test]
fn infeasible_verdicts_carry_a_checked_certificate() {
    use granet::unstable::checks::a1::{farkas_holds, farkas_residual};
    for k in [1e-9, 1.0, 1e9] {
        let mut scene = squeeze_scene(0.1);
        for p in scene.packing.particles.as_mut().unwrap() {
            for x in p.iter_mut() {
                *x *= k;
            }
        }
        for g in &mut scene.groups {
            g.translate = [g.translate[0] * k, g.translate[1] * k];
            g.about = g.about.map(|a| [a[0] * k, a[1] * k]);
        }
        scene.model.d *= k;
        let out = solve(&scene);
        assert_eq!(out.report.status, Status::Infeasible, "k = {k:e}");
        let (problem, solution) = (
            out.problem.as_ref().unwrap(),
            out.solution.as_ref().unwrap(),
        );
        assert!(
            farkas_holds(problem, &solution.lambda),
            "k = {k:e}: residual {:?}",
            farkas_residual(problem, &solution.lambda)
        );
    }
    let feasible = solve(&explicit_box(4, 4));
    let problem = feasible.problem.as_ref().unwrap();
    assert!(!farkas_holds(problem, &vec![1.0; problem.rows.len()]));
    assert!(farkas_residual(problem, &vec![0.0; problem.rows.len()]).is_none());
}
