//! The `granet` command line.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use granet::{Error, Scene};

#[derive(Parser)]
#[command(
    name = "granet",
    version,
    about = "Solid and broken contacts of a pre-stressed 2D granular packing"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve a scene (the embedded dilatant shear box when none is given).
    Run {
        /// The scene file (TOML, or JSON when it ends in .json).
        scene: Option<PathBuf>,
        /// Write the result JSON to this file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the result JSON to stdout instead of the summary.
        #[arg(long)]
        json: bool,
        /// Draw the network into this .svg file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Check the paper's hypotheses only; no QP is assembled or solved.
    Check {
        /// The scene file.
        scene: PathBuf,
        /// Print the result JSON to stdout instead of the summary.
        #[arg(long)]
        json: bool,
    },
    /// Print the embedded default scene.
    DefaultScene,
    /// Print a scene that satisfies every hypothesis of the paper by construction (a
    /// parallelogram on a triangular lattice, see `granet::checks::construct`).
    RegularScene {
        /// Disks along the bottom side (>= 3).
        nx: usize,
        /// Rows (>= 3).
        ny: usize,
        /// Radius of the disks.
        #[arg(long, default_value_t = 0.5)]
        radius: f64,
        /// Jitter of the interior disks as a fraction of the spacing (<= 0.1).
        #[arg(long, default_value_t = 0.05)]
        jitter: f64,
        /// Seed of the jitter and of δ.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The pre-stress scale d.
        #[arg(long, default_value_t = 1e4)]
        d: f64,
    },
    /// A property campaign over random scenes: without --drop every scene satisfies every
    /// hypothesis by construction; with it, the scenes violate that one. Failures are shrunk
    /// and written as scene files that `granet run` replays.
    Fuzz {
        /// Number of scenes.
        #[arg(long, default_value_t = 100)]
        cases: usize,
        /// The seed: the same seed gives the same campaign.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// The hypothesis to drop (a name of the hypotheses report).
        #[arg(long)]
        drop: Option<String>,
        /// Write the shrunk counterexamples into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the campaign JSON to stdout instead of the summary.
        #[arg(long)]
        json: bool,
        /// The pre-stress scale d, in spacings (2 × radius).
        #[arg(long, default_value_t = granet::fuzz::DEFAULT_D)]
        d: f64,
        /// Largest lattice side.
        #[arg(long, default_value_t = 8)]
        max_side: usize,
        /// Worker threads (0: every core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// How many failing cases are shrunk and written (the first ones by case number).
        #[arg(long, default_value_t = 10)]
        max_counterexamples: usize,
    },
}

/// `granet fuzz`: the campaign with a progress bar on stderr (hidden off a terminal and with
/// --json), then the summary or the JSON. Unknown --drop names exit with status 2.
#[allow(clippy::too_many_arguments)]
fn fuzz(
    cases: usize,
    seed: u64,
    drop: Option<&String>,
    out: Option<&PathBuf>,
    json: bool,
    d: f64,
    max_side: usize,
    threads: usize,
    max_counterexamples: usize,
) -> Result<bool, Error> {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    let settings = granet::fuzz::FuzzSettings {
        cases,
        seed,
        drop: drop.cloned(),
        out: out.cloned(),
        d,
        max_side,
        threads,
        max_counterexamples,
        ..Default::default()
    };
    settings.validate()?;
    let bar = ProgressBar::new(cases as u64);
    if json || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{prefix:>6} [{bar:40}] {pos}/{len} {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix("cases");
    let tick = |phase: &str, done: usize, total: usize| {
        if bar.prefix() != phase {
            bar.set_prefix(phase.to_string());
            bar.set_length(total as u64);
        }
        bar.set_position(done as u64);
    };
    let campaign = granet::fuzz::campaign(&settings, Some(&tick));
    bar.finish_and_clear();
    let campaign = campaign?;
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    let _ = if json {
        writeln!(lock, "{}", campaign.to_json(false))
    } else {
        write!(lock, "{}", campaign.summary())
    };
    Ok(true)
}

fn load(path: Option<&PathBuf>) -> Result<Scene, Error> {
    match path {
        Some(p) => Scene::from_file(p),
        None => Ok(Scene::default_scene()),
    }
}

fn emit(report: &granet::Report, json: bool, out: Option<&PathBuf>) -> Result<(), Error> {
    let text = report.to_json();
    if let Some(path) = out {
        std::fs::write(path, &text).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    let printed = if json {
        writeln!(lock, "{text}")
    } else {
        write!(lock, "{}", report.summary())
    };
    // A closed pipe is not an error of the run.
    let _ = printed;
    Ok(())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match &cli.command {
        Command::Run {
            scene,
            out,
            json,
            plot,
        } => load(scene.as_ref()).and_then(|mut scene| {
            if let Some(p) = plot {
                scene.outputs.plot = p.display().to_string();
                scene.validate()?;
            }
            let report = granet::run(&scene)?;
            emit(&report, *json, out.as_ref())?;
            Ok(report.status == "optimal")
        }),
        Command::Check { scene, json } => load(Some(scene)).and_then(|scene| {
            let report = granet::check(&scene)?;
            emit(&report, *json, None)?;
            Ok(true)
        }),
        Command::DefaultScene => {
            print!("{}", granet::scene::DEFAULT_SCENE);
            Ok(true)
        }
        Command::RegularScene {
            nx,
            ny,
            radius,
            jitter,
            seed,
            d,
        } => granet::checks::construct::regular_scene(*nx, *ny, *radius, *jitter, *seed, *d).map(
            |scene| {
                print!("{}", scene.to_toml_string());
                true
            },
        ),
        Command::Fuzz {
            cases,
            seed,
            drop,
            out,
            json,
            d,
            max_side,
            threads,
            max_counterexamples,
        } => fuzz(
            *cases,
            *seed,
            drop.as_ref(),
            out.as_ref(),
            *json,
            *d,
            *max_side,
            *threads,
            *max_counterexamples,
        ),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("granet: error: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}
