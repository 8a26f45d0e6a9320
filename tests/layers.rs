//! The modules of `src/` import only the modules before them in the pipeline's order
//! (docs/architecture.md): a `crate::` path to a later module outside a comment fails here.

use std::path::Path;

/// The top modules in order; each may use only those before it.
const LAYERS: [&str; 10] = [
    "error",
    "model",
    "solver",
    "checks",
    "analysis",
    "report",
    "pipeline",
    "campaigns",
    "cli",
    "python",
];

/// Public paths of `lib.rs` and the module they re-export.
const ALIASES: [(&str, &str); 9] = [
    ("scene", "model"),
    ("output", "report"),
    ("plot", "report"),
    ("viewers", "report"),
    ("clusters", "analysis"),
    ("stress", "campaigns"),
    ("fuzz", "campaigns"),
    ("strategies", "campaigns"),
    ("unstable", "lib"),
];

fn layer(name: &str) -> Option<usize> {
    let name = ALIASES
        .iter()
        .find(|(alias, _)| *alias == name)
        .map_or(name, |(_, module)| module);
    LAYERS.iter().position(|l| *l == name)
}

/// The `crate::` paths of one file outside comments, with their line numbers.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let tail = &rest[at + "crate::".len()..];
            let name: String = tail
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push((n + 1, name));
            rest = tail;
        }
    }
    out
}

fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn modules_import_only_earlier_steps() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut all = Vec::new();
    files(&src, &mut all);
    let mut wrong = Vec::new();
    let mut seen = 0;
    for path in all {
        let relative = path.strip_prefix(&src).unwrap();
        let top = relative
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        let Some(own) = layer(&top) else { continue };
        let text = std::fs::read_to_string(&path).unwrap();
        for (line, name) in crate_paths(&text) {
            seen += 1;
            // `crate::unstable` paths appear in doc links only; root items (`crate::Scene`,
            // `crate::run`) belong to the layer that defines them, checked through their module.
            if let Some(used) = layer(&name) {
                if used > own {
                    wrong.push(format!(
                        "{}:{line}: {top} uses crate::{name}",
                        relative.display()
                    ));
                }
            }
        }
    }
    assert!(seen > 100, "the scan found only {seen} crate paths");
    assert!(
        wrong.is_empty(),
        "imports against the pipeline's order:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scan_sees_paths_and_skips_comments() {
    let text = "use crate::model::scene::Scene; // crate::python\n/// [`crate::report`]\n";
    assert_eq!(crate_paths(text), [(1, "model".to_string())]);
}
