//! Degenerate scenes: each must give a clear answer, never a panic.

use granet::solver::Status;
use granet::{Error, Scene};

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text).unwrap_or_else(|e| panic!("{e}"))
}

/// Every particle on the boundary: nothing to solve, the prescribed motion is the answer.
#[test]
fn every_particle_on_the_boundary() {
    let report = granet::run(&scene(
        r#"
        [packing]
        particles = [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.866, 0.5]]
        [[groups]]
        particles = [0, 1, 2]
        translate = [0.1, 0.0]
        "#,
    ))
    .unwrap();
    assert_eq!(report.status, Status::Optimal);
    assert_eq!(report.interior, 0);
    for u in report.displacements.unwrap() {
        assert_eq!(u, [0.1, 0.0]);
    }
    assert_eq!(report.unique, Some(true));
    // All three disks belong to one group: their contacts are no constraints.
    let states = report.states.unwrap();
    assert_eq!((states.solid, states.in_group), (0, 3));
}

/// Without any wall the interior can drift rigidly: the report says the answer is not unique.
#[test]
fn no_walls_is_not_unique() {
    let report = granet::run(&scene(
        r#"
        [packing]
        particles = [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.866, 0.5], [0.5, -0.866, 0.5]]
        "#,
    ))
    .unwrap();
    assert_eq!(report.status, Status::Optimal);
    assert_eq!(report.unique, Some(false));
    assert!(report.message.unwrap().contains("not unique"));
}

/// A pinned interior disk is unique (Γ_max places it).
#[test]
fn pinned_disk_is_unique() {
    let report = granet::run(&scene(
        r#"
        [packing]
        particles = [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.866, 0.5], [0.5, 0.3, 0.3]]
        [[groups]]
        particles = [0, 1, 2]
        "#,
    ))
    .unwrap();
    assert_eq!(report.unique, Some(true));
    assert!(report.message.is_none());
}

/// `-0.0` and `0.0` are the same coordinate.
#[test]
fn negative_zero_duplicates_are_found() {
    let err = granet::run(&scene(
        r#"
        [packing]
        particles = [[-0.0, 1, 0.5], [-0.0, 2, 0.5], [0.0, 1, 0.5], [1, 0, 0.5]]
        "#,
    ))
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::DuplicateCentre {
                first: 0,
                second: 2,
                ..
            }
        ),
        "{err}"
    );
}

/// Two groups with one name would make every message about them ambiguous.
#[test]
fn duplicate_group_names_are_rejected() {
    let err = granet::run(&scene(
        r#"
        [packing]
        particles = [[0, 0, 0.5], [1, 0, 0.5], [0.5, 0.866, 0.5], [0.5, -0.866, 0.5]]
        [[groups]]
        name = "w"
        particles = [0]
        [[groups]]
        name = "w"
        particles = [1]
        "#,
    ))
    .unwrap_err();
    assert!(err.to_string().contains("groups[1].name"), "{err}");
    assert!(err.is_bad_input());
}

/// Without impenetrability there is no Theorem 5.1 verdict: the theorem is about the
/// constrained problem.
#[test]
fn no_theorem_without_impenetrability() {
    let mut s = Scene::default_scene();
    s.effects.impenetrability = false;
    let report = granet::run(&s).unwrap();
    assert!(report.theorem.is_none());
    assert_eq!(
        report.solver.unwrap().name,
        granet::solver::Method::Cholesky
    );
}

/// Every scene file committed under `examples/` parses, validates and builds (the benchmark
/// scenes once carried duplicate group names and nothing noticed).
#[test]
fn every_committed_example_scene_builds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).expect("examples/scenes exists") {
        let path = entry.expect("readable").path();
        let ext = path.extension().and_then(|e| e.to_str());
        if !matches!(ext, Some("toml") | Some("json")) {
            continue;
        }
        let scene =
            granet::Scene::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        granet::Built::new(&scene).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        seen += 1;
    }
    assert!(seen >= 2, "found {seen} scenes in {}", dir.display());
}
