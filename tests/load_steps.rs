//! Load steps (`[effects] steps = K`): the wall motion in K increments, each warm-started. The
//! linearized model is path-independent, so the last step must reproduce the one-step answer.

mod common;

use common::*;

/// The certified default: K = 1, 3 and 8 end at the same displacements (each answer exact for
/// data within `ε <= 1e-10` of the scene's, so to a few times that) and the same states beyond
/// the contacts the certificate does not resolve (open by less than `ε` of the wall scale);
/// every step is verified, and every warm step from the previous answer alone: no
/// interior-point iteration, a handful of factorizations against the cold step's dozens.
#[test]
fn certified_steps_end_at_the_one_step_answer() {
    let mut scene = small_box(10, 10);
    let one = solve(&scene);
    assert_verified_and_decided(&one, "one step");
    let w = wall_scale(&one);
    for k in [3, 8] {
        scene.effects.steps = k;
        let stepped = solve(&scene);
        let steps = stepped.report.steps.as_ref().expect("steps are reported");
        assert_eq!(steps.len(), k);
        assert!((steps[k - 1].fraction - 1.0).abs() < 1e-15);
        assert!(steps.iter().all(|s| s.verified == Some(true)), "{steps:?}");
        let cold = steps[0].iterations as usize + steps[0].factorizations.unwrap();
        for s in &steps[1..] {
            assert_eq!(s.iterations, 0, "{steps:?}");
            assert!(s.factorizations.unwrap() * 4 < cold, "{steps:?}");
        }
        let du = max_diff2(&u_of(&stepped.report), &u_of(&one.report)) / w;
        assert!(du <= 1e-8, "K = {k}: du = {du:e}");
        assert_states_agree_beyond(&stepped, &one, 1e-9, &format!("K = {k}"));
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
    scene.solve.exact = false;
    scene.solve.solver = granet::scene::Solver::Clarabel;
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

/// Each step is a verified KKT point of its own fraction of the motion, and where the solid
/// rows fix every displacement and are the same at both fractions, `θ̃_B = 0` gives
/// `z(f) = f z(1)`: the half step is the full answer halved, which is why the warm start
/// extrapolates `z`.
#[test]
fn each_step_solves_its_own_fraction() {
    use granet::solver::Settings;
    use granet::unstable::solver::normal::Factorizer;
    let scene = small_box(8, 8);
    let built = granet::Built::new(&scene).unwrap();
    let problem = built.assemble(&scene);
    let half = problem.with_motion_fraction(0.5);
    let settings = Settings::from_scene(&scene.solve);
    let a = granet::solver::solve(&half, &settings, None, &mut Factorizer::new(&half));
    let b = granet::solver::solve(&problem, &settings, None, &mut Factorizer::new(&problem));
    let (ca, cb) = (a.certificate.unwrap(), b.certificate.unwrap());
    assert!(ca.verified && cb.verified, "{ca:?} {cb:?}");
    assert_eq!(a.solid, b.solid);
    let off = a
        .theta
        .iter()
        .zip(&b.theta)
        .fold(0.0f64, |m, (x, y)| m.max((x - 0.5 * y).abs()));
    assert!(
        off <= 1e-9,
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

/// Warm steps on two boxes of 24² (disordered and hex): each verifies from the previous
/// step's answer, with no interior point.
#[test]
fn warm_steps_verify_from_the_previous_answer() {
    for scene in [
        granet::Scene::shear_box(24, 1, 0.02, 0.2),
        granet::Scene::shear_box(24, 0, 0.05, 0.0),
    ] {
        let mut scene = scene;
        scene.effects.steps = 4;
        let stepped = solve(&scene);
        let steps = stepped.report.steps.as_ref().expect("steps are reported");
        assert!(steps.iter().all(|s| s.verified == Some(true)), "{steps:?}");
        assert!(steps[1..].iter().all(|s| s.iterations == 0), "{steps:?}");
        assert_kkt(&stepped, 1e-9);
    }
}
