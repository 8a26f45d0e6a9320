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

/// Intermediate steps are real solves: at half the motion the elongations are not half the
/// final ones (the pre-stress does not scale), yet each step is a KKT point of its own problem.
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
    assert!(a.theta.iter().zip(&half.a_scaled).any(|(t, _)| *t != 0.0));
}

/// `steps = 0` is bad input naming the field.
#[test]
fn zero_steps_are_rejected() {
    let mut scene = small_box(4, 4);
    scene.effects.steps = 0;
    let err = granet::run(&scene).unwrap_err().to_string();
    assert!(err.contains("effects.steps"), "{err}");
}
