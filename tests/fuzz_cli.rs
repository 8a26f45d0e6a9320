//! `granet fuzz` as docs/reference.md gives it: the JSON shape, exit status 2 for unknown names, the
//! same campaign for the same seed, counterexamples that `granet run` replays.
#![cfg(feature = "cli")]

mod common;

use std::path::PathBuf;
use std::process::Output;

use common::granet;

fn json(out: &Output) -> serde_json::Value {
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[test]
fn unknown_hypothesis_exits_2_listing_the_names() {
    let out = granet(&["fuzz", "--cases", "3", "--drop", "a2"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.lines().filter(|l| !l.trim().is_empty()).count(),
        1,
        "{err}"
    );
    for name in ["\"a2\"", "triangulation", "full_rank", "generic_prestress"] {
        assert!(err.contains(name), "{err}");
    }
}

#[test]
fn campaign_json_follows_the_contract_and_is_reproducible() {
    let args = [
        "fuzz",
        "--cases",
        "8",
        "--seed",
        "5",
        "--max-side",
        "5",
        "--json",
    ];
    let mut a = json(&granet(&args));
    let mut b = json(&granet(&args));
    for key in [
        "cases",
        "seed",
        "dropped",
        "hypotheses",
        "conclusion_failures",
        "counterexamples",
    ] {
        assert!(a.get(key).is_some(), "missing {key}");
    }
    assert_eq!(a["cases"], 8);
    assert_eq!(a["seed"], 5);
    assert!(a["dropped"].is_null());
    assert_eq!(a["hypotheses"]["delaunay"]["held"], 8);
    assert_eq!(a["hypotheses"]["delaunay"]["failed"], 0);
    for v in [&mut a, &mut b] {
        v["seconds"] = 0.into();
    }
    assert_eq!(a, b);
    // The human summary names the d used and why it is large enough.
    let out = granet(&["fuzz", "--cases", "4", "--seed", "5", "--max-side", "5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("d = 1.0e6 spacings"), "{text}");
    assert!(text.contains("decades above the largest"), "{text}");
    assert!(text.contains("generic_prestress"), "{text}");
}

#[test]
fn counterexamples_replay_with_granet_run() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-cli-replay");
    let _ = std::fs::remove_dir_all(&dir);
    let dir_s = dir.display().to_string();
    let out = granet(&[
        "fuzz",
        "--cases",
        "3",
        "--seed",
        "2",
        "--drop",
        "boundary_adjacency",
        "--max-side",
        "6",
        "--out",
        &dir_s,
        "--json",
    ]);
    let c = json(&out);
    assert_eq!(c["dropped"], "boundary_adjacency");
    assert_eq!(c["hypotheses"]["boundary_adjacency"]["failed"], 3);
    let list = c["counterexamples"].as_array().expect("a list");
    assert!(!list.is_empty(), "dropping (ii) breaks the theorem: {c}");
    for ce in list {
        let path = ce["scene"].as_str().expect("a path");
        assert!(ce["failed"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "theorem_5_1"));
        let run = granet(&["run", path, "--json"]);
        let r = json(&run);
        assert_eq!(r["particles"], ce["particles"]);
        assert_eq!(r["theorem"]["holds"], false, "{path}");
    }
}
