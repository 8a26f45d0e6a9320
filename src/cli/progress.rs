//! The command line's messages on stderr: the `-v` lines, each with the seconds since the start,
//! and on a terminal a progress line (the stage and the latest solver message, such as the
//! interior point's iteration and gap) once a run has gone on for a second. Both come from the
//! core's `log` records; stdout is never touched.

use std::io::IsTerminal;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a run goes on before the progress line appears.
const QUIET_START: Duration = Duration::from_secs(1);

struct CliLogger {
    started: Instant,
    /// The records printed as lines (`-v`: info, `-vv`: debug).
    lines: log::LevelFilter,
    /// Whether a progress line may be drawn.
    progress: bool,
    state: Mutex<Line>,
}

#[derive(Default)]
struct Line {
    bar: Option<ProgressBar>,
    stage: String,
    finished: bool,
}

static LOGGER: OnceLock<CliLogger> = OnceLock::new();

/// Installs the command line's logger: `verbose` picks the lines printed, `progress` allows the
/// progress line (drawn only when stderr is a terminal).
pub fn install(verbose: u8, progress: bool) {
    let lines = match verbose {
        0 => log::LevelFilter::Off,
        1 => log::LevelFilter::Info,
        _ => log::LevelFilter::Debug,
    };
    let progress = progress && std::io::stderr().is_terminal();
    if lines == log::LevelFilter::Off && !progress {
        return;
    }
    let logger = LOGGER.get_or_init(|| CliLogger {
        started: Instant::now(),
        lines,
        progress,
        state: Mutex::new(Line::default()),
    });
    if log::set_logger(logger).is_ok() {
        log::set_max_level(if progress {
            log::LevelFilter::Debug
        } else {
            lines
        });
    }
}

/// Clears the progress line (before the command's output is final).
pub fn finish() {
    if let Some(logger) = LOGGER.get() {
        let mut line = logger.state.lock().unwrap_or_else(|e| e.into_inner());
        line.finished = true;
        if let Some(bar) = line.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl log::Log for CliLogger {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        metadata.target().starts_with("granet") && (self.progress || metadata.level() <= self.lines)
    }

    fn log(&self, record: &log::Record<'_>) {
        if !self.enabled(record.metadata()) {
            return;
        }
        let text = record.args().to_string();
        let mut line = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if self.progress
            && !line.finished
            && line.bar.is_none()
            && self.started.elapsed() >= QUIET_START
        {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
                .with_elapsed(self.started.elapsed());
            bar.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            bar.enable_steady_tick(Duration::from_millis(200));
            line.bar = Some(bar);
        }
        if record.level() <= log::Level::Info {
            if let Some(stage) = text.strip_suffix(": started") {
                line.stage = stage.to_string();
            } else if text
                .split_once(": done in ")
                .is_some_and(|(stage, _)| stage == line.stage)
            {
                line.stage.clear();
            }
        }
        if record.level() <= self.lines {
            let seconds = self.started.elapsed().as_secs_f64();
            let printed = format!("[{seconds:9.2} s] {text}");
            match &line.bar {
                Some(bar) => bar.println(printed),
                None => eprintln!("{printed}"),
            }
        }
        if let Some(bar) = &line.bar {
            let first = text.lines().next().unwrap_or("");
            bar.set_message(match line.stage.as_str() {
                "" => first.to_string(),
                stage => format!("{stage} · {first}"),
            });
        }
    }

    fn flush(&self) {}
}
