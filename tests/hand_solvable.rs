//! Scenes whose minimizer is derived by hand (in each test's comment) and compared with
//! granet's displacements, elongations, states, reactions and energy.
//!
//! Conventions (docs/model.md): `t_e = (u_j - u_i) · q_e`, `Q = 1/2 d⁻³ Σ_e (t_e - d δ_e)²` over
//! every edge, KKT `Σ_{e ∋ i} (θ_e - d δ_e - λ_e) q_{i→j} = 0` at each interior vertex,
//! reaction `μ = d⁻³ λ`. The directions of the six spokes of the hex ring are
//! `q_k = (cos φ_k, sin φ_k)`, `φ_k = 60° (k - 1)`, so `Σ q_k = 0` and `Σ q_k q_kᵀ = 3 I`; the
//! three spokes of the triangle (90°, 210°, 330°) have `Σ q_k = 0`, `Σ q_k q_kᵀ = 3/2 I`.

use granet::solver::Status;
use granet::State;
mod common;

use common::*;
use granet::scene::Delta;
use granet::{Outcome, Scene};

/// What a test expects of a solved scene; `states` entries are `solid`, `broken` or `active`
/// (solid or undecided: a degenerate active contact, `θ = λ = 0`, that the interior-point
/// output may not decide, but that must never be called broken).
struct Expected {
    u: Vec<[f64; 2]>,
    theta: Vec<f64>,
    states: Vec<&'static str>,
    /// `μ_e` where the multiplier is unique, by edge id.
    reactions: Vec<(usize, f64)>,
}

/// `Q = 1/2 d⁻³ Σ_e (θ_e - d δ_e)²`.
fn energy(d: f64, theta: &[f64], delta: &[f64]) -> f64 {
    0.5 * theta
        .iter()
        .zip(delta)
        .map(|(t, x)| (t - d * x).powi(2))
        .sum::<f64>()
        / d.powi(3)
}

/// Solves `scene` and compares it with `exp`: displacements and elongations within `tol` of
/// the wall-motion scale, states, reactions (relative `1e-6`), the energy (relative `1e-7`),
/// and the KKT check recomputed from the report (each residual <= 1e-8).
fn check(scene: &Scene, exp: &Expected, tol: f64) -> Outcome {
    let out = solve(scene);
    let report = &out.report;
    assert_eq!(report.status, Status::Optimal, "{:?}", report.message);
    let s = wall_scale(&out);
    let u = u_of(report);
    let du = max_diff2(&u, &exp.u);
    assert!(
        du <= tol * s,
        "displacements off by {du:e} (scale {s}): {u:?}"
    );
    let contacts = report.contacts.as_ref().expect("contacts");
    let theta: Vec<f64> = contacts.iter().map(|c| c.elongation).collect();
    let dt = max_diff(&theta, &exp.theta);
    assert!(dt <= tol * s, "elongations off by {dt:e}: {theta:?}");
    for (e, (c, want)) in contacts.iter().zip(&exp.states).enumerate() {
        let ok = match *want {
            "active" => c.state != State::Broken,
            w => c.state == common::state(w),
        };
        assert!(
            ok,
            "contact {e} ({}, {}): {} but expected {want}",
            c.i, c.j, c.state
        );
    }
    for &(e, mu) in &exp.reactions {
        let got = contacts[e].reaction;
        // μ = λ̃ / d² with λ̃ = λ / d the O(1) multiplier of the scaled problem.
        let unit = 1.0 / (scene.model.d * scene.model.d);
        assert!(
            (got - mu).abs() <= 1e-6 * mu.abs().max(unit),
            "reaction of contact {e}: {got:e}, expected {mu:e}"
        );
    }
    let delta = if scene.effects.prestress {
        out.built.delta.clone()
    } else {
        vec![0.0; exp.theta.len()]
    };
    let want = energy(scene.model.d, &exp.theta, &delta);
    let got = report.energy.expect("energy");
    assert!(
        (got - want).abs() <= 1e-7 * want.max(1e-300),
        "energy {got:e}, expected {want:e}"
    );
    assert_kkt(&out, 1e-8);
    out
}

fn spoke_states(n: usize, state: &'static str) -> Vec<&'static str> {
    vec![state; n]
}

/// Ring: every ring disk fixed, uniform δ = 3/4, d = 1. The spokes need `-q_k · u_0 >= 0` for
/// six directions with `q_{k+3} = -q_k`, so the only feasible point is `u_0 = 0`: every
/// `θ_e = 0`. Ring edges are boundary-boundary with `a_e = 0` (solid, exact data). The
/// multipliers solve `Σ (0 - d δ - λ_k) q_k = 0`, i.e. `Σ λ_k q_k = 0`: degenerate, so the
/// spokes are `active` (never broken). `Q = 1/2 d⁻³ · 12 (d · 3/4)² = 3.375`.
#[test]
fn ring_fixed_walls_uniform_prestress() {
    let scene = hex_ring_scene(1.0, Delta::Constant(0.75), |_| [0.0, 0.0]);
    let mut states = spoke_states(6, "active");
    states.extend(spoke_states(6, "solid"));
    let exp = Expected {
        u: vec![[0.0, 0.0]; 7],
        theta: vec![0.0; 12],
        states,
        reactions: vec![],
    };
    let out = check(&scene, &exp, 1e-8);
    assert!((out.report.energy.unwrap() - 3.375).abs() < 1e-8);
}

/// Ring translated as one rigid group by `c = (0.03, -0.02)`, δ = 1 on spoke (0,1) and 1/2
/// elsewhere, d = 10: `θ_k = (c - u_0) · q_k >= 0` for all six spokes forces `u_0 = c`, every
/// `θ_e = 0`. Every spoke is stuck (the pair moves as one translation).
#[test]
fn ring_translated_as_one_group() {
    let c = [0.03, -0.02];
    let p = hex_ring_particles();
    let groups = vec![translated("ring", vec![1, 2, 3, 4, 5, 6], c)];
    let mut delta = vec![0.5; 12];
    delta[0] = 1.0;
    let scene = explicit_scene(p, hex_ring_edges(), groups, 10.0, Delta::List(delta));
    let mut states = spoke_states(6, "active");
    states.extend(spoke_states(6, "in_group"));
    let exp = Expected {
        u: vec![c; 7],
        theta: vec![0.0; 12],
        states,
        reactions: vec![],
    };
    let out = check(&scene, &exp, 1e-8);
    for c in out.report.contacts.unwrap().iter().take(6) {
        if c.state == State::Solid {
            assert_eq!(
                c.motion,
                Some(granet::unstable::analysis::Motion::Stuck),
                "{c:?}"
            );
        }
        assert!(c.tangential.abs() < 1e-8 * 0.03);
    }
}

/// Ring rotated as one rigid group: `c = (0.01, 0.02)`, `α = 0.01`, `x* = (0.3, -0.2)`. On a
/// spoke `u_k - u_0 = c + α K (x_k - x*) - u_0`; feasibility again leaves only the rigid
/// motion itself, `u_0 = c + α K (0 - x*) = (0.01 + α (0.2), 0.02 + α (0.3)) = (0.012, 0.023)`
/// (`K (x, y) = (y, -x)`), every `θ = 0`. The spokes slide: `u_k - u_0 = α K q_k`, tangential
/// `(α K q_k) · Kᵀ q_k = -α`, so solid spokes are `sheared` with tangential `-0.01`.
#[test]
fn ring_rotated_as_one_group() {
    let p = hex_ring_particles();
    let (c, alpha, about) = ([0.01, 0.02], 0.01, [0.3, -0.2]);
    let groups = vec![rigid("ring", vec![1, 2, 3, 4, 5, 6], c, alpha, about)];
    let scene = explicit_scene(
        p.clone(),
        hex_ring_edges(),
        groups,
        1.0,
        Delta::Constant(0.75),
    );
    let mut u = vec![[0.012, 0.023]];
    for q in p.iter().skip(1) {
        // c + α K (x - x*)
        u.push([
            c[0] + alpha * (q[1] - about[1]),
            c[1] - alpha * (q[0] - about[0]),
        ]);
    }
    let mut states = spoke_states(6, "active");
    states.extend(spoke_states(6, "in_group"));
    let exp = Expected {
        u,
        theta: vec![0.0; 12],
        states,
        reactions: vec![],
    };
    let out = check(&scene, &exp, 1e-8);
    for c in out.report.contacts.unwrap().iter().take(6) {
        assert!((c.tangential + alpha).abs() < 1e-9, "{c:?}");
        if c.state == State::Solid {
            assert_eq!(
                c.motion,
                Some(granet::unstable::analysis::Motion::Sheared),
                "{c:?}"
            );
        }
    }
}

/// Ring expanded radially, `u_k = ε q_k`, ε = 0.01, uniform δ = 3/4, d = 1. Ring edges:
/// `a = ε |q_{k+1} - q_k| = ε` (a regular hexagon's side equals its radius). Spokes:
/// `θ_k = ε - q_k · u_0`. The unconstrained minimizer solves `3 u_0 = -Σ q_k (dδ - ε) = 0`,
/// so `u_0 = 0`, `θ = ε > 0` everywhere, `λ = 0`: every contact broken.
#[test]
fn ring_expanded_uniform_prestress() {
    let eps = 0.01;
    let scene = hex_ring_scene(1.0, Delta::Constant(0.75), |x| [eps * x[0], eps * x[1]]);
    let p = hex_ring_particles();
    let mut u = vec![[0.0, 0.0]];
    u.extend(p.iter().skip(1).map(|x| [eps * x[0], eps * x[1]]));
    let exp = Expected {
        u,
        theta: vec![eps; 12],
        states: vec!["broken"; 12],
        reactions: (0..6).map(|e| (e, 0.0)).collect(),
    };
    check(&scene, &exp, 1e-8);
}

/// Ring expanded by ε = 0.01 with δ = 1 on spoke (0,1) (toward +x) and 1/2 on every other
/// edge, d = 1.
///
/// Unconstrained: `u_0 = -(d/3) Σ δ_k q_k = -(d/3)(1/2, 0) = (-1/6, 0)`, which makes spoke
/// (0,4) (toward -x) `θ_4 = ε - 1/6 < 0`. By the mirror symmetry `y -> -y`, `u_0 = (x, 0)` and
/// the binding constraint is `θ_4 = ε + x >= 0`: `u_0 = (-ε, 0)`. Then
/// `θ_k = ε (1 + cos φ_k) = (2ε, 1.5ε, 0.5ε, 0, 0.5ε, 1.5ε)`, ring edges `ε`.
/// KKT at disk 0: `Σ (θ_k - dδ_k) q_k = (ε Σ cos φ_k q_k) - d (1/2, 0) = (3ε - d/2, 0)`, and
/// `-λ_4 q_4 = (λ_4, 0)`, so `λ_4 = d/2 - 3ε = 0.47 > 0` (unique: one active row), `μ_4 = λ_4 /
/// d³`. Spoke (0,4) solid, everything else broken; disk 0 has one solid contact, so the
/// Theorem 5.1 check reports it.
#[test]
fn ring_expanded_one_strong_spoke() {
    let (eps, d) = (0.01, 1.0);
    let mut delta = vec![0.5; 12];
    delta[0] = 1.0;
    let scene = hex_ring_scene(d, Delta::List(delta), |x| [eps * x[0], eps * x[1]]);
    let p = hex_ring_particles();
    let mut u = vec![[-eps, 0.0]];
    u.extend(p.iter().skip(1).map(|x| [eps * x[0], eps * x[1]]));
    let mut theta = vec![2.0 * eps, 1.5 * eps, 0.5 * eps, 0.0, 0.5 * eps, 1.5 * eps];
    theta.extend([eps; 6]);
    let mut states = vec!["broken"; 12];
    states[3] = "solid";
    let exp = Expected {
        u,
        theta,
        states,
        reactions: vec![(3, (d / 2.0 - 3.0 * eps) / d.powi(3)), (0, 0.0), (1, 0.0)],
    };
    let out = check(&scene, &exp, 1e-8);
    let theorem = out.report.theorem.expect("theorem");
    assert_eq!(theorem.holds, Some(false));
    assert_eq!(theorem.violations, vec![0]);
}

/// The same scene without impenetrability: one least-squares solve. `RᵀR = 3 I`,
/// `Rᵀ(dδ - a) = -Σ q_k (d δ_k - ε) = -d (1/2, 0)`, so `u_0 = (-d/6, 0)` and
/// `θ_k = ε + (d/6) cos φ_k`; the ring edges keep `a = ε`.
#[test]
fn ring_expanded_one_strong_spoke_unconstrained() {
    let (eps, d) = (0.01, 1.0);
    let mut delta = vec![0.5; 12];
    delta[0] = 1.0;
    let mut scene = hex_ring_scene(d, Delta::List(delta.clone()), |x| [eps * x[0], eps * x[1]]);
    scene.effects.impenetrability = false;
    let out = solve(&scene);
    assert_eq!(out.report.status, Status::Optimal);
    assert_eq!(
        out.report.solver.as_ref().unwrap().name,
        granet::solver::Method::Cholesky
    );
    let u = u_of(&out.report);
    assert!(max_diff2(&u[..1], &[[-d / 6.0, 0.0]]) < 1e-12);
    let mut theta: Vec<f64> = (0..6)
        .map(|k| eps + d / 6.0 * (60.0 * k as f64).to_radians().cos())
        .collect();
    theta.extend([eps; 6]);
    let got: Vec<f64> = out
        .report
        .contacts
        .as_ref()
        .unwrap()
        .iter()
        .map(|c| c.elongation)
        .collect();
    assert!(max_diff(&got, &theta) < 1e-12, "{got:?}");
    let want = energy(d, &theta, &delta);
    assert!((out.report.energy.unwrap() - want).abs() < 1e-12 * want);
    assert_kkt(&out, 1e-10);
}

/// Triangle expanded radially, `u_k = ε q_k`, ε = 0.02, uniform δ = 3/4, d = 5. Sides:
/// `a = ε |q_j - q_i| = ε √3`; spokes `θ_k = ε - q_k · u_0`; the unconstrained minimizer
/// `(3/2) u_0 = -Σ q_k (dδ - ε) = 0` is feasible: `u_0 = 0`, all broken.
#[test]
fn triangle_expanded_uniform_prestress() {
    let eps = 0.02;
    let scene = triangle_scene(5.0, Delta::Constant(0.75), |x| [eps * x[0], eps * x[1]]);
    let p = triangle_particles();
    let mut u = vec![[0.0, 0.0]];
    u.extend(p.iter().skip(1).map(|x| [eps * x[0], eps * x[1]]));
    let s3 = 3f64.sqrt();
    let exp = Expected {
        u,
        theta: vec![eps, eps, eps, eps * s3, eps * s3, eps * s3],
        states: vec!["broken"; 6],
        reactions: vec![],
    };
    check(&scene, &exp, 1e-8);
}

/// Triangle expanded by ε = 0.01, δ = 1 on spoke (0,1) (toward disk 1, straight up), 1/2 on
/// the other spokes, 3/4 on the sides.
///
/// By the mirror symmetry `x -> -x`, `u_0 = (0, y)`: `θ_1 = ε - y`, `θ_2 = θ_3 = ε + y/2`.
/// Minimizing `(ε - y - d)² + 2 (ε + y/2 - d/2)²` gives `y = -d/3`, feasible iff
/// `θ_2 = ε - d/6 >= 0`.
/// - d = 1 (> 6ε): the bound `y >= -2ε` binds, `u_0 = (0, -2ε)`, `θ = (3ε, 0, 0)`, sides
///   `ε√3`. KKT: `(3ε - d) q_1 + (-d/2 - λ)(q_2 + q_3) = 0` with `q_2 + q_3 = -q_1` gives
///   `λ_2 = λ_3 = d/2 - 3ε` (unique: two independent active rows). Two solid, non-collinear
///   contacts: Theorem 5.1 holds.
/// - d = 1e3: the same with `λ = 500 - 0.03`.
/// - d = 0.03 (< 6ε): the unconstrained point is feasible: `u_0 = (0, -d/3)`,
///   `θ = (ε + d/3, ε - d/6, ε - d/6)`, all broken.
#[test]
fn triangle_expanded_one_strong_spoke() {
    let eps = 0.01;
    let s3 = 3f64.sqrt();
    let p = triangle_particles();
    let walls: Vec<[f64; 2]> = p.iter().skip(1).map(|x| [eps * x[0], eps * x[1]]).collect();
    for d in [1.0, 1e3, 0.03] {
        let scene = triangle_scene(d, Delta::List(vec![1.0, 0.5, 0.5, 0.75, 0.75, 0.75]), |x| {
            [eps * x[0], eps * x[1]]
        });
        let bound = d > 6.0 * eps;
        let (y, theta, states, reactions) = if bound {
            let mu = (d / 2.0 - 3.0 * eps) / d.powi(3);
            (
                -2.0 * eps,
                vec![3.0 * eps, 0.0, 0.0],
                vec!["broken", "solid", "solid"],
                vec![(1, mu), (2, mu), (0, 0.0)],
            )
        } else {
            (
                -d / 3.0,
                vec![eps + d / 3.0, eps - d / 6.0, eps - d / 6.0],
                vec!["broken"; 3],
                vec![],
            )
        };
        let mut u = vec![[0.0, y]];
        u.extend(walls.iter().copied());
        let mut theta = theta;
        theta.extend([eps * s3; 3]);
        let mut states = states;
        states.extend(["broken"; 3]);
        let exp = Expected {
            u,
            theta,
            states,
            reactions,
        };
        let out = check(&scene, &exp, 1e-8);
        let theorem = out.report.theorem.expect("theorem");
        assert_eq!(theorem.holds, Some(bound), "d = {d}: {theorem:?}");
    }
}

/// The same without impenetrability, d = 1: `u_0 = (0, -1/3)`, `θ = (ε + 1/3, ε - 1/6, ε -
/// 1/6)`, sides `ε√3` (the least-squares point overlaps spokes 2 and 3).
#[test]
fn triangle_one_strong_spoke_unconstrained() {
    let (eps, d) = (0.01, 1.0);
    let mut scene = triangle_scene(d, Delta::List(vec![1.0, 0.5, 0.5, 0.75, 0.75, 0.75]), |x| {
        [eps * x[0], eps * x[1]]
    });
    scene.effects.impenetrability = false;
    let out = solve(&scene);
    assert_eq!(out.report.status, Status::Optimal);
    let u = u_of(&out.report);
    assert!(max_diff2(&u[..1], &[[0.0, -d / 3.0]]) < 1e-12, "{u:?}");
    let s3 = 3f64.sqrt();
    let theta = [
        eps + d / 3.0,
        eps - d / 6.0,
        eps - d / 6.0,
        eps * s3,
        eps * s3,
        eps * s3,
    ];
    let got: Vec<f64> = out
        .report
        .contacts
        .as_ref()
        .unwrap()
        .iter()
        .map(|c| c.elongation)
        .collect();
    assert!(max_diff(&got, &theta) < 1e-12, "{got:?}");
    assert_kkt(&out, 1e-10);
}

/// Triangle moved as one rigid group (`c = (-0.02, 0.01)`, `α = -0.005` about `(1, 1)`), d =
/// 1e4: the three spokes surround disk 0 (`Σ q_k = 0`), so only the rigid motion itself is
/// feasible: `u_0 = c + α K (0 - x*) = (-0.02 + α (-1), 0.01 - α (-1)) = (-0.015, 0.005)`.
#[test]
fn triangle_moved_as_one_group() {
    let p = triangle_particles();
    let (c, alpha, about) = ([-0.02, 0.01], -0.005, [1.0, 1.0]);
    let groups = vec![rigid("corners", vec![1, 2, 3], c, alpha, about)];
    let edges = vec![[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];
    let scene = explicit_scene(p.clone(), edges, groups, 1e4, Delta::Constant(0.6));
    let u: Vec<[f64; 2]> = p
        .iter()
        .map(|x| {
            [
                c[0] + alpha * (x[1] - about[1]),
                c[1] - alpha * (x[0] - about[0]),
            ]
        })
        .collect();
    assert!(max_diff2(&u[..1], &[[-0.015, 0.005]]) < 1e-15);
    let exp = Expected {
        u,
        theta: vec![0.0; 6],
        states: vec![
            "active", "active", "active", "in_group", "in_group", "in_group",
        ],
        reactions: vec![],
    };
    check(&scene, &exp, 1e-8);
}

/// Two interior disks in their ring of eight lattice neighbours (all edges of unit length),
/// with the ring moved by an affine field `u = F x`, uniform δ = 0.6, d = 2.
///
/// For `u = F x` everywhere, `θ_e = q_eᵀ F q_e` (unit edges), the same for `q` and `-q`; each
/// interior disk sees a full hexagon of directions (`q` and `-q` in pairs), so
/// `Σ (θ_e - dδ) q_{i→j} = 0`: the affine field is stationary with `λ = 0`, hence the
/// minimizer whenever it is feasible (`θ >= 0`).
/// - `F = [[ε, 0], [0, ε]]` (dilation): `θ = ε` on every edge, all broken,
///   `u_0 = (-ε/2, 0)`, `u_1 = (ε/2, 0)`.
/// - `F = [[0, γ], [0, l]]` (shear γ with lift l = γ): `θ = γ q_x q_y + l q_y²`, zero on the
///   horizontal edges (0,1), (0,2), (1,6) (degenerate: `θ = λ = 0`, never broken) and on the
///   horizontal ring edges (3,4), (4,5), (7,8), (8,9) (data, solid); `u_0 = u_1 = 0` (y = 0).
#[test]
fn pair_affine_walls_uniform_prestress() {
    let eps = 0.01;
    for shear in [false, true] {
        let f = if shear {
            [[0.0, eps], [0.0, eps]]
        } else {
            [[eps, 0.0], [0.0, eps]]
        };
        let field = |x: [f64; 2]| {
            [
                f[0][0] * x[0] + f[0][1] * x[1],
                f[1][0] * x[0] + f[1][1] * x[1],
            ]
        };
        let scene = pair_scene(2.0, Delta::Constant(0.6), field);
        let p = pair_particles();
        let u: Vec<[f64; 2]> = p.iter().map(|x| field([x[0], x[1]])).collect();
        let mut theta = Vec::new();
        let mut states = Vec::new();
        for (e, &[i, j]) in pair_edges().iter().enumerate() {
            let (dx, dy) = (p[j][0] - p[i][0], p[j][1] - p[i][1]);
            let t = dx * (f[0][0] * dx + f[0][1] * dy) + dy * (f[1][0] * dx + f[1][1] * dy);
            theta.push(t);
            states.push(if t > 1e-6 {
                "broken"
            } else if e < 11 {
                "active"
            } else {
                "solid"
            });
        }
        let exp = Expected {
            u,
            theta,
            states,
            reactions: vec![],
        };
        check(&scene, &exp, 1e-8);
    }
}

/// The pair, ring dilated by ε = 0.01 (`u = ε x` on the ring), δ = 1 on the edge (0,1)
/// between the two interior disks and 1/2 elsewhere, d = 1.
///
/// Write `u = ε x + w`: the dilation gives `θ = ε` on every edge, so `θ = ε + R w`.
/// Unconstrained, `RᵀR w = Rᵀ(dδ - ε) = (d/2) Rᵀ e_(0,1)`; by the mirror symmetries
/// `w_1 = (s, 0) = -w_0`: `θ(0,1) = ε + 2s`, `θ(1,6) = ε - s`, `θ(1,5) = θ(1,7) = ε - s/2`,
/// `θ(1,4) = θ(1,8) = ε + s/2`. The x-balance at disk 1 (`q_x = -1` to 0, `+1` to 6, `+1/2`
/// to 5, 7, `-1/2` to 4, 8) is `-(ε + 2s - d) + (ε - s - d/2) + (ε - s/2 - d/2) - (ε + s/2 -
/// d/2) = d/2 - 4s = 0`: `s = d/8`.
/// The edges to the walls straight ahead get `θ = ε - s`, so for d/8 > ε the bound `s <= ε`
/// binds: `s = ε`, i.e. `u_1 = (3ε/2, 0)`, `u_0 = (-3ε/2, 0)`, and
/// `θ(0,1) = 3ε`, `θ(0,2) = θ(1,6) = 0`, `θ(0,4) = θ(0,8) = θ(1,4) = θ(1,8) = 3ε/2`,
/// `θ(0,3) = θ(0,9) = θ(1,5) = θ(1,7) = ε/2`, ring `ε`.
/// KKT, x at disk 1: `(3ε - d)(-1) + (-d/2 - λ)(1) + 2 (3ε/2 - d/2)(-1/2) + 2 (ε/2 - d/2)(1/2)
/// = d/2 - 4ε - λ = 0`: `λ(1,6) = λ(0,2) = d/2 - 4ε = 0.46`. (0,2) and (1,6) are solid and
/// stuck (`u_2 - u_0 = 0`), the rest broken; each interior disk has one solid contact.
#[test]
fn pair_dilated_strong_middle_edge() {
    let (eps, d) = (0.01, 1.0);
    let mut delta = vec![0.5; 19];
    delta[0] = 1.0;
    let scene = pair_scene(d, Delta::List(delta), |x| [eps * x[0], eps * x[1]]);
    let p = pair_particles();
    let mut u: Vec<[f64; 2]> = p.iter().map(|x| [eps * x[0], eps * x[1]]).collect();
    u[0] = [-1.5 * eps, 0.0];
    u[1] = [1.5 * eps, 0.0];
    // Canonical order: (0,1) (0,2) (0,3) (0,4) (0,8) (0,9) (1,4) (1,5) (1,6) (1,7) (1,8),
    // then the ring (2,3) (2,9) (3,4) (4,5) (5,6) (6,7) (7,8) (8,9).
    let (a, b, c) = (3.0 * eps, 1.5 * eps, 0.5 * eps);
    let mut theta = vec![a, 0.0, c, b, b, c, b, c, 0.0, c, b];
    theta.extend([eps; 8]);
    let mut states = vec!["broken"; 19];
    states[1] = "solid";
    states[8] = "solid";
    let mu = (d / 2.0 - 4.0 * eps) / d.powi(3);
    let exp = Expected {
        u,
        theta,
        states,
        reactions: vec![(1, mu), (8, mu), (0, 0.0)],
    };
    let out = check(&scene, &exp, 1e-8);
    let contacts = out.report.contacts.as_ref().unwrap();
    assert_eq!(
        contacts[1].motion,
        Some(granet::unstable::analysis::Motion::Stuck)
    );
    let theorem = out.report.theorem.as_ref().unwrap();
    assert_eq!(theorem.violations, vec![0, 1]);
}

/// The same without impenetrability: `u_1 = (ε/2 + d/8, 0) = -u_0`.
#[test]
fn pair_dilated_strong_middle_edge_unconstrained() {
    let (eps, d) = (0.01, 1.0);
    let mut delta = vec![0.5; 19];
    delta[0] = 1.0;
    let mut scene = pair_scene(d, Delta::List(delta), |x| [eps * x[0], eps * x[1]]);
    scene.effects.impenetrability = false;
    let out = solve(&scene);
    assert_eq!(out.report.status, Status::Optimal);
    let u = u_of(&out.report);
    let s = eps / 2.0 + d / 8.0;
    assert!(max_diff2(&u[..2], &[[-s, 0.0], [s, 0.0]]) < 1e-12, "{u:?}");
    assert_kkt(&out, 1e-10);
}

/// An interior disk squeezed between walls that close in on it with no room: the constraint
/// set is empty, no boundary-boundary edge is shortened, so this is a solved run with status
/// `infeasible` (not bad input) and no displacements.
#[test]
fn squeezed_disk_is_infeasible() {
    let report = granet::run(&squeeze_scene(0.01)).expect("not bad input");
    assert_eq!(report.status, Status::Infeasible, "{report:?}");
    assert!(report.displacements.is_none());
    assert!(report.message.is_some());
}
