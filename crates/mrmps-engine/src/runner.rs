//! The run loop: a case stepped to its end time with outputs (VTU frames + PVD,
//! timeseries.csv, summary.json, checkpoint.bin), as a type that a front drives.
//!
//! A front makes a [`Runner`] ([`Runner::start`] or [`Runner::resume`]), then
//! calls [`Runner::run`] (to the end, with an [`Observer`] for progress) or
//! [`Runner::advance_to`] and [`Runner::finish`]. A [`StopFlag`] asks the run to
//! stop at the end of the current step (the command line sets it from SIGINT /
//! SIGTERM, the Python package from Ctrl-C).
//!
//! Robustness:
//! - every whole file (frames, frames.pvd, summary.json, case.toml, checkpoint.bin)
//!   is written atomically (temporary sibling, fsync, rename) and timeseries.csv is
//!   appended one flushed line at a time, so a killed run leaves complete files;
//! - any [`SimError`] of a step (or a panic inside it) stops the run: the last
//!   state is written as a frame and summary.json gets `status = "failed"`, a
//!   `reason` (what, at which step and time, which particle and where) and a
//!   `failure` record;
//! - a stop request ends the run at the end of the current step with a
//!   checkpoint and `status = "interrupted"`;
//! - `checkpoint_every` writes checkpoint.bin on a simulated-time schedule, and
//!   [`Runner::resume`] continues from it exactly (same state bit for bit as an
//!   uninterrupted run), truncating the rows and frames written after it.

use crate::case::{self, Case};
use crate::output::{
    self, by_spacing, fluid_sizes, Counts, Failure, FailureKind, Phases, PpeSummary, SkinCheck,
    Status, Summary, CASE, CHECKPOINT, PVD, SUMMARY, TIMESERIES,
};
use mrmps::analysis::hydrostatic_report;
use mrmps::io::checkpoint::{self, RunLoopState};
use mrmps::io::csv::CsvWriter;
use mrmps::io::pvd::PvdSeries;
use mrmps::io::vtu::{write_vtu, ArrayData, PointArray};
use mrmps::io::write_file_atomic;
use mrmps::step::StepReport;
use mrmps::{Kind, Particles, SimError, Simulation};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Reached the end time.
    Completed,
    /// Stopped by an instability, a failed solve or an internal error; the reason.
    Failed(String),
    /// Stopped on request (the signal number, 2 for Ctrl-C) after writing a checkpoint.
    Interrupted(i32),
}

impl Outcome {
    /// The command line's exit code: 0, 3, or 128 + the signal.
    pub fn exit_code(&self) -> u8 {
        match self {
            Outcome::Completed => 0,
            Outcome::Failed(_) => 3,
            Outcome::Interrupted(sig) => u8::try_from(128 + sig).unwrap_or(1),
        }
    }
}

/// Why a run could not start or go on.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// A bad case, argument, output directory or checkpoint (exit code 2).
    BadInput(String),
    /// An I/O failure (exit code 1).
    Io(String),
}

impl RunError {
    /// The command line's exit code: 2 for bad input, 1 for I/O.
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

impl std::error::Error for RunError {}

/// Options of a run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Write DIR/checkpoint.bin every this many simulated seconds (and at the
    /// end); `None`: only when interrupted. On resume, `None` keeps the run's own.
    pub checkpoint_every: Option<f64>,
    /// Asks the run to stop at the end of the current step.
    pub stop: StopFlag,
}

/// A request to stop a run at the end of the current step, shared between the
/// run and whoever asks (a signal handler, another thread). It holds the number
/// of the signal that asked (any positive number; 2 is Ctrl-C).
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicUsize>);

impl StopFlag {
    /// Asks the run to stop; `signal` is reported in the outcome.
    pub fn request(&self, signal: i32) {
        self.0.store(signal.max(1) as usize, Ordering::SeqCst);
    }

    /// The signal number received, if one was.
    pub fn signal(&self) -> Option<i32> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => i32::try_from(s).ok(),
        }
    }

    /// The shared cell, for signal handlers that store the signal number into it
    /// (`signal_hook::flag::register_usize`).
    pub fn cell(&self) -> Arc<AtomicUsize> {
        Arc::clone(&self.0)
    }
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a stop request",
    }
}

/// Where a run stands after a step, for progress displays.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Simulated time [s].
    pub time: f64,
    /// The end time [s].
    pub end: f64,
    /// Steps taken.
    pub step_count: u64,
    /// The step just taken.
    pub report: &'a StepReport,
}

/// An output the run loop has just written.
#[derive(Debug, Clone, PartialEq)]
pub enum Written {
    /// A row of timeseries.csv, at this simulated time [s].
    Row(f64),
    /// A frame (its path inside the run directory) at this time.
    Frame(f64, String),
    /// checkpoint.bin, at this time.
    Checkpoint(f64),
}

/// Watches a run: called after every step (a display throttles itself) and
/// after every output written on the schedule.
pub trait Observer {
    /// After each step.
    fn progress(&mut self, _progress: &Progress) {}
    /// After each row, frame or checkpoint of the schedule.
    fn written(&mut self, _what: &Written) {}
}

/// An observer that does nothing.
pub struct Silent;

impl Observer for Silent {}

struct Writers {
    dir: PathBuf,
    csv: CsvWriter,
    pvd: PvdSeries,
    frame: u64,
    /// The fluid's particle sizes when it has several, each with its own
    /// kinetic-energy column; empty for a single-resolution run.
    fluid_sizes: Vec<f64>,
}

fn columns(case: &Case, fluid_sizes: &[f64]) -> Vec<String> {
    output::columns(fluid_sizes, case.probes.iter().map(|p| p.name()))
}

impl Writers {
    fn open(dir: &Path, case: &Case, fluid_sizes: Vec<f64>) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join(output::FRAMES_DIR))?;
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
        std::fs::create_dir_all(dir.join(output::FRAMES_DIR))?;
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
        let name = output::frame_name(self.frame);
        let [pressure, velocity, kind_name, spacing, free_surface, number_density, id] =
            output::FRAME_ARRAYS;
        write_vtu(
            &self.dir.join(&name),
            &p.pos,
            &[
                PointArray {
                    name: pressure,
                    data: ArrayData::F64(&p.pressure),
                },
                PointArray {
                    name: velocity,
                    data: ArrayData::Vec2(&p.vel),
                },
                PointArray {
                    name: kind_name,
                    data: ArrayData::U8(&kind),
                },
                PointArray {
                    name: spacing,
                    data: ArrayData::F64(&p.spacing),
                },
                PointArray {
                    name: free_surface,
                    data: ArrayData::U8(&surface),
                },
                PointArray {
                    name: number_density,
                    data: ArrayData::F64(&p.number_density),
                },
                PointArray {
                    name: id,
                    data: ArrayData::U32(&p.id),
                },
            ],
        )?;
        self.frame += 1;
        // The frame time is finite: a non-finite state stops the run before
        // the clock could become NaN.
        self.pvd.push(sim.time, &name)
    }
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
    std::fs::create_dir_all(dir.join(output::FRAMES_DIR)).map_err(bad)?;
    let probe = dir.join(format!(".mrmps-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"ok").map_err(bad)?;
    std::fs::remove_file(&probe).map_err(bad)
}

/// A run in progress: the simulation, its outputs and its schedule.
pub struct Runner {
    case: Case,
    resolved: String,
    dir: PathBuf,
    sim: Simulation,
    out: Writers,
    state: RunLoopState,
    started: Instant,
    /// Wall seconds of the earlier sessions of this run.
    wall_before: f64,
    stop: StopFlag,
    checkpoint_time: Option<f64>,
    /// Fluid particles the case starts with (removed spray = this − current).
    initial_fluid: usize,
    /// (time, step) of the checkpoint a resumed run started from.
    resumed_from: Option<(f64, u64)>,
    /// Set once the run has ended.
    outcome: Option<Outcome>,
}

impl std::fmt::Debug for Runner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runner")
            .field("case", &self.case.name)
            .field("dir", &self.dir)
            .field("time", &self.sim.time)
            .field("outcome", &self.outcome)
            .finish()
    }
}

impl Runner {
    /// Starts a case in `dir` at t = 0: writes case.toml, the first row and
    /// frame, and summary.json with `status = "running"`. An earlier
    /// checkpoint in `dir` is removed (it belongs to another run).
    pub fn start(case: &Case, dir: &Path, opts: &RunOptions) -> Result<Runner, RunError> {
        let started = Instant::now();
        if let Some(every) = opts.checkpoint_every {
            check_checkpoint_every(every)?;
        }
        check_output_dir(dir)?;
        let io_err = |e: std::io::Error| RunError::Io(format!("{}: {e}", dir.display()));
        let sim = case
            .build()
            .map_err(|e| RunError::BadInput(format!("case {}: {e}", case.name)))?;
        match std::fs::remove_file(dir.join(CHECKPOINT)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_err(e)),
            _ => {}
        }
        let mut out = Writers::open(dir, case, fluid_sizes(&sim.particles)).map_err(io_err)?;
        // The case as run (overrides and --spacing-scale applied), for
        // reproducibility, for post-processing (validation reads the geometry
        // from it) and for the checkpoints.
        let resolved =
            toml::to_string(case).map_err(|e| RunError::Io(format!("case {}: {e}", case.name)))?;
        write_file_atomic(&dir.join(CASE), resolved.as_bytes()).map_err(io_err)?;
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
        let runner = Runner {
            case: case.clone(),
            resolved,
            dir: dir.to_path_buf(),
            sim,
            out,
            state,
            started,
            wall_before: 0.0,
            stop: opts.stop.clone(),
            checkpoint_time: None,
            initial_fluid,
            resumed_from: None,
            outcome: None,
        };
        runner
            .write_summary(Status::Running, None, None)
            .map_err(|e| runner.io_err(e))?;
        Ok(runner)
    }

    /// Continues the run in `dir` from `dir/checkpoint.bin`, to `end_time`
    /// (default: the case's `time.end`). `set` may change `solver.*`, `time.*`
    /// and `physics.*` keys of the stored case from here on.
    pub fn resume(
        dir: &Path,
        end_time: Option<f64>,
        set: &[String],
        opts: &RunOptions,
    ) -> Result<Runner, RunError> {
        let started = Instant::now();
        if let Some(every) = opts.checkpoint_every {
            check_checkpoint_every(every)?;
        }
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
            check_end_time(t)?;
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
        let io_err = |e: std::io::Error| RunError::Io(format!("{}: {e}", dir.display()));
        let mut state = ck.run_loop;
        // A changed output or frame interval applies from the checkpoint on:
        // the stored schedule would otherwise keep the old cadence until its
        // next due time (a row every 0.1 s asked to become one every step
        // would write nothing before t0 + 0.1 s). Unchanged, the schedule is
        // the stored one, so that a resumed run is the straight one bit for bit.
        let stored = case::parse_str(&ck.case_toml, &label, &[], 1.0)
            .map_err(|e| RunError::BadInput(e.to_string()))?
            .case
            .time;
        if case.time.output_interval != stored.output_interval {
            state.next_row = t0 + case.time.output_interval;
        }
        if case.time.frame_interval != stored.frame_interval {
            state.next_frame = t0 + case.time.frame_interval;
        }
        if let Some(every) = opts.checkpoint_every {
            state.checkpoint_every = every;
            state.next_checkpoint = t0 + every;
        }
        let step0 = ck.state.step_count;
        let sim = ck
            .state
            .restore(case.physics, case.solver, case.time, case.domain())
            .map_err(|e| RunError::BadInput(format!("{}: {e}", path.display())))?;
        let sizes = fluid_sizes(&sim.particles);
        let out = Writers::resume(dir, &case, sizes, t0, state.frames_written).map_err(|e| {
            if e.kind() == std::io::ErrorKind::InvalidData
                || e.kind() == std::io::ErrorKind::NotFound
            {
                RunError::BadInput(format!("cannot resume in {}: {e}", dir.display()))
            } else {
                io_err(e)
            }
        })?;
        let resolved =
            toml::to_string(&case).map_err(|e| RunError::Io(format!("case {}: {e}", case.name)))?;
        write_file_atomic(&dir.join(CASE), resolved.as_bytes()).map_err(io_err)?;
        let wall_before = state.wall_seconds;
        let initial_fluid = case.particles().count(Kind::Fluid);
        let runner = Runner {
            case,
            resolved,
            dir: dir.to_path_buf(),
            sim,
            out,
            state,
            started,
            wall_before,
            stop: opts.stop.clone(),
            checkpoint_time: Some(t0),
            initial_fluid,
            resumed_from: Some((t0, step0)),
            outcome: None,
        };
        runner
            .write_summary(Status::Running, None, None)
            .map_err(|e| runner.io_err(e))?;
        Ok(runner)
    }

    /// The case as run.
    pub fn case(&self) -> &Case {
        &self.case
    }

    /// The run directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The simulation as it stands.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The flag that stops this run at the end of the current step.
    pub fn stop_flag(&self) -> &StopFlag {
        &self.stop
    }

    /// (time, step) of the checkpoint a resumed run started from.
    pub fn resumed_from(&self) -> Option<(f64, u64)> {
        self.resumed_from
    }

    /// How the run ended, once it has.
    pub fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }

    /// The end time [s].
    pub fn end_time(&self) -> f64 {
        self.case.time.end
    }

    /// Steps to the end time (or until stopped or failed) and closes the run.
    pub fn run(&mut self, observer: &mut dyn Observer) -> Result<Outcome, RunError> {
        let end = self.end_time();
        self.advance_to(end, observer)?;
        self.finish()
    }

    /// Steps until the simulated time reaches `t` (at most the end time), the
    /// stop flag is set or a step fails; a stop or a failure ends the run
    /// (its outcome is then set). Returns the steps taken.
    pub fn advance_to(&mut self, t: f64, observer: &mut dyn Observer) -> Result<u64, RunError> {
        let target = t.min(self.end_time());
        let first = self.sim.step_count;
        while self.outcome.is_none() {
            if let Some(sig) = self.stop.signal() {
                self.interrupted(sig)?;
                break;
            }
            if self.sim.time >= target - 1e-12 {
                break;
            }
            if let Some(report) = self.step_once(observer)? {
                observer.progress(&Progress {
                    time: self.sim.time,
                    end: self.end_time(),
                    step_count: self.sim.step_count,
                    report: &report,
                });
            }
        }
        Ok(self.sim.step_count - first)
    }

    /// Ends the run: a failed or interrupted run is already closed; otherwise a
    /// final checkpoint (when checkpoints are on) and summary.json. A run
    /// stopped before its end time is `Interrupted` only through the stop flag;
    /// `finish` before the end time closes it as completed at that time.
    pub fn finish(&mut self) -> Result<Outcome, RunError> {
        if let Some(o) = &self.outcome {
            return Ok(o.clone());
        }
        if self.state.checkpoint_every > 0.0 && self.checkpoint_time != Some(self.sim.time) {
            // A final checkpoint, so that a resume with a later end time can extend the run.
            self.checkpoint().map_err(|e| self.io_err(e))?;
        }
        self.write_summary(Status::Completed, None, None)
            .map_err(|e| self.io_err(e))?;
        self.outcome = Some(Outcome::Completed);
        Ok(Outcome::Completed)
    }

    fn io_err(&self, e: std::io::Error) -> RunError {
        RunError::Io(format!("{}: {e}", self.dir.display()))
    }

    /// One step with its outputs; `None` when the step failed (the run is then
    /// closed as failed).
    fn step_once(&mut self, observer: &mut dyn Observer) -> Result<Option<StepReport>, RunError> {
        let sim = &mut self.sim;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sim.step()));
        let rep = match result {
            Ok(Ok(rep)) => rep,
            Ok(Err(e)) => {
                let (reason, f) = describe_failure(&e, &self.sim);
                self.failed(reason, f)?;
                return Ok(None);
            }
            Err(panic) => {
                let msg = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                let f = Failure {
                    kind: FailureKind::InternalError,
                    step: self.sim.step_count,
                    time: self.sim.time,
                    particle: None,
                    position: None,
                };
                let reason = format!(
                    "internal error (a bug: please report it) in step {} (t = {:.6} s): {msg}",
                    self.sim.step_count, self.sim.time
                );
                self.failed(reason, f)?;
                return Ok(None);
            }
        };
        let case = &self.case;
        let st = &mut self.state;
        let iterations = rep.ppe.iterations as u64;
        st.ppe_iterations_sum += iterations;
        st.ppe_iterations_max = st.ppe_iterations_max.max(iterations);
        let t = self.sim.time;
        let io_err = |e: std::io::Error| RunError::Io(format!("{}: {e}", self.dir.display()));
        if t >= st.next_row - 1e-12 {
            self.out.row(&self.sim, case, rep.dt).map_err(io_err)?;
            st.next_row += case.time.output_interval;
            observer.written(&Written::Row(t));
        }
        if t >= st.next_frame - 1e-12 {
            self.out.frame(&self.sim).map_err(io_err)?;
            st.next_frame += case.time.frame_interval;
            observer.written(&Written::Frame(t, output::frame_name(self.out.frame - 1)));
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
            self.write_summary(Status::Running, None, None)
                .map_err(|e| self.io_err(e))?;
            observer.written(&Written::Checkpoint(t));
        }
        Ok(Some(rep))
    }

    /// Closes a failed run: the last state as a frame (the last checkpoint, if
    /// any, stays the last good state) and the summary.
    fn failed(&mut self, reason: String, f: Failure) -> Result<(), RunError> {
        self.out.frame(&self.sim).map_err(|e| self.io_err(e))?;
        self.write_summary(Status::Failed, Some(reason.clone()), Some(f))
            .map_err(|e| self.io_err(e))?;
        self.outcome = Some(Outcome::Failed(reason));
        Ok(())
    }

    /// Closes an interrupted run: a checkpoint and the summary.
    fn interrupted(&mut self, sig: i32) -> Result<(), RunError> {
        self.checkpoint().map_err(|e| self.io_err(e))?;
        let reason = format!(
            "interrupted by {} at step {} (t = {:.6} s); checkpoint written: continue with `mrmps resume {}`",
            signal_name(sig),
            self.sim.step_count,
            self.sim.time,
            self.dir.display()
        );
        self.write_summary(Status::Interrupted, Some(reason), None)
            .map_err(|e| self.io_err(e))?;
        self.outcome = Some(Outcome::Interrupted(sig));
        Ok(())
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

    /// The summary as it stands.
    pub fn summary(
        &self,
        status: Status,
        reason: Option<String>,
        failure: Option<Failure>,
    ) -> Summary {
        let sim = &self.sim;
        let p = &sim.particles;
        let st = &self.state;
        Summary {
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
            neighbour_skin: Some(SkinCheck {
                skin: sim.time_params.skin(),
                largest_move: sim.largest_move,
                largest_isolated_move: sim.largest_isolated_move,
                overruns: sim.skin_overruns,
            }),
            checkpoint_time: self.checkpoint_time,
            hydrostatic: (self.case.output.hydrostatic_report && status != Status::Running).then(
                || {
                    let g = sim.physics.gravity[0].hypot(sim.physics.gravity[1]);
                    hydrostatic_report(p, sim.physics.density, g, 10)
                },
            ),
        }
    }

    fn write_summary(
        &self,
        status: Status,
        reason: Option<String>,
        failure: Option<Failure>,
    ) -> std::io::Result<()> {
        let summary = self.summary(status, reason, failure);
        let text = serde_json::to_string_pretty(&summary).map_err(std::io::Error::other)?;
        write_file_atomic(&self.dir.join(SUMMARY), (text + "\n").as_bytes())
    }
}

/// `checkpoint_every` must be a positive number of seconds.
pub fn check_checkpoint_every(every: f64) -> Result<(), RunError> {
    if every > 0.0 && every.is_finite() {
        Ok(())
    } else {
        Err(RunError::BadInput(format!(
            "--checkpoint-every {every}: must be a positive number of seconds"
        )))
    }
}

/// An end time must be a positive number of seconds.
pub fn check_end_time(t: f64) -> Result<(), RunError> {
    if t > 0.0 && t.is_finite() {
        Ok(())
    } else {
        Err(RunError::BadInput(format!(
            "--end-time {t}: must be a positive number of seconds"
        )))
    }
}

/// The fastest fluid particle with a finite speed: id, position, speed.
fn fastest(p: &Particles) -> Option<(usize, [f64; 2], f64)> {
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| (p.id[i] as usize, p.pos[i], p.vel[i][0].hypot(p.vel[i][1])))
        .filter(|(_, _, s)| s.is_finite())
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

/// The reason line and the failure record of a stopped step.
fn describe_failure(e: &SimError, sim: &Simulation) -> (String, Failure) {
    let mut f = Failure {
        kind: FailureKind::Setup,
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
            (f.kind, f.step, f.time) = (FailureKind::NonFinite, step, time);
            (f.particle, f.position) = (Some(particle), Some([x, y]));
        }
        SimError::LeftDomain {
            step,
            time,
            particle,
            x,
            y,
        } => {
            (f.kind, f.step, f.time) = (FailureKind::LeftDomain, step, time);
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
            (f.kind, f.step, f.time) = (FailureKind::PpeNotConverged, step, time);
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
            (f.kind, f.step, f.time) = (FailureKind::TimeStepCollapsed, step, time);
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
