//! The certified answer (the default): granet's interior point, the projection onto the optimal
//! face and the backward-error certificate. Cross-checked against the reference scenes (an
//! independent route), clarabel, the KKT conditions recomputed here from the geometry, the
//! perturbed problem the certificate names, and the brute force (tests/brute_force.rs).

mod common;

use common::*;
use granet::solver::types::{Route, Unverified};
use granet::solver::{self, PhaseKind, Settings, Status};
use granet::unstable::solver::certify;
use granet::unstable::solver::normal::Factorizer;
use granet::State;

/// On every reference scene the certified answer decides every contact, agrees with every
/// contact the reference decided, and matches its displacements.
#[test]
fn reference_scenes_are_certified_and_fully_decided() {
    for (name, mut scene, expected) in reference_scenes() {
        scene.solve.tolerance = 1e-8;
        let outcome = solve(&scene);
        let report = &outcome.report;
        let ours = assert_verified_and_decided(&outcome, &name);
        assert_eq!(
            report
                .stage_names()
                .iter()
                .filter(|s| **s == "solve.exact")
                .count(),
            1
        );
        let certificate = &report.solver.as_ref().unwrap().certificate;
        assert!(certificate.epsilon <= 1e-10, "{name}: {certificate:?}");
        for (e, (&a, c)) in ours
            .iter()
            .zip(expected["contacts"].as_array().unwrap())
            .enumerate()
        {
            let b = state(c["state"].as_str().unwrap());
            // The reference calls a contact within one wall group solid.
            assert!(
                b == State::Undecided || a == b || (a == State::InGroup && b == State::Solid),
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

/// Hex shear boxes up to 16 x 16 across seeds and jitters are all certified, and agree with
/// every contact that clarabel at tolerance 1e-12 decides (an independent solver).
#[test]
fn small_boxes_are_certified_and_agree_with_clarabel() {
    for n in [4, 6, 8, 12, 16] {
        for seed in 0..3 {
            for jitter in [0.0, 0.05, 0.15] {
                let mut scene = small_box_variant(n, n, seed, jitter, 0.0);
                let certified = solve(&scene);
                let label = format!("{n}x{n}, seed {seed}, jitter {jitter}");
                let ours = assert_verified_and_decided(&certified, &label);
                scene.solve.exact = false;
                scene.solve.solver = granet::scene::Solver::Clarabel;
                scene.solve.tolerance = 1e-12;
                let clarabel = solve(&scene);
                assert_states_compatible(&ours, &states_of(&clarabel.report), &label);
                let du = max_diff2(&u_of(&certified.report), &u_of(&clarabel.report))
                    / wall_scale(&certified);
                assert!(du <= 1e-6, "{label}: displacements differ by {du:e}");
            }
        }
    }
}

/// Larger boxes with contacts open by 1e-12 to 1e-9 of the wall scale (the near-degenerate
/// rows that decide how far the interior point must go): each is certified, with every contact
/// decided and the KKT conditions recomputed here within 1e-9.
#[test]
fn boxes_with_nearly_shut_open_contacts_are_certified() {
    for (n, seed, jitter, poly) in [(24, 0, 0.05, 0.0), (24, 1, 0.02, 0.0), (32, 0, 0.1, 0.2)] {
        let scene = small_box_variant(n, n, seed, jitter, poly);
        let label = format!("{n}x{n}, seed {seed}, jitter {jitter}, polydispersity {poly}");
        assert_verified_and_decided(&solve(&scene), &label);
    }
}

/// The committed hard box (`examples/scenes/hard-200.toml`, 40,000 disks) is certified.
#[test]
#[ignore = "slow in a debug build: cargo test --release --test certified -- --ignored"]
fn the_committed_hard_box_is_certified() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/hard-200.toml");
    let scene = granet::Scene::from_file(path).expect("the committed scene");
    assert_verified_and_decided(&solve(&scene), "hard-200");
}

/// Started from its own certified answer, the solve verifies again at once from the warm
/// projection: no interior-point iteration, a few factorizations, the same displacements.
#[test]
fn a_certified_answer_restarts_warm_without_an_interior_point() {
    let scene = granet::Scene::default_scene();
    let problem = granet::Built::new(&scene).unwrap().assemble(&scene);
    let settings = Settings::from_scene(&scene.solve);
    let mut factorizer = Factorizer::new(&problem);
    let cold = solver::solve(&problem, &settings, None, &mut factorizer);
    assert!(cold.certificate.as_ref().unwrap().verified, "{cold:?}");
    let warm = solver::solve(
        &problem,
        &settings,
        Some(solver::Warm {
            z: &cold.z,
            lambda: &cold.lambda,
        }),
        &mut factorizer,
    );
    let certificate = warm.certificate.as_ref().unwrap();
    assert!(certificate.verified, "{certificate:?}");
    assert_eq!(certificate.method, Some(Route::WarmProjection));
    assert_eq!(certificate.interior_point_iterations, 0);
    assert!(certificate.factorizations <= 4, "{certificate:?}");
    assert!(warm.phases.iter().all(|p| p.kind == PhaseKind::Projection));
    assert_eq!(warm.solid, cold.solid);
    let dz = max_diff(&warm.z, &cold.z);
    assert!(dz <= 1e-9, "{dz:e}");
}

/// A warm start far from the answer (every multiplier 1, the displacements zero) does not
/// verify by itself; the interior point runs after it, cold, and certifies.
#[test]
fn a_poor_warm_start_hands_over_to_the_interior_point() {
    let scene = small_box(12, 12);
    let problem = granet::Built::new(&scene).unwrap().assemble(&scene);
    let settings = Settings::from_scene(&scene.solve);
    let z = vec![0.0; problem.unknowns()];
    let lambda = vec![1.0; problem.rows.len()];
    let answer = solver::solve(
        &problem,
        &settings,
        Some(solver::Warm {
            z: &z,
            lambda: &lambda,
        }),
        &mut Factorizer::new(&problem),
    );
    let certificate = answer.certificate.as_ref().unwrap();
    assert!(certificate.verified, "{certificate:?}");
    assert_eq!(certificate.method, Some(Route::Projection));
    assert_eq!(answer.phases[0].kind, PhaseKind::Projection);
    assert!(answer
        .phases
        .iter()
        .any(|p| p.kind == PhaseKind::InteriorPoint));
}

/// An empty constraint set is reported infeasible (clarabel's certificate), with no
/// displacements and no claim of a certified answer.
#[test]
fn infeasible_scenes_are_reported_with_clarabels_certificate() {
    let scene = squeeze_scene(0.01);
    let report = granet::run(&scene).expect("runs");
    assert_eq!(report.status, Status::Infeasible);
    assert!(report.displacements.is_none());
    let solver = report.solver.as_ref().unwrap();
    assert!(!solver.certificate.verified);
    assert!(solver
        .phases
        .iter()
        .any(|p| p.kind == PhaseKind::Clarabel && p.end == granet::solver::PhaseEnd::Infeasible));
}

/// The interior point alone (`exact = false`) claims no certificate and says none was asked.
#[test]
fn the_interior_point_alone_asks_no_certificate() {
    let mut scene = small_box(6, 6);
    scene.solve.exact = false;
    let report = solve(&scene).report;
    let certificate = &report.solver.as_ref().unwrap().certificate;
    assert!(!certificate.verified);
    assert_eq!(certificate.reason, Some(Unverified::NotAsked));
    assert_eq!(certificate.method, None);
}

/// Case `case` of `granet stress --cases 1000 --seed {seed}`, with its contacts reported.
fn stress_case(seed: u64, case: usize) -> granet::Scene {
    let settings = granet::stress::StressSettings::default();
    let (mut scene, _) =
        granet::stress::random_scene(seed, case, settings.max_side, settings.exact_fraction);
    assert!(scene.solve.exact, "case {case} is certified");
    scene.outputs.contacts = true;
    scene
}

/// Stress case `case` of `granet stress --seed seed`: certified, every contact decided, the
/// KKT residuals recomputed; returns the solid rows' count and their dense rank.
fn certified_stress_case(seed: u64, case: usize) -> (usize, usize) {
    let outcome = solve(&stress_case(seed, case));
    assert_verified_and_decided(&outcome, &format!("stress seed {seed}, case {case}"));
    let certificate = &outcome.report.solver.as_ref().unwrap().certificate;
    let (rank, solid) = solid_rows_rank(&outcome);
    let boundary = outcome.report.states.unwrap().solid - solid;
    assert_eq!(certificate.active + boundary, solid + boundary);
    (solid, rank)
}

/// Solid rows that do not fix the displacements (a small `d`: the minimizer lies inside a face):
/// case 281 of `granet stress --seed 0`, 209 solid rows of rank 148 for 160 unknowns, and case
/// 16 of `--seed 2`, 197 rows of rank 176 for 196 unknowns with a smallest nonzero singular
/// value of 1.07e-3 (both ranks by a dense SVD here).
#[test]
fn rank_deficient_solid_rows_are_certified() {
    assert_eq!(certified_stress_case(0, 281), (209, 148));
    assert_eq!(certified_stress_case(2, 16), (197, 176));
}

/// Nearly linear programs (`κ` of 1.8e-7 and 9.5e-12: cases 47 and 678 of `granet stress
/// --seed 8`), whose multipliers reach 2,004 and 1,499 along force chains. Both solid sets fix
/// every displacement (242 and 442 unknowns). Case 678's solid count is not a property of the
/// problem at double precision (rows open by up to 3e-9 of the wall scale trade places under
/// perturbations of `a` by 1e-14), so a range is asserted.
#[test]
fn nearly_linear_programs_are_certified() {
    for (case, solid_range, expected_rank) in [(47, 266..=266, 242), (678, 541..=559, 442)] {
        let (solid, rank) = certified_stress_case(8, case);
        assert!(solid_range.contains(&solid), "case {case}: {solid} solid");
        assert_eq!(rank, expected_rank, "case {case}");
    }
}

/// The same nearly linear programs with the interior point alone: it jams from the cold start
/// and converges from the rescaled one, and its answer passes the KKT check recomputed from the
/// report and lies within the tolerance of the certified one.
#[test]
fn the_interior_point_alone_restarts_at_scale_after_a_jam() {
    for case in [47, 678] {
        let mut scene = stress_case(8, case);
        let certified = solve(&scene);
        assert_verified_and_decided(&certified, &format!("case {case}"));
        scene.solve.exact = false;
        scene.solve.solver = granet::scene::Solver::Ipm;
        let ipm = solve(&scene);
        let phases = &ipm.report.solver.as_ref().unwrap().phases;
        assert_eq!(
            phases[0].end,
            granet::solver::PhaseEnd::Jammed,
            "{phases:?}"
        );
        assert_eq!(
            phases[1].kind,
            PhaseKind::RescaledInteriorPoint,
            "{phases:?}"
        );
        assert_eq!(phases[1].end, granet::solver::PhaseEnd::Done, "{phases:?}");
        assert_kkt(&ipm, 10.0 * scene.solve.tolerance);
        let w = wall_scale(&certified);
        let du = max_diff2(&u_of(&certified.report), &u_of(&ipm.report)) / w;
        assert!(du <= 1e-5, "case {case}: displacements differ by {du:e}");
    }
}

/// The certificate's meaning, checked from outside: with the imposed elongations and the
/// pre-stress moved by the perturbation the certificate names (each within `ε` of its scale),
/// the answer is the exact KKT point of the perturbed problem — its solid rows shut, its broken
/// rows open, its multipliers non-negative and zero on the broken rows, stationarity to
/// rounding, all recomputed here with a dense `R` assembled from the geometry — and solving
/// the perturbed problem again gives the same solid set and displacements.
#[test]
fn the_answer_is_the_exact_kkt_point_of_the_perturbed_data() {
    let scenes = [
        ("default", granet::Scene::default_scene()),
        ("disordered 16²", small_box_variant(16, 16, 2, 0.2, 0.2)),
        ("stress seed 8 case 47", stress_case(8, 47)),
        ("stress seed 0 case 281", stress_case(0, 281)),
    ];
    for (name, scene) in scenes {
        let outcome = solve(&scene);
        assert_verified_and_decided(&outcome, name);
        let problem = outcome.problem.as_ref().unwrap();
        let solution = outcome.solution.as_ref().unwrap();
        let solid = solution.solid.as_ref().expect("a certified set");
        let be = certify::recheck(problem, solution).expect("RᵀR factors");
        let epsilon = solution.certificate.as_ref().unwrap().epsilon;
        assert!(be.epsilon() <= 2.0 * epsilon.max(1e-15), "{name}: {be:?}");
        let (da, dd) = (&be.delta_a, &be.delta_delta);
        let a_max = da.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(a_max <= 1e-10, "{name}: |Δa| = {a_max:e}");
        let delta_scale = problem
            .delta_scaled
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(problem.kappa);
        let d_max = dd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(d_max <= 1e-10 * delta_scale, "{name}: |Δδ| = {d_max:e}");
        // The perturbed problem, checked with the dense R of the geometry.
        let dense = dense(&outcome);
        assert_eq!(dense.edge.len(), problem.rows.len());
        let z = nalgebra::DVector::from_column_slice(&solution.z);
        let rz = &dense.r * &z;
        let mut stationarity = nalgebra::DVector::zeros(problem.rows.len());
        let mut largest = 0.0f64;
        for r in 0..problem.rows.len() {
            let theta = rz[r] + problem.a_scaled[r] + da[r];
            let lambda = be.lambda[r];
            if solid[r] {
                assert!(
                    theta.abs() <= 1e-15,
                    "{name}: solid row {r}: θ' = {theta:e}"
                );
                assert!(lambda >= 0.0, "{name}: row {r}: λ = {lambda:e}");
            } else {
                assert!(theta > 0.0, "{name}: broken row {r}: θ' = {theta:e}");
                assert_eq!(lambda, 0.0, "{name}: broken row {r}");
            }
            let theta = if solid[r] { 0.0 } else { theta };
            let w = problem.kappa * theta - (problem.delta_scaled[r] + dd[r]) - lambda;
            stationarity[r] = w;
            largest = largest
                .max((problem.kappa * theta).abs())
                .max(problem.delta_scaled[r].abs())
                .max(lambda.abs());
        }
        let residual = dense.r.transpose() * stationarity;
        let worst = residual.amax() / largest.max(1.0);
        assert!(worst <= 1e-13, "{name}: stationarity {worst:e}");
        // Solved again, the perturbed problem gives the same answer.
        let mut perturbed = problem.clone();
        for r in 0..problem.rows.len() {
            perturbed.a_scaled[r] += da[r];
            perturbed.delta_scaled[r] += dd[r];
        }
        let settings = Settings::from_scene(&scene.solve);
        let again = solver::solve(
            &perturbed,
            &settings,
            None,
            &mut Factorizer::new(&perturbed),
        );
        assert!(again.certificate.as_ref().unwrap().verified, "{name}");
        let moved = max_diff(&again.z, &solution.z);
        assert!(moved <= 1e-8, "{name}: displacements moved by {moved:e}");
        let again_solid = again.solid.as_ref().unwrap();
        let theta = perturbed.theta(&solution.z);
        for r in 0..problem.rows.len() {
            if again_solid[r] != solid[r] {
                assert!(
                    theta[r].abs() <= 1e-10,
                    "{name}: row {r} changed state with θ' = {:e}",
                    theta[r]
                );
            }
        }
    }
}

/// The certificate recomputed from the returned answer alone ([`certify::recheck`], one fresh
/// factorization of `RᵀR`) agrees with the one the solve reported.
#[test]
fn the_certificate_recomputed_from_the_answer_agrees() {
    for n in [8, 16, 24] {
        let scene = small_box_variant(n, n, 1, 0.1, 0.1);
        let outcome = solve(&scene);
        let reported = outcome.report.solver.as_ref().unwrap().certificate.clone();
        let again = certify::recheck(
            outcome.problem.as_ref().unwrap(),
            outcome.solution.as_ref().unwrap(),
        )
        .unwrap();
        assert!(reported.verified, "{n}: {reported:?}");
        assert!(
            again.epsilon() <= 2.0 * reported.epsilon.max(1e-15),
            "{n}: {} against {}",
            again.epsilon(),
            reported.epsilon
        );
    }
}
