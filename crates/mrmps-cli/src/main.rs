//! `mrmps`: the command line of the mrmps solver.

//!
//! A thin front over `mrmps_engine`: argument parsing, the progress bar,
//! signals, exit codes and the plots. Everything a run does (case checks, the
//! run loop, outputs, checkpoints, validation metrics) is the engine's.

mod bench;
mod plot;
mod progress;
mod signals;
mod validate;

use clap::{Parser, Subcommand};
use mrmps_engine::runner::{check_checkpoint_every, check_end_time, Outcome, RunError};
use mrmps_engine::{case, output, RunOptions, Runner};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Multi-resolution MPS solver for 2D free-surface flows.
///
/// Exit codes: 0 success, 2 bad input (case file, arguments, output directory,
/// checkpoint), 3 the run failed (instability or pressure solve), 130 / 143
/// interrupted by SIGINT / SIGTERM (a checkpoint was written), 1 other errors (I/O).
#[derive(Parser)]
#[command(name = "mrmps", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case file and write frames, a time series and a summary.
    ///
    /// Outputs in DIR: summary.json, timeseries.csv, frames/*.vtu and frames.pvd
    /// (open frames.pvd in ParaView).
    Run {
        /// The case file (TOML), for example cases/hydrostatic_a1.toml.
        case: PathBuf,
        /// Output directory [default: runs/<case name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// End time in seconds (overrides time.end).
        #[arg(long)]
        end_time: Option<f64>,
        /// Multiply every particle spacing by F (F = 2 halves H/d): try a case coarse first.
        #[arg(long, value_name = "F")]
        spacing_scale: Option<f64>,
        /// Override any key of the case file, e.g. --set solver.gamma=0.05 --set time.courant=0.1.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Write PNG plots into DIR/plots when the run ends.
        #[arg(long)]
        plot: bool,
        /// Write DIR/checkpoint.bin every SECONDS of simulated time (and at the end),
        /// for `mrmps resume`.
        #[arg(long, value_name = "SECONDS")]
        checkpoint_every: Option<f64>,
    },
    /// Continue a run from DIR/checkpoint.bin (written by --checkpoint-every or on
    /// Ctrl-C / SIGTERM).
    ///
    /// Appends to timeseries.csv and frames.pvd (rows and frames after the
    /// checkpoint are dropped first) and rewrites summary.json. The state is
    /// restored exactly: the result is the same, bit for bit, as a run that never
    /// stopped.
    Resume {
        /// A run directory holding checkpoint.bin.
        dir: PathBuf,
        /// New end time in seconds [default: the case's time.end].
        #[arg(long)]
        end_time: Option<f64>,
        /// Checkpoint interval in simulated seconds [default: the run's own].
        #[arg(long, value_name = "SECONDS")]
        checkpoint_every: Option<f64>,
        /// Change a `solver.*`, `time.*` or `physics.*` key of the stored case from
        /// here on (the run is then no longer the one that was checkpointed; case.toml
        /// records the new value), e.g. --set solver.compressibility=4.5e-10.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Write PNG plots into DIR/plots when the run ends.
        #[arg(long)]
        plot: bool,
    },
    /// Write PNG plots of a run directory (time series and the last pressure field).
    Plot {
        /// A run directory written by `mrmps run`.
        dir: PathBuf,
    },
    /// Draw a dam-break run against experiments: PNGs and metrics.json in DIR/validation.
    ///
    /// `dam-break` (Buchner / Zhou et al.: 3.22 m tank, 1.2 m × 0.6 m column): front.png,
    /// p1.png, p2.png, h1.png, snapshot_t1.45.png, snapshot_t5.70.png, and with runs of two
    /// or more H/d (--compare) noise_convergence.png. `ko` (Koshizuka &
    /// Oka 1996, a column twice as high as wide): front.png.
    ///
    /// Reads DIR/case.toml, DIR/timeseries.csv and DIR/frames.pvd; a plot whose column
    /// or frame is missing is skipped with a note. Prints the files written and a table
    /// of metrics (definitions: docs/CASES.md, "Validation plots").
    Validate {
        /// A run directory written by `mrmps run`.
        dir: PathBuf,
        /// Another run directory to overlay on the line plots (repeatable), e.g. a
        /// resolution series.
        #[arg(long, value_name = "DIR2")]
        compare: Vec<PathBuf>,
        /// The case kind [default: detected from DIR/case.toml].
        #[arg(long, value_enum)]
        kind: Option<validate::Kind>,
    },
    /// Measure the cost of the solver against problem size: fixed cases at several
    /// sizes, one table row per size, and the fitted cost exponents.
    ///
    /// Families: `hydrostatic` (cases/hydrostatic_a1.toml) and `dam-break`
    /// (cases/dam_break_single.toml), started from t = 0. For each target number of
    /// fluid particles the spacing scale is chosen so that the fluid count is about
    /// the target (the count goes like 1/scale²). Each row runs in its own child
    /// process, so that its peak memory (VmHWM) is its own.
    ///
    /// Timed steps per size: min(N, max(3, ⌊2e6 / target⌋)) with N = --steps, after
    /// --warmup untimed steps: 20 up to 100k fluid particles, 6 at 300k, 3 at 1M.
    ///
    /// Columns: family; particles (fluid + wall + dummy) and fluid; timed steps;
    /// seconds per step; particle-steps per second (particles × steps / seconds);
    /// mean PPE iterations per step; share of the step (of the sum of the phase
    /// timers) and milliseconds per step of the neighbour search, PPE assembly, PPE
    /// solve and the rest; rayon threads; peak resident memory of the row's process
    /// (MiB) and bytes per particle (VmHWM growth over the row / particles). Then the
    /// exponents of seconds per step and of PPE iterations against particles
    /// (least squares on log-log, per family).
    ///
    /// Exit code 3 when a row failed (the others still run).
    Bench {
        /// Which case families.
        #[arg(long, value_enum, default_value = "all")]
        family: bench::Family,
        /// Target fluid particle counts, comma separated (suffix k or M allowed)
        /// [default: 10000,30000,100000,300000,1000000].
        #[arg(long, value_delimiter = ',', value_parser = mrmps_engine::bench::parse_size, value_name = "N,N,..")]
        sizes: Vec<u64>,
        /// Timed steps per size N, capped for large sizes: min(N, max(3, ⌊2e6 / target⌋))
        /// [default: 20].
        #[arg(long, value_name = "N")]
        steps: Option<usize>,
        /// Untimed steps before the timed ones, from t = 0.
        #[arg(long, value_name = "N", default_value_t = 2)]
        warmup: usize,
        /// Rayon threads [default: rayon's default, the number of cores or RAYON_NUM_THREADS].
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Override a key of every case, e.g. --set solver.ppe_preconditioner=amg (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Write the table and the fits as JSON.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Write the table and the fits as Markdown.
        #[arg(long, value_name = "FILE")]
        markdown: Option<PathBuf>,
        /// No progress lines on stderr.
        #[arg(long)]
        quiet: bool,
        /// Run one row (one family, one size) in this process and print it as one
        /// JSON line (how the bench runs each row in a child process).
        #[arg(long, hide = true)]
        single_row: bool,
        /// The spacing scale of --whole-run [default: 2, H/d = 60 for the dam
        /// break] (and of --single-row, where the parent chooses it).
        #[arg(long, value_name = "F")]
        spacing_scale: Option<f64>,
        /// Time a whole run instead of the first steps: the family's case
        /// (`all`: the dam break) at --spacing-scale from t = 0 to --end-time,
        /// no output written; particle-steps per second, steps, PPE iterations
        /// and phase shares over the run and over t > --late-after.
        #[arg(long)]
        whole_run: bool,
        /// End time of --whole-run [s].
        #[arg(long, value_name = "SECONDS", default_value_t = 1.7)]
        end_time: f64,
        /// Start of the late (violent) part of --whole-run [s].
        #[arg(long, value_name = "SECONDS", default_value_t = 1.0)]
        late_after: f64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            case,
            out,
            end_time,
            spacing_scale,
            overrides,
            quiet,
            plot,
            checkpoint_every,
        } => run(
            &case,
            out,
            end_time,
            spacing_scale,
            overrides,
            quiet,
            plot,
            checkpoint_every,
        ),
        Command::Resume {
            dir,
            end_time,
            checkpoint_every,
            set,
            quiet,
            plot,
        } => {
            let result = options(checkpoint_every).and_then(|opts| {
                let runner = Runner::resume(&dir, end_time, &set, &opts)?;
                if !quiet {
                    let (t0, step) = runner.resumed_from().unwrap_or_default();
                    eprintln!(
                        "mrmps: resuming case '{}' at t = {t0} s (step {step}) to t = {} s in {}",
                        runner.case().name,
                        runner.end_time(),
                        dir.display()
                    );
                }
                drive(runner, quiet)
            });
            finish(result, &dir, quiet, plot)
        }
        Command::Plot { dir } => match plot::plot_run(&dir) {
            Ok(files) => {
                for f in files {
                    println!("{}", f.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Command::Validate { dir, compare, kind } => validate::command(dir, compare, kind),
        Command::Bench {
            family,
            sizes,
            steps,
            warmup,
            threads,
            overrides,
            json,
            markdown,
            quiet,
            single_row,
            spacing_scale,
            whole_run,
            end_time,
            late_after,
        } => bench::command(&bench::Options {
            family,
            sizes: if sizes.is_empty() {
                mrmps_engine::bench::DEFAULT_SIZES.to_vec()
            } else {
                sizes
            },
            steps,
            warmup,
            threads,
            overrides,
            json,
            markdown,
            quiet,
            single_row,
            spacing_scale,
            whole_run: whole_run.then_some((end_time, late_after)),
        }),
    }
}

/// `mrmps run`.
#[allow(clippy::too_many_arguments)] // one per command-line option
fn run(
    case: &Path,
    out: Option<PathBuf>,
    end_time: Option<f64>,
    spacing_scale: Option<f64>,
    mut overrides: Vec<String>,
    quiet: bool,
    plot: bool,
    checkpoint_every: Option<f64>,
) -> ExitCode {
    if let Some(t) = end_time {
        if let Err(e) = check_end_time(t) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
        overrides.push(format!("time.end={t:?}"));
    }
    let opts = match options(checkpoint_every) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let loaded = match case::load_scaled(case, &overrides, spacing_scale.unwrap_or(1.0)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let c = loaded.case;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(&c.name));
    if !quiet {
        eprintln!(
            "mrmps: case '{}' (spacing {} m) to t = {} s into {}",
            c.name,
            c.geometry.spacing,
            c.time.end,
            dir.display()
        );
    }
    let result = Runner::start(&c, &dir, &opts).and_then(|runner| drive(runner, quiet));
    finish(result, &dir, quiet, plot)
}

/// The run options with the signal handlers installed on their stop flag.
fn options(checkpoint_every: Option<f64>) -> Result<RunOptions, RunError> {
    if let Some(every) = checkpoint_every {
        check_checkpoint_every(every)?;
    }
    let opts = RunOptions {
        checkpoint_every,
        ..RunOptions::default()
    };
    signals::install(&opts.stop).map_err(|e| RunError::Io(format!("signal handlers: {e}")))?;
    Ok(opts)
}

/// Runs to the end with a progress bar.
fn drive(mut runner: Runner, quiet: bool) -> Result<Outcome, RunError> {
    let mut bar = progress::Bar::new(runner.end_time(), runner.simulation().step_count, quiet);
    let outcome = runner.run(&mut bar);
    bar.finish();
    outcome
}

/// Warns when a particle outran the neighbour lists' skin in some step: the
/// run is then not to be trusted at that Courant number.
fn warn_skin_overruns(dir: &Path) {
    let Ok(summary) = output::Summary::read(dir) else {
        return;
    };
    if let Some(check) = summary.neighbour_skin.filter(|c| c.overruns > 0) {
        eprintln!(
            "warning: in {} steps a particle outran the neighbour lists' skin ({:.2} spacings; \
             largest move {:.2} spacings, {:.2} for isolated spray), so a pair may have been \
             missed: lower time.courant (or time.courant_isolated, time.dt_max)",
            check.overruns, check.skin, check.largest_move, check.largest_isolated_move
        );
    }
}

/// Reports how `run` / `resume` ended, plots if asked, and gives the exit code.
fn finish(result: Result<Outcome, RunError>, dir: &Path, quiet: bool, plot: bool) -> ExitCode {
    let outcome = match result {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(e.exit_code());
        }
    };
    match &outcome {
        Outcome::Completed if !quiet => eprintln!(
            "mrmps: completed; summary in {}",
            dir.join(output::SUMMARY).display()
        ),
        Outcome::Completed => {}
        Outcome::Failed(reason) => eprintln!(
            "error: run failed: {reason}\n(last state written to {})",
            dir.display()
        ),
        Outcome::Interrupted(_) => eprintln!(
            "mrmps: interrupted; checkpoint in {}: continue with `mrmps resume {}`",
            dir.join(output::CHECKPOINT).display(),
            dir.display()
        ),
    }
    warn_skin_overruns(dir);
    if plot {
        if let Err(e) = plot::plot_run(dir) {
            eprintln!("error: plotting: {e}");
            return ExitCode::from(1);
        }
    }
    ExitCode::from(outcome.exit_code())
}
