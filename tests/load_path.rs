//! The load path with the geometry updated (`[effects] geometry = "updated"`): one step is the
//! linear answer, the answer converges as the increment shrinks, a path there and back returns
//! to the start, the interpenetration stays at rounding and the linearization error is of the
//! second order of the increment.

mod common;

use common::*;
use granet::output::PathStep;
use granet::scene::{ContactRule, Geometry, NewContactPrestress};
use granet::unstable::build::Built;
use granet::unstable::load_path::walk;
use granet::State;
use granet::{Error, Scene, Settings};

fn updated(mut scene: Scene, steps: usize) -> Scene {
    scene.effects.geometry = Geometry::Updated;
    scene.effects.steps = steps;
    scene
}

fn path_of(outcome: &granet::Outcome) -> &[PathStep] {
    outcome
        .report
        .path
        .as_deref()
        .expect("the path is reported")
}

/// With one step and no rotation the updated path solves the same problem as the linear
/// model: the same displacements to rounding and the same states, certified.
#[test]
fn one_updated_step_is_the_linear_answer() {
    let scene = small_box(10, 10);
    let linear = solve(&scene);
    let one = solve(&updated(scene, 1));
    assert_verified_and_decided(&one, "one updated step");
    let w = wall_scale(&linear);
    let du = max_diff2(&u_of(&one.report), &u_of(&linear.report)) / w;
    assert!(du <= 1e-12, "du = {du:e}");
    assert_eq!(states_of(&one.report), states_of(&linear.report));
    let path = path_of(&one);
    assert_eq!(path.len(), 1);
    assert!(path[0].certified && (path[0].fraction - 1.0).abs() < 1e-15);
    assert_eq!((path[0].made, path[0].lost), (0, 0));
    let counts = one.report.states.unwrap();
    assert_eq!(
        (path[0].solid, path[0].broken),
        (counts.solid, counts.broken)
    );
    assert!((path[0].energy.unwrap() - one.report.energy.unwrap()).abs() <= 1e-15);
}

/// Halving the increment changes the final displacements by about a quarter as much (each step
/// is a Newton step towards the equilibrium at the exact geometry), every step certified.
#[test]
fn the_final_state_converges_as_the_increment_shrinks() {
    let scene = small_box(10, 10);
    let finals: Vec<Vec<[f64; 2]>> = [8, 16, 32, 64]
        .into_iter()
        .map(|k| {
            let outcome = solve(&updated(scene.clone(), k));
            assert!(path_of(&outcome).iter().all(|p| p.certified), "K = {k}");
            u_of(&outcome.report)
        })
        .collect();
    let changes: Vec<f64> = finals.windows(2).map(|w| max_diff2(&w[0], &w[1])).collect();
    for pair in changes.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(ratio > 1.7, "changes {changes:?}");
    }
}

/// The linearization error (exact elongation after the step against the linearized one) is of
/// the second order of the increment, and the linearized constraint, which holds the disks
/// outside a tangent line of their contact circle, lets no contact interpenetrate beyond
/// rounding.
#[test]
fn the_linearization_error_is_second_order_and_no_contact_interpenetrates() {
    let scene = small_box(10, 10);
    let mut errors = Vec::new();
    for k in [4, 8, 16] {
        let outcome = solve(&updated(scene.clone(), k));
        let path = path_of(&outcome);
        assert_eq!(path.len(), k);
        errors.push(
            path.iter()
                .map(|p| p.linearization_error)
                .fold(0.0, f64::max),
        );
        let overlap = path.iter().map(|p| p.max_overlap).fold(0.0, f64::max);
        assert!(overlap <= 1e-10, "K = {k}: overlap {overlap:e}");
    }
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((3.0..5.0).contains(&ratio), "errors {errors:?}");
    }
}

/// Every wall translated together, there and back: the packing follows as one body and
/// returns to its start; no contact breaks, is made or is lost on the way.
#[test]
fn a_path_there_and_back_returns_to_the_start() {
    let mut scene = small_box(8, 8);
    for group in &mut scene.groups {
        group.translate = [0.2, -0.1];
    }
    scene.effects.geometry = Geometry::Updated;
    let built = Built::new(&scene).unwrap();
    let settings = Settings::from_scene(&scene.solve);
    let k = 8;
    let fractions: Vec<f64> = (1..=k)
        .chain((0..k).rev())
        .map(|s| s as f64 / k as f64)
        .collect();
    let walked = walk(&scene, &built, &settings, &fractions).unwrap();
    assert_eq!(walked.path.len(), 2 * k);
    for p in &walked.path {
        assert_eq!((p.broken, p.made, p.lost), (0, 0, 0), "step {}", p.step);
        assert!(p.certified);
    }
    let start = &built.packing.centres;
    let back = walked
        .positions
        .iter()
        .zip(start)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(back <= 1e-12, "returned within {back:e}");
}

/// A wall that turns is put at its true rotation after every step: its particles keep their
/// distance to the centre, and the linearized step sees only the second-order difference.
#[test]
fn a_turning_wall_follows_its_finite_rotation() {
    let mut scene = small_box(10, 10);
    for group in &mut scene.groups {
        if group.name.as_deref() == Some("top") {
            group.translate = [0.05, 0.08];
            group.rotate = 0.01;
        }
    }
    let outcome = solve(&updated(scene.clone(), 8));
    assert!(path_of(&outcome).iter().all(|p| p.certified));
    let built = Built::new(&scene).unwrap();
    let top = &built.boundary.groups[1];
    let u = u_of(&outcome.report);
    let (s, c) = top.rotate.sin_cos();
    for &i in &top.members {
        let v = built.packing.centres[i] - top.about;
        let turned = nalgebra::Vector2::new(c * v.x + s * v.y, -s * v.x + c * v.y);
        let expected = top.translate + turned - v;
        assert!((u[i][0] - expected.x).hypot(u[i][1] - expected.y) <= 1e-14);
    }
}

/// The forces the contacts exert on the walls balance (the interior is in equilibrium), and
/// the mean stress is symmetric and compressive under the pre-stress.
#[test]
fn wall_forces_balance_and_the_stress_is_compressive() {
    let outcome = solve(&updated(small_box(10, 10), 4));
    for p in path_of(&outcome) {
        let (mut sum, mut size) = ([0.0f64; 2], 0.0f64);
        for f in p.wall_forces.values() {
            sum[0] += f[0];
            sum[1] += f[1];
            size = size.max(f[0].hypot(f[1]));
        }
        assert!(sum[0].hypot(sum[1]) <= 1e-8 * size, "{:?}", p.wall_forces);
        assert_eq!(p.wall_forces.len(), 4);
        let scale = p.stress[0][0].abs().max(p.stress[1][1].abs());
        assert!((p.stress[0][1] - p.stress[1][0]).abs() <= 1e-12 * scale);
        assert!(
            p.stress[0][0] < 0.0 && p.stress[1][1] < 0.0,
            "{:?}",
            p.stress
        );
        assert!(p.area > 0.0);
    }
}

/// The touching rule finds contacts again: a contact the walls pull apart leaves the graph and
/// its counts say so; the symbolic analysis is kept while the graph stays the same.
#[test]
fn the_touching_rule_loses_contacts_pulled_apart() {
    let mut scene = small_box(8, 8);
    scene.contacts.rule = ContactRule::Touching;
    scene.contacts.tolerance = 0.2;
    for group in &mut scene.groups {
        if group.name.as_deref() == Some("top") {
            group.translate = [0.0, 0.6];
        } else if group.name.as_deref() != Some("bottom") {
            group.translate = [0.0, 0.3];
        }
    }
    scene.effects.new_contact_prestress = NewContactPrestress::Value(0.5);
    let outcome = solve(&updated(scene, 6));
    let path = path_of(&outcome);
    let lost: usize = path.iter().map(|p| p.lost).sum();
    assert!(lost > 0, "{path:?}");
    for (a, b) in path.iter().zip(&path[1..]) {
        assert_eq!(b.contacts, a.contacts + b.made - b.lost);
        if b.made + b.lost == 0 {
            assert!(b.symbolic_reused, "step {}", b.step);
        }
    }
    assert_eq!(
        outcome.report.edges,
        path.last().unwrap().contacts,
        "the report is the last step's graph"
    );
}

/// Bad input: no steps, a motion whose walls pass through each other, an updated path without
/// impenetrability, a new contact's pre-stress outside [0, 1]; each names its field.
#[test]
fn bad_load_paths_are_errors_naming_the_field() {
    let base = updated(small_box(6, 6), 4);
    let field_of = |scene: &Scene| match granet::run(scene) {
        Err(Error::Field { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    };
    let mut scene = base.clone();
    scene.effects.steps = 0;
    assert_eq!(field_of(&scene), "effects.steps");
    let mut scene = base.clone();
    scene.effects.impenetrability = false;
    assert_eq!(field_of(&scene), "effects.geometry");
    let mut scene = base.clone();
    scene.effects.new_contact_prestress = NewContactPrestress::Value(-0.5);
    assert_eq!(field_of(&scene), "effects.new_contact_prestress");
    let mut scene = base.clone();
    scene.effects.new_contact_prestress = NewContactPrestress::Value(f64::NAN);
    assert_eq!(field_of(&scene), "effects.new_contact_prestress");
    // The top wall driven down through the packing into the bottom wall.
    let mut scene = base;
    for group in &mut scene.groups {
        if group.name.as_deref() == Some("top") {
            group.translate = [0.0, -8.0];
        }
    }
    assert!(granet::run(&scene).is_err());
    let built = Built::new(&small_box(6, 6)).unwrap();
    let settings = Settings::from_scene(&scene.solve);
    assert!(matches!(
        walk(&small_box(6, 6), &built, &settings, &[]),
        Err(Error::Field { .. })
    ));
}

/// A particle without any contact is a rattler: reported in the step, moved along its free
/// directions by nothing, never a panic.
#[test]
fn a_particle_without_contacts_is_a_reported_rattler() {
    let mut scene = small_box(6, 6);
    let built = Built::new(&scene).unwrap();
    let interior = built.boundary.interior[7];
    let edges: Vec<[usize; 2]> = built
        .graph
        .edges()
        .iter()
        .copied()
        .filter(|e| !e.contains(&interior))
        .collect();
    scene.contacts.rule = ContactRule::Explicit;
    scene.contacts.edges = Some(edges);
    let outcome = solve(&updated(scene, 2));
    for p in path_of(&outcome) {
        assert_eq!(p.rattlers, vec![interior]);
    }
    let u = u_of(&outcome.report)[interior];
    assert_eq!(u, [0.0, 0.0]);
}

/// With `[outputs] hypotheses` every step says which geometric hypotheses fail at its geometry
/// (with one step, those of the reference report), and with `[outputs] percolates` whether one
/// rigid cluster joins the two walls (at the last step, the report's answer).
#[test]
fn each_step_checks_the_geometric_hypotheses_and_percolation() {
    use granet::output::Hypothesis;
    let geometric = [
        Hypothesis::Triangulation,
        Hypothesis::Delaunay,
        Hypothesis::A3Gaps,
        Hypothesis::GenericPrestress,
    ];
    let mut scene = small_box(8, 8);
    scene.outputs.hypotheses = true;
    scene.outputs.percolates = Some(["bottom".into(), "top".into()]);
    for steps in [1, 4] {
        let outcome = solve(&updated(scene.clone(), steps));
        let path = path_of(&outcome);
        assert_eq!(path.len(), steps);
        for p in path {
            let failed = p.failed_hypotheses.as_ref().expect("checked at every step");
            assert!(failed.iter().all(|h| geometric.contains(h)), "{failed:?}");
            assert!(p.percolates.is_some(), "step {}", p.step);
        }
        let clusters = outcome.report.rigid_clusters.as_ref().expect("asked for");
        let last = path.last().unwrap();
        assert_eq!(
            last.percolates,
            clusters.percolates.as_ref().map(|p| p.holds)
        );
        if steps == 1 {
            let reference = outcome.report.hypotheses.as_ref().unwrap().failed();
            let expected: Vec<Hypothesis> = geometric
                .into_iter()
                .filter(|h| reference.contains(h))
                .collect();
            assert_eq!(last.failed_hypotheses.as_deref(), Some(&expected[..]));
        }
    }
    // Not asked: neither is recorded.
    let plain = solve(&updated(small_box(8, 8), 2));
    assert!(path_of(&plain)
        .iter()
        .all(|p| p.failed_hypotheses.is_none() && p.percolates.is_none()));
}

/// `[outputs] path_frames` keeps the centres, contacts and states after the chosen steps: the
/// last step's are the answer's, and each frame's counts are its step's.
#[test]
fn the_chosen_steps_keep_their_frames() {
    let mut scene = updated(small_box(8, 8), 3);
    scene.outputs.path_frames = vec![1, 3];
    let outcome = solve(&scene);
    let path = path_of(&outcome);
    let frames = &outcome.path_frames;
    assert_eq!(frames.iter().map(|f| f.step).collect::<Vec<_>>(), [1, 3]);
    for f in frames {
        let p = &path[f.step - 1];
        assert_eq!(f.fraction, p.fraction);
        assert_eq!((f.edges.len(), f.states.len()), (p.contacts, p.contacts));
        let solid = f.states.iter().filter(|s| **s == State::Solid).count();
        assert_eq!(solid, p.solid);
    }
    let last = &frames[1];
    assert_eq!(last.edges, outcome.built.graph.edges());
    let u = outcome.displacements.as_ref().unwrap();
    for (i, c) in last.centres.iter().enumerate() {
        let moved = outcome.built.packing.centres[i] + u[i];
        assert!(
            (c - moved).norm() <= 1e-10,
            "particle {i}: {c} against {moved}"
        );
    }
    assert!(solve(&updated(small_box(8, 8), 3)).path_frames.is_empty());
}
