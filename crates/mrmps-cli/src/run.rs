//! `mrmps run` and `mrmps resume`: the time loop with outputs (VTU frames + PVD,
//! timeseries.csv, summary.json, checkpoint.bin) and a progress bar.
//!
//! Robustness:
//! - every whole file (frames, frames.pvd, summary.json, case.toml, checkpoint.bin)
//!   is written atomically (temporary sibling, fsync, rename) and timeseries.csv is
//!   appended one flushed line at a time, so a killed run leaves complete files;
//! - any [`SimError`] of a step (or a panic inside it) stops the run: the last
//!   state is written as a frame and summary.json gets `status = "failed"`, a
//!   `reason` (what, at which step and time, which particle and where) and a
//!   `failure` record;
//! - SIGINT / SIGTERM stop the run at the end of the current step with a
//!   checkpoint and `status = "interrupted"`; a second signal exits at once;
//! - `--checkpoint-every` writes checkpoint.bin on a simulated-time schedule, and
//!   `resume` continues from it exactly (same state bit for bit as an
//!   uninterrupted run), truncating the rows and frames written after it.

use crate::case::{self, Case};
use indicatif::{ProgressBar, ProgressStyle};
use mrmps::analysis::{hydrostatic_report, HydrostaticReport};
use mrmps::io::checkpoint::{self, RunLoopState};
use mrmps::io::csv::CsvWriter;
use mrmps::io::pvd::PvdSeries;
use mrmps::io::vtu::{write_vtu, ArrayData, PointArray};
use mrmps::io::write_file_atomic;
use mrmps::{Kind, Particles, SimError, Simulation};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// File names inside a run directory.
pub const CHECKPOINT: &str = "checkpoint.bin";
const SUMMARY: &str = "summary.json";
const TIMESERIES: &str = "timeseries.csv";
const PVD: &str = "frames.pvd";

/// Particle counts by kind.
#[derive(Debug, Serialize)]
pub struct Counts {
    fluid: usize,
    wall: usize,
    dummy: usize,
    /// Fluid particles removed for leaving the domain (`solver.on_leave = "remove"`).
    removed_fluid: usize,
}

/// PPE iteration statistics.
#[derive(Debug, Serialize)]
pub struct PpeSummary {
    iterations_mean: f64,
    iterations_max: u64,
}

/// Wall seconds per phase.
#[derive(Debug, Serialize)]
pub struct Phases {
    neighbor_search: f64,
    ppe_assembly: f64,
    ppe_solve: f64,
    other: f64,
}

/// What stopped a failed run, for scripts.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// `non_finite`, `left_domain`, `ppe_not_converged`, `time_step_collapsed`,
    /// `setup` or `internal_error`.
    kind: &'static str,
    /// Steps taken when it was detected.
    step: u64,
    /// Simulated time then [s].
    time: f64,
    /// The particle concerned (for a PPE or time-step failure: the fastest fluid particle).
    #[serde(skip_serializing_if = "Option::is_none")]
    particle: Option<usize>,
    /// Its position [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    position: Option<[f64; 2]>,
}

/// The summary.json contract (README, docs/CASES.md).
#[derive(Debug, Serialize)]
pub struct Summary {
    case: String,
    /// `running` (written at the start and at each checkpoint), `completed`,
    /// `failed` or `interrupted`.
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<Failure>,
    particles: Counts,
    /// Particles of every kind by spacing (spacing in m, as text → count).
    particles_by_spacing: std::collections::BTreeMap<String, usize>,
    /// Fluid particles by spacing.
    fluid_by_spacing: std::collections::BTreeMap<String, usize>,
    steps: u64,
    simulated_time: f64,
    wall_seconds: f64,
    ppe: PpeSummary,
    phase_seconds: Phases,
    /// Simulated time of DIR/checkpoint.bin, when this run wrote one.
    #[serde(skip_serializing_if = "Option::is_none")]
    checkpoint_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    hydrostatic: Option<HydrostaticReport>,
}

/// How a run ended, for the exit code.
#[derive(Debug)]
pub enum Outcome {
    /// Reached the end time.
    Completed,
    /// Stopped by an instability, a failed solve or an internal error; the reason.
    Failed(String),
    /// Stopped by a signal (its number) after writing a checkpoint.
    Interrupted(i32),
}

impl Outcome {
    /// The process exit code: 0, 3, or 128 + the signal (130 SIGINT, 143 SIGTERM).
    pub fn exit_code(&self) -> u8 {
        match self {
            Outcome::Completed => 0,
            Outcome::Failed(_) => 3,
            Outcome::Interrupted(sig) => u8::try_from(128 + sig).unwrap_or(130),
        }
    }
}

/// Why a run could not be carried out.
#[derive(Debug)]
pub enum RunError {
    /// A user mistake: an output directory that cannot be written, a missing or
    /// corrupt checkpoint, an end time already passed (exit code 2).
    BadInput(String),
    /// Any other I/O error during the run (exit code 1).
    Io(String),
}

impl RunError {
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::BadInput(_) => 2,
            RunError::Io(_) => 1,
        }
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::BadInput(m) | RunError::Io(m) => f.write_str(m),
        }
    }
}

/// Options shared by `run` and `resume`.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// No progress bar.
    pub quiet: bool,
    /// Write DIR/checkpoint.bin every this many simulated seconds.
    pub checkpoint_every: Option<f64>,
}

/// The signal that asked the run to stop, if any (set by the handlers).
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicUsize>);

impl StopFlag {
    /// Installs SIGINT and SIGTERM handlers that set the flag; a second signal
    /// exits at once with 128 + its number. No handler outside Unix.
    pub fn install() -> std::io::Result<Self> {
        let flag = StopFlag::default();
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            use signal_hook::flag;
            use std::sync::atomic::AtomicBool;
            let seen = Arc::new(AtomicBool::new(false));
            for sig in [SIGINT, SIGTERM] {
                flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&seen))?;
                flag::register(sig, Arc::clone(&seen))?;
                flag::register_usize(sig, Arc::clone(&flag.0), sig as usize)?;
            }
        }
        Ok(flag)
    }

    /// The signal number received, if one was.
    pub fn signal(&self) -> Option<i32> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => i32::try_from(s).ok(),
        }
    }
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

struct Writers {
    dir: PathBuf,
    csv: CsvWriter,
    pvd: PvdSeries,
    frame: u64,
    /// The fluid's particle sizes when it has several, each with its own
    /// kinetic-energy column; empty for a single-resolution run.
    fluid_sizes: Vec<f64>,
}

/// The fluid's distinct spacings, ascending, when there are several.
fn fluid_sizes(p: &Particles) -> Vec<f64> {
    let fluid: Vec<f64> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| p.spacing[i])
        .collect();
    let sizes = mrmps::resolution::distinct_spacings(&fluid);
    if sizes.len() > 1 {
        sizes
    } else {
        Vec::new()
    }
}

/// The timeseries.csv column of the kinetic energy of the fluid of spacing `l`.
fn kinetic_energy_column(l: f64) -> String {
    format!("{KINETIC_ENERGY_BY_SIZE}{l}")
}

/// The prefix of the per-size kinetic-energy columns (`kinetic_energy_L0.01`).
pub const KINETIC_ENERGY_BY_SIZE: &str = "kinetic_energy_L";

fn columns(case: &Case, fluid_sizes: &[f64]) -> Vec<String> {
    let mut columns = vec!["t".to_string(), "dt".into(), "kinetic_energy".into()];
    columns.extend(fluid_sizes.iter().map(|&l| kinetic_energy_column(l)));
    columns.extend(case.probes.iter().map(|p| p.name().to_string()));
    columns
}

impl Writers {
    fn open(dir: &Path, case: &Case, fluid_sizes: Vec<f64>) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("frames"))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            csv: CsvWriter::create(&dir.join(TIMESERIES), &columns(case, &fluid_sizes))?,
            pvd: PvdSeries::new(&dir.join(PVD)),
            frame: 0,
            fluid_sizes,
        })
    }

    /// Reopens the outputs of a run resumed at time `t`: rows and frames after
    /// `t` are dropped, the next frame is number `frame`.
    fn resume(
        dir: &Path,
        case: &Case,
        fluid_sizes: Vec<f64>,
        t: f64,
        frame: u64,
    ) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("frames"))?;
        let csv = CsvWriter::resume_at(&dir.join(TIMESERIES), &columns(case, &fluid_sizes), t)?;
        let mut pvd = match PvdSeries::from_existing(&dir.join(PVD)) {
            Ok(p) => p,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => PvdSeries::new(&dir.join(PVD)),
            Err(e) => return Err(e),
        };
        pvd.truncate_after(t);
        pvd.write()?;
        Ok(Self {
            dir: dir.to_path_buf(),
            csv,
            pvd,
            frame,
            fluid_sizes,
        })
    }

    fn row(&mut self, sim: &Simulation, case: &Case, dt: f64) -> std::io::Result<()> {
        let mut row = vec![
            sim.time,
            dt,
            sim.particles.kinetic_energy(sim.physics.density),
        ];
        row.extend(
            sim.particles
                .kinetic_energy_by_size(sim.physics.density, &self.fluid_sizes),
        );
        row.extend(case.probes.iter().map(|p| p.measure(&sim.particles)));
        self.csv.write_row(&row)
    }

    fn frame(&mut self, sim: &Simulation) -> std::io::Result<()> {
        let p = &sim.particles;
        let kind: Vec<u8> = p.kind.iter().map(|&k| k as u8).collect();
        let surface: Vec<u8> = p.free_surface.iter().map(|&s| s as u8).collect();
        let name = format!("frames/frame_{:05}.vtu", self.frame);
        write_vtu(
            &self.dir.join(&name),
            &p.pos,
            &[
                PointArray {
                    name: "pressure",
                    data: ArrayData::F64(&p.pressure),
                },
                PointArray {
                    name: "velocity",
                    data: ArrayData::Vec2(&p.vel),
                },
                PointArray {
                    name: "kind",
                    data: ArrayData::U8(&kind),
                },
                PointArray {
                    name: "spacing",
                    data: ArrayData::F64(&p.spacing),
                },
                PointArray {
                    name: "free_surface",
                    data: ArrayData::U8(&surface),
                },
                PointArray {
                    name: "number_density",
                    data: ArrayData::F64(&p.number_density),
                },
            ],
        )?;
        self.frame += 1;
        // The frame time is finite: a non-finite state stops the run before
        // the clock could become NaN.
        self.pvd.push(sim.time, &name)
    }
}

fn progress_bar(end: f64, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} t = {msg} | elapsed {elapsed_precise}, left {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(format!("0 / {end} s"));
    bar
}

/// Checks, before anything is computed, that `dir` (and `dir/frames`) can be
/// created and written.
pub fn check_output_dir(dir: &Path) -> Result<(), RunError> {
    let bad = |e: std::io::Error| {
        RunError::BadInput(format!(
            "output directory {}: cannot be written: {e}",
            dir.display()
        ))
    };
    std::fs::create_dir_all(dir.join("frames")).map_err(bad)?;
    let probe = dir.join(format!(".mrmps-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"ok").map_err(bad)?;
    std::fs::remove_file(&probe).map_err(bad)
}

/// Runs a case into `dir`; returns how it ended.
pub fn run(case: &Case, dir: &Path, opts: &Options) -> Result<Outcome, RunError> {
    let started = Instant::now();
    check_output_dir(dir)?;
    let stop = StopFlag::install().map_err(|e| RunError::Io(format!("signal handlers: {e}")))?;
    let io_err = |e: std::io::Error| RunError::Io(format!("{}: {e}", dir.display()));
    let sim = Simulation::new(
        case.particles(),
        case.physics,
        case.solver,
        case.time,
        case.domain(),
    )
    .map_err(|e| RunError::BadInput(format!("case {}: {e}", case.name)))?;
    // A checkpoint left by an earlier run in this directory belongs to that run.
    match std::fs::remove_file(dir.join(CHECKPOINT)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_err(e)),
        _ => {}
    }
    let mut out = Writers::open(dir, case, fluid_sizes(&sim.particles)).map_err(io_err)?;
    // The case as run (overrides and --spacing-scale applied), for reproducibility,
    // for post-processing (`mrmps validate` reads the geometry from it) and for
    // the checkpoints.
    let resolved =
        toml::to_string(case).map_err(|e| RunError::Io(format!("case {}: {e}", case.name)))?;
    write_file_atomic(&dir.join("case.toml"), resolved.as_bytes()).map_err(io_err)?;
    out.row(&sim, case, sim.dt).map_err(io_err)?;
    out.frame(&sim).map_err(io_err)?;
    let every = opts.checkpoint_every.unwrap_or(0.0);
    let state = RunLoopState {
        next_row: case.time.output_interval,
        next_frame: case.time.frame_interval,
        next_checkpoint: if every > 0.0 { every } else { f64::INFINITY },
        checkpoint_every: every,
        frames_written: out.frame,
        ppe_iterations_sum: 0,
        ppe_iterations_max: 0,
        wall_seconds: 0.0,
    };
    let initial_fluid = sim.particles.count(Kind::Fluid);
    Session {
        case,
        resolved,
        dir,
        sim,
        out,
        state,
        started,
        wall_before: 0.0,
        quiet: opts.quiet,
        stop,
        checkpoint_time: None,
        initial_fluid,
    }
    .drive()
}

/// Continues the run in `dir` from `dir/checkpoint.bin`, to `end_time` (default:
/// the case's `time.end`). Returns how it ended.
pub fn resume(
    dir: &Path,
    end_time: Option<f64>,
    set: &[String],
    opts: &Options,
) -> Result<Outcome, RunError> {
    let started = Instant::now();
    let path = dir.join(CHECKPOINT);
    let ck = checkpoint::load(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => RunError::BadInput(format!(
            "{}: no checkpoint to resume from (a run writes one with --checkpoint-every, or when interrupted by Ctrl-C / SIGTERM)",
            path.display()
        )),
        std::io::ErrorKind::InvalidData => RunError::BadInput(format!("{e}")),
        _ => RunError::Io(format!("{}: {e}", path.display())),
    })?;
    for s in set {
        let key = s.split('=').next().unwrap_or("").trim();
        if !["solver.", "time.", "physics."]
            .iter()
            .any(|p| key.starts_with(p))
        {
            return Err(RunError::BadInput(format!(
                "--set {s}: on resume only solver.*, time.* and physics.* keys may change (the particles are those of the checkpoint)"
            )));
        }
    }
    let mut overrides: Vec<String> = set.to_vec();
    if let Some(t) = end_time {
        if !(t > 0.0 && t.is_finite()) {
            return Err(RunError::BadInput(format!(
                "--end-time {t}: must be a positive number of seconds"
            )));
        }
        overrides.push(format!("time.end={}", toml::Value::Float(t)));
    }
    let label = format!("{} (the case stored in it)", path.display());
    let case = case::parse_str(&ck.case_toml, &label, &overrides, 1.0)
        .map_err(|e| RunError::BadInput(e.to_string()))?
        .case;
    let t0 = ck.state.time;
    if case.time.end <= t0 + 1e-12 {
        return Err(RunError::BadInput(format!(
            "{}: the run is already at t = {t0} s, time.end = {} s: pass a later --end-time",
            path.display(),
            case.time.end
        )));
    }
    check_output_dir(dir)?;
    if !opts.quiet {
        eprintln!(
            "mrmps: resuming case '{}' at t = {t0} s (step {}) to t = {} s in {}",
            case.name,
            ck.state.step_count,
            case.time.end,
            dir.display()
        );
    }
    let stop = StopFlag::install().map_err(|e| RunError::Io(format!("signal handlers: {e}")))?;
    let io_err = |e: std::io::Error| RunError::Io(format!("{}: {e}", dir.display()));
    let mut state = ck.run_loop;
    if let Some(every) = opts.checkpoint_every {
        state.checkpoint_every = every;
        state.next_checkpoint = t0 + every;
    }
    let sim = ck
        .state
        .restore(case.physics, case.solver, case.time, case.domain())
        .map_err(|e| RunError::BadInput(format!("{}: {e}", path.display())))?;
    let sizes = fluid_sizes(&sim.particles);
    let out = Writers::resume(dir, &case, sizes, t0, state.frames_written).map_err(|e| {
        if e.kind() == std::io::ErrorKind::InvalidData || e.kind() == std::io::ErrorKind::NotFound {
            RunError::BadInput(format!("cannot resume in {}: {e}", dir.display()))
        } else {
            io_err(e)
        }
    })?;
    let resolved =
        toml::to_string(&case).map_err(|e| RunError::Io(format!("case {}: {e}", case.name)))?;
    write_file_atomic(&dir.join("case.toml"), resolved.as_bytes()).map_err(io_err)?;
    let wall_before = state.wall_seconds;
    Session {
        case: &case,
        resolved: resolved.clone(),
        dir,
        sim,
        out,
        state,
        started,
        wall_before,
        quiet: opts.quiet,
        stop,
        checkpoint_time: Some(t0),
        initial_fluid: case.particles().count(Kind::Fluid),
    }
    .drive()
}

/// A run in progress.
struct Session<'a> {
    case: &'a Case,
    resolved: String,
    dir: &'a Path,
    sim: Simulation,
    out: Writers,
    state: RunLoopState,
    started: Instant,
    /// Wall seconds of the earlier sessions of this run.
    wall_before: f64,
    quiet: bool,
    stop: StopFlag,
    checkpoint_time: Option<f64>,
    /// Fluid particles the case starts with (removed spray = this − current).
    initial_fluid: usize,
}

impl Session<'_> {
    fn io_err(&self, e: std::io::Error) -> RunError {
        RunError::Io(format!("{}: {e}", self.dir.display()))
    }

    fn drive(mut self) -> Result<Outcome, RunError> {
        self.write_summary("running", None, None)
            .map_err(|e| self.io_err(e))?;
        let case = self.case;
        let end = case.time.end;
        let bar = progress_bar(end, self.quiet);
        let mut last_report = Instant::now();
        let mut steps_at_report = self.sim.step_count;
        let mut failure: Option<(String, Failure)> = None;
        let mut interrupted = None;
        loop {
            if let Some(sig) = self.stop.signal() {
                interrupted = Some(sig);
                break;
            }
            if self.sim.time >= end - 1e-12 {
                break;
            }
            let sim = &mut self.sim;
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sim.step()));
            let rep = match result {
                Ok(Ok(rep)) => rep,
                Ok(Err(e)) => {
                    failure = Some(describe_failure(&e, &self.sim));
                    break;
                }
                Err(panic) => {
                    let msg = panic
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown panic".into());
                    let f = Failure {
                        kind: "internal_error",
                        step: self.sim.step_count,
                        time: self.sim.time,
                        particle: None,
                        position: None,
                    };
                    failure = Some((
                        format!(
                            "internal error (a bug: please report it) in step {} (t = {:.6} s): {msg}",
                            self.sim.step_count, self.sim.time
                        ),
                        f,
                    ));
                    break;
                }
            };
            let st = &mut self.state;
            let iterations = rep.ppe.iterations as u64;
            st.ppe_iterations_sum += iterations;
            st.ppe_iterations_max = st.ppe_iterations_max.max(iterations);
            let t = self.sim.time;
            if t >= st.next_row - 1e-12 {
                self.out
                    .row(&self.sim, case, rep.dt)
                    .map_err(|e| RunError::Io(format!("{}: {e}", self.dir.display())))?;
                st.next_row += case.time.output_interval;
            }
            if t >= st.next_frame - 1e-12 {
                self.out
                    .frame(&self.sim)
                    .map_err(|e| RunError::Io(format!("{}: {e}", self.dir.display())))?;
                st.next_frame += case.time.frame_interval;
            }
            if t >= st.next_checkpoint - 1e-12 {
                if st.checkpoint_every > 0.0 {
                    while st.next_checkpoint <= t + 1e-12 {
                        st.next_checkpoint += st.checkpoint_every;
                    }
                } else {
                    st.next_checkpoint = f64::INFINITY;
                }
                self.checkpoint().map_err(|e| self.io_err(e))?;
                self.write_summary("running", None, None)
                    .map_err(|e| self.io_err(e))?;
            }
            let since = last_report.elapsed().as_secs_f64();
            if since > 0.5 {
                let rate = (self.sim.step_count - steps_at_report) as f64 / since;
                bar.set_position((t / end * 1000.0) as u64);
                bar.set_message(format!(
                    "{t:.4} / {end} s, dt {:.2e} s, {rate:.1} steps/s, PPE {} it",
                    rep.dt, rep.ppe.iterations
                ));
                last_report = Instant::now();
                steps_at_report = self.sim.step_count;
            }
        }
        bar.finish_and_clear();
        if let Some((reason, f)) = failure {
            // Keep the last state for inspection; the last checkpoint (if any)
            // stays the last good state.
            self.out.frame(&self.sim).map_err(|e| self.io_err(e))?;
            self.write_summary("failed", Some(reason.clone()), Some(f))
                .map_err(|e| self.io_err(e))?;
            return Ok(Outcome::Failed(reason));
        }
        if let Some(sig) = interrupted {
            self.checkpoint().map_err(|e| self.io_err(e))?;
            let reason = format!(
                "interrupted by {} at step {} (t = {:.6} s); checkpoint written: continue with `mrmps resume {}`",
                signal_name(sig),
                self.sim.step_count,
                self.sim.time,
                self.dir.display()
            );
            self.write_summary("interrupted", Some(reason), None)
                .map_err(|e| self.io_err(e))?;
            return Ok(Outcome::Interrupted(sig));
        }
        if self.state.checkpoint_every > 0.0 && self.checkpoint_time != Some(self.sim.time) {
            // A final checkpoint, so that `resume --end-time` can extend the run.
            self.checkpoint().map_err(|e| self.io_err(e))?;
        }
        self.write_summary("completed", None, None)
            .map_err(|e| self.io_err(e))?;
        Ok(Outcome::Completed)
    }

    fn wall_seconds(&self) -> f64 {
        self.wall_before + self.started.elapsed().as_secs_f64()
    }

    fn checkpoint(&mut self) -> std::io::Result<()> {
        self.state.frames_written = self.out.frame;
        self.state.wall_seconds = self.wall_seconds();
        checkpoint::save(
            &self.dir.join(CHECKPOINT),
            &self.sim,
            &self.resolved,
            &self.state,
        )?;
        self.checkpoint_time = Some(self.sim.time);
        Ok(())
    }

    fn write_summary(
        &self,
        status: &'static str,
        reason: Option<String>,
        failure: Option<Failure>,
    ) -> std::io::Result<()> {
        let sim = &self.sim;
        let p = &sim.particles;
        let st = &self.state;
        let summary = Summary {
            case: self.case.name.clone(),
            status,
            reason,
            failure,
            particles: Counts {
                fluid: p.count(Kind::Fluid),
                wall: p.count(Kind::Wall),
                dummy: p.count(Kind::Dummy),
                removed_fluid: self.initial_fluid.saturating_sub(p.count(Kind::Fluid)),
            },
            particles_by_spacing: by_spacing(p, |_| true),
            fluid_by_spacing: by_spacing(p, |k| k == Kind::Fluid),
            steps: sim.step_count,
            simulated_time: sim.time,
            wall_seconds: self.wall_seconds(),
            ppe: PpeSummary {
                iterations_mean: st.ppe_iterations_sum as f64 / sim.step_count.max(1) as f64,
                iterations_max: st.ppe_iterations_max,
            },
            phase_seconds: Phases {
                neighbor_search: sim.timers.neighbor_search,
                ppe_assembly: sim.timers.ppe_assembly,
                ppe_solve: sim.timers.ppe_solve,
                other: sim.timers.other,
            },
            checkpoint_time: self.checkpoint_time,
            hydrostatic: (self.case.output.hydrostatic_report && status != "running").then(|| {
                let g = sim.physics.gravity[0].hypot(sim.physics.gravity[1]);
                hydrostatic_report(p, sim.physics.density, g, 10)
            }),
        };
        let text = serde_json::to_string_pretty(&summary).map_err(std::io::Error::other)?;
        write_file_atomic(&self.dir.join(SUMMARY), (text + "\n").as_bytes())
    }
}

/// Counts of the particles whose kind passes `keep`, by spacing; the key is the
/// size class's spacing in m, written as the shortest decimal that reads back.
fn by_spacing(
    p: &Particles,
    keep: impl Fn(Kind) -> bool,
) -> std::collections::BTreeMap<String, usize> {
    let sizes = mrmps::resolution::distinct_spacings(&p.spacing);
    let mut counts = vec![0usize; sizes.len()];
    for (s, &k) in p.spacing.iter().zip(&p.kind) {
        if keep(k) {
            let c = sizes
                .iter()
                .position(|&x| (x - s).abs() <= 1e-9 * x)
                .unwrap_or(0);
            counts[c] += 1;
        }
    }
    sizes
        .iter()
        .zip(counts)
        .filter(|(_, n)| *n > 0)
        .map(|(s, n)| (format!("{s}"), n))
        .collect()
}

/// The fastest fluid particle with a finite speed: index, position, speed.
fn fastest(p: &Particles) -> Option<(usize, [f64; 2], f64)> {
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| (i, p.pos[i], p.vel[i][0].hypot(p.vel[i][1])))
        .filter(|(_, _, s)| s.is_finite())
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

/// The reason line and the failure record of a stopped step.
fn describe_failure(e: &SimError, sim: &Simulation) -> (String, Failure) {
    let mut f = Failure {
        kind: "setup",
        step: sim.step_count,
        time: sim.time,
        particle: None,
        position: None,
    };
    let mut reason = e.to_string();
    match *e {
        SimError::NonFinite {
            step,
            time,
            particle,
            x,
            y,
            ..
        } => {
            (f.kind, f.step, f.time) = ("non_finite", step, time);
            (f.particle, f.position) = (Some(particle), Some([x, y]));
        }
        SimError::LeftDomain {
            step,
            time,
            particle,
            x,
            y,
        } => {
            (f.kind, f.step, f.time) = ("left_domain", step, time);
            (f.particle, f.position) = (Some(particle), Some([x, y]));
            let [lo, hi] = sim.domain;
            reason.push_str(&format!(
                " (domain [{}, {}] × [{}, {}] m)",
                lo[0], hi[0], lo[1], hi[1]
            ));
        }
        SimError::PpeNotConverged {
            step,
            time,
            iterations,
            residual,
            ..
        } => {
            (f.kind, f.step, f.time) = ("ppe_not_converged", step, time);
            if iterations < sim.solver.ppe_max_iterations || !residual.is_finite() {
                reason.push_str(
                    " (CG broke down before its iteration cap: the matrix is not positive \
                     definite or holds non-finite values, usually a group of interior \
                     particles cut off from every free surface, such as fluid that went \
                     through a wall)",
                );
            }
        }
        SimError::TimeStepCollapsed { step, time, .. } => {
            (f.kind, f.step, f.time) = ("time_step_collapsed", step, time);
        }
        SimError::Setup(_) => {}
    }
    if f.particle.is_none() {
        if let Some((i, q, s)) = fastest(&sim.particles).filter(|f| f.2 > 0.0) {
            reason.push_str(&format!(
                "; fastest fluid particle {i} at ({:.4}, {:.4}) m, {s:.3} m/s",
                q[0], q[1]
            ));
            (f.particle, f.position) = (Some(i), Some(q));
        }
    }
    (reason, f)
}
