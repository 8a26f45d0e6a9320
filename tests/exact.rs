//! The exact mode: an active set identified from clarabel's output, solved on to rounding and
//! verified. Cross-checked against the reference scenes (an independent route) and the KKT
//! conditions recomputed here.

mod common;

use common::*;

/// On every reference scene the exact mode verifies its certificate, decides every contact,
/// agrees with every contact the reference decided, and matches its displacements.
#[test]
fn reference_scenes_are_verified_and_fully_decided() {
    let scenes = reference_scenes();
    if scenes.is_empty() {
        eprintln!("skipped: ../shared/reference is not beside the repository");
        return;
    }
    for (name, mut scene, expected) in scenes {
        scene.solve.tolerance = 1e-8;
        scene.solve.exact = true;
        let outcome = solve(&scene);
        let report = &outcome.report;
        let certificate = &report.solver.as_ref().unwrap().certificate;
        assert!(certificate.verified, "{name}: {certificate:?}");
        assert_eq!(
            report
                .stage_names()
                .iter()
                .filter(|s| **s == "solve.exact")
                .count(),
            1
        );
        let kkt = certificate.kkt.unwrap();
        assert!(kkt.primal <= 1e-12 && kkt.dual <= 1e-12, "{name}: {kkt:?}");
        assert_kkt(&outcome, 1e-9);
        let ours = states_of(report);
        assert!(
            ours.iter().all(|s| s == "solid" || s == "broken"),
            "{name}: undecided left"
        );
        let reference: Vec<String> = expected["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["state"].as_str().unwrap().to_string())
            .collect();
        for (e, (a, b)) in ours.iter().zip(&reference).enumerate() {
            assert!(
                b == "undecided" || a == b,
                "{name}: contact {e} ours {a}, reference {b}"
            );
        }
        let w = wall_scale(&outcome);
        let u_ref: Vec<[f64; 2]> = expected["displacements"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()])
            .collect();
        let du = max_diff2(&u_of(report), &u_ref) / w;
        assert!(
            du <= 1e-7,
            "{name}: displacements differ by {du:e} of the wall scale"
        );
    }
}

/// The exact answer does not depend on the tolerance of the clarabel solve that seeds it.
#[test]
fn exact_answer_is_independent_of_the_seed_tolerance() {
    let mut scene = small_box(8, 8);
    scene.solve.exact = true;
    let mut answers = Vec::new();
    for tolerance in [1e-7, 1e-9, 1e-11] {
        scene.solve.tolerance = tolerance;
        let outcome = solve(&scene);
        let certificate = &outcome.report.solver.as_ref().unwrap().certificate;
        if certificate.verified {
            answers.push((tolerance, u_of(&outcome.report), states_of(&outcome.report)));
        }
    }
    assert!(!answers.is_empty(), "no tolerance gave a verified answer");
    let w = wall_scale(&solve(&scene));
    for pair in answers.windows(2) {
        let du = max_diff2(&pair[0].1, &pair[1].1) / w;
        assert!(
            du <= 1e-10,
            "tolerances {:e} and {:e}: du = {du:e}",
            pair[0].0,
            pair[1].0
        );
        assert_eq!(pair[0].2, pair[1].2);
    }
}

/// An unverified attempt says so: it never claims a certificate it did not check.
#[test]
fn interior_point_output_is_not_verified() {
    let scene = small_box(6, 6);
    let report = solve(&scene).report;
    let certificate = &report.solver.as_ref().unwrap().certificate;
    assert!(!certificate.verified);
    assert!(certificate
        .detail
        .as_deref()
        .unwrap()
        .contains("interior-point"));
}
