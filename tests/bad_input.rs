//! Every bad input of docs/reference.md ("Bad input gets exit status 2 and one clear message that
//! names the field, particle or edge"): an `Err` (never a panic) whose one-line message names
//! what is wrong, and `is_bad_input()`.

use granet::solver::Status;
mod common;

use granet::{Error, Scene};

/// A valid scene: a small ring (disk 0 inside disks 1..=4), explicit edges, one fixed group and
/// one moving group. Each test changes one thing.
const BASE: &str = r#"
name = "base"

[packing]
particles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [-1.0, 0.0, 0.5], [0.0, -1.0, 0.5]]

[contacts]
rule = "explicit"
edges = [[0, 1], [0, 2], [0, 3], [0, 4], [1, 2], [2, 3], [3, 4], [1, 4]]

[[groups]]
name = "fixed"
particles = [3, 4]

[[groups]]
name = "moving"
particles = [1, 2]
translate = [0.01, 0.01]
rotate = 0.0

[model]
d = 10.0
delta = 0.75

[effects]
impenetrability = true
prestress = true

[solve]
tolerance = 1e-8

[outputs]
contacts = true
"#;

/// A valid generated scene.
const GENERATED: &str = r#"
[packing]
generator = { kind = "hex", nx = 4, ny = 4, radius = 0.5, jitter = 0.05, seed = 1 }

[[groups]]
side = "bottom"

[[groups]]
side = "top"
translate = [0.01, 0.01]

[model]
delta = { uniform = [0.5, 1.0], seed = 2 }
"#;

/// Parses `text` and, when that succeeds, runs it; returns the error, or panics if the scene
/// is accepted.
fn error_of(text: &str) -> Error {
    let result = Scene::from_toml_str(text).and_then(|scene| granet::run(&scene));
    match result {
        Ok(report) => panic!("accepted (status {}):\n{text}", report.status),
        Err(e) => e,
    }
}

/// Asserts that `text` is rejected as bad input with a one-line message containing every
/// string of `needles`.
fn rejects(text: &str, needles: &[&str]) -> String {
    let e = error_of(text);
    let message = e.to_string();
    assert!(e.is_bad_input(), "not bad input: {message}");
    assert!(!message.contains('\n'), "more than one line: {message:?}");
    for n in needles {
        assert!(
            message.contains(n),
            "the message does not name {n:?}: {message}\n--- scene:\n{text}"
        );
    }
    message
}

/// `BASE` with the first occurrence of `from` replaced by `to` (which must occur).
fn base_with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from:?} is not in the base scene");
    BASE.replacen(from, to, 1)
}

fn generated_with(from: &str, to: &str) -> String {
    assert!(
        GENERATED.contains(from),
        "{from:?} is not in the generated scene"
    );
    GENERATED.replacen(from, to, 1)
}

#[test]
fn the_base_scenes_are_valid() {
    for text in [BASE, GENERATED] {
        let scene = Scene::from_toml_str(text).expect("valid");
        let report = granet::run(&scene).expect("runs");
        assert_eq!(report.status, Status::Optimal);
    }
}

#[test]
fn nan_and_infinite_numbers() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "[0.0, 0.0, 0.5]",
            "[nan, 0.0, 0.5]",
            &["packing.particles[0]", "finite"],
        ),
        (
            "[1.0, 0.0, 0.5]",
            "[1.0, inf, 0.5]",
            &["packing.particles[1]", "finite"],
        ),
        (
            "[0.0, 1.0, 0.5]",
            "[0.0, 1.0, -inf]",
            &["packing.particles[2]", "finite"],
        ),
        (
            "translate = [0.01, 0.01]",
            "translate = [nan, 0.01]",
            &["groups[1]", "translate", "moving"],
        ),
        (
            "translate = [0.01, 0.01]",
            "translate = [0.01, -inf]",
            &["groups[1]", "translate"],
        ),
        ("rotate = 0.0", "rotate = nan", &["groups[1]", "rotate"]),
        (
            "rotate = 0.0",
            "rotate = 0.0\nabout = [inf, 0.0]",
            &["groups[1]", "about"],
        ),
        ("d = 10.0", "d = inf", &["model.d", "finite"]),
        ("d = 10.0", "d = nan", &["model.d"]),
        ("delta = 0.75", "delta = nan", &["model.delta"]),
        (
            "delta = 0.75",
            "delta = [0.75, 0.75, nan, 0.75, 0.75, 0.75, 0.75, 0.75]",
            &["model.delta[2]"],
        ),
        (
            "delta = 0.75",
            "delta = { uniform = [0.5, inf], seed = 1 }",
            &["model.delta.uniform"],
        ),
        ("tolerance = 1e-8", "tolerance = nan", &["solve.tolerance"]),
    ];
    for (from, to, needles) in cases {
        rejects(&base_with(from, to), needles);
    }
    rejects(
        &generated_with("radius = 0.5", "radius = nan"),
        &["packing.generator.radius"],
    );
    rejects(
        &generated_with("jitter = 0.05", "jitter = inf"),
        &["packing.generator.jitter"],
    );
    rejects(
        &BASE.replace("[contacts]", "[contacts]\ntolerance = nan"),
        &["contacts.tolerance"],
    );
}

#[test]
fn non_positive_radii() {
    rejects(
        &base_with("[1.0, 0.0, 0.5]", "[1.0, 0.0, 0.0]"),
        &["particle 1", "radius"],
    );
    rejects(
        &base_with("[0.0, -1.0, 0.5]", "[0.0, -1.0, -0.5]"),
        &["particle 4", "radius"],
    );
    rejects(
        &generated_with("radius = 0.5", "radius = 0.0"),
        &["packing.generator.radius"],
    );
}

#[test]
fn duplicate_centres() {
    let text = base_with("[0.0, -1.0, 0.5]", "[0.0, 1.0, 0.3]");
    rejects(&text, &["particles 2 and 4", "same centre"]);
}

#[test]
fn ids_out_of_range() {
    rejects(
        &base_with("particles = [3, 4]", "particles = [3, 7]"),
        &["groups[0]", "fixed", "7"],
    );
    rejects(
        &base_with("[0, 2], [0, 3]", "[0, 2], [0, 9]"),
        &["contacts.edges[2]", "9"],
    );
    rejects(
        &base_with("[0, 1], [0, 2]", "[5, 1], [0, 2]"),
        &["contacts.edges[0]", "5"],
    );
}

#[test]
fn negative_group_ids_name_the_group_and_the_id() {
    let message = rejects(
        &base_with("particles = [3, 4]", "particles = [3, -1]"),
        &["groups[0].particles (fixed)", "particle id -1 is negative"],
    );
    assert!(!message.contains("usize"), "{message}");
    let unnamed = BASE.replacen("name = \"moving\"\n", "", 1).replacen(
        "particles = [1, 2]",
        "particles = [-2, 2]",
        1,
    );
    rejects(&unnamed, &["groups[1].particles (groups[1])", "id -2"]);
    let json = r#"{"packing": {"particles": [[0, 0, 0.5], [1, 0, 0.5]]},
                   "groups": [{"name": "wall", "particles": [0, -1]}]}"#;
    let e = Scene::from_json_str(json).unwrap_err();
    let message = e.to_string();
    assert!(e.is_bad_input(), "{message}");
    assert!(
        message.contains("groups[0].particles (wall): particle id -1"),
        "{message}"
    );
}

#[test]
fn particle_in_two_groups() {
    let text = base_with("particles = [1, 2]", "particles = [1, 2, 4]");
    rejects(&text, &["particle 4", "fixed", "moving"]);
    // Listed twice in one group.
    rejects(
        &base_with("particles = [3, 4]", "particles = [3, 4, 3]"),
        &["fixed", "3"],
    );
}

#[test]
fn crossing_explicit_edges() {
    // (1, 3) runs through centre 0, along (0, 1) and (0, 3): it overlaps them.
    let text = base_with("[3, 4], [1, 4]]", "[3, 4], [1, 4], [1, 3]]");
    let m = rejects(&text, &["(1, 3)"]);
    assert!(m.contains("cross") || m.contains("passes through"), "{m}");
    // Two diagonals of a square with no centre between them.
    let square = r#"
[packing]
particles = [[0.0, 0.0, 0.4], [1.0, 0.0, 0.4], [1.0, 1.0, 0.4], [0.0, 1.0, 0.4], [0.5, 2.0, 0.4]]
[contacts]
rule = "explicit"
edges = [[0, 1], [1, 2], [2, 3], [0, 3], [0, 2], [1, 3], [2, 4], [3, 4]]
[[groups]]
particles = [0, 1, 2, 3]
"#;
    rejects(square, &["(0, 2)", "(1, 3)", "cross"]);
}

#[test]
fn repeated_explicit_edges_and_self_loops() {
    rejects(
        &base_with("[1, 4]]", "[1, 4], [0, 1]]"),
        &["(0, 1)", "twice"],
    );
    // The same edge in the other orientation is a repeat too.
    rejects(
        &base_with("[1, 4]]", "[1, 4], [2, 0]]"),
        &["(0, 2)", "twice"],
    );
    rejects(
        &base_with("[1, 4]]", "[1, 4], [2, 2]]"),
        &["contacts.edges[8]", "(2, 2)"],
    );
}

#[test]
fn delta_of_wrong_length_or_range() {
    rejects(
        &base_with("delta = 0.75", "delta = [0.75, 0.75, 0.75]"),
        &["model.delta", "3", "8 edges"],
    );
    rejects(
        &base_with(
            "delta = 0.75",
            "delta = [0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75]",
        ),
        &["model.delta", "9"],
    );
    rejects(
        &base_with(
            "delta = 0.75",
            "delta = [0.75, 0.3, 0.75, 0.75, 0.75, 0.75, 0.75, 0.75]",
        ),
        &["model.delta[1]", "0.3"],
    );
    rejects(
        &base_with("delta = 0.75", "delta = 1.5"),
        &["model.delta", "1.5"],
    );
    rejects(
        &base_with("delta = 0.75", "delta = 0.49"),
        &["model.delta", "0.49"],
    );
    rejects(
        &base_with("delta = 0.75", "delta = { uniform = [0.2, 0.9], seed = 1 }"),
        &["model.delta.uniform[0]"],
    );
    rejects(
        &base_with("delta = 0.75", "delta = { uniform = [0.9, 0.6], seed = 1 }"),
        &["model.delta.uniform"],
    );
}

#[test]
fn wall_motions_that_interpenetrate_name_the_edge() {
    // The moving group (1, 2) pushes into the fixed group (3, 4) along edges (2, 3), (1, 4).
    let text = base_with("translate = [0.01, 0.01]", "translate = [-0.01, -0.01]");
    let m = rejects(&text, &["interpenetrate", "(2, 3)", "(1, 4)"]);
    assert!(m.contains("2 edge"), "{m}");
    // A pure shear of the default box with rigid side walls shortens the corner contacts.
    let shear = granet::scene::DEFAULT_SCENE
        .replace("translate = [0.05, 0.05]", "translate = [0.05, 0.0]")
        .replace("translate = [0.025, 0.025]", "translate = [0.025, 0.0]");
    assert_ne!(shear, granet::scene::DEFAULT_SCENE);
    let m = rejects(&shear, &["interpenetrate"]);
    assert!(m.contains("shortened by"), "{m}");
}

#[test]
fn unknown_keys_anywhere() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "name = \"base\"",
            "name = \"base\"\ncolour = \"red\"",
            "colour",
        ),
        ("[packing]", "[packing]\nspacing = 1.0", "spacing"),
        (
            "rule = \"explicit\"",
            "rule = \"explicit\"\nrules = 1",
            "rules",
        ),
        (
            "name = \"fixed\"",
            "name = \"fixed\"\ntranslation = [0.0, 0.0]",
            "translation",
        ),
        ("d = 10.0", "d = 10.0\nD = 1.0", "D"),
        (
            "prestress = true",
            "prestress = true\ngravity = true",
            "gravity",
        ),
        ("tolerance = 1e-8", "tolerance = 1e-8\ntol = 1e-3", "tol"),
        ("contacts = true", "contacts = true\nplots = \"\"", "plots"),
        (
            "delta = 0.75",
            "delta = { uniform = [0.5, 1.0], sede = 1 }",
            "sede",
        ),
        ("[effects]", "[effect]\nx = 1\n[effects]", "effect"),
    ];
    for (from, to, key) in cases {
        rejects(&base_with(from, to), &[key]);
    }
    rejects(&generated_with("seed = 1 }", "seed = 1, nz = 3 }"), &["nz"]);
    rejects(
        &generated_with("kind = \"hex\"", "kind = \"square\""),
        &["square"],
    );
    // The same in JSON.
    let json = r#"{"packing": {"particles": [[0, 0, 0.5], [1, 0, 0.5]]}, "extra": 1}"#;
    let e = Scene::from_json_str(json).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("extra"), "{e}");
    let json =
        r#"{"packing": {"particles": [[0, 0, 0.5], [1, 0, 0.5]]}, "model": {"d": 1, "dd": 2}}"#;
    let e = Scene::from_json_str(json).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("dd"), "{e}");
}

#[test]
fn wrong_types() {
    rejects(&base_with("d = 10.0", "d = \"big\""), &["d"]);
    rejects(
        &base_with("rule = \"explicit\"", "rule = \"voronoi\""),
        &["voronoi"],
    );
    // A particle with two numbers: the parser's message quotes the line and says why.
    rejects(
        &base_with("[0.0, 0.0, 0.5],", "[0.0, 0.0],"),
        &["particles", "length 3"],
    );
    rejects(
        &base_with("impenetrability = true", "impenetrability = 1"),
        &["impenetrability"],
    );
}

#[test]
fn particles_and_generator_both_or_neither() {
    let both = BASE.replace(
        "[packing]\n",
        "[packing]\ngenerator = { kind = \"hex\", nx = 3, ny = 3, radius = 0.5 }\n",
    );
    rejects(&both, &["packing", "not both"]);
    let neither = BASE.replace(
        "particles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [-1.0, 0.0, 0.5], [0.0, -1.0, 0.5]]\n",
        "",
    );
    assert_ne!(neither, BASE);
    rejects(&neither, &["packing"]);
    let empty = BASE.replace(
        "particles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [-1.0, 0.0, 0.5], [0.0, -1.0, 0.5]]",
        "particles = []",
    );
    rejects(&empty, &["packing.particles", "empty"]);
}

#[test]
fn side_without_generator_and_group_shape() {
    rejects(
        &base_with("particles = [3, 4]", "side = \"bottom\""),
        &["groups[0]", "side"],
    );
    rejects(
        &base_with("particles = [3, 4]", "particles = [3, 4]\nside = \"top\""),
        &["groups[0]", "fixed"],
    );
    rejects(
        &base_with("particles = [3, 4]", "particles = []"),
        &["groups[0]", "fixed"],
    );
    rejects(&base_with("particles = [3, 4]", ""), &["groups[0]"]);
    rejects(
        &generated_with("side = \"top\"", "side = \"middle\""),
        &["middle"],
    );
}

#[test]
fn tolerances_out_of_range() {
    for t in ["0.5", "1e-20", "0.0", "-1e-8"] {
        rejects(
            &base_with("tolerance = 1e-8", &format!("tolerance = {t}")),
            &["solve.tolerance"],
        );
    }
    rejects(
        &BASE.replace("[contacts]", "[contacts]\ntolerance = -0.1"),
        &["contacts.tolerance"],
    );
    rejects(
        &base_with("tolerance = 1e-8", "tolerance = 1e-8\nmax_iter = 0"),
        &["solve.max_iter"],
    );
    let updated = base_with(
        "prestress = true",
        "prestress = true\ngeometry = \"updated\"\nsteps = 4",
    );
    for frames in ["[0]", "[5]", "[2, 2]"] {
        rejects(
            &updated.replacen(
                "contacts = true",
                &format!("contacts = true\npath_frames = {frames}"),
                1,
            ),
            &["outputs.path_frames"],
        );
    }
    rejects(
        &base_with("contacts = true", "contacts = true\npath_frames = [1]"),
        &["outputs.path_frames", "updated"],
    );
}

#[test]
fn other_ranges() {
    rejects(&base_with("d = 10.0", "d = 0.0"), &["model.d"]);
    rejects(&base_with("d = 10.0", "d = -5.0"), &["model.d"]);
    rejects(
        &generated_with("nx = 4", "nx = 1"),
        &["packing.generator", "nx"],
    );
    rejects(
        &generated_with("jitter = 0.05", "jitter = 0.5"),
        &["packing.generator.jitter"],
    );
    rejects(
        &generated_with("jitter = 0.05", "jitter = -0.1"),
        &["packing.generator.jitter"],
    );
    rejects(
        &generated_with("seed = 1 }", "seed = 1, polydispersity = 1.0 }"),
        &["packing.generator.polydispersity"],
    );
    rejects(
        &base_with("contacts = true", "contacts = true\nplot = \"net.bmp\""),
        &["outputs.plot"],
    );
    rejects(
        &base_with("tolerance = 1e-8", "tolerance = 1e-8\nmax_iter = 0"),
        &["solve.max_iter"],
    );
}

#[test]
fn contact_rule_and_edge_list_must_match() {
    rejects(
        &base_with("rule = \"explicit\"", "rule = \"delaunay\""),
        &["contacts.edges"],
    );
    let no_edges = base_with(
        "edges = [[0, 1], [0, 2], [0, 3], [0, 4], [1, 2], [2, 3], [3, 4], [1, 4]]",
        "",
    );
    rejects(&no_edges, &["contacts.edges"]);
}

#[test]
fn an_edge_through_a_third_centre() {
    // (1, 3) passes through the centre of 0.
    let text = base_with(
        "edges = [[0, 1], [0, 2], [0, 3], [0, 4],",
        "edges = [[1, 3], [0, 2], [0, 4],",
    );
    rejects(&text, &["(1, 3)"]);
}

#[test]
fn scene_files_that_cannot_be_read() {
    let e = Scene::from_file("/nonexistent/granet/scene.toml").unwrap_err();
    assert!(
        e.to_string().contains("/nonexistent/granet/scene.toml"),
        "{e}"
    );
    let e = Scene::from_toml_str("[packing\nparticles = 1").unwrap_err();
    assert!(e.is_bad_input(), "{e}");
    assert!(!e.to_string().contains('\n'), "{e:?}");
    let e = Scene::from_json_str("{\"packing\": ").unwrap_err();
    assert!(e.is_bad_input(), "{e}");
}

/// Nothing in a check run panics on bad input either.
#[test]
fn check_rejects_bad_input_too() {
    let text = base_with("[0.0, -1.0, 0.5]", "[0.0, 1.0, 0.3]");
    let scene = Scene::from_toml_str(&text).expect("parses");
    let e = granet::check(&scene).unwrap_err();
    assert!(
        e.is_bad_input() && e.to_string().contains("particles 2 and 4"),
        "{e}"
    );
    let text = base_with("translate = [0.01, 0.01]", "translate = [-0.01, -0.01]");
    let e = granet::check(&Scene::from_toml_str(&text).unwrap()).unwrap_err();
    assert!(e.to_string().contains("(2, 3)"), "{e}");
}

/// A parse error in a scene with a long inline line stays one short line: the parser quotes
/// the source line, which must not carry the whole packing into the message.
#[test]
fn parse_errors_on_long_lines_stay_short() {
    let particles: Vec<String> = (0..2000).map(|i| format!("[{}.0, 0.0, 0.5]", i)).collect();
    let text = format!(
        "[packing]\nparticles = [{}, [nan_here, 0.0, 0.5]]\n",
        particles.join(", ")
    );
    let err = granet::Scene::from_toml_str(&text).unwrap_err().to_string();
    assert!(
        err.len() < 1000,
        "{} characters: {}",
        err.len(),
        &err[..200]
    );
    assert!(!err.contains('\n'), "{err}");
    assert!(err.contains("TOML"), "{err}");
}
