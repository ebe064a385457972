//! `mrmps`: the command line of the mrmps solver.

mod case;
mod plot;
mod run;
mod validate;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Multi-resolution MPS solver for 2D free-surface flows.
///
/// Exit codes: 0 success, 2 bad input (case file or arguments), 3 the run failed
/// (instability or pressure solve), 1 other errors (I/O).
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
    },
    /// Write PNG plots of a run directory (time series and the last pressure field).
    Plot {
        /// A run directory written by `mrmps run`.
        dir: PathBuf,
    },
    /// Draw a dam-break run against experiments: PNGs and metrics.json in DIR/validation.
    ///
    /// `dam-break` (Buchner / Zhou et al.: 3.22 m tank, 1.2 m × 0.6 m column): front.png,
    /// p1.png, p2.png, h1.png, snapshot_t1.45.png, snapshot_t5.70.png. `ko` (Koshizuka &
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            case,
            out,
            end_time,
            spacing_scale,
            mut overrides,
            quiet,
            plot,
        } => {
            if let Some(t) = end_time {
                overrides.push(format!("time.end={t}"));
            }
            let mut c = match case::load(&case, &overrides) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            if let Some(f) = spacing_scale {
                if !(f > 0.0 && f.is_finite()) {
                    eprintln!("error: --spacing-scale {f}: must be a positive number");
                    return ExitCode::from(2);
                }
                c.scale_spacing(f);
            }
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
            let code = match run::run(&c, &dir, quiet) {
                Ok(run::Outcome::Completed) => {
                    if !quiet {
                        eprintln!(
                            "mrmps: completed; summary in {}",
                            dir.join("summary.json").display()
                        );
                    }
                    ExitCode::SUCCESS
                }
                Ok(run::Outcome::Failed(e)) => {
                    eprintln!(
                        "error: run failed: {e}\n(last state written to {})",
                        dir.display()
                    );
                    ExitCode::from(3)
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(1);
                }
            };
            if plot {
                if let Err(e) = plot::plot_run(&dir) {
                    eprintln!("error: plotting: {e}");
                    return ExitCode::from(1);
                }
            }
            code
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
        Command::Validate { dir, compare, kind } => {
            validate::command(&validate::Options { dir, compare, kind })
        }
    }
}
