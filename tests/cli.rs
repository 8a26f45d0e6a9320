//! The command line (docs/reference.md): exit status 0 done, 1 done but infeasible or failed, 2 bad
//! input or usage with one clear line on stderr.
#![cfg(feature = "cli")]

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

use common::*;

/// A scratch directory of this test binary, one per test.
fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{test}"));
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit status 2 and exactly one non-empty line on stderr containing every needle.
fn assert_bad_input(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "not one line: {err:?}");
    for n in needles {
        assert!(lines[0].contains(n), "stderr does not name {n:?}: {err}");
    }
}

#[test]
fn default_run_succeeds() {
    let out = granet(&["run"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("optimal"), "{summary}");
}

#[test]
fn run_writes_the_result_json() {
    let dir = scratch("run_writes_the_result_json");
    let scene = dir.join("ring.toml");
    let eps = 0.01;
    let ring = hex_ring_scene(1.0, granet::scene::Delta::Constant(0.75), |x| {
        [eps * x[0], eps * x[1]]
    });
    std::fs::write(&scene, ring.to_toml_string()).unwrap();
    let result = dir.join("result.json");
    let out = granet(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        result.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    assert_eq!(json["status"], "optimal");
    // The hand answer of tests/hand_solvable.rs: the centre stays, every contact opens by ε.
    let u0 = &json["displacements"][0];
    assert!(u0[0].as_f64().unwrap().abs() < 1e-10 && u0[1].as_f64().unwrap().abs() < 1e-10);
    for c in json["contacts"].as_array().unwrap() {
        assert_eq!(c["state"], "broken");
    }
    // --json prints the same document to stdout.
    let out = granet(&["run", scene.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0));
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(printed["contacts"], json["contacts"]);
    // A JSON scene file works the same.
    let as_json = dir.join("ring.json");
    std::fs::write(&as_json, serde_json::to_string(&ring).unwrap()).unwrap();
    let out = granet(&["run", as_json.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn export_writes_the_problem_as_npz() {
    let dir = scratch("export_writes_the_problem_as_npz");
    let out_path = dir.join("problem.npz");
    let out = granet(&["export", "--out", out_path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let bytes = std::fs::read(&out_path).unwrap();
    assert_eq!(&bytes[..2], b"PK", "a zip archive");
    for name in [
        "rows.npy",
        "cols.npy",
        "values.npy",
        "a.npy",
        "delta.npy",
        "kappa.npy",
        "edges.npy",
        "interior.npy",
    ] {
        assert!(
            bytes.windows(name.len()).any(|w| w == name.as_bytes()),
            "{name} missing"
        );
    }
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(
        summary.contains(" rows, ") && summary.contains(" unknowns"),
        "{summary}"
    );
    let unwritable = dir.join("missing").join("problem.npz");
    let out = granet(&["export", "--out", unwritable.to_str().unwrap()]);
    assert_ne!(out.status.code(), Some(0));
    assert!(stderr(&out).contains("problem.npz"), "{}", stderr(&out));
}

#[test]
fn runs_draw_no_progress_off_a_terminal_and_quiet_is_accepted() {
    for args in [&["run"][..], &["run", "--quiet"], &["-q", "run"]] {
        let out = granet(args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert_eq!(stderr(&out), "", "{args:?}");
        assert!(String::from_utf8_lossy(&out.stdout).contains("optimal"));
    }
}

#[test]
fn check_solves_nothing() {
    let dir = scratch("check_solves_nothing");
    let scene = dir.join("box.toml");
    std::fs::write(&scene, small_box(5, 5).to_toml_string()).unwrap();
    let out = granet(&["check", scene.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stages: Vec<&str> = json["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(stages, ["build", "checks"]);
    assert!(json.get("displacements").is_none());
}

#[test]
fn bad_scene_files_exit_2_with_one_line() {
    let dir = scratch("bad_scene_files_exit_2_with_one_line");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "unknown.toml",
            "[packing]\nparticles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5]]\nwobble = 1\n",
            &["wobble"],
        ),
        (
            "radius.toml",
            "[packing]\nparticles = [[0.0, 0.0, 0.5], [1.0, 0.0, -0.5]]\n",
            &["particle 1", "radius"],
        ),
        (
            "nan.toml",
            "[packing]\nparticles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5]]\n[model]\nd = nan\n",
            &["model.d"],
        ),
        (
            "crossing.json",
            r#"{"packing": {"particles": [[0, 0, 0.4], [1, 0, 0.4], [1, 1, 0.4], [0, 1, 0.4]]},
                "contacts": {"rule": "explicit", "edges": [[0, 2], [1, 3]]}}"#,
            &["(0, 2)", "(1, 3)"],
        ),
        (
            "squash.toml",
            "[packing]\nparticles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.5, 1.0, 0.5]]\n\
             [[groups]]\nparticles = [0]\ntranslate = [0.01, 0.0]\n\
             [[groups]]\nparticles = [1]\ntranslate = [-0.01, 0.0]\n",
            &["interpenetrate", "(0, 1)"],
        ),
        (
            "negative.toml",
            "[packing]\nparticles = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.5]]\n\
             [[groups]]\nname = \"wall\"\nparticles = [0, -1]\n",
            &["groups[0].particles (wall)", "particle id -1"],
        ),
    ];
    for (file, text, needles) in cases {
        let path = dir.join(file);
        std::fs::write(&path, text).unwrap();
        assert_bad_input(&granet(&["run", path.to_str().unwrap()]), needles);
    }
    let path = dir.join("radius.toml");
    assert_bad_input(&granet(&["check", path.to_str().unwrap()]), &["particle 1"]);
}

#[test]
fn usage_errors_exit_2() {
    let out = granet(&["frobnicate"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = granet(&["run", "--no-such-flag"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = granet(&["check"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

/// A scene file that does not exist is bad input (status 2), not a failed run (status 1):
/// The command line reserves 1 for "done but the problem is infeasible or the solver failed".
#[test]
fn a_missing_scene_file_exits_2() {
    let out = granet(&["run", "/nonexistent/granet/missing.toml"]);
    assert_bad_input(&out, &["/nonexistent/granet/missing.toml"]);
}

#[test]
fn infeasible_scene_exits_1() {
    let dir = scratch("infeasible_scene_exits_1");
    let path = dir.join("squeeze.toml");
    std::fs::write(&path, squeeze_scene(0.01).to_toml_string()).unwrap();
    let out = granet(&["run", path.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the JSON says why");
    assert_eq!(json["status"], "infeasible");
    assert!(json.get("displacements").is_none());
    assert!(json["message"].is_string());
}

#[test]
fn the_embedded_default_scene_is_printed_and_reads_back() {
    let out = granet(&["default-scene"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        granet::Scene::from_toml_str(&text).unwrap(),
        granet::Scene::default_scene()
    );
}

/// `granet bench certify`: for each scene the interior point alone, the certified solve
/// (verified, nothing undecided, its ratio its seconds over the former's) and K certified load
/// steps; bad sizes and step counts are bad input.
#[test]
fn bench_certify_reports_what_the_certificate_costs() {
    let out = granet(&[
        "bench", "certify", "--sizes", "64", "--steps", "3", "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON rows");
    let rows = rows.as_array().expect("an array");
    let kinds: Vec<&str> = rows.iter().map(|r| r["scene"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["hex", "disordered"]);
    for row in rows {
        let alone = &row["interior_point"];
        let certified = &row["certified"];
        assert_eq!(alone["verified"], false, "{row}");
        assert_eq!(certified["verified"], true, "{row}");
        assert_eq!(certified["undecided"], 0, "{row}");
        let ratio = row["ratio"].as_f64().unwrap();
        let expected = certified["seconds"].as_f64().unwrap() / alone["seconds"].as_f64().unwrap();
        assert!((ratio - expected).abs() <= 1e-9 * ratio.max(1.0), "{row}");
        let steps = row["steps"].as_array().unwrap();
        assert_eq!(steps.len(), 3, "{row}");
        assert!(steps.iter().all(|s| s["verified"] == true), "{row}");
    }
    assert_bad_input(&granet(&["bench", "certify", "--steps", "0"]), &["--steps"]);
    assert_bad_input(&granet(&["bench", "certify", "--sizes", "8"]), &["--sizes"]);
}

/// `granet bench accuracy --scenes`: only the scene kinds asked for, each with a row per
/// tolerance of the methods asked for, compared with the scene's certified answer; an
/// unknown kind is bad input.
#[test]
fn bench_accuracy_runs_the_scenes_asked_for() {
    let out = granet(&[
        "bench",
        "accuracy",
        "--sizes",
        "64",
        "--methods",
        "ipm,certified",
        "--scenes",
        "disordered",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let table: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON table");
    let rows = table["rows"].as_array().expect("rows");
    let methods: Vec<&str> = rows.iter().map(|r| r["method"].as_str().unwrap()).collect();
    assert_eq!(
        methods,
        ["certified", "ipm", "ipm", "ipm", "ipm", "ipm", "ipm"]
    );
    for row in rows {
        assert_eq!(row["scene"], "disordered", "{row}");
        assert_eq!(row["reference"], "certified", "{row}");
    }
    assert_eq!(rows[0]["verified"], true);
    assert_bad_input(
        &granet(&["bench", "accuracy", "--scenes", "square"]),
        &["--scenes", "square"],
    );
}

/// `-v` tells each stage on stderr and leaves stdout alone; `-vv` adds the interior point's
/// iterations; without it stderr stays empty.
#[test]
fn verbose_runs_tell_their_stages_on_stderr() {
    let quiet = granet(&["run", "--json"]);
    assert_eq!(quiet.status.code(), Some(0), "{}", stderr(&quiet));
    assert!(quiet.stderr.is_empty(), "{}", stderr(&quiet));
    let report: serde_json::Value = serde_json::from_slice(&quiet.stdout).unwrap();
    let loud = granet(&["run", "--json", "-v"]);
    assert_eq!(loud.status.code(), Some(0), "{}", stderr(&loud));
    let told = stderr(&loud);
    for stage in report["stages"].as_array().unwrap() {
        let name = stage["name"].as_str().unwrap();
        assert!(
            told.contains(&format!("] {name}: done in ")),
            "{name}: {told}"
        );
    }
    assert!(
        told.contains("] interior point: converged after "),
        "{told}"
    );
    assert!(told.contains("] projection: "), "{told}");
    assert!(
        !told.contains("interior point 1:"),
        "-v tells no iterations: {told}"
    );
    // stdout is the same JSON (but for the seconds).
    let again: serde_json::Value = serde_json::from_slice(&loud.stdout).unwrap();
    assert_eq!(again["contacts"], report["contacts"]);
    // Every iteration of every interior-point run, each run counting from 0.
    let louder = stderr(&granet(&["run", "-vv"]));
    let iterations = report["solver"]["iterations"].as_u64().unwrap() as usize;
    let runs = report["solver"]["phases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["kind"] == "interior_point")
        .count();
    let lines = louder
        .lines()
        .filter(|l| l.contains("] interior point ") && l.contains(": gap "))
        .count();
    assert_eq!(lines, iterations + runs, "{louder}");
}

/// clarabel prints its iterations to stdout when verbose: with `-vv` they come on stderr, one
/// log line each, and stdout stays the JSON alone, the same as a quiet run's; with `-v` clarabel
/// tells nothing.
#[test]
fn clarabel_iterations_go_to_stderr_with_vv() {
    let dir = scratch("clarabel_iterations_go_to_stderr_with_vv");
    let scene = dir.join("default.toml");
    let text = granet::scene::DEFAULT_SCENE.replace("[solve]", "[solve]\nsolver = \"clarabel\"");
    assert_ne!(text, granet::scene::DEFAULT_SCENE);
    std::fs::write(&scene, text).unwrap();
    let path = scene.to_str().unwrap();
    let quiet = granet(&["run", "--json", path]);
    assert_eq!(quiet.status.code(), Some(0), "{}", stderr(&quiet));
    let report: serde_json::Value = serde_json::from_slice(&quiet.stdout).unwrap();
    assert_eq!(report["solver"]["name"], "clarabel", "{report}");
    // One form solved it (a retry in the other form would sum both runs' iterations).
    assert_eq!(report["solver"]["status"], "Solved", "{report}");
    let loud = granet(&["run", "--json", "-vv", path]);
    assert_eq!(loud.status.code(), Some(0), "{}", stderr(&loud));
    let again: serde_json::Value = serde_json::from_slice(&loud.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not the JSON alone ({e}): {}",
            String::from_utf8_lossy(&loud.stdout)
        )
    });
    assert_eq!(again["contacts"], report["contacts"]);
    let told = stderr(&loud);
    let iterations = report["solver"]["iterations"].as_u64().unwrap();
    assert!(iterations > 0);
    // clarabel's table: one row per iteration, from 0, each starting with its number.
    for k in 0..=iterations {
        assert!(
            told.lines().any(|l| l
                .split_once("] clarabel: ")
                .is_some_and(|(_, row)| row.trim_start().starts_with(&format!("{k} ")))),
            "iteration {k}: {told}"
        );
    }
    let less = stderr(&granet(&["run", "--json", "-v", path]));
    assert!(!less.contains("] clarabel: "), "{less}");
}

/// `granet check -v` times every hypothesis; a certified run tells how its projection ended.
#[test]
fn verbose_checks_and_exact_runs() {
    let dir = scratch("verbose_checks_and_exact_runs");
    let scene = dir.join("default.toml");
    let text = granet::scene::DEFAULT_SCENE.replace("[solve]", "[solve]\nexact = true");
    assert_ne!(
        text,
        granet::scene::DEFAULT_SCENE,
        "the default scene has a [solve] table"
    );
    std::fs::write(&scene, text).unwrap();
    let path = scene.to_str().unwrap();
    let check = granet(&["check", "--json", "-v", path]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    let report: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    let told = stderr(&check);
    for (name, entry) in report["hypotheses"].as_object().unwrap() {
        let verdict = match entry["holds"].as_bool() {
            Some(true) => "holds",
            Some(false) => "fails",
            None => "undecided",
        };
        assert!(
            told.contains(&format!("] checks: {name} {verdict} in ")),
            "{name}: {told}"
        );
    }
    let run = granet(&["run", "-v", path]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let told = stderr(&run);
    assert!(
        told.contains("] interior point: converged after "),
        "{told}"
    );
    assert!(
        told.contains("] projection: ") && told.contains(" solid, ε "),
        "{told}"
    );
}

/// `[solve] time_limit` ends the solve with the status `time_limit`, the best answer so far
/// (displacements written), uncertified, exit status 1.
#[test]
fn a_time_limit_ends_the_solve_with_the_best_answer_so_far() {
    let dir = scratch("time_limit");
    let scene = granet::Scene::shear_box(60, 3, 0.05, 0.0);
    let mut text = scene.to_toml_string();
    text = text.replace("time_limit = 0.0", "time_limit = 1e-6");
    assert!(text.contains("time_limit = 1e-6"), "{text}");
    let path = dir.join("limited.toml");
    std::fs::write(&path, text).unwrap();
    let out_json = dir.join("limited.json");
    let run = granet(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out_json.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1), "{}", stderr(&run));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    assert_eq!(report["status"], "time_limit");
    assert_eq!(report["solver"]["certificate"]["verified"], false);
    assert_eq!(report["solver"]["certificate"]["reason"], "stopped");
    assert!(report["displacements"]
        .as_array()
        .is_some_and(|d| d.len() == 3600));
    assert!(report["message"].as_str().unwrap().contains("time_limit"));
}

/// Ctrl-C (SIGINT) stops `granet run`: the result JSON is still written, with the status
/// `interrupted`, and the exit status is 130.
#[test]
fn ctrl_c_stops_a_run_and_keeps_its_output() {
    let dir = scratch("ctrl_c");
    let scene = granet::Scene::shear_box(150, 3, 0.05, 0.0);
    let path = dir.join("large.toml");
    std::fs::write(&path, scene.to_toml_string()).unwrap();
    let out_json = dir.join("large.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_granet"))
        .args([
            "run",
            path.to_str().unwrap(),
            "--out",
            out_json.to_str().unwrap(),
            "-v",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the granet binary runs");
    // Wait until the solve has started, then interrupt.
    let mut err = child.stderr.take().unwrap();
    let mut seen = Vec::new();
    let mut buffer = [0u8; 4096];
    use std::io::Read;
    while !String::from_utf8_lossy(&seen).contains("solve.exact: started") {
        let n = err.read(&mut buffer).unwrap();
        assert!(
            n > 0,
            "the run ended before its solve: {}",
            String::from_utf8_lossy(&seen)
        );
        seen.extend_from_slice(&buffer[..n]);
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let mut rest = String::new();
    err.read_to_string(&mut rest).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{rest}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_json).unwrap()).unwrap();
    assert_eq!(report["status"], "interrupted");
    assert_eq!(report["solver"]["certificate"]["verified"], false);
}
