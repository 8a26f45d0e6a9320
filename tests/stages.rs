//! Only what the scene calls for runs, and the result has the contract's
//! shape: `check` is `build` + `checks`; without impenetrability one Cholesky solve that equals
//! a dense least-squares solve; without pre-stress `d_e = 0`; outputs switch stages off.

use granet::solver::Status;
use granet::State;
mod common;

use common::*;
use granet::scene::Delta;
use granet::Scene;

fn names(report: &granet::Report) -> Vec<&str> {
    report.stages.iter().map(|s| s.name.as_str()).collect()
}

/// `names` contains `want` in this order (other stages may sit in between).
fn assert_in_order(report: &granet::Report, want: &[&str]) {
    let got = names(report);
    let mut at = 0;
    for w in want {
        match got[at..].iter().position(|g| g == w) {
            Some(k) => at += k + 1,
            None => panic!("stage {w:?} missing or out of order in {got:?}"),
        }
    }
    for s in &report.stages {
        assert!(s.seconds >= 0.0 && s.seconds.is_finite(), "{s:?}");
    }
}

fn small() -> Scene {
    let mut s = small_box(6, 6);
    s.solve.tolerance = 1e-10;
    s
}

#[test]
fn check_runs_build_and_checks_only() {
    let report = granet::check(&small()).expect("check");
    assert_eq!(names(&report), ["build", "checks"]);
    assert_eq!(report.status, Status::NotSolved);
    assert!(report.displacements.is_none());
    assert!(report.contacts.is_none());
    assert!(report.energy.is_none());
    assert!(report.solver.is_none());
    assert!(report.hypotheses.is_some());
    // The JSON says the same.
    let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
    assert!(json.get("displacements").is_none());
    let stages: Vec<&str> = json["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(stages, ["build", "checks"]);
}

/// The default run: no checks stage, the certified route (granet's interior point, then a
/// projection that verifies), every contact decided.
#[test]
fn a_default_run_has_no_checks_stage_and_is_certified() {
    let report = granet::run(&small()).expect("run");
    assert_eq!(report.status, Status::Optimal);
    assert_in_order(
        &report,
        &["build", "assemble", "solve", "analysis", "output"],
    );
    let n = names(&report);
    assert!(!n.contains(&"checks"), "{n:?}");
    assert!(
        n.contains(&"solve.exact")
            && !n.contains(&"solve.clarabel")
            && !n.contains(&"solve.cholesky"),
        "{n:?}"
    );
    let solver = report.solver.as_ref().unwrap();
    assert_eq!(solver.name, granet::solver::Method::Exact);
    assert!(solver.certificate.verified, "{solver:?}");
    let kinds: Vec<_> = solver.phases.iter().map(|p| p.kind).collect();
    assert_eq!(
        kinds.first(),
        Some(&granet::solver::PhaseKind::InteriorPoint)
    );
    assert_eq!(kinds.last(), Some(&granet::solver::PhaseKind::Projection));
    assert_eq!(report.states.unwrap().undecided, 0);
    assert!(report.hypotheses.is_none());
}

/// `exact = false`: granet's interior point alone (`solver = "auto"`); it converges here, so
/// clarabel never runs.
#[test]
fn the_interior_point_alone_runs_without_clarabel_when_it_converges() {
    let mut scene = small();
    scene.solve.exact = false;
    let report = granet::run(&scene).expect("run");
    let n = names(&report);
    assert!(
        n.contains(&"solve.ipm") && !n.contains(&"solve.clarabel"),
        "{n:?}"
    );
    assert_eq!(
        report.solver.as_ref().unwrap().name,
        granet::solver::Method::Ipm
    );
}

/// `solver = "auto"` resumes its interior point when the cap stops it still progressing,
/// instead of starting clarabel from scratch: the default scene's interior point needs 16
/// iterations; with `max_iter = 10` `auto` answers with it in 16 (before: clarabel answered),
/// while `solver = "ipm"` keeps the cap and stops at 10.
#[test]
fn auto_resumes_its_interior_point_past_the_cap() {
    let mut scene = Scene::default_scene();
    scene.solve.exact = false;
    scene.solve.max_iter = 10;
    let report = granet::run(&scene).expect("run");
    assert_eq!(report.status, Status::Optimal);
    let solver = report.solver.as_ref().unwrap();
    assert_eq!(solver.name, granet::solver::Method::Ipm, "{solver:?}");
    assert!(
        (11..=20).contains(&solver.iterations),
        "{} iterations",
        solver.iterations
    );
    assert!(!names(&report).contains(&"solve.clarabel"));
    scene.solve.solver = granet::scene::Solver::Ipm;
    scene.solve.exact = false;
    let capped = granet::run(&scene).expect("run");
    assert_eq!(capped.status, Status::SolverFailed);
    assert_eq!(capped.solver.as_ref().unwrap().iterations, 10);
}

/// `solver = "auto"` on an empty constraint set: granet's interior point does not converge
/// (it certifies nothing), clarabel runs after it and its Farkas certificate says `infeasible`;
/// the phases record both, in that order.
#[test]
fn auto_falls_back_to_clarabel_when_the_interior_point_does_not_converge() {
    use granet::solver::{PhaseEnd, PhaseKind};
    let mut scene = squeeze_scene(0.02);
    scene.solve.exact = false;
    let report = granet::run(&scene).expect("not bad input");
    assert_eq!(report.status, Status::Infeasible);
    let solver = report.solver.as_ref().unwrap();
    assert_eq!(solver.name, granet::solver::Method::Clarabel);
    let kinds: Vec<_> = solver.phases.iter().map(|p| p.kind).collect();
    assert_eq!(kinds.first(), Some(&PhaseKind::InteriorPoint), "{kinds:?}");
    assert_ne!(solver.phases[0].end, PhaseEnd::Done);
    let last = solver.phases.last().unwrap();
    assert_eq!(
        (last.kind, last.end),
        (PhaseKind::Clarabel, PhaseEnd::Infeasible)
    );
}

#[test]
fn hypotheses_add_the_checks_stage() {
    let mut scene = small();
    scene.outputs.hypotheses = true;
    let report = granet::run(&scene).expect("run");
    assert_in_order(
        &report,
        &["build", "checks", "assemble", "solve", "analysis"],
    );
    assert!(report.hypotheses.is_some());
    scene.outputs.hypotheses = false;
    let report = granet::run(&scene).expect("run");
    assert!(!names(&report).contains(&"checks"));
}

#[test]
fn outputs_switch_the_analysis_stage() {
    let mut scene = small();
    scene.outputs.contacts = false;
    scene.outputs.theorem = false;
    scene.outputs.hypotheses = false;
    scene.outputs.order_parameter = vec![];
    scene.outputs.plot = String::new();
    let report = granet::run(&scene).expect("run");
    assert_eq!(report.status, Status::Optimal);
    let n = names(&report);
    assert!(!n.contains(&"analysis") && !n.contains(&"checks"), "{n:?}");
    assert!(report.contacts.is_none() && report.theorem.is_none());
    assert!(report.states.is_none() && report.order_parameter.is_none());
    assert!(report.displacements.is_some() && report.energy.is_some());

    // Any one of them brings the analysis back, and only what was asked is reported.
    scene.outputs.order_parameter = vec![1, 2];
    let report = granet::run(&scene).expect("run");
    assert!(names(&report).contains(&"analysis"));
    let order = report.order_parameter.as_ref().expect("order parameter");
    assert_eq!(order.keys().collect::<Vec<_>>(), ["1", "2"]);
    assert_eq!(order["1"].len(), report.particles);
    assert!(report.contacts.is_none() && report.theorem.is_none());
    for v in order.values().flatten().flatten() {
        assert!((0.0..=1.0).contains(v), "ρ = {v}");
    }

    scene.outputs.order_parameter = vec![];
    scene.outputs.theorem = true;
    let report = granet::run(&scene).expect("run");
    assert!(names(&report).contains(&"analysis"));
    assert!(report.theorem.is_some() && report.contacts.is_none());
}

/// Without impenetrability the run is one sparse Cholesky solve of `RᵀR z = Rᵀ(dδ - a)`; it
/// must equal a dense SVD least-squares solve of the same data, assembled here.
#[test]
fn unconstrained_run_is_one_least_squares_solve() {
    for d in [1.0, 1e4] {
        let mut scene = small();
        scene.model.d = d;
        scene.effects.impenetrability = false;
        let out = solve(&scene);
        let report = &out.report;
        assert_eq!(report.status, Status::Optimal);
        assert_eq!(
            report.solver.as_ref().unwrap().name,
            granet::solver::Method::Cholesky
        );
        let n = names(report);
        assert!(
            n.contains(&"solve.cholesky") && !n.contains(&"solve.clarabel"),
            "{n:?}"
        );
        assert!(!n.iter().any(|s| s.contains("clarabel")));
        let dense = dense(&out);
        assert!(full_column_rank(&dense));
        let z = dense_least_squares(&dense);
        let u = u_of(report);
        let size = z.iter().fold(wall_scale(&out), |m, x| m.max(x.abs()));
        for (k, &i) in dense.interior.iter().enumerate() {
            let err = (u[i][0] - z[2 * k])
                .abs()
                .max((u[i][1] - z[2 * k + 1]).abs());
            assert!(
                err <= 1e-9 * size,
                "d = {d}: particle {i} differs by {err:e}"
            );
        }
        assert_kkt(&out, 1e-9);
        // The unconstrained minimizer overlaps contacts (A1 of the paper holds here).
        let theta = elongations_from_u(&out);
        assert!(theta.iter().any(|&t| t < -1e-3 * wall_scale(&out)));
    }
}

/// Without pre-stress and with every wall at rest the answer is `u = 0`, `Q = 0`.
#[test]
fn no_prestress_and_walls_at_rest_give_zero() {
    let mut scene = small();
    for g in &mut scene.groups {
        g.translate = [0.0, 0.0];
        g.rotate = 0.0;
    }
    scene.effects.prestress = false;
    for impenetrability in [true, false] {
        scene.effects.impenetrability = impenetrability;
        let out = solve(&scene);
        assert_eq!(out.report.status, Status::Optimal);
        let u = u_of(&out.report);
        let biggest = u
            .iter()
            .fold(0.0f64, |m, v| m.max(v[0].abs()).max(v[1].abs()));
        if impenetrability {
            // The interior-point iterate is zero to the solver tolerance (here 1e-10 of the
            // fallback scale, the mean radius).
            assert!(biggest <= 1e-9 * wall_scale(&out), "|u| = {biggest:e}");
            assert!(out.report.energy.unwrap() <= 1e-20);
            assert_kkt(&out, 1e-8);
        } else {
            assert_eq!(biggest, 0.0, "the Cholesky solve of a zero right-hand side");
            assert_eq!(out.report.energy, Some(0.0));
        }
    }
}

/// Without pre-stress `d_e = 0`: the minimizer of `1/2 d⁻³ Σ θ²` does not depend on `d` or
/// `δ`, and `Q` scales as `d⁻³`. On the hex ring expanded radially by ε the spokes are
/// `θ_k = ε - q_k · u_0` and the minimizer of `Σ (ε - q_k · u_0)²` is `u_0 = 0` (`Σ q_k = 0`):
/// every contact broken with `θ = ε`, `Q = 1/2 d⁻³ · 12 ε²`.
#[test]
fn no_prestress_means_zero_targets() {
    let eps = 0.01;
    let mut delta = vec![0.5; 12];
    delta[0] = 1.0;
    for (d, delta) in [(1.0, Delta::List(delta)), (1e6, Delta::Constant(0.9))] {
        let mut scene = hex_ring_scene(d, delta, |x| [eps * x[0], eps * x[1]]);
        scene.effects.prestress = false;
        let out = solve(&scene);
        let report = &out.report;
        assert_eq!(report.status, Status::Optimal);
        let u = u_of(report);
        assert!(u[0][0].abs().max(u[0][1].abs()) <= 1e-9 * eps, "{:?}", u[0]);
        for c in report.contacts.as_ref().unwrap() {
            assert!((c.elongation - eps).abs() <= 1e-9 * eps, "{c:?}");
            assert_eq!(c.state, State::Broken);
        }
        let q = 0.5 * 12.0 * eps * eps / d.powi(3);
        let got = report.energy.unwrap();
        assert!(
            (got - q).abs() <= 1e-7 * q,
            "d = {d}: Q = {got:e}, expected {q:e}"
        );
        assert_kkt(&out, 1e-8);
        assert!(out
            .problem
            .as_ref()
            .unwrap()
            .target
            .iter()
            .all(|&t| t == 0.0));
    }
}

/// With pre-stress off the answer of a general scene does not depend on `d`.
#[test]
fn no_prestress_answer_is_independent_of_d() {
    let mut scene = small();
    scene.effects.prestress = false;
    let base = solve(&scene);
    assert_kkt(&base, 1e-7);
    for d in [1e-3, 1e8] {
        scene.model.d = d;
        let out = solve(&scene);
        assert_kkt(&out, 1e-7);
        let du = max_diff2(&u_of(&base.report), &u_of(&out.report));
        assert!(
            du <= 1e-8 * wall_scale(&out),
            "d = {d}: u differs by {du:e}"
        );
        assert_states_compatible(
            &states_of(&base.report),
            &states_of(&out.report),
            "prestress off",
        );
        let ratio = out.report.energy.unwrap() / base.report.energy.unwrap();
        let want = (1e4f64 / d).powi(3);
        assert!(
            (ratio / want - 1.0).abs() < 1e-6,
            "energy ratio {ratio:e}, want {want:e}"
        );
    }
}

/// An infeasible scene is a completed run: stages up to the solve, no displacements, no
/// analysis, a message that says why.
#[test]
fn infeasible_run_reports_why_and_solves_nothing_more() {
    let report = granet::run(&squeeze_scene(0.02)).expect("not bad input");
    assert_eq!(report.status, Status::Infeasible);
    assert!(report.displacements.is_none() && report.contacts.is_none());
    assert!(report.energy.is_none());
    assert_in_order(&report, &["build", "assemble", "solve"]);
    assert!(!names(&report).contains(&"analysis"));
    assert!(report
        .message
        .as_deref()
        .unwrap_or("")
        .contains("constraint"));
}

/// The result JSON carries every required field of docs/reference.md.
#[test]
fn result_json_has_the_contract_fields() {
    let mut scene = small();
    scene.outputs.order_parameter = vec![1];
    let report = granet::run(&scene).expect("run");
    let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
    assert_eq!(json["status"], "optimal");
    assert_eq!(json["particles"], 36);
    assert_eq!(json["interior"], 16);
    let edges = json["edges"].as_u64().unwrap() as usize;
    for stage in json["stages"].as_array().unwrap() {
        assert!(
            stage["name"].is_string() && stage["seconds"].is_f64(),
            "{stage}"
        );
    }
    assert_eq!(json["displacements"].as_array().unwrap().len(), 36);
    let contacts = json["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), edges);
    for c in contacts {
        for key in ["i", "j", "elongation", "reaction", "state"] {
            assert!(c.get(key).is_some(), "contact without {key}: {c}");
        }
        assert!(
            ["solid", "broken", "undecided", "in_group"].contains(&c["state"].as_str().unwrap())
        );
    }
    assert!(json["energy"].is_f64());
    let solver = &json["solver"];
    assert_eq!(solver["name"], "exact");
    assert!(solver["iterations"].is_u64());
    assert_eq!(solver["certificate"]["verified"], true);
    assert!(solver["certificate"]["epsilon"].as_f64().unwrap() <= 1e-10);
    assert!(solver["phases"].is_array());
    assert_eq!(solver["tolerance"], 1e-10);
    for key in ["primal", "dual", "complementarity"] {
        assert!(solver["kkt"][key].is_f64(), "kkt.{key}");
    }
    assert!(solver["certificate"]["verified"].is_boolean());
    assert!(json["theorem"]["holds"].is_boolean() || json["theorem"]["holds"].is_null());
    assert!(json["theorem"]["violations"].is_array());
    assert_eq!(json["order_parameter"]["1"].as_array().unwrap().len(), 36);
    // The report reads back.
    let back: granet::Report = serde_json::from_str(&report.to_json()).unwrap();
    assert_eq!(back, report);
}
