//! The `granet` command line: one parser and one dispatcher, run by the `granet` binary and by
//! `python -m granet` alike.

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand};

use crate::{Error, Scene};

mod bench;
mod certify_bench;
mod clusters_bench;
mod export;
mod finish_bench;
mod ordering_bench;
mod path_bench;
mod progress;
mod table;
mod viewers;

/// What the command line needs from the program that hosts it.
pub struct Host<'a> {
    /// The command that runs this command line again (`granet bench accuracy` times each solve
    /// in a process of its own).
    pub program: Vec<OsString>,
    /// Installs the `-v` messages at the level asked for (0: none, 1: info, 2: debug), and
    /// whether a progress line may be drawn on stderr.
    pub logging: &'a (dyn Fn(u8, bool) + Sync),
    /// Set when the user interrupts (Ctrl-C): `granet run` then stops its solve, writes what
    /// it has, and exits with status 130.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Whether this process's Ctrl-C is the command line's to handle (the binary): `granet run`
    /// then installs a handler that sets `interrupt`; the other commands keep the default
    /// (Ctrl-C ends them at once). A host that sets `interrupt` itself (Python) says `false`.
    pub handles_ctrl_c: bool,
}

impl Host<'static> {
    /// The `granet` binary: itself as the program, messages and progress on stderr.
    pub fn binary() -> Self {
        Host {
            program: std::env::current_exe()
                .map(|p| vec![p.into_os_string()])
                .unwrap_or_else(|_| vec!["granet".into()]),
            logging: &progress::install,
            interrupt: Some(Arc::new(AtomicBool::new(false))),
            handles_ctrl_c: true,
        }
    }
}

/// Makes Ctrl-C set `flag`; a second Ctrl-C ends the process at once (status 130). Without a
/// handler (it cannot be installed) Ctrl-C keeps its default.
fn on_ctrl_c(flag: &Arc<AtomicBool>) {
    let set = flag.clone();
    let installed = ctrlc::set_handler(move || {
        if set.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("granet: interrupted; stopping the solve (Ctrl-C again to quit at once)");
    });
    if let Err(e) = installed {
        log::debug!("no Ctrl-C handler: {e}");
    }
}

#[derive(Parser)]
#[command(
    name = "granet",
    version,
    about = "Solid and broken contacts of a pre-stressed 2D granular packing"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Tell on stderr what runs and how far it got: `-v` each stage and solver phase with its
    /// seconds, `-vv` also every interior-point iteration, crossover round and row of
    /// clarabel's iteration table.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    /// Draw no progress line on stderr (none is drawn off a terminal either).
    #[arg(short, long, global = true)]
    quiet: bool,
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
        /// Draw the displacements as arrows in the --plot picture.
        #[arg(long, requires = "plot")]
        arrows: bool,
        /// Colour the --plot picture's solid contacts by the logarithm of the reaction.
        #[arg(long, requires = "plot")]
        log_force: bool,
        /// Write the answer for a viewer into this file, the format by its extension: .vtu or
        /// .vtp (ParaView), .dump (with a .bonds.dump beside it), .data or .xyz (OVITO).
        /// Repeatable.
        #[arg(long, value_name = "FILE")]
        write: Vec<PathBuf>,
    },
    /// Check the paper's hypotheses only; the scene's QP is not solved (A1 decides feasibility).
    Check {
        /// The scene file.
        scene: PathBuf,
        /// Print the result JSON to stdout instead of the summary.
        #[arg(long)]
        json: bool,
    },
    /// Write the scene's assembled, nondimensionalized QP as a NumPy .npz archive, for other
    /// solvers (`granet.load_problem` in Python reads it; `docs/reference.md`).
    Export {
        /// The scene file (the embedded default scene when none is given).
        scene: Option<PathBuf>,
        /// The archive to write (the directory, with --steps).
        #[arg(long)]
        out: PathBuf,
        /// Walk the scene's load path (`geometry = "updated"`) and write each step's problem
        /// with granet's answer to it as OUT/stepKKK.npz.
        #[arg(long)]
        steps: bool,
    },
    /// Benchmarks (`granet bench accuracy`).
    Bench {
        #[command(subcommand)]
        which: BenchCommand,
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
        #[arg(long, default_value_t = crate::campaigns::fuzz::DEFAULT_D)]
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
    /// Print the embedded default scene.
    DefaultScene,
    /// Print the JSON Schema of the result JSON that `run --json` and `check --json` write.
    Schema,
    /// Print a scene that satisfies every hypothesis of the paper by construction (a
    /// parallelogram on a triangular lattice, see `granet::unstable::checks::construct`).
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
    /// Run random scenes across length scales, d, jitter and solver modes, and count crashes,
    /// errors, statuses, KKT failures, uncertified exact results and undecided contacts.
    Stress {
        /// Number of random scenes.
        #[arg(long, default_value_t = 1000)]
        cases: usize,
        /// The campaign's seed (case k is generated from the seed and k).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print the counts as JSON instead of the table.
        #[arg(long)]
        json: bool,
        /// Print the scene of this case (TOML, for `granet run`) instead of running the campaign.
        #[arg(long)]
        scene: Option<usize>,
    },
}

/// `granet stress`: succeeds (exit 0) when no case crashed, failed the KKT check or stayed
/// uncertified.
fn stress_command(
    cases: usize,
    seed: u64,
    json: bool,
    scene: Option<usize>,
) -> Result<bool, Error> {
    let settings = crate::campaigns::stress::StressSettings {
        cases,
        seed,
        ..Default::default()
    };
    if let Some(index) = scene {
        let (scene, _) = crate::campaigns::stress::random_scene(
            seed,
            index,
            settings.max_side,
            settings.exact_fraction,
        );
        print!("{}", scene.to_toml_string());
        return Ok(true);
    }
    let report = crate::campaigns::stress::stress(&settings)?;
    if json {
        let text = serde_json::to_string_pretty(&report).expect("stress reports serialize");
        println!("{text}");
    } else {
        print!("{}", report.table());
    }
    Ok(report.passed())
}

#[derive(Subcommand)]
enum BenchCommand {
    /// What accuracy costs in time: clarabel and granet's interior point at tolerances 1e-2 to
    /// 1e-12 and the certified solve, on hex and disordered shear boxes, each run in its own process.
    Accuracy {
        /// Print the table as JSON (`{"rows": [...]}`).
        #[arg(long)]
        json: bool,
        /// Particle counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "1000,10000")]
        sizes: Vec<usize>,
        /// Methods (comma-separated): clarabel, ipm, certified.
        #[arg(long, value_delimiter = ',', default_value = "clarabel,ipm,certified")]
        methods: Vec<String>,
        /// Scenes (comma-separated): hex, disordered.
        #[arg(long, value_delimiter = ',', default_value = "hex,disordered")]
        scenes: Vec<String>,
        /// Also draw seconds against elongation error into this .svg file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The Cholesky factor of RᵀR under nested dissection against AMD: fill, factorization and
    /// solve seconds, residual, on hex and disordered shear boxes.
    Ordering {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Particle counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
        sizes: Vec<usize>,
    },
    /// What the certificate costs: each shear box solved by the interior point alone, then
    /// certified, then certified in load steps whose later steps start warm, in one run.
    Certify {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Particle counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "1000,10000")]
        sizes: Vec<usize>,
        /// Packing seeds (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "7")]
        seeds: Vec<u64>,
        /// Load steps of the stepped solve (1: none).
        #[arg(long, default_value_t = 4)]
        steps: usize,
    },
    /// How far the certificate's finish gets from the interior point stopped at a given gap,
    /// and how many more iterations a verified finish needs (docs/performance.md).
    Finish {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Particle counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "1000,4000,16000")]
        sizes: Vec<usize>,
        /// The duality gap of the first finish.
        #[arg(long, default_value_t = 1e-8)]
        gap: f64,
    },
    /// A load path with the geometry updated against as many cold solves (docs/load-path.md).
    Path {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Particle counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "10000")]
        sizes: Vec<usize>,
        /// Load steps.
        #[arg(long, default_value_t = 100)]
        steps: usize,
    },
    /// The rigid-cluster decomposition of the solid network against the solve it follows.
    Clusters {
        /// Print the rows as JSON.
        #[arg(long)]
        json: bool,
        /// Particle counts (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
        sizes: Vec<usize>,
        /// Solve with the interior point alone (`exact = false`) instead of certified.
        #[arg(long)]
        uncertified: bool,
    },
}

fn bench_accuracy(
    program: &[OsString],
    json: bool,
    sizes: &[usize],
    methods: &[String],
    scenes: &[String],
    plot: Option<&PathBuf>,
) -> Result<bool, Error> {
    for m in methods {
        if !["clarabel", "ipm", "certified"].contains(&m.as_str()) {
            return Err(Error::Field {
                field: "--methods".into(),
                message: format!("unknown method {m:?}: use clarabel, ipm or certified"),
            });
        }
    }
    for k in scenes {
        if !bench::KINDS.contains(&k.as_str()) {
            return Err(Error::Field {
                field: "--scenes".into(),
                message: format!("unknown scene {k:?}: use hex or disordered"),
            });
        }
    }
    check_sizes(sizes)?;
    let table = bench::accuracy(program, sizes, methods, scenes)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&table).expect("the table serializes")
        );
    } else {
        print!("{}", bench::format_table(&table));
    }
    if let Some(path) = plot {
        std::fs::write(path, bench::plot_svg(&table)).map_err(|e| Error::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
    }
    Ok(true)
}

/// The benches' `--sizes`: each at least 16 particles.
fn check_sizes(sizes: &[usize]) -> Result<(), Error> {
    if sizes.iter().any(|&n| n < 16) {
        return Err(Error::Field {
            field: "--sizes".into(),
            message: "each size must be at least 16".into(),
        });
    }
    Ok(())
}

/// The benches' `--steps`: in `[1, 10000]`, as `[effects] steps`.
fn check_steps(steps: usize) -> Result<(), Error> {
    if !(1..=10_000).contains(&steps) {
        return Err(Error::Field {
            field: "--steps".into(),
            message: format!("{steps} is outside [1, 10000]"),
        });
    }
    Ok(())
}

/// A bench's rows as JSON (`--json`) or as its text table; `true` (done).
fn print_rows<T: serde::Serialize>(rows: &[T], json: bool, text: fn(&[T]) -> String) -> bool {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(rows).expect("the rows serialize")
        );
    } else {
        print!("{}", text(rows));
    }
    true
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
    let settings = crate::campaigns::fuzz::FuzzSettings {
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
    let campaign = crate::campaigns::fuzz::campaign(&settings, Some(&tick));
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

fn emit(report: &crate::Report, json: bool, out: Option<&PathBuf>) -> Result<(), Error> {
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

/// Parses `args` (the program name first) and runs the command; returns the exit status: 0 done,
/// 1 done but infeasible, failed or uncertified (the output says why), 2 bad input or usage.
pub fn main<I, T>(args: I, host: &Host<'_>) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    let progress = !cli.quiet && matches!(cli.command, Command::Run { .. } | Command::Check { .. });
    if let (true, Command::Run { .. }, Some(flag)) =
        (host.handles_ctrl_c, &cli.command, &host.interrupt)
    {
        on_ctrl_c(flag);
    }
    (host.logging)(cli.verbose, progress);
    let result = dispatch(&cli.command, host);
    progress::finish();
    if host
        .interrupt
        .as_ref()
        .is_some_and(|flag| flag.load(Ordering::Relaxed))
    {
        if let Err(e) = &result {
            eprintln!("granet: error: {e}");
        }
        return 130;
    }
    match result {
        Ok(true) => 0,
        Ok(false) => 1,
        Err(e) => {
            eprintln!("granet: error: {e}");
            if e.is_bad_input() {
                2
            } else {
                1
            }
        }
    }
}

fn dispatch(command: &Command, host: &Host<'_>) -> Result<bool, Error> {
    match command {
        Command::Run {
            scene,
            out,
            json,
            plot,
            arrows,
            log_force,
            write,
        } => load(scene.as_ref()).and_then(|mut scene| {
            if let Some(p) = plot {
                check_plot_path(&mut scene, p)?;
            }
            viewers::check_paths(write)?;
            scene.outputs.contacts |= !write.is_empty() || plot.is_some();
            let outcome = crate::run_detailed_until(&scene, host.interrupt.clone())?;
            let report = &outcome.report;
            emit(report, *json, out.as_ref())?;
            let drawn = plot
                .as_ref()
                .map_or(Ok(()), |p| draw(&outcome, p, *arrows, *log_force));
            viewers::write_all(&outcome, write)?;
            drawn?;
            warn_uncertified(report);
            Ok(report.status == crate::solver::Status::Optimal)
        }),
        Command::Export { scene, out, steps } => {
            load(scene.as_ref()).and_then(|scene| export_command(&scene, out, *steps))
        }
        Command::Check { scene, json } => load(Some(scene)).and_then(|scene| {
            let report = crate::check(&scene)?;
            emit(&report, *json, None)?;
            Ok(true)
        }),
        Command::Bench { which } => bench_command(which, host),
        Command::Stress {
            cases,
            seed,
            json,
            scene,
        } => stress_command(*cases, *seed, *json, *scene),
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
        Command::DefaultScene => {
            print!("{}", crate::model::scene::DEFAULT_SCENE);
            Ok(true)
        }
        Command::Schema => {
            println!("{}", crate::output::result_schema());
            Ok(true)
        }
        Command::RegularScene {
            nx,
            ny,
            radius,
            jitter,
            seed,
            d,
        } => crate::checks::construct::regular_scene(*nx, *ny, *radius, *jitter, *seed, *d).map(
            |scene| {
                print!("{}", scene.to_toml_string());
                true
            },
        ),
    }
}

/// `run --plot`: the path validated as the scene's own plot path (the picture is then drawn
/// here, with the command's flags, not by the run).
fn check_plot_path(scene: &mut Scene, plot: &Path) -> Result<(), Error> {
    scene.outputs.plot = plot.display().to_string();
    scene.validate()?;
    scene.outputs.plot.clear();
    Ok(())
}

/// `run --plot`: draws the run's answer into `plot`, with arrows and a logarithmic scale as
/// asked.
fn draw(outcome: &crate::Outcome, plot: &Path, arrows: bool, log_force: bool) -> Result<(), Error> {
    let options = crate::report::plot::PlotOptions {
        arrows,
        log_force,
        ..crate::report::plot::PlotOptions::default()
    };
    let drawing = crate::report::plot::drawing_of(outcome, &options);
    crate::report::plot::write_svg(&plot.display().to_string(), &drawing)
}

/// An answer left uncertified says so on stderr too, whatever the output.
fn warn_uncertified(report: &crate::Report) {
    let warning = report
        .solver
        .as_ref()
        .filter(|_| report.status.has_answer())
        .and_then(|s| s.certificate.warning());
    if let Some(warning) = warning {
        eprintln!("granet: warning: {warning}");
    }
}

/// `export`: writes the scene's QP to `out` and tells its shape, or with `steps` each step's
/// of its load path into the directory `out`.
fn export_command(scene: &Scene, out: &Path, steps: bool) -> Result<bool, Error> {
    if steps {
        let written = export::export_steps(scene, out)?;
        println!("{}: {} steps", out.display(), written.len());
        return Ok(true);
    }
    let problem = export::export(scene, out)?;
    println!(
        "{}: {} rows, {} unknowns, {} entries of R, kappa {:.3e}, length scale {:.3e}",
        out.display(),
        problem.shape[0],
        problem.shape[1],
        problem.values.len(),
        problem.kappa,
        problem.length_scale
    );
    Ok(true)
}

/// `bench`: runs the benchmark asked for and prints its rows.
fn bench_command(which: &BenchCommand, host: &Host<'_>) -> Result<bool, Error> {
    match which {
        BenchCommand::Accuracy {
            json,
            sizes,
            methods,
            scenes,
            plot,
        } => bench_accuracy(&host.program, *json, sizes, methods, scenes, plot.as_ref()),
        BenchCommand::Ordering { json, sizes } => check_sizes(sizes)
            .and_then(|()| ordering_bench::ordering(sizes))
            .map(|rows| print_rows(&rows, *json, ordering_bench::format_rows)),
        BenchCommand::Certify {
            json,
            sizes,
            seeds,
            steps,
        } => check_sizes(sizes)
            .and_then(|()| check_steps(*steps))
            .and_then(|()| certify_bench::certify(sizes, seeds, *steps))
            .map(|rows| print_rows(&rows, *json, certify_bench::format_rows)),
        BenchCommand::Finish { json, sizes, gap } => check_sizes(sizes)
            .and_then(|()| {
                if !(gap.is_finite() && (1e-16..=1e-2).contains(gap)) {
                    return Err(Error::Field {
                        field: "--gap".into(),
                        message: format!("{gap} is outside [1e-16, 1e-2]"),
                    });
                }
                finish_bench::finish(sizes, *gap)
            })
            .map(|rows| print_rows(&rows, *json, finish_bench::format_rows)),
        BenchCommand::Path { json, sizes, steps } => check_sizes(sizes)
            .and_then(|()| check_steps(*steps))
            .and_then(|()| path_bench::path(sizes, *steps))
            .map(|rows| print_rows(&rows, *json, path_bench::format_rows)),
        BenchCommand::Clusters {
            json,
            sizes,
            uncertified,
        } => check_sizes(sizes)
            .and_then(|()| clusters_bench::clusters(sizes, !*uncertified))
            .map(|rows| print_rows(&rows, *json, clusters_bench::format_rows)),
    }
}
