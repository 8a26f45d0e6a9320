//! The exact mode: granet's interior point on the normal equations, a crossover to the active
//! set (or the augmented Lagrangian method), and a verified KKT certificate. Cross-checked
//! against the reference scenes (an independent route), clarabel at a tight tolerance, the
//! brute force (tests/brute_force.rs) and the KKT conditions recomputed here.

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

/// Hex shear boxes up to 16 x 16 across seeds and jitters are all verified, and agree with
/// every contact that clarabel at tolerance 1e-12 decides (an independent solver).
#[test]
fn exact_mode_verifies_small_boxes_and_agrees_with_clarabel() {
    for n in [4, 6, 8, 12, 16] {
        for seed in 0..3 {
            for jitter in [0.0, 0.05, 0.15] {
                let mut scene = small_box_variant(n, n, seed, jitter, 0.0);
                scene.solve.exact = true;
                let exact = solve(&scene);
                let label = format!("{n}x{n}, seed {seed}, jitter {jitter}");
                let ours = assert_verified_and_decided(&exact, &label);
                scene.solve.exact = false;
                scene.solve.tolerance = 1e-12;
                let clarabel = solve(&scene);
                assert_states_compatible(&ours, &states_of(&clarabel.report), &label);
                let du =
                    max_diff2(&u_of(&exact.report), &u_of(&clarabel.report)) / wall_scale(&exact);
                assert!(du <= 1e-6, "{label}: displacements differ by {du:e}");
            }
        }
    }
}

/// Boxes on which the support guess `λ >= 10 θ` keeps rows shut that are open by ~1e-12 of the
/// wall scale, so that `θ_B = 0` is inconsistent: before the crossover tried higher ratios
/// (`exact::SUPPORT_RATIOS`) nothing verified them (found by `benches/exact_sweep.py`). Each
/// verifies now by the crossover and decides every contact. Cross-checked with clarabel at
/// 1e-12: the displacements agree, and so does every contact whose elongation is clear of
/// clarabel's own residuals. Contacts open by less do not: on the 24² box contact (252, 275)
/// is open by 2.5e-10 of the wall scale in the verified answer (granet's interior point at
/// 1e-12 agrees: 2.6e-10, multiplier 1e-13), while clarabel, whose primal residual there is
/// 1.4e-11, holds it shut with a multiplier of 1e-3 and reads it solid — a neighbouring problem
/// within clarabel's residuals flips it.
#[test]
fn boxes_that_need_a_higher_support_ratio_verify() {
    for (n, seed, jitter, poly) in [(24, 0, 0.05, 0.0), (24, 1, 0.02, 0.0), (32, 0, 0.1, 0.2)] {
        let mut scene = small_box_variant(n, n, seed, jitter, poly);
        scene.solve.exact = true;
        let label = format!("{n}x{n}, seed {seed}, jitter {jitter}, polydispersity {poly}");
        let exact = solve(&scene);
        assert_verified_and_decided(&exact, &label);
        let certificate = &exact.report.solver.as_ref().unwrap().certificate;
        assert_eq!(certificate.method.as_deref(), Some("crossover"), "{label}");
        scene.solve.exact = false;
        scene.solve.solver = granet::scene::Solver::Clarabel;
        scene.solve.tolerance = 1e-12;
        let clarabel = solve(&scene);
        let w = wall_scale(&exact);
        let du = max_diff2(&u_of(&exact.report), &u_of(&clarabel.report)) / w;
        assert!(du <= 1e-6, "{label}: displacements differ by {du:e}");
        // Clear of clarabel's residuals: a thousand times its primal residual (relative to the
        // wall scale, like the elongations here).
        let residual = clarabel.report.solver.as_ref().unwrap().kkt.primal;
        let clear = 1e3 * residual.max(1e-12);
        let theirs = clarabel.report.contacts.as_ref().unwrap();
        for (e, (c, other)) in exact
            .report
            .contacts
            .as_ref()
            .unwrap()
            .iter()
            .zip(theirs)
            .enumerate()
        {
            if c.state == "broken" && c.elongation / w < clear {
                continue;
            }
            let clash = (c.state == "solid" && other.state == "broken")
                || (c.state == "broken" && other.state == "solid");
            assert!(
                !clash,
                "{label}: contact {e} is {} (elongation {:e} of the wall scale) and {} in clarabel's",
                c.state,
                c.elongation / w,
                other.state
            );
        }
    }
}

/// A 64 × 64 sweep box (`python benches/exact_sweep.py --sizes 64`: seed 5, jitter 0.02) where
/// no support ratio verifies and the multiplier search with the displacements fixed fails from
/// the round nearest valid, after the first interior-point stage and after the resume to 1e-16
/// alike; from the third nearest round of the resume it verifies (121 factorizations). With
/// one start only the whole exact route failed there and the pipeline fell back to clarabel
/// (checked on the code before `exact::MULTIPLIER_STARTS`).
#[test]
fn a_box_whose_nearest_multiplier_search_fails_verifies() {
    let mut scene = small_box_variant(64, 64, 5, 0.02, 0.0);
    scene.solve.exact = true;
    let exact = solve(&scene);
    assert_verified_and_decided(&exact, "64x64, seed 5, jitter 0.02");
    let certificate = &exact.report.solver.as_ref().unwrap().certificate;
    assert_eq!(certificate.method.as_deref(), Some("crossover"));
}

/// The committed hard case `examples/scenes/hard-exact-200.toml` (40,000 disks): no support
/// ratio and no multiplier search with the displacements fixed verifies it, the crossover's
/// exchanges do (before them the route failed and clarabel's unverified answer was reported).
/// Verified, every contact decided, the KKT conditions recomputed here, and no clarabel stage.
/// 37.6 s in a release build (sixteenth session): `cargo test --release --all-features --test
/// exact -- --ignored`.
#[test]
#[ignore = "slow: cargo test --release --all-features --test exact -- --ignored"]
fn the_committed_hard_box_verifies() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/hard-exact-200.toml"
    );
    let scene = granet::Scene::from_file(path).expect("the committed scene reads");
    let exact = solve(&scene);
    assert_verified_and_decided(&exact, "hard-exact-200");
    let solver = exact.report.solver.as_ref().unwrap();
    assert_eq!(solver.certificate.method.as_deref(), Some("crossover"));
    let stages = exact.report.stage_names();
    assert!(stages.contains(&"solve.exact"), "{stages:?}");
    assert!(!stages.iter().any(|s| s.contains("clarabel")), "{stages:?}");
}

/// Started from its own verified answer, the exact solve verifies again at once: one crossover
/// round, no interior-point iteration (the warm start of load steps).
#[test]
fn a_verified_answer_is_a_fixed_point() {
    let scene = granet::Scene::default_scene();
    let built = granet::Built::new(&scene).unwrap();
    let problem = built.assemble(&scene);
    let cold = granet::exact::solve(&problem, None);
    assert!(cold.certificate.verified, "{:?}", cold.certificate);
    let warm = granet::exact::solve(
        &problem,
        Some(granet::exact::Start {
            z: &cold.z,
            lambda: &cold.lambda,
        }),
    );
    assert!(warm.certificate.verified, "{:?}", warm.certificate);
    assert_eq!(warm.certificate.interior_point_iterations, 0);
    assert!(
        warm.certificate.factorizations <= 2,
        "{:?}",
        warm.certificate
    );
    let dz = max_diff(&warm.z, &cold.z);
    assert!(dz <= 1e-12, "{dz:e}");
}

/// An empty constraint set in exact mode is reported infeasible (clarabel's certificate), with
/// no displacements and no claim of a verified answer.
#[test]
fn exact_mode_reports_infeasible_scenes() {
    let mut scene = squeeze_scene(0.01);
    scene.solve.exact = true;
    let report = granet::run(&scene).expect("runs");
    assert_eq!(report.status, "infeasible");
    assert!(report.displacements.is_none());
    assert!(!report.solver.as_ref().unwrap().certificate.verified);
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

/// From the verified displacements with a multiplier that is not a valid one (every row that is
/// shut gets 0.5 more, so the multiplier nearest it has negative entries), the crossover finds
/// a non-negative multiplier with the displacements fixed: verified, the same displacements,
/// and a multiplier this test checks itself (λ >= 0, zero on open rows, stationarity).
#[test]
fn a_wrong_multiplier_is_repaired_with_the_displacements_fixed() {
    for (nx, ny) in [(16, 16), (24, 24)] {
        let mut scene = small_box(nx, ny);
        scene.solve.exact = true;
        let built = granet::Built::new(&scene).unwrap();
        let problem = built.assemble(&scene);
        let cold = granet::exact::solve(&problem, None);
        assert!(cold.certificate.verified, "{:?}", cold.certificate);
        let lambda: Vec<f64> = cold
            .theta
            .iter()
            .zip(&cold.lambda)
            .map(|(&t, &l)| if t.abs() <= 1e-12 { l + 0.5 } else { l })
            .collect();
        let start = granet::exact::Start {
            z: &cold.z,
            lambda: &lambda,
        };
        let mut factorizer = granet::normal::Factorizer::new(&problem);
        let warm = granet::exact::polish(&problem, start, &mut factorizer);
        let label = format!("{nx}×{ny}");
        assert!(warm.certificate.verified, "{label}: {:?}", warm.certificate);
        assert_eq!(warm.certificate.method, "crossover", "{label}");
        assert!(
            warm.certificate.iterations >= 2,
            "{label}: {:?}",
            warm.certificate
        );
        let dz = max_diff(&warm.z, &cold.z);
        assert!(dz <= 1e-11, "{label}: dz = {dz:e}");
        // The certificate recomputed from the returned pair.
        let theta = problem.theta(&warm.z);
        assert!(warm.lambda.iter().all(|&l| l >= 0.0), "{label}");
        let mut g: Vec<f64> = (0..problem.rows.len())
            .map(|r| problem.kappa * theta[r] - problem.delta_scaled[r] - warm.lambda[r])
            .collect();
        let scale = problem
            .rt_mul(&problem.delta_scaled)
            .iter()
            .fold(1.0f64, |m, v| m.max(v.abs()));
        g = problem.rt_mul(&g);
        let stationarity = g.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
        assert!(
            stationarity <= 1e-11,
            "{label}: stationarity {stationarity:e}"
        );
        for (r, (&t, &l)) in theta.iter().zip(&warm.lambda).enumerate() {
            assert!(t >= -1e-12, "{label}: row {r} θ = {t:e}");
            assert!(
                l == 0.0 || t.abs() <= 1e-12,
                "{label}: row {r} θ = {t:e}, λ = {l:e}"
            );
        }
    }
}

/// A support that does not fix the displacements (a small d: the minimizer lies inside a face,
/// and every support guess, 209 rows for 160 unknowns, is rank-deficient) is solved as
/// `min f` subject to `θ_B = 0`. Case 281 of `granet stress --cases 1000 --seed 0`, the one
/// exact run there that did not verify before (the crossover had no round to run, the
/// augmented Lagrangian method failed, clarabel answered unverified), now verifies in the
/// crossover, and its KKT residuals are recomputed by `common::assert_kkt`.
#[test]
fn a_rank_deficient_support_is_solved_with_the_displacements_free() {
    // 209 solid rows of rank 148 for 160 unknowns (a dense SVD of the active rows in a
    // throwaway numpy check agreed).
    assert_eq!(stress_case_by_the_crossover(0, 281), (209, 148));
}

/// Case `case` of `granet stress --cases 1000 --seed {seed}`, an exact-mode case, with its
/// contacts reported.
fn stress_case(seed: u64, case: usize) -> granet::Scene {
    let settings = granet::stress::StressSettings::default();
    let (mut scene, _) =
        granet::stress::random_scene(seed, case, settings.max_side, settings.exact_fraction);
    assert!(scene.solve.exact, "case {case} is an exact-mode case");
    scene.outputs.contacts = true;
    scene
}

/// Stress case `case` of `granet stress --seed seed`, an exact-mode case: verified by the
/// crossover, every contact decided, the KKT residuals recomputed (`common::assert_kkt`), and
/// the certificate's active count and rank equal to the solid rows' count and dense rank,
/// which it returns with the certificate's detail.
fn stress_case_by_the_crossover_with_detail(seed: u64, case: usize) -> (usize, usize, String) {
    let outcome = solve(&stress_case(seed, case));
    assert_verified_and_decided(&outcome, &format!("stress seed {seed}, case {case}"));
    let certificate = &outcome.report.solver.as_ref().unwrap().certificate;
    assert_eq!(certificate.method.as_deref(), Some("crossover"));
    let (rank, solid) = solid_rows_rank(&outcome);
    assert_eq!(certificate.active, Some(solid));
    assert_eq!(certificate.rank, Some(rank));
    (solid, rank, certificate.detail.clone().unwrap_or_default())
}

/// [`stress_case_by_the_crossover_with_detail`] without the detail.
fn stress_case_by_the_crossover(seed: u64, case: usize) -> (usize, usize) {
    let (solid, rank, _) = stress_case_by_the_crossover_with_detail(seed, case);
    (solid, rank)
}

/// A rank-deficient support with a slow direction: case 16 of `granet stress --cases 1000
/// --seed 2` (9 × 16 disks, 196 unknowns). The interior point's support at the first ratio is
/// the active set itself, 197 rows of rank 176, whose smallest nonzero singular value is
/// 1.07e-3. With the penalty of the displacement iterations at 100κ, `θ_B = 0` stalled at
/// 3.7e-12 and no route verified (clarabel answered unverified); at `EQUALITY_PENALTY` = 1e8κ
/// and the multiplier computed afresh at `z` it verifies in the first round. Cross-checked
/// (throwaway scipy check, not kept): Lawson–Hanson NNLS on the least-distance dual
/// finds the same 197 rows at `θ <= 1.5e-14` (the next at 1.05e-8) with a multiplier of 176
/// independent rows, all at least 1.5e-3; from that point granet's crossover verifies in one
/// round.
#[test]
fn a_rank_deficient_support_with_a_slow_direction_verifies() {
    assert_eq!(stress_case_by_the_crossover(2, 16), (197, 176));
}

/// Nearly linear programs (`κ` of 1.8e-7 and 9.5e-12: cases 47 and 678 of `granet stress
/// --cases 1000 --seed 8`), whose multipliers reach 2,004 and 1,499 along force chains: from
/// the default start (multipliers 1) the interior point jams at a gap of 3e-3 and 5e-3; from
/// the rescaled start (`ipm::RESCALED_START`) each verifies. Before, neither verified and
/// clarabel answered with KKT residuals of 2.4e-7 and 3.1e-10 (clarabel in Python at 1e-12
/// ends `AlmostSolved` on case 47, rows violated by 1.6e-9: a throwaway check).
///
/// Case 47's 266 solid rows are robust: the same count comes back when every `ã_e` is moved
/// by up to 1e-14 at random ([`perturbed_data_keep_a_robust_count_and_move_a_fragile_one`]).
/// Case 678's count is not a property of the problem at double precision: under the same
/// perturbations, each answer verified, it ranges from 541 to 558 (559 unperturbed before
/// `Row::dot` formed `q · (z_j - z_i)`, 557 after). The rows that change state carry
/// multipliers of at most 0.11 (against a largest of 1.7e3 to 1.9e3) and open by at most
/// 3.3e-9 of the wall scale.
/// Both unperturbed supports, of 559 and 557 rows, are inconsistent by 3.9e-13 even in
/// 50-digit arithmetic, and their smallest singular value is 1.8e-5. So the test asserts the
/// rank and a count within that range (docs/exact-history.md, twenty-fifth session).
#[test]
fn nearly_linear_programs_verify_from_the_rescaled_start() {
    // Solid rows and their rank: both answers fix every displacement (242 and 442 unknowns);
    // the default start did jam (without the rescaled start these would not verify).
    for (case, solid_range, expected_rank) in [(47, 266..=266, 242), (678, 541..=559, 442)] {
        let (solid, rank, detail) = stress_case_by_the_crossover_with_detail(8, case);
        assert!(solid_range.contains(&solid), "case {case}: {solid} solid");
        assert_eq!(rank, expected_rank, "case {case}");
        assert!(detail.contains("(no progress)"), "case {case}: {detail}");
    }
}

/// The solid count under a perturbation of the data far below the certificate's tolerance:
/// `ã` moved by up to 1e-14 at random on every row (four draws), each answer verified. Case 47
/// of `granet stress --cases 1000 --seed 8` keeps its 266 solid rows of rank 242 every time.
/// Case 678 keeps its rank, 442, but not its count: in eleven draws it ranged from 541 to
/// 558 (559 or 557 unperturbed, by the rounding of `R z`), the rows that change state of
/// multiplier at most 0.11 against a largest of 1.7e3 to 1.9e3 (docs/exact-history.md,
/// twenty-fifth session).
#[test]
fn perturbed_data_keep_a_robust_count_and_move_a_fragile_one() {
    use rand::{Rng, SeedableRng};
    for (case, solid_range, rank) in [(47, 266..=266, 242), (678, 541..=559, 442)] {
        let scene = stress_case(8, case);
        let problem = granet::Built::new(&scene).unwrap().assemble(&scene);
        for draw in 1..=4u64 {
            let mut perturbed = problem.clone();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(draw);
            for a in &mut perturbed.a_scaled {
                *a += 1e-14 * (2.0 * rng.random::<f64>() - 1.0);
            }
            let answer = granet::exact::solve(&perturbed, None);
            let c = &answer.certificate;
            let label = format!("case {case}, draw {draw}");
            assert!(c.verified, "{label}: {c:?}");
            assert!(
                solid_range.contains(&c.active),
                "{label}: {} solid",
                c.active
            );
            assert_eq!(c.rank, Some(rank), "{label}");
        }
    }
}

/// The same nearly linear programs with `solver = "ipm"` (no exact mode): the interior point
/// jams from the default start and converges from the rescaled one, and its answer passes the
/// KKT check recomputed from the report and lies within the tolerance of the verified one.
/// Before the retry, `solver = "ipm"` ended `solver_failed` on both.
#[test]
fn the_interior_point_alone_restarts_at_scale_after_a_jam() {
    for case in [47, 678] {
        let mut scene = stress_case(8, case);
        let exact = solve(&scene);
        assert_verified_and_decided(&exact, &format!("case {case}"));
        scene.solve.exact = false;
        scene.solve.solver = granet::scene::Solver::Ipm;
        let ipm = solve(&scene);
        let status = &ipm.report.solver.as_ref().unwrap().status;
        assert!(
            status.starts_with("from the rescaled start: converged")
                && status.contains("(no progress)"),
            "case {case}: {status}"
        );
        assert_kkt(&ipm, 10.0 * scene.solve.tolerance);
        let w = wall_scale(&exact);
        let du = max_diff2(&u_of(&exact.report), &u_of(&ipm.report)) / w;
        assert!(du <= 1e-5, "case {case}: displacements differ by {du:e}");
    }
}

/// A start whose crossover fails: the interior point then starts near it
/// (`ipm::Iterate::near`) before its default point. The answer at 14/32 of the sweep box's
/// motion, extrapolated to 15/32: the crossover from it fails there (a few rows with
/// multipliers of 1e-7 to 1e-3 that open or shut together, docs/exact-history.md, thirteenth
/// session); from near it the interior point verifies in fewer iterations than from its
/// default point (61 against 92 when this came; 106 factorizations against 120, the failed
/// crossover's counted in the first).
#[test]
fn a_start_whose_crossover_fails_starts_the_interior_point_near_it() {
    // The box of `python benches/exact_sweep.py` with side 64, seed 2, jitter 0.02.
    let mut scene = granet::Scene::shear_box(64, 2, 0.02, 0.0);
    scene.solve.exact = true;
    let built = granet::Built::new(&scene).unwrap();
    let problem = built.assemble(&scene);
    let before = problem.with_motion_fraction(14.0 / 32.0);
    let step = problem.with_motion_fraction(15.0 / 32.0);
    let previous = granet::exact::solve(&before, None);
    assert!(previous.certificate.verified, "{:?}", previous.certificate);
    let z: Vec<f64> = previous.z.iter().map(|v| v * 15.0 / 14.0).collect();
    let start = granet::exact::Start {
        z: &z,
        lambda: &previous.lambda,
    };
    let warm = granet::exact::solve(&step, Some(start));
    let cold = granet::exact::solve(&step, None);
    for (label, answer) in [("warm", &warm), ("cold", &cold)] {
        assert!(
            answer.certificate.verified,
            "{label}: {:?}",
            answer.certificate
        );
    }
    let detail = &warm.certificate.detail;
    assert!(
        detail.starts_with("verified; from the start: the crossover did not verify"),
        "{detail}"
    );
    assert!(
        warm.certificate.interior_point_iterations < cold.certificate.interior_point_iterations,
        "near the start {}, default {}",
        warm.certificate.interior_point_iterations,
        cold.certificate.interior_point_iterations
    );
    let scale = cold.z.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let dz = max_diff(&warm.z, &cold.z) / scale;
    assert!(dz <= 1e-9, "{dz:e}");
}
