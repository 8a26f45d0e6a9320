//! `granet run --write FILE`: the viewer files (`granet::viewers`), checked before the solve and
//! written after the result JSON, so a failed write never loses the result.

use std::path::PathBuf;

use crate::report::viewers::{write_outcome, Format};
use crate::{Error, Outcome};

/// Fails before any solve when a `--write` file has an unknown extension or its folder does not
/// exist.
pub(super) fn check_paths(paths: &[PathBuf]) -> Result<(), Error> {
    for path in paths {
        Format::of_path(path)?;
        let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
        if folder.is_some_and(|f| !f.is_dir()) {
            return Err(Error::Io {
                path: path.display().to_string(),
                message: "its folder does not exist".into(),
            });
        }
    }
    Ok(())
}

/// Writes every file, telling each failure on stderr; the last failure is returned (exit
/// status 2). A run without a solution writes nothing and says so.
pub(super) fn write_all(outcome: &Outcome, paths: &[PathBuf]) -> Result<(), Error> {
    if paths.is_empty() {
        return Ok(());
    }
    if outcome.report.displacements.is_none() {
        for path in paths {
            eprintln!(
                "granet: warning: {}: not written, the run ended {} with no solution",
                path.display(),
                outcome.report.status.word()
            );
        }
        return Ok(());
    }
    let mut failure = None;
    for path in paths {
        if let Err(e) = write_outcome(outcome, path) {
            if let Some(previous) = failure.replace(e) {
                eprintln!("granet: error: {previous}");
            }
        }
    }
    failure.map_or(Ok(()), Err)
}
