//! The output schema of a run directory, stated once: the file names, the
//! columns of timeseries.csv, summary.json and its failure record. The run loop
//! writes these types and every reader (plots, validation, the Python package)
//! reads them back through the same types.
//!
//! A run directory holds:
//! - `case.toml`: the case as run (overrides and `--spacing-scale` applied);
//! - `timeseries.csv`: [`columns`] — `t`, `dt`, `kinetic_energy`, then
//!   `kinetic_energy_L<spacing>` per fluid size in a multi-resolution run, then
//!   one column per probe, named as in the case;
//! - `frames/frame_NNNNN.vtu` and `frames.pvd`: point arrays [`FRAME_ARRAYS`];
//! - `summary.json`: [`Summary`];
//! - `checkpoint.bin`: the last checkpoint (`mrmps::io::checkpoint`).

use mrmps::analysis::HydrostaticReport;
use mrmps::{Kind, Particles};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The checkpoint file.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// The summary file.
pub const SUMMARY: &str = "summary.json";
/// The time-series file.
pub const TIMESERIES: &str = "timeseries.csv";
/// The frame series (ParaView opens it).
pub const PVD: &str = "frames.pvd";
/// The case as run.
pub const CASE: &str = "case.toml";
/// The folder of the frames.
pub const FRAMES_DIR: &str = "frames";
/// The point arrays of every frame, in order.
pub const FRAME_ARRAYS: [&str; 7] = [
    "pressure",
    "velocity",
    "kind",
    "spacing",
    "free_surface",
    "number_density",
    "id",
];

/// The time column [s].
pub const TIME: &str = "t";
/// The time-step column [s].
pub const DT: &str = "dt";
/// The kinetic energy of all the fluid [J/m].
pub const KINETIC_ENERGY: &str = "kinetic_energy";
/// The prefix of the per-size kinetic-energy columns (`kinetic_energy_L0.01`).
pub const KINETIC_ENERGY_BY_SIZE: &str = "kinetic_energy_L";

/// The name of frame number `k` inside the run directory.
pub fn frame_name(k: u64) -> String {
    format!("{FRAMES_DIR}/frame_{k:05}.vtu")
}

/// The timeseries.csv column of the kinetic energy of the fluid of spacing `l`.
pub fn kinetic_energy_column(l: f64) -> String {
    format!("{KINETIC_ENERGY_BY_SIZE}{l}")
}

/// The spacing of a per-size kinetic-energy column, as written (`"0.01"`).
pub fn kinetic_energy_column_size(column: &str) -> Option<&str> {
    column.strip_prefix(KINETIC_ENERGY_BY_SIZE)
}

/// The columns of timeseries.csv for these fluid sizes (empty for one size)
/// and probe names.
pub fn columns<'a>(fluid_sizes: &[f64], probes: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut columns = vec![TIME.to_string(), DT.into(), KINETIC_ENERGY.into()];
    columns.extend(fluid_sizes.iter().map(|&l| kinetic_energy_column(l)));
    columns.extend(probes.into_iter().map(str::to_string));
    columns
}

/// The fluid's distinct spacings, ascending, when there are several (each gets
/// its own kinetic-energy column); empty for a single-resolution run.
pub fn fluid_sizes(p: &Particles) -> Vec<f64> {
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

/// How a run stands or ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Written at the start and at each checkpoint.
    Running,
    /// Reached the end time.
    Completed,
    /// Stopped by an instability, a failed solve or an internal error.
    Failed,
    /// Stopped on request (a signal, Ctrl-C) after writing a checkpoint.
    Interrupted,
}

/// Particle counts by kind.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Counts {
    /// Fluid particles.
    pub fluid: usize,
    /// Wall particles.
    pub wall: usize,
    /// Dummy particles.
    pub dummy: usize,
    /// Fluid particles removed for leaving the domain (`solver.on_leave = "remove"`).
    pub removed_fluid: usize,
}

/// PPE iteration statistics.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PpeSummary {
    /// Mean iterations per step.
    pub iterations_mean: f64,
    /// Most iterations of one step.
    pub iterations_max: u64,
}

/// The check that no particle outran the neighbour lists' skin
/// (`mrmps::params::TimeParams::skin`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SkinCheck {
    /// The skin, in spacings (2C + 0.1).
    pub skin: f64,
    /// The largest distance a fluid particle with neighbours moved in one
    /// step (r^k to r*), in spacings.
    pub largest_move: f64,
    /// The same for isolated spray (no neighbour within r_e + the skin).
    #[serde(default)]
    pub largest_isolated_move: f64,
    /// Steps in which a particle with neighbours moved more than half the
    /// skin, or isolated spray more than the skin (0 in a sound run; otherwise
    /// lower `time.courant` or `time.courant_isolated`).
    pub overruns: u64,
}

/// Wall seconds per phase (`mrmps::step::PhaseTimes`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Phases {
    /// Neighbour search.
    pub neighbor_search: f64,
    /// PPE assembly with its source terms.
    pub ppe_assembly: f64,
    /// PPE solve.
    pub ppe_solve: f64,
    /// Everything else.
    pub other: f64,
}

/// What kind of failure stopped a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// A position, velocity or pressure became NaN or infinite.
    NonFinite,
    /// A fluid particle left the domain.
    LeftDomain,
    /// The pressure solve did not converge.
    PpeNotConverged,
    /// The time step fell below `time.dt_min`.
    TimeStepCollapsed,
    /// The simulation could not be set up.
    Setup,
    /// A bug: a panic inside the step.
    InternalError,
}

/// What stopped a failed run, for scripts.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Failure {
    /// What happened.
    pub kind: FailureKind,
    /// Steps taken when it was detected.
    pub step: u64,
    /// Simulated time then [s].
    pub time: f64,
    /// The particle concerned (for a PPE or time-step failure: the fastest fluid particle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particle: Option<usize>,
    /// Its position [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 2]>,
}

/// summary.json (README, docs/CASES.md).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    /// The case name.
    pub case: String,
    /// How the run stands.
    pub status: Status,
    /// Why it failed or was interrupted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The failure record of a failed run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<Failure>,
    /// Particle counts.
    pub particles: Counts,
    /// Particles of every kind by spacing (spacing in m, as text → count).
    pub particles_by_spacing: BTreeMap<String, usize>,
    /// Fluid particles by spacing.
    pub fluid_by_spacing: BTreeMap<String, usize>,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time [s].
    pub simulated_time: f64,
    /// Wall-clock seconds of the run, all sessions together.
    pub wall_seconds: f64,
    /// PPE iterations.
    pub ppe: PpeSummary,
    /// Wall seconds by phase.
    pub phase_seconds: Phases,
    /// The neighbour-skin check (absent in summaries of older versions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_skin: Option<SkinCheck>,
    /// Simulated time of DIR/checkpoint.bin, when this run wrote one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_time: Option<f64>,
    /// The hydrostatic figures (`output.hydrostatic_report`), once the run ended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hydrostatic: Option<HydrostaticReport>,
}

impl Summary {
    /// Reads `dir/summary.json`.
    pub fn read(dir: &Path) -> std::io::Result<Summary> {
        let path = dir.join(SUMMARY);
        let text = std::fs::read_to_string(&path)?;
        serde_json::from_str(&text).map_err(|e| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{}: {e}", path.display()),
            )
        })
    }
}

/// Counts of the particles whose kind passes `keep`, by spacing; the key is the
/// size class's spacing in m, written as the shortest decimal that reads back.
pub fn by_spacing(p: &Particles, keep: impl Fn(Kind) -> bool) -> BTreeMap<String, usize> {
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
