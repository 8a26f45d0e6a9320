//! Load steps (`[effects] steps = K`): the wall motion in K increments, each warm-started. The
//! linearized model is path-independent, so the last step must reproduce the one-step answer.

mod common;

use common::*;

/// Exact mode: K = 1, 3 and 8 give the same displacements (to rounding) and the same states;
/// every warm step is verified and costs fewer factorizations than the cold first one.
#[test]
fn exact_steps_end_at_the_one_step_answer() {
    let mut scene = small_box(10, 10);
    scene.solve.exact = true;
    let one = solve(&scene);
    assert!(one.report.solver.as_ref().unwrap().certificate.verified);
    let w = wall_scale(&one);
    for k in [3, 8] {
        scene.effects.steps = k;
        let stepped = solve(&scene);
        let steps = stepped.report.steps.as_ref().expect("steps are reported");
        assert_eq!(steps.len(), k);
        assert!((steps[k - 1].fraction - 1.0).abs() < 1e-15);
        assert!(steps.iter().all(|s| s.verified == Some(true)), "{steps:?}");
        let cold = steps[0].factorizations.unwrap();
        for s in &steps[1..] {
            assert!(s.factorizations.unwrap() < cold, "{steps:?}");
        }
        let du = max_diff2(&u_of(&stepped.report), &u_of(&one.report)) / w;
        assert!(du <= 1e-10, "K = {k}: du = {du:e}");
        assert_eq!(
            states_of(&stepped.report),
            states_of(&one.report),
            "K = {k}"
        );
        assert_kkt(&stepped, 1e-9);
        // One solve stage, with the steps summed.
        let names = stepped.report.stage_names();
        assert_eq!(names.iter().filter(|n| **n == "solve.exact").count(), 1);
    }
}

/// clarabel (no warm start) ends at the one-step answer within its tolerance.
#[test]
fn clarabel_steps_end_at_the_one_step_answer() {
    let mut scene = small_box(8, 8);
    let one = solve(&scene);
    scene.effects.steps = 4;
    let stepped = solve(&scene);
    let du = max_diff2(&u_of(&stepped.report), &u_of(&one.report)) / wall_scale(&one);
    assert!(du <= 1e-6, "du = {du:e}");
    assert_states_compatible(
        &states_of(&stepped.report),
        &states_of(&one.report),
        "clarabel, 4 steps",
    );
    assert_eq!(stepped.report.steps.as_ref().unwrap().len(), 4);
}

/// Each step is a verified KKT point of its own fraction of the motion, and when the active
/// set fixes every displacement (rank of the active rows 2n) and is the same at both fractions,
/// `θ̃_A = 0` gives `z(f) = f z(1)`: the half step is the full answer halved, which is why the
/// warm start extrapolates `z`.
#[test]
fn each_step_solves_its_own_fraction() {
    let scene = small_box(8, 8);
    let built = granet::Built::new(&scene).unwrap();
    let problem = built.assemble(&scene);
    let half = problem.with_motion_fraction(0.5);
    let a = granet::exact::solve(&half, None);
    let b = granet::exact::solve(&problem, None);
    assert!(a.certificate.verified && b.certificate.verified);
    let kkt = granet::solve::kkt_residuals(&half, &a.theta, &a.lambda);
    assert!(kkt.primal <= 1e-12 && kkt.dual <= 1e-12, "{kkt:?}");
    let active = |t: &[f64], l: &[f64]| -> Vec<bool> {
        t.iter()
            .zip(l)
            .map(|(t, l)| *l > 0.0 || t.abs() <= 1e-12)
            .collect()
    };
    assert_eq!(a.certificate.rank, Some(problem.unknowns()));
    assert_eq!(active(&a.theta, &a.lambda), active(&b.theta, &b.lambda));
    let off = a
        .theta
        .iter()
        .zip(&b.theta)
        .fold(0.0f64, |m, (x, y)| m.max((x - 0.5 * y).abs()));
    assert!(
        off <= 1e-12,
        "the half step differs from the full answer halved by {off:e}"
    );
}

/// `steps = 0` is bad input naming the field.
#[test]
fn zero_steps_are_rejected() {
    let mut scene = small_box(4, 4);
    scene.effects.steps = 0;
    let err = granet::run(&scene).unwrap_err().to_string();
    assert!(err.contains("effects.steps"), "{err}");
}

/// A warm step whose first support round holds `θ_B = 0` only to a few times the tolerance
/// does not search for a multiplier from it (that search can only verify by re-solving on a
/// smaller support): the next support ratio verifies at once. On this sweep box of
/// `python benches/exact_sweep.py --steps 4` (24², seed 1, jitter 0.02, polydispersity 0.2)
/// the third step took 3 factorizations with the search at once, 2 without (checked).
#[test]
fn a_warm_round_short_of_the_tolerance_waits_for_the_next_ratio() {
    let warm = warm_factorizations(granet::Scene::shear_box(24, 1, 0.02, 0.2));
    assert!(warm.iter().all(|&f| f <= 2), "{warm:?}");
}

/// The factorizations of the warm steps of `scene` solved in exact mode in four load steps,
/// each step checked verified and the whole answer's KKT residuals bounded.
fn warm_factorizations(mut scene: granet::Scene) -> Vec<usize> {
    scene.solve.exact = true;
    scene.effects.steps = 4;
    let stepped = solve(&scene);
    let steps = stepped.report.steps.as_ref().expect("steps are reported");
    assert!(steps.iter().all(|s| s.verified == Some(true)), "{steps:?}");
    assert_kkt(&stepped, 1e-9);
    steps[1..]
        .iter()
        .map(|s| s.factorizations.unwrap())
        .collect()
}

/// A warm step whose support changes in a few rows solves with the factor of the support before
/// updated in those rows (`exact::UPDATED_ROWS`), not with a new factorization: on this sweep
/// box of `python benches/exact_sweep.py --steps 4` (24², seed 0, jitter 0.05) every warm step
/// takes one factorization (the second took two with new factorizations only, checked).
#[test]
fn a_warm_step_updates_the_factor_for_the_rows_that_change() {
    let warm = warm_factorizations(granet::Scene::shear_box(24, 0, 0.05, 0.0));
    assert_eq!(warm, [1, 1, 1]);
}
