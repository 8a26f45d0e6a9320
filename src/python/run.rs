//! Running the core from Python: the command line, and solves that Ctrl-C stops, with the
//! core's messages sent to `logging`.

use pyo3::prelude::*;

use super::errors::{to_py_err, GranetError};

/// The cache of Python's logging levels that the core's messages are filtered by (on the Rust
/// side, so that a message nobody listens to does not take the GIL from a solve that released
/// it). It is emptied at the start of every `solve` and `check`, so a level set since the last
/// call holds.
pub(super) static LOG_LEVELS: std::sync::OnceLock<pyo3_log::ResetHandle> =
    std::sync::OnceLock::new();

/// Runs `work` on a worker thread while this one, holding the GIL for a moment every 50 ms,
/// looks for a pending signal: Ctrl-C sets `flag`, which the work watches (it ends within an
/// iteration), and the signal's exception (KeyboardInterrupt) is handed back beside the work's
/// result. `None` for the result when the work panicked.
pub(super) fn interruptibly<T: Send>(
    py: Python<'_>,
    flag: &std::sync::Arc<std::sync::atomic::AtomicBool>,
    work: impl FnOnce() -> T + Send,
) -> (Option<T>, Option<PyErr>) {
    std::thread::scope(|scope| {
        let worker = scope.spawn(work);
        let mut signal = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    flag.store(true, std::sync::atomic::Ordering::Relaxed);
                    signal = Some(e);
                }
            }
        }
        (worker.join().ok(), signal)
    })
}

/// Runs the scene interruptibly ([`interruptibly`]): KeyboardInterrupt on Ctrl-C.
pub(super) fn solve_interruptibly(
    py: Python<'_>,
    scene: &crate::Scene,
) -> PyResult<crate::Outcome> {
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop = flag.clone();
    match interruptibly(py, &flag, move || {
        crate::run_detailed_until(scene, Some(stop))
    }) {
        (_, Some(signal)) => Err(signal),
        (Some(outcome), None) => outcome.map_err(to_py_err),
        (None, None) => Err(GranetError::new_err(
            "granet's solve panicked; please report the scene",
        )),
    }
}

/// Empties [`LOG_LEVELS`] (called with the GIL held, before the work releases it).
pub(super) fn refresh_log_levels() {
    if let Some(handle) = LOG_LEVELS.get() {
        handle.reset();
    }
}

/// Runs the `granet` command line on `argv` (the program name first) and returns its exit
/// status; `program` is the command that runs it again, `logging(verbose, progress)` sets
/// Python's `granet` logger to the level `-v` asked for and shows progress when allowed.
#[pyfunction]
pub(super) fn cli_main(
    py: Python<'_>,
    argv: Vec<String>,
    program: Vec<String>,
    logging: Py<PyAny>,
) -> u8 {
    let set_level = |verbose: u8, progress: bool| {
        Python::attach(|py| {
            if let Err(e) = logging.call1(py, (verbose, progress)) {
                e.print(py);
            }
            refresh_log_levels();
        });
    };
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let host = crate::cli::Host {
        program: program.into_iter().map(Into::into).collect(),
        logging: &set_level,
        interrupt: Some(flag.clone()),
        handles_ctrl_c: false,
    };
    // As in `Scene.solve`; the command line reports the interrupt with its exit status 130.
    interruptibly(py, &flag, || crate::cli::main(argv, &host))
        .0
        .unwrap_or(1)
}
