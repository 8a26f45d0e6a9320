//! Scenes outside what the model assumes are answered with a warning that names the cause, and
//! the counts mean what their names say (docs/model.md, "Which scenes the model admits").

use granet::solver::Status;
use granet::{Scene, State};

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text).unwrap_or_else(|e| panic!("{e}"))
}

fn has_warning(report: &granet::Report, start: &str) -> bool {
    report.warnings.iter().any(|w| w.starts_with(start))
}

/// A box with a bottom and a top wall only: the pre-stress pushes the packing apart. The
/// answer is certified and the warning names the cause; a confined box gets none.
#[test]
fn an_unconfined_box_is_certified_and_warned() {
    let report = granet::run(&scene(
        r#"
        [packing]
        generator = { kind = "hex", nx = 16, ny = 16, radius = 0.5, jitter = 0.05, seed = 0 }
        [[groups]]
        side = "bottom"
        [[groups]]
        side = "top"
        translate = [0.05, -0.03]
        [model]
        d = 1e4
        "#,
    ))
    .unwrap();
    assert_eq!(report.status, Status::Optimal);
    assert!(report.solver.as_ref().unwrap().certificate.verified);
    assert!(
        has_warning(&report, "unconfined packing"),
        "{:?}",
        report.warnings
    );
    let confined = granet::run(&Scene::default_scene()).unwrap();
    assert!(
        !has_warning(&confined, "unconfined packing"),
        "{:?}",
        confined.warnings
    );
}

/// Radii far beyond the spacing: the disks overlap by more than a quarter of the sum of their
/// radii, and the warning names the pairs; the same centres with touching radii get none.
#[test]
fn overlapping_disks_are_warned() {
    let box_of = |radius: f64| {
        let mut particles = Vec::new();
        for row in 0..4 {
            for column in 0..4 {
                let x = column as f64 + 0.5 * (row % 2) as f64;
                let y = row as f64 * 3f64.sqrt() / 2.0;
                particles.push(format!("[{x}, {y}, {radius}]"));
            }
        }
        scene(&format!(
            r#"
            [packing]
            particles = [{}]
            [[groups]]
            particles = [0, 1, 2, 3]
            [[groups]]
            particles = [12, 13, 14, 15]
            translate = [0.01, 0.01]
            [model]
            d = 100.0
            "#,
            particles.join(", ")
        ))
    };
    let report = granet::run(&box_of(0.8)).unwrap();
    assert!(
        has_warning(&report, "overlapping disks"),
        "{:?}",
        report.warnings
    );
    let touching = granet::run(&box_of(0.5)).unwrap();
    assert!(
        !has_warning(&touching, "overlapping disks"),
        "{:?}",
        touching.warnings
    );
}

/// A hinge disk held by two collinear contacts between two wall disks: its perpendicular
/// direction is free, reported, zero in the displacements (the minimum-norm answer), and the
/// answer is certified.
#[test]
fn a_hinge_disk_has_a_free_direction_with_no_displacement_along_it() {
    let report = granet::run(&scene(
        r#"
        [packing]
        particles = [[0.0, 0.0, 0.5], [2.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 2.0, 0.5], [2.0, 2.0, 0.5]]
        [contacts]
        rule = "explicit"
        edges = [[0, 2], [1, 2], [0, 3], [1, 4], [3, 4]]
        [[groups]]
        name = "left"
        particles = [0, 3]
        translate = [-0.01, 0.0]
        [[groups]]
        name = "right"
        particles = [1, 4]
        translate = [0.01, 0.0]
        [model]
        d = 10.0
        "#,
    ))
    .unwrap();
    assert_eq!(report.status, Status::Optimal);
    assert!(report.solver.as_ref().unwrap().certificate.verified);
    assert_eq!(
        report.free_directions.len(),
        1,
        "{:?}",
        report.free_directions
    );
    let free = &report.free_directions[0];
    assert_eq!(free.particle, 2);
    assert!(free.direction[0].abs() < 1e-12 && (free.direction[1].abs() - 1.0).abs() < 1e-12);
    let u = report.displacements.as_ref().unwrap();
    assert_eq!(u[2][1], 0.0, "{u:?}");
    assert!(
        has_warning(&report, "free directions"),
        "{:?}",
        report.warnings
    );
}

/// Contacts between two disks of one group are in_group: neither solid nor broken, and the
/// counts add up to the contacts.
#[test]
fn contacts_within_one_group_are_counted_apart() {
    let report = granet::run(&Scene::default_scene()).unwrap();
    let counts = report.states.unwrap();
    assert!(counts.in_group > 0);
    assert_eq!(
        counts.solid + counts.broken + counts.undecided + counts.in_group,
        report.edges
    );
    let contacts = report.contacts.as_ref().unwrap();
    let in_group = contacts
        .iter()
        .filter(|c| c.state == State::InGroup)
        .count();
    assert_eq!(in_group, counts.in_group);
    assert!(contacts
        .iter()
        .filter(|c| c.state == State::InGroup)
        .all(|c| c.reaction == 0.0 && c.elongation == 0.0));
}

/// The theorem's verdict says whether the hypotheses were checked and which fail.
#[test]
fn the_theorem_says_whether_its_hypotheses_were_checked() {
    let unchecked = granet::run(&Scene::default_scene()).unwrap();
    let theorem = unchecked.theorem.as_ref().unwrap();
    assert!(!theorem.hypotheses_checked && theorem.failed_hypotheses.is_empty());
    assert!(unchecked.summary().contains("hypotheses were not checked"));
    let mut scene = Scene::default_scene();
    scene.outputs.hypotheses = true;
    let checked = granet::run(&scene).unwrap();
    let theorem = checked.theorem.as_ref().unwrap();
    assert!(theorem.hypotheses_checked);
    let failing: Vec<granet::output::Hypothesis> = checked
        .hypotheses
        .as_ref()
        .unwrap()
        .iter()
        .filter(|(_, c)| c.holds == Some(false))
        .map(|(k, _)| k)
        .collect();
    assert_eq!(theorem.failed_hypotheses, failing);
}

/// An infeasible verdict names the walls and contacts of its Farkas certificate; walls that
/// meet name the groups.
#[test]
fn an_empty_constraint_set_and_meeting_walls_name_their_cause() {
    let (scene, _) = granet::stress::random_scene(0, 505, 20, 1.0);
    let report = granet::run(&scene).unwrap();
    assert_eq!(report.status, Status::Infeasible);
    let message = report.message.unwrap();
    assert!(message.contains("the walls"), "{message}");
    assert!(message.contains("Farkas"), "{message}");
    let mut pushed = Scene::default_scene();
    pushed.groups[1].translate = [0.0, -0.05];
    let error = granet::run(&pushed).unwrap_err().to_string();
    assert!(error.contains("meets top"), "{error}");
}
