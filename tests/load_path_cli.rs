//! The load path on the command line: the table `granet run` prints, exit status 2 for bad
//! load-path keys, `granet bench path` and `granet export --steps`.
#![cfg(feature = "cli")]

mod common;

use common::granet;

fn scene_file(name: &str, effects: &str) -> std::path::PathBuf {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("load-path-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let text = granet(&["default-scene"]).stdout;
    let text = String::from_utf8(text)
        .unwrap()
        .replace("nx = 16, ny = 16", "nx = 8, ny = 8")
        .replacen("[model]", &format!("[effects]\n{effects}\n\n[model]"), 1);
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// `granet run` prints one line a step after the summary, and the JSON has the path.
#[test]
fn run_prints_the_path_table() {
    let path = scene_file("path.toml", "steps = 3\ngeometry = \"updated\"");
    let out = granet(&["run", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    let table: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("path "))
        .collect();
    assert_eq!(table.len(), 4, "{text}");
    assert!(table[3].trim_start().starts_with("3 "), "{text}");
    let out = granet(&["run", path.to_str().unwrap(), "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["path"].as_array().unwrap().len(), 3);
    assert_eq!(json["path"][2]["fraction"], 1.0);
}

/// Bad load-path keys: exit status 2, one line naming the field.
#[test]
fn bad_load_path_keys_exit_2_naming_the_field() {
    for (effects, field) in [
        (
            "steps = 2\ngeometry = \"updated\"\nimpenetrability = false",
            "effects.geometry",
        ),
        (
            "steps = 2\ngeometry = \"updated\"\nnew_contact_prestress = 1.5",
            "effects.new_contact_prestress",
        ),
        ("steps = 2\ngeometry = \"bent\"", "geometry"),
    ] {
        let path = scene_file("bad.toml", effects);
        let out = granet(&["run", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(field), "{err}");
    }
}

/// `granet bench path`: one row, every step certified, the symbolic analysis kept on the
/// steps whose graph did not change.
#[test]
fn bench_path_gives_a_row() {
    let out = granet(&["bench", "path", "--sizes", "64", "--steps", "3", "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = &rows[0];
    assert_eq!(row["steps"], 3);
    assert_eq!(row["path_certified"], 3);
    assert_eq!(row["cold_certified"], 3);
    assert!(row["symbolic_reused"].as_u64().unwrap() >= 1, "{row}");
    let out = granet(&["bench", "path", "--steps", "0"]);
    assert_eq!(out.status.code(), Some(2));
}

/// `granet export --steps` writes one archive a step of a load path, and names the field for
/// a scene without one.
#[test]
fn export_steps_writes_one_archive_a_step() {
    let path = scene_file("export.toml", "steps = 2\ngeometry = \"updated\"");
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("export-steps");
    let _ = std::fs::remove_dir_all(&dir);
    let export_steps = |scene: &std::path::Path| {
        granet(&[
            "export",
            scene.to_str().unwrap(),
            "--steps",
            "--out",
            dir.to_str().unwrap(),
        ])
    };
    let out = export_steps(&path);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["step001.npz", "step002.npz"]);
    let fixed = scene_file("fixed.toml", "steps = 2");
    let out = export_steps(&fixed);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("effects.geometry"));
}
