//! Invariances of the model, checked on the default shear box (smaller) and the reference
//! scenes:
//! - translating the whole scene (centres and centres of rotation, with the wall motions
//!   unchanged) leaves `u` unchanged;
//! - rotating everything by `φ` (centres, centres of rotation, translation vectors; the
//!   infinitesimal rotations `α` stay, since `K` commutes with rotations) rotates `u`;
//! - relabelling the particles relabels `u` and permutes the contacts;
//! - multiplying every length (`x`, `r`, `c`, `x*`, `d`) by `s` multiplies `u` and `θ` by `s`
//!   and divides `Q = 1/2 d⁻³ Σ (θ - dδ)²` by `s`.
//!
//! In all of them no contact may flip between solid and broken (an undecided one may become
//! decided), and every run passes the KKT check recomputed from its report.

mod common;

use common::*;
use granet::scene::{ContactRule, Delta};
use granet::{Outcome, Scene};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Relative agreement asked of two runs of transformed scenes, in wall-motion scales.
const TOL: f64 = 1e-8;

/// The scenes, all explicit (particle lists, explicit edges, δ lists, explicit `about`), at
/// solver tolerance 1e-10. `with_bigd` adds the d = 1e9 reference box (the slowest in debug;
/// scaled by 1e9 it has d = 1e18).
fn scenes(with_bigd: bool) -> Vec<(String, Scene)> {
    let mut out = vec![("small-box".to_string(), to_explicit(&small_box(8, 8)))];
    for (name, scene, _) in reference_scenes() {
        if with_bigd || name != "ref-box-bigd" {
            out.push((name, to_explicit(&scene)));
        }
    }
    for (_, s) in &mut out {
        s.solve.tolerance = 1e-10;
    }
    out
}

fn particles_mut(scene: &mut Scene) -> &mut Vec<[f64; 3]> {
    scene
        .packing
        .particles
        .as_mut()
        .expect("an explicit packing")
}

fn translate(scene: &Scene, v: [f64; 2]) -> Scene {
    let mut s = scene.clone();
    for p in particles_mut(&mut s) {
        p[0] += v[0];
        p[1] += v[1];
    }
    for g in &mut s.groups {
        let a = g.about.expect("explicit about");
        g.about = Some([a[0] + v[0], a[1] + v[1]]);
    }
    s
}

fn rot(phi: f64, v: [f64; 2]) -> [f64; 2] {
    let (c, s) = (phi.cos(), phi.sin());
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

fn rotate(scene: &Scene, phi: f64) -> Scene {
    let mut s = scene.clone();
    for p in particles_mut(&mut s) {
        let [x, y] = rot(phi, [p[0], p[1]]);
        p[0] = x;
        p[1] = y;
    }
    for g in &mut s.groups {
        g.about = Some(rot(phi, g.about.expect("explicit about")));
        g.translate = rot(phi, g.translate);
    }
    s
}

fn scale(scene: &Scene, k: f64) -> Scene {
    let mut s = scene.clone();
    for p in particles_mut(&mut s) {
        for x in p.iter_mut() {
            *x *= k;
        }
    }
    for g in &mut s.groups {
        let a = g.about.expect("explicit about");
        g.about = Some([a[0] * k, a[1] * k]);
        g.translate = [g.translate[0] * k, g.translate[1] * k];
    }
    s.model.d *= k;
    s
}

/// Relabels particle `i` as `perm[i]`: particles, groups, edges and the δ list (in the new
/// canonical edge order).
fn relabel(scene: &Scene, perm: &[usize]) -> Scene {
    let mut s = scene.clone();
    let old = scene.packing.particles.as_ref().unwrap();
    let mut new = vec![[0.0; 3]; old.len()];
    for (i, p) in old.iter().enumerate() {
        new[perm[i]] = *p;
    }
    s.packing.particles = Some(new);
    for g in &mut s.groups {
        let ids = g.particles.as_mut().expect("explicit groups");
        for id in ids.iter_mut() {
            *id = perm[*id];
        }
    }
    let mut edges: Vec<[usize; 2]> = scene.contacts.edges.clone().expect("explicit edges");
    for e in &mut edges {
        *e = [e[0].min(e[1]), e[0].max(e[1])];
    }
    edges.sort_unstable();
    let Delta::List(delta) = &scene.model.delta else {
        panic!("a δ list")
    };
    let mut mapped: Vec<([usize; 2], f64)> = edges
        .iter()
        .zip(delta)
        .map(|(&[i, j], &x)| ([perm[i].min(perm[j]), perm[i].max(perm[j])], x))
        .collect();
    // Give the edges in scrambled order: the canonical order is granet's job.
    s.contacts.edges = Some(mapped.iter().rev().map(|m| [m.0[1], m.0[0]]).collect());
    mapped.sort_by_key(|a| a.0);
    s.model.delta = Delta::List(mapped.iter().map(|m| m.1).collect());
    s
}

fn elongations(out: &Outcome) -> Vec<f64> {
    out.report
        .contacts
        .as_ref()
        .unwrap()
        .iter()
        .map(|c| c.elongation)
        .collect()
}

fn run(scene: &Scene) -> Outcome {
    let out = solve(scene);
    assert_kkt(&out, 1e-7);
    out
}

/// Compares `u` (after `map_u`), θ and the states of a transformed run with the base run.
fn assert_same(
    base: &Outcome,
    other: &Outcome,
    what: &str,
    length: f64,
    map_u: impl Fn([f64; 2]) -> [f64; 2],
) {
    let s = wall_scale(base);
    let u: Vec<[f64; 2]> = u_of(&other.report).into_iter().map(map_u).collect();
    let du = max_diff2(&u_of(&base.report), &u);
    assert!(
        du <= TOL * s,
        "{what}: displacements differ by {du:e} (scale {s:e})"
    );
    let t: Vec<f64> = elongations(other).iter().map(|t| t / length).collect();
    let dt = max_diff(&elongations(base), &t);
    assert!(dt <= TOL * s, "{what}: elongations differ by {dt:e}");
    assert_states_compatible(&states_of(&base.report), &states_of(&other.report), what);
    let (e0, e1) = (
        base.report.energy.unwrap(),
        other.report.energy.unwrap() * length,
    );
    assert!(
        (e0 - e1).abs() <= 1e-7 * e0,
        "{what}: energy {e0:e} vs {e1:e}"
    );
}

#[test]
fn translating_the_scene_leaves_u_unchanged() {
    for (name, scene) in scenes(true) {
        let base = run(&scene);
        for v in [[3.0, -2.0], [1e4, 1e4], [-0.123, 0.456]] {
            let moved = run(&translate(&scene, v));
            assert_same(
                &base,
                &moved,
                &format!("{name} translated by {v:?}"),
                1.0,
                |u| u,
            );
        }
    }
}

#[test]
fn rotating_the_scene_rotates_u() {
    for (name, scene) in scenes(false) {
        let base = run(&scene);
        for phi in [std::f64::consts::FRAC_PI_2, 0.3, -2.0] {
            let turned = run(&rotate(&scene, phi));
            // Rotating the answer back by -φ must give the base answer.
            assert_same(
                &base,
                &turned,
                &format!("{name} rotated by {phi}"),
                1.0,
                |u| rot(-phi, u),
            );
        }
    }
}

/// With the Delaunay rule the graph is recomputed from the moved centres: a rigid motion of
/// the plane must give the same contact graph (and then the same answer).
#[test]
fn rigid_motions_keep_the_delaunay_graph() {
    let (name, explicit) = scenes(false).remove(0);
    let mut scene = explicit.clone();
    scene.contacts.rule = ContactRule::Delaunay;
    scene.contacts.edges = None;
    let base = run(&scene);
    for (what, moved) in [
        ("translated", translate(&scene, [-7.5, 2.25])),
        ("rotated", rotate(&scene, 1.0)),
        (
            "rotated and translated",
            translate(&rotate(&scene, -0.7), [100.0, 0.1]),
        ),
    ] {
        let out = run(&moved);
        assert_eq!(
            out.built.graph.edges(),
            base.built.graph.edges(),
            "{name} {what}: the Delaunay graph changed"
        );
        let phi = match what {
            "translated" => 0.0,
            "rotated" => 1.0,
            _ => -0.7,
        };
        assert_same(
            &base,
            &out,
            &format!("{name} {what} (delaunay)"),
            1.0,
            |u| rot(-phi, u),
        );
    }
}

#[test]
fn relabelling_particles_relabels_u_and_contacts() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (name, scene) in scenes(false) {
        let base = run(&scene);
        let n = scene.packing.particles.as_ref().unwrap().len();
        let mut perms: Vec<Vec<usize>> = vec![(0..n).rev().collect()];
        let mut p: Vec<usize> = (0..n).collect();
        p.shuffle(&mut rng);
        perms.push(p);
        for perm in perms {
            let other = run(&relabel(&scene, &perm));
            let what = format!("{name} relabelled");
            // u'[perm[i]] = u[i]
            let u1 = u_of(&other.report);
            let back: Vec<[f64; 2]> = (0..n).map(|i| u1[perm[i]]).collect();
            let s = wall_scale(&base);
            let du = max_diff2(&u_of(&base.report), &back);
            assert!(du <= TOL * s, "{what}: displacements differ by {du:e}");
            // Contact (i, j) of the base run is contact (perm i, perm j) of the other.
            let contacts = other.report.contacts.as_ref().unwrap();
            let mut by_pair = std::collections::HashMap::new();
            for c in contacts {
                by_pair.insert((c.i, c.j), c);
            }
            let mut states = (Vec::new(), Vec::new());
            for c in base.report.contacts.as_ref().unwrap() {
                let (a, b) = (perm[c.i], perm[c.j]);
                let o = by_pair[&(a.min(b), a.max(b))];
                assert!(
                    (o.elongation - c.elongation).abs() <= TOL * s,
                    "{what}: contact ({}, {}) elongation {} vs {}",
                    c.i,
                    c.j,
                    c.elongation,
                    o.elongation
                );
                states.0.push(c.state);
                states.1.push(o.state);
            }
            assert_states_compatible(&states.0, &states.1, &what);
            assert!(contacts
                .windows(2)
                .all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j)));
            let (e0, e1) = (base.report.energy.unwrap(), other.report.energy.unwrap());
            assert!(
                (e0 - e1).abs() <= 1e-7 * e0,
                "{what}: energy {e0:e} vs {e1:e}"
            );
        }
    }
}

#[test]
fn scaling_every_length_scales_u_and_theta() {
    for (name, scene) in scenes(true) {
        let base = run(&scene);
        for k in [1e-9, 1e-3, 1e3, 1e9] {
            let big = run(&scale(&scene, k));
            assert_same(&base, &big, &format!("{name} scaled by {k:e}"), k, |u| {
                [u[0] / k, u[1] / k]
            });
        }
    }
}

/// The hand-solved triangle (tests/hand_solvable.rs) under all four transformations at once,
/// against its closed-form answer `u_0 = (0, -2ε)`.
#[test]
fn hand_solved_triangle_under_all_transformations() {
    let eps = 0.01;
    let mut scene = triangle_scene(
        1.0,
        Delta::List(vec![1.0, 0.5, 0.5, 0.75, 0.75, 0.75]),
        |x| [eps * x[0], eps * x[1]],
    );
    for g in &mut scene.groups {
        g.about = Some([0.0, 0.0]);
    }
    let (phi, v, k) = (0.9, [5.0, -3.0], 1e3);
    // Interior disk 0 becomes id 3; the corners 1, 2, 3 become 0, 1, 2.
    let perm = [3, 0, 1, 2];
    let moved = relabel(&scale(&translate(&rotate(&scene, phi), v), k), &perm);
    let out = run(&moved);
    let u = u_of(&out.report);
    let want = rot(phi, [0.0, -2.0 * eps * k]);
    assert!(max_diff2(&u[3..4], &[want]) <= 1e-8 * eps * k, "{u:?}");
    let states = states_of(&out.report);
    // Spokes are now (0,3), (1,3), (2,3): the one toward the old disk 1 (now 0) is broken.
    let contacts = out.report.contacts.as_ref().unwrap();
    for (c, s) in contacts.iter().zip(&states) {
        let want = match (c.i, c.j) {
            (0, 3) => "broken",
            (1, 3) | (2, 3) => "solid",
            _ => "broken",
        };
        assert_eq!(*s, common::state(want), "contact ({}, {})", c.i, c.j);
    }
}
