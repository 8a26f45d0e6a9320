//! The repository speaks about granet only: no tracked text file mentions work sessions, issue
//! numbers or reviews, or points outside itself for what a user needs. Their history is
//! `git log`; user-visible changes are in `CHANGELOG.md`.

use std::path::{Path, PathBuf};

/// Directories that are not part of the product's text (build output, environments, VCS).
const SKIPPED: [&str; 8] = [
    "target",
    ".git",
    ".venv",
    "venv",
    "node_modules",
    "__pycache__",
    ".pytest_cache",
    ".mypy_cache",
];

/// Text files of the repository: sources, docs, scenes, scripts.
fn text_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if !SKIPPED.contains(&name.as_str()) && !name.ends_with(".egg-info") {
                text_files(&path, out);
            }
        } else if [
            "rs", "py", "pyi", "md", "toml", "json", "sh", "txt", "yml", "yaml", "cfg",
        ]
        .iter()
        .any(|ext| name.ends_with(&format!(".{ext}")))
            || name == "run"
        {
            out.push(path);
        }
    }
}

/// The words that name the work rather than granet, each with what it names; assembled from
/// pieces so that no tracked file, this one included, spells them out.
const WORK_WORDS: [(&str, &str); 3] = [
    (concat!("ses", "sion"), "a work session"),
    (concat!("found in ", "rev", "iew"), "a review"),
    (concat!("rev", "iewer"), "a review"),
];

/// Documents that lie outside the repository.
const OUTSIDE: [&str; 4] = ["../shared", "CONTRACT.md", "MODEL.md", "STYLE.md"];

/// The phrases that speak of the work rather than of granet, found in `line`.
fn offences(original: &str) -> Vec<&'static str> {
    let line = original.to_lowercase();
    let mut found = Vec::new();
    for (word, what) in WORK_WORDS {
        if line.contains(word) && !found.contains(&what) {
            found.push(what);
        }
    }
    if OUTSIDE.iter().any(|p| original.contains(p)) {
        found.push("a document outside the repository");
    }
    let bytes = line.as_bytes();
    for (i, _) in line.match_indices("issue") {
        let rest = &bytes[i + 5..];
        let rest = rest.strip_prefix(b"s").unwrap_or(rest);
        let rest = rest.strip_prefix(b" ").unwrap_or(rest);
        if rest.first() == Some(&b'#') && rest.get(1).is_some_and(u8::is_ascii_digit) {
            found.push("an issue number");
        }
    }
    found
}

#[test]
fn no_tracked_file_speaks_of_the_work_history() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    text_files(root, &mut files);
    assert!(
        files.len() > 20,
        "the walk found only {} files",
        files.len()
    );
    let this = Path::new(file!()).file_name().expect("a file name");
    let mut hits = Vec::new();
    for path in files {
        if path.file_name() == Some(this) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            for what in offences(line) {
                let shown = path.strip_prefix(root).unwrap_or(&path).display();
                hits.push(format!("{shown}:{}: {what}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(
        hits.is_empty(),
        "work history in the repository:\n{}",
        hits.join("\n")
    );
}

#[test]
fn the_phrases_are_caught() {
    let [(session, _), (review, _), _] = WORK_WORDS;
    assert_eq!(
        offences(&format!("the fifth {session}'s run")),
        ["a work session"]
    );
    assert_eq!(
        offences(&format!("see {} #7", "issue")),
        ["an issue number"]
    );
    assert_eq!(offences(&format!("{}s #36", "issue")), ["an issue number"]);
    assert_eq!(offences(&format!("edge cases {review}")), ["a review"]);
    assert!(offences("a github issue tracker; #3 in the list").is_empty());
    assert_eq!(
        offences(&format!("see {}/x", OUTSIDE[0])),
        ["a document outside the repository"]
    );
    assert_eq!(
        offences(&format!("the schema of {}", OUTSIDE[1])),
        ["a document outside the repository"]
    );
    assert!(offences("notation: docs/model.md").is_empty());
}
