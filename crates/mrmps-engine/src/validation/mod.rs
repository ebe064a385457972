//! Validation of a run directory (or several) against experiments: the
//! metrics (typed, written to `DIR/validation/metrics.json`), a printed table,
//! and the comparison figures as data ([`figure`]), which each front draws
//! (`mrmps validate` into PNGs in `DIR/validation/`).
//!
//! Two kinds of case are known:
//! - `dam-break`: the Buchner (2002) / Zhou et al. (1999) dam break, a
//!   1.2 m × 0.6 m column in a 3.22 m tank: surge front, wall pressures P1
//!   and P2, water height H1 and pressure snapshots;
//! - `ko`: the Koshizuka & Oka (1996) column, twice as high as wide: surge
//!   front only.
//!
//! The reference data are embedded from `validation/data/` (see
//! [`refdata`]); the metrics are computed by the same functions for the
//! simulation and the experiment ([`metrics`]). The definitions are in
//! docs/CASES.md, section "Validation plots".

pub mod figure;
mod hydrostatic;
pub mod metrics;
pub mod noise;
pub mod refdata;

pub use hydrostatic::{HydrostaticMetrics, ZoneEdgeJump};

use figure::{line, markers, FieldFigure, Figure, LegendCorner, LineFigure, Series};
use metrics::{
    finite, first_crossing, moving_average, peak_time, rms_at_reference, rms_in_window, window_mean,
};
use mrmps::io::{read_csv, read_vtu, PvdSeries, VtuData};
use serde::{Deserialize, Serialize};
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// Tank width [m] of the Buchner / Zhou et al. dam break.
const BUCHNER_TANK_WIDTH: f64 = 3.22;
/// Initial water height H [m] of the Buchner / Zhou et al. dam break.
const BUCHNER_H: f64 = 0.6;
/// Relative tolerance of the dam-break geometry detection.
const BUCHNER_TOLERANCE: f64 = 0.01;
/// Relative tolerance on H / a = 2 of the Koshizuka-Oka detection.
const KO_TOLERANCE: f64 = 0.02;

/// The front has reached the right wall when `front_x` is at least the
/// tank width minus this many spacings (particle centres stay about half a
/// spacing off the wall).
const WALL_GAP_SPACINGS: f64 = 1.5;
/// P1 "rise": the first time p* reaches this.
const P1_RISE: f64 = 0.1;
/// Window (t*) of the mean P1 between the impact and the second peak.
const PLATEAU: (f64, f64) = (3.0, 5.5);
/// Window (t*) searched for the second P1 peak (after smoothing).
const SECOND_PEAK: (f64, f64) = (5.0, 7.0);
/// Width (t*) of the moving average applied before the peak and the RMS.
const SMOOTH_WIDTH: f64 = 0.1;
/// Window (t*) of the RMS difference to the experiment.
const RMS_WINDOW: (f64, f64) = (2.0, 7.0);
/// Pressure plots stop at this t*.
const PRESSURE_T_STAR_MAX: f64 = 8.0;
/// H1 "arrival": the first time the water height reaches this [m].
const H1_ARRIVAL: f64 = 0.02;
/// Times t* of the pressure snapshots.
const SNAPSHOT_T_STAR: [f64; 2] = [1.45, 5.7];
/// Reference fronts are drawn up to this many tank widths (beyond the
/// right wall they mean nothing for a closed tank).
const REFERENCE_CLIP: f64 = 1.15;

/// Which validation case a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// The Buchner / Zhou et al. dam break: 3.22 m tank, 1.2 m × 0.6 m column.
    DamBreak,
    /// The Koshizuka & Oka 1996 column, twice as high as wide.
    Ko,
    /// A still tank (A1, A2): water filling the tank's width.
    Hydrostatic,
}

impl Kind {
    /// The name on the command line and in metrics.json.
    pub fn name(self) -> &'static str {
        match self {
            Kind::DamBreak => "dam-break",
            Kind::Ko => "ko",
            Kind::Hydrostatic => "hydrostatic",
        }
    }
}

/// The case kind from the tank width and the first fluid block's width `a`
/// and height `h`: `dam-break` for the 3.22 m tank with H = 0.6 m (within
/// 1 %), else `ko` for a column twice as high as wide (within 2 %).
pub fn detect_kind(tank_width: f64, a: f64, h: f64) -> Option<Kind> {
    let near = |v: f64, target: f64, tol: f64| (v - target).abs() <= tol * target;
    if near(tank_width, BUCHNER_TANK_WIDTH, BUCHNER_TOLERANCE)
        && near(h, BUCHNER_H, BUCHNER_TOLERANCE)
    {
        Some(Kind::DamBreak)
    } else if a > 0.0 && near(h / a, 2.0, KO_TOLERANCE) {
        Some(Kind::Ko)
    } else if near(a, tank_width, 1e-6) {
        Some(Kind::Hydrostatic)
    } else {
        None
    }
}

/// What `mrmps validate` is asked to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// The run directory; the figures go into `dir/validation/`.
    pub dir: PathBuf,
    /// More run directories overlaid on the line plots.
    pub compare: Vec<PathBuf>,
    /// The case kind; `None` detects it from `dir/case.toml`.
    pub kind: Option<Kind>,
}

/// Why `mrmps validate` failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A missing or malformed input file or column (exit code 2).
    BadInput(String),
    /// Any other I/O or drawing failure (exit code 1).
    Io(String),
}

impl Error {
    /// The process exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::BadInput(_) => 2,
            Error::Io(_) => 1,
        }
    }

    fn message(&self) -> &str {
        match self {
            Error::BadInput(m) | Error::Io(m) => m,
        }
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message())
    }
}

/// What a validation found and wrote.
#[derive(Debug, Clone)]
pub struct Report {
    /// The metrics as written to metrics.json.
    pub metrics: Metrics,
    /// Where metrics.json was written.
    pub metrics_path: PathBuf,
    /// The comparison figures, to be drawn by the front.
    pub figures: Vec<Figure>,
    /// Plots or metrics skipped and why.
    pub notes: Vec<String>,
    /// The metrics table as printed.
    pub table: String,
}

impl Report {
    /// The metrics as a JSON value (as in metrics.json).
    pub fn metrics_value(&self) -> serde_json::Value {
        serde_json::to_value(&self.metrics).expect("metrics serialise")
    }

    /// The paths of the figures, in order.
    pub fn figure_paths(&self) -> Vec<PathBuf> {
        self.figures
            .iter()
            .map(|f| f.path().to_path_buf())
            .collect()
    }
}

/// metrics.json: the case kind and one entry per run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Metrics {
    /// The case kind.
    pub kind: Kind,
    /// Where the metrics are defined.
    pub definitions: String,
    /// One entry per run, the primary run first.
    pub runs: Vec<RunEntry>,
}

/// One run of metrics.json.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunEntry {
    /// The run directory.
    pub dir: String,
    /// The case name.
    pub case: String,
    /// The legend label.
    pub label: String,
    /// The finest fluid spacing [m].
    pub spacing: f64,
    /// Water height over the finest spacing.
    pub h_over_d: f64,
    /// The figures of the case kind.
    pub metrics: RunMetrics,
}

/// The metrics of one run, by case kind.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum RunMetrics {
    /// The dam break.
    DamBreak(DamBreakMetrics),
    /// The Koshizuka-Oka column.
    Ko(KoMetrics),
    /// A still tank.
    Hydrostatic(HydrostaticMetrics),
}

/// Reads the run directories, computes the metrics, writes `metrics.json`
/// into `options.dir/validation/` and returns the metrics and the figures (to
/// be drawn there by the front).
pub fn validate(options: &Options) -> Result<Report, Error> {
    let mut runs = vec![Run::load(&options.dir)?];
    for d in &options.compare {
        runs.push(Run::load(d)?);
    }
    label_runs(&mut runs);
    let primary = &runs[0];
    let kind = match options.kind {
        Some(k) => k,
        None => detect_kind(primary.tank_width, primary.a(), primary.h()).ok_or_else(|| {
            Error::BadInput(format!(
                "{}: cannot tell the case kind (tank width {} m, first fluid block {} m wide, \
                 {} m high): expected the dam break (tank {BUCHNER_TANK_WIDTH} m, water \
                 {BUCHNER_H} m high) or a Koshizuka-Oka column (twice as high as wide) or a still tank (water as wide as the tank); \
                 pass --kind dam-break, --kind ko or --kind hydrostatic",
                primary.case_path.display(),
                primary.tank_width,
                primary.a(),
                primary.h()
            ))
        })?,
    };
    let out_dir = primary.dir.join("validation");
    fs::create_dir_all(&out_dir).map_err(|e| Error::Io(io_message(&out_dir, &e)))?;
    let mut report = Report {
        metrics: Metrics {
            kind,
            definitions: "docs/CASES.md, section \"Validation plots (`mrmps validate`)\"".into(),
            runs: Vec::new(),
        },
        metrics_path: out_dir.join("metrics.json"),
        figures: Vec::new(),
        notes: Vec::new(),
        table: String::new(),
    };
    for r in &runs {
        if r.origin_x.abs() > 1e-9 {
            report.notes.push(format!(
                "{}: the water column starts at x = {} m, not at the left wall; front_x is \
                 measured from x = 0",
                r.case_path.display(),
                r.origin_x
            ));
        }
    }
    let per_run: Vec<RunMetrics> = match kind {
        Kind::DamBreak => dam_break(&runs, &out_dir, &mut report)
            .into_iter()
            .map(RunMetrics::DamBreak)
            .collect(),
        Kind::Ko => koshizuka_oka(&runs, &out_dir, &mut report)
            .into_iter()
            .map(RunMetrics::Ko)
            .collect(),
        Kind::Hydrostatic => hydrostatic::hydrostatic(&runs, &out_dir, &mut report)?
            .into_iter()
            .map(RunMetrics::Hydrostatic)
            .collect(),
    };
    report.metrics.runs = runs
        .iter()
        .zip(per_run)
        .map(|(r, metrics)| RunEntry {
            dir: r.dir.display().to_string(),
            case: r.name.clone(),
            label: r.label.clone(),
            spacing: r.spacing,
            h_over_d: r.finest_hd(),
            metrics,
        })
        .collect();
    let path = &report.metrics_path;
    let text = serde_json::to_string_pretty(&report.metrics)
        .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    fs::write(path, text + "\n").map_err(|e| Error::Io(io_message(path, &e)))?;
    Ok(report)
}

// ---------------------------------------------------------------------------
// Run directories
// ---------------------------------------------------------------------------

/// The keys of `case.toml` that validation needs; others are ignored.
#[derive(Debug, Deserialize)]
struct CaseToml {
    name: Option<String>,
    geometry: GeometryToml,
    #[serde(default)]
    physics: PhysicsToml,
    #[serde(default)]
    solver: SolverToml,
    #[serde(default)]
    probes: Vec<ProbeToml>,
}

#[derive(Debug, Deserialize)]
#[serde(default)]
struct SolverToml {
    re_factor: f64,
}

impl Default for SolverToml {
    fn default() -> Self {
        SolverToml {
            re_factor: mrmps::params::SolverParams::default().re_factor,
        }
    }
}

#[derive(Debug, Deserialize)]
struct ProbeToml {
    kind: String,
    name: String,
}

#[derive(Debug, Deserialize)]
struct GeometryToml {
    tank_width: f64,
    spacing: f64,
    #[serde(default)]
    fluid: Vec<BlockToml>,
    /// Resolution zones (multi-resolution): only their spacings are read.
    #[serde(default)]
    zones: Vec<ZoneToml>,
}

#[derive(Debug, Deserialize)]
struct ZoneToml {
    origin: [f64; 2],
    size: [f64; 2],
    spacing: f64,
}

#[derive(Debug, Deserialize)]
struct BlockToml {
    origin: [f64; 2],
    size: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(default)]
struct PhysicsToml {
    density: f64,
    gravity: [f64; 2],
}

impl Default for PhysicsToml {
    fn default() -> Self {
        PhysicsToml {
            density: 1000.0,
            gravity: [0.0, -9.81],
        }
    }
}

/// One run directory: its case geometry and time series.
#[derive(Debug, Clone)]
struct Run {
    dir: PathBuf,
    case_path: PathBuf,
    ts_path: PathBuf,
    name: String,
    /// Legend entry: case name and H/d.
    label: String,
    /// The finest fluid spacing [m].
    spacing: f64,
    /// The coarsest fluid spacing [m] (the same with one size).
    coarsest: f64,
    /// Lower and upper y of each resolution zone [m].
    zone_y: Vec<[f64; 2]>,
    tank_width: f64,
    /// Left edge of the water column [m].
    origin_x: f64,
    /// Width a and height H of the water column [m].
    column: [f64; 2],
    density: f64,
    /// |g| [m/s²].
    g: f64,
    /// r_e / L of the run.
    re_factor: f64,
    /// The time-series columns of its wall-pressure probes.
    wall_sensors: Vec<String>,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Run {
    fn load(dir: &Path) -> Result<Run, Error> {
        let case_path = dir.join("case.toml");
        let text = fs::read_to_string(&case_path).map_err(|e| match e.kind() {
            io::ErrorKind::NotFound => Error::BadInput(format!(
                "{}: no such file (is {} a run directory written by `mrmps run`?)",
                case_path.display(),
                dir.display()
            )),
            _ => Error::Io(io_message(&case_path, &e)),
        })?;
        let case: CaseToml = toml::from_str(&text).map_err(|e| {
            Error::BadInput(format!(
                "{}: cannot read the case: {}",
                case_path.display(),
                e.message()
            ))
        })?;
        let bad = |m: String| Error::BadInput(format!("{}: {m}", case_path.display()));
        let g = case.physics.gravity[0].hypot(case.physics.gravity[1]);
        let block = case
            .geometry
            .fluid
            .first()
            .ok_or_else(|| bad("no [[geometry.fluid]] block (the water column)".into()))?;
        for (key, v) in [
            ("geometry.tank_width", case.geometry.tank_width),
            ("geometry.spacing", case.geometry.spacing),
            ("geometry.fluid[0].size[0]", block.size[0]),
            ("geometry.fluid[0].size[1]", block.size[1]),
            ("physics.density", case.physics.density),
            ("|physics.gravity|", g),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(bad(format!("{key} = {v}: must be a positive number")));
            }
        }
        let ts_path = dir.join("timeseries.csv");
        let (header, rows) = read_csv(&ts_path).map_err(|e| match e.kind() {
            io::ErrorKind::NotFound | io::ErrorKind::InvalidData => {
                Error::BadInput(io_message(&ts_path, &e))
            }
            _ => Error::Io(io_message(&ts_path, &e)),
        })?;
        if !header.iter().any(|c| c == "t") {
            return Err(Error::BadInput(format!(
                "{}: no column `t` (header: {})",
                ts_path.display(),
                header.join(",")
            )));
        }
        if rows.is_empty() {
            return Err(Error::BadInput(format!(
                "{}: no data rows",
                ts_path.display()
            )));
        }
        let name = case.name.unwrap_or_else(|| {
            dir.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| dir.display().to_string())
        });
        Ok(Run {
            dir: dir.to_path_buf(),
            case_path,
            ts_path,
            label: name.clone(),
            name,
            spacing: case
                .geometry
                .zones
                .iter()
                .map(|z| z.spacing)
                .fold(case.geometry.spacing, f64::min),
            coarsest: case
                .geometry
                .zones
                .iter()
                .map(|z| z.spacing)
                .fold(case.geometry.spacing, f64::max),
            zone_y: case
                .geometry
                .zones
                .iter()
                .map(|z| [z.origin[1], z.origin[1] + z.size[1]])
                .collect(),
            tank_width: case.geometry.tank_width,
            origin_x: block.origin[0],
            column: block.size,
            density: case.physics.density,
            g,
            re_factor: case.solver.re_factor,
            wall_sensors: case
                .probes
                .iter()
                .filter(|p| p.kind == "wall_pressure" || p.kind == "wall_fluid_pressure")
                .map(|p| p.name.clone())
                .collect(),
            header,
            rows,
        })
    }

    /// Column width a [m].
    fn a(&self) -> f64 {
        self.column[0]
    }

    /// The heights of the zones' lower and upper edges [m], each once.
    fn zone_edges(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.zone_y.iter().flatten().copied().collect();
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        v
    }

    /// Water height H [m].
    fn h(&self) -> f64 {
        self.column[1]
    }

    /// √(g/H): multiplies t to give t*.
    fn t_star_per_s(&self) -> f64 {
        (self.g / self.h()).sqrt()
    }

    /// ρ g H: divides p to give p*.
    fn p_scale(&self) -> f64 {
        self.density * self.g * self.h()
    }

    /// The time series column `name` as `(t [s], value)`, if present.
    fn series(&self, name: &str) -> Option<Vec<(f64, f64)>> {
        let t = self.header.iter().position(|c| c == "t")?;
        let c = self.header.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| (r[t], r[c])).collect())
    }

    /// [`series`](Run::series), with a note when the column is missing.
    fn series_or_note(
        &self,
        name: &str,
        what: &str,
        notes: &mut Vec<String>,
    ) -> Option<Vec<(f64, f64)>> {
        let s = self.series(name);
        if s.is_none() {
            notes.push(format!(
                "{}: no column `{name}`: {what}",
                self.ts_path.display()
            ));
        }
        s
    }

    /// H/d of the finest particles.
    fn finest_hd(&self) -> f64 {
        self.h() / self.spacing
    }

    /// Whether the run has particles of more than one size.
    fn is_multi_resolution(&self) -> bool {
        self.coarsest > self.spacing * (1.0 + 1e-9)
    }

    /// Last time of the time series [s].
    fn t_end(&self) -> f64 {
        self.rows
            .iter()
            .filter_map(|r| self.header.iter().position(|c| c == "t").map(|t| r[t]))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Legend labels "name, H/d = N", with the directory added where two runs
/// would otherwise read the same.
fn label_runs(runs: &mut [Run]) {
    let base: Vec<String> = runs
        .iter()
        .map(|r| {
            if r.is_multi_resolution() {
                format!(
                    "{}, H/d = {}-{}",
                    r.name,
                    format_hd(r.h() / r.coarsest),
                    format_hd(r.finest_hd())
                )
            } else {
                format!("{}, H/d = {}", r.name, format_hd(r.finest_hd()))
            }
        })
        .collect();
    for (i, r) in runs.iter_mut().enumerate() {
        let twin = base.iter().filter(|b| **b == base[i]).count() > 1;
        r.label = if twin {
            format!("{} ({})", base[i], r.dir.display())
        } else {
            base[i].clone()
        };
    }
}

/// H/d as an integer when it is one, else with one decimal.
fn format_hd(hd: f64) -> String {
    if (hd - hd.round()).abs() < 1e-6 * hd.abs().max(1.0) {
        format!("{:.0}", hd.round())
    } else {
        format!("{hd:.1}")
    }
}

/// A message naming `path`; "no such file" for a missing file.
fn io_message(path: &Path, e: &io::Error) -> String {
    let shown = path.display().to_string();
    match e.kind() {
        io::ErrorKind::NotFound => format!("{shown}: no such file"),
        _ if e.to_string().contains(&shown) => e.to_string(),
        _ => format!("{shown}: {e}"),
    }
}

// ---------------------------------------------------------------------------
// Plot helpers
// ---------------------------------------------------------------------------

/// Titles and legend of a line figure.
struct Layout<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    /// Where the curves leave room: lower right for fronts (late times are
    /// at the wall), upper left for pressures and heights (nothing has
    /// arrived yet).
    legend: LegendCorner,
}

/// Records a line figure to be drawn at `path`.
fn write_plot(report: &mut Report, path: PathBuf, layout: &Layout, series: &[Series]) {
    report.figures.push(Figure::Line(LineFigure {
        path,
        title: layout.title.to_string(),
        x_label: layout.x_label.to_string(),
        y_label: layout.y_label.to_string(),
        series: series.to_vec(),
        log_y: false,
        legend: layout.legend,
    }));
}

/// A horizontal line at `y` over the x range of `series` (at least
/// `[0, 1]`).
fn horizontal(label: String, y: f64, series: &[Series]) -> Series {
    let xs = series.iter().flat_map(|s| finite(&s.points)).map(|p| p.0);
    let (x0, x1) = xs.fold((0.0f64, 1.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    line(label, vec![(x0, y), (x1, y)])
}

/// Maps every point of a signal.
fn map(points: &[(f64, f64)], f: impl Fn(f64, f64) -> (f64, f64)) -> Vec<(f64, f64)> {
    points.iter().map(|&(t, v)| f(t, v)).collect()
}

// ---------------------------------------------------------------------------
// The Buchner / Zhou et al. dam break
// ---------------------------------------------------------------------------

/// Metrics of the experiment, computed like those of the simulation.
struct Experiment {
    p1: Vec<(f64, f64)>,
    p1_rise: Option<f64>,
    p1_plateau: Option<f64>,
    p1_peak: Option<f64>,
    /// Raw-axis time [s] at which Zhou's H1 first reaches [`H1_ARRIVAL`].
    h1_arrival_raw: Option<f64>,
}

impl Experiment {
    fn new() -> Self {
        let p1 = refdata::load(refdata::BUCHNER_P1).rows;
        let h1 = refdata::load(refdata::ZHOU_H1).rows;
        Experiment {
            p1_rise: first_crossing(&p1, P1_RISE),
            p1_plateau: window_mean(&p1, PLATEAU.0, PLATEAU.1),
            p1_peak: peak_time(
                &moving_average(&p1, SMOOTH_WIDTH),
                SECOND_PEAK.0,
                SECOND_PEAK.1,
            ),
            h1_arrival_raw: first_crossing(&h1, H1_ARRIVAL),
            p1,
        }
    }
}

/// The dam-break measurements of one run, as computed (times in t*, p in p*).
#[derive(Debug, Clone, Default)]
struct DamBreakRun {
    front_at_wall: Option<f64>,
    p1_rise: Option<f64>,
    p1_plateau: Option<f64>,
    p1_peak: Option<f64>,
    p1_rms: Option<f64>,
    /// RMS of this run's smoothed P1 minus the first run's, t* in [2, 7].
    p1_rms_vs_first: Option<f64>,
    h1_arrival: Option<f64>,
    h1_t0: Option<f64>,
    noise: noise::PressureNoise,
}

/// The pressure-noise figures of a run: each wall sensor's raw signal, and the
/// field of the frames nearest the snapshot times.
fn pressure_noise(run: &Run) -> noise::PressureNoise {
    let sensors = run
        .wall_sensors
        .iter()
        .filter_map(|name| {
            let s = run.series(name)?;
            Some(noise::sensor_noise(name, &p_star(run, &s)))
        })
        .collect();
    let field = SNAPSHOT_T_STAR
        .iter()
        .filter_map(|&target| field_noise_at(run, target))
        .collect();
    noise::PressureNoise { sensors, field }
}

/// [`noise::field_noise`] of the frame nearest t* = `target`, if the run has one.
/// The frame of `run` nearest t* = `target` (if the run got there): its time
/// [s], its t*, its file and its data; otherwise why not, naming the file.
fn frame_near(run: &Run, target: f64) -> Result<(f64, f64, PathBuf, VtuData), String> {
    let pvd_path = run.dir.join("frames.pvd");
    let pvd = PvdSeries::from_existing(&pvd_path).map_err(|e| io_message(&pvd_path, &e))?;
    let ts = run.t_star_per_s();
    let times: Vec<f64> = pvd.frames().iter().map(|(t, _)| t * ts).collect();
    let Some(i) = pick_frame(&times, target) else {
        let last = times.iter().copied().fold(f64::NAN, f64::max);
        return Err(format!(
            "{} has no frame near t* = {target} (last frame at t* = {last:.3})",
            pvd_path.display()
        ));
    };
    let (t, file) = &pvd.frames()[i];
    let vtu_path = run.dir.join(file);
    let data = read_vtu(&vtu_path).map_err(|e| io_message(&vtu_path, &e))?;
    Ok((*t, times[i], vtu_path, data))
}

fn field_noise_at(run: &Run, target: f64) -> Option<noise::FieldNoise> {
    let (_, t_star, _, data) = frame_near(run, target).ok()?;
    let n = data.positions.len();
    let scalars = |name: &str| {
        data.array(name)
            .and_then(|a| a.to_scalars())
            .filter(|v| v.len() == n)
    };
    let (kind, pressure) = (scalars("kind")?, scalars("pressure")?);
    let spacing = scalars("spacing").unwrap_or_else(|| vec![run.spacing; n]);
    let surface = scalars("free_surface").unwrap_or_else(|| vec![0.0; n]);
    let fluid: Vec<usize> = (0..n).filter(|&k| kind[k] == 0.0).collect();
    let pick = |v: &[f64]| fluid.iter().map(|&k| v[k]).collect::<Vec<f64>>();
    let pos: Vec<[f64; 2]> = fluid.iter().map(|&k| data.positions[k]).collect();
    let frame = noise::FluidFrame {
        pos: &pos,
        pressure: &pick(&pressure),
        spacing: &pick(&spacing),
        surface: &fluid
            .iter()
            .map(|&k| surface[k] != 0.0)
            .collect::<Vec<bool>>(),
    };
    Some(noise::field_noise(
        &frame,
        run.re_factor,
        run.p_scale(),
        t_star,
    ))
}

/// A pressure signal (t [s], p [Pa]) of a run as (t*, p*).
fn p_star(run: &Run, signal: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let (ts, ps) = (run.t_star_per_s(), run.p_scale());
    map(signal, |t, p| (t * ts, p / ps))
}

fn dam_break_metrics(run: &Run, exp: &Experiment, notes: &mut Vec<String>) -> DamBreakRun {
    let ts = run.t_star_per_s();
    let mut m = DamBreakRun::default();
    if let Some(front) = run.series_or_note("front_x", "no front metric", notes) {
        let wall = run.tank_width - WALL_GAP_SPACINGS * run.spacing;
        m.front_at_wall = first_crossing(&front, wall).map(|t| t * ts);
    }
    if let Some(p1) = run.series_or_note("P1", "no P1 metrics", notes) {
        let p1 = p_star(run, &p1);
        let smooth = moving_average(&p1, SMOOTH_WIDTH);
        m.p1_rise = first_crossing(&p1, P1_RISE);
        m.p1_plateau = window_mean(&p1, PLATEAU.0, PLATEAU.1);
        m.p1_peak = peak_time(&smooth, SECOND_PEAK.0, SECOND_PEAK.1);
        m.p1_rms = rms_in_window(&smooth, &exp.p1, RMS_WINDOW.0, RMS_WINDOW.1);
    }
    m.noise = pressure_noise(run);
    if let Some(h1) = run.series_or_note("H1", "no H1 arrival or aligned t0", notes) {
        m.h1_arrival = first_crossing(&h1, H1_ARRIVAL);
        m.h1_t0 = match (exp.h1_arrival_raw, m.h1_arrival) {
            (Some(e), Some(s)) => Some(e - s),
            _ => None,
        };
    }
    m
}

/// A figure of the simulation beside the same figure of the experiment.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Pair {
    /// The run's.
    pub simulation: Option<f64>,
    /// The experiment's, computed the same way.
    pub experiment: Option<f64>,
}

fn pair(simulation: Option<f64>, experiment: Option<f64>) -> Pair {
    Pair {
        simulation,
        experiment,
    }
}

/// The first time H1 reaches 0.02 m, in the run and on the experiment's raw time axis.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct H1Arrival {
    /// The run's [s].
    pub simulation: Option<f64>,
    /// Zhou et al.'s, on their raw time axis [s].
    pub experiment_raw: Option<f64>,
}

/// The dam-break metrics of one run (definitions: docs/CASES.md, "Validation plots").
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DamBreakMetrics {
    /// t* at which the front reaches the right wall.
    pub front_at_wall_t_star: Option<f64>,
    /// t* at which P1 first reaches 0.1 ρgH.
    pub p1_rise_t_star: Pair,
    /// Mean p* of P1 over t* ∈ [3, 5.5].
    pub p1_plateau_mean: Pair,
    /// t* of the second P1 peak (smoothed), t* ∈ [5, 7].
    pub p1_second_peak_t_star: Pair,
    /// RMS of the smoothed P1 minus the experiment, t* ∈ [2, 7].
    pub p1_rms_error: Option<f64>,
    /// RMS of the smoothed P1 minus the first run's, t* ∈ [2, 7].
    pub p1_rms_vs_first_run: Option<f64>,
    /// H1 arrival.
    pub h1_arrival_s: H1Arrival,
    /// The shift of Zhou et al.'s time axis that aligns the H1 arrivals [s].
    pub h1_t0_aligned_s: Option<f64>,
    /// The fixed shift of Zhou et al.'s time axis [s].
    pub h1_t0_fixed_s: f64,
    /// How noisy the pressure is (wall sensors and field).
    pub pressure_noise: noise::PressureNoise,
}

/// The Koshizuka-Oka metrics of one run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct KoMetrics {
    /// RMS of Z = x/a against the experiment at its times.
    pub front_rms_z_vs_experiment: Option<f64>,
    /// Experiment points compared.
    pub front_experiment_points: usize,
    /// RMS of Z against Koshizuka & Oka's MPS.
    pub front_rms_z_vs_ko_mps: Option<f64>,
    /// MPS points compared.
    pub front_ko_mps_points: usize,
}

fn dam_break(runs: &[Run], out: &Path, report: &mut Report) -> Vec<DamBreakMetrics> {
    let exp = Experiment::new();
    let mut m: Vec<DamBreakRun> = runs
        .iter()
        .map(|r| dam_break_metrics(r, &exp, &mut report.notes))
        .collect();
    // The smoothed P1 of each run against the first run's (e.g. multi against single).
    let smooth_p1 = |r: &Run| {
        r.series("P1")
            .map(|p| moving_average(&p_star(r, &p), SMOOTH_WIDTH))
    };
    if let Some(first) = smooth_p1(&runs[0]) {
        for (r, mr) in runs.iter().zip(m.iter_mut()).skip(1) {
            mr.p1_rms_vs_first =
                smooth_p1(r).and_then(|s| rms_in_window(&s, &first, RMS_WINDOW.0, RMS_WINDOW.1));
        }
    }
    dam_break_front(runs, out, report);
    dam_break_pressure(runs, out, report, "P1");
    dam_break_pressure(runs, out, report, "P2");
    dam_break_h1(runs, &m, out, report);
    noise_convergence(runs, &m, out, report);
    for target in SNAPSHOT_T_STAR {
        snapshot(&runs[0], target, out, report);
    }
    report.table = dam_break_table(runs, &m, &exp);
    m.iter()
        .map(|m| DamBreakMetrics {
            front_at_wall_t_star: m.front_at_wall,
            p1_rise_t_star: pair(m.p1_rise, exp.p1_rise),
            p1_plateau_mean: pair(m.p1_plateau, exp.p1_plateau),
            p1_second_peak_t_star: pair(m.p1_peak, exp.p1_peak),
            p1_rms_error: m.p1_rms,
            p1_rms_vs_first_run: m.p1_rms_vs_first,
            h1_arrival_s: H1Arrival {
                simulation: m.h1_arrival,
                experiment_raw: exp.h1_arrival_raw,
            },
            h1_t0_aligned_s: m.h1_t0,
            h1_t0_fixed_s: refdata::ZHOU_T0_FIXED,
            pressure_noise: m.noise.clone(),
        })
        .collect()
}

/// The noise figures against H/d (issue 14: does the pressure converge?):
/// each wall sensor's raw scatter and the field noise at each snapshot time,
/// one line over the single-resolution runs in order of H/d, and the
/// multi-resolution runs as markers at their finest H/d. Drawn only when the
/// runs have at least two H/d.
fn noise_convergence(runs: &[Run], m: &[DamBreakRun], out: &Path, report: &mut Report) {
    let mut distinct: Vec<f64> = runs.iter().map(Run::finest_hd).collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup_by(|a, b| (*a - *b).abs() < 1e-6 * b.abs());
    if distinct.len() < 2 {
        return;
    }
    // Each run's figures by label; the labels in the order first met.
    let figures: Vec<Vec<(String, f64)>> = m.iter().map(noise_figures).collect();
    let mut labels: Vec<&String> = Vec::new();
    for (label, _) in figures.iter().flatten() {
        if !labels.contains(&label) {
            labels.push(label);
        }
    }
    let mut series = Vec::new();
    for label in labels {
        let points = |want_multi: bool| {
            let mut p: Vec<(f64, f64)> = runs
                .iter()
                .zip(&figures)
                .filter(|(r, _)| r.is_multi_resolution() == want_multi)
                .filter_map(|(r, f)| {
                    f.iter()
                        .find(|(l, _)| l == label)
                        .map(|(_, v)| (r.finest_hd(), *v))
                })
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            p
        };
        let single = points(false);
        if !single.is_empty() {
            series.push(line(label.clone(), single));
        }
        let several = points(true);
        if !several.is_empty() {
            series.push(markers(format!("{label}, multi-resolution"), several));
        }
    }
    if series.is_empty() {
        report.notes.push(
            "noise_convergence.png skipped: no run covers the noise windows (t* 3-5.5, the snapshot frames)"
                .into(),
        );
        return;
    }
    write_plot(
        report,
        out.join("noise_convergence.png"),
        &Layout {
            title: "Pressure noise against resolution (multi-resolution at the finest H/d)",
            x_label: "H/d (finest)",
            y_label: "p / (ρ g H)",
            legend: LegendCorner::UpperLeft,
        },
        &series,
    )
}

/// A run's noise figures that [`noise_convergence`] draws, by legend label:
/// each wall sensor's raw scatter, the field noise at each snapshot time.
fn noise_figures(m: &DamBreakRun) -> Vec<(String, f64)> {
    let sensors = m.noise.sensors.iter().filter_map(|s| {
        s.raw_scatter
            .map(|v| (format!("{} raw scatter, t* 3-5.5", s.probe), v))
    });
    let field = m.noise.field.iter().filter_map(|f| {
        // The frame nearest a snapshot time, labelled with that time.
        let target = SNAPSHOT_T_STAR
            .iter()
            .min_by(|a, b| (*a - f.t_star).abs().total_cmp(&(*b - f.t_star).abs()))?;
        f.rms.map(|v| (format!("field noise RMS, t* {target}"), v))
    });
    sensors.chain(field).collect()
}

/// Reference fronts (T, Z) rescaled to the run's (t*, x/H) with a = its
/// column width, up to [`REFERENCE_CLIP`] tank widths.
fn rescaled_front(run: &Run, data: refdata::Embedded) -> Vec<(f64, f64)> {
    let (a, h) = (run.a(), run.h());
    let t_star_per_t = (a / (2.0 * h)).sqrt(); // t* = T · √(a / 2H)
    refdata::load(data)
        .rows
        .iter()
        .filter(|(_, z)| z * a <= REFERENCE_CLIP * run.tank_width)
        .map(|&(t, z)| (t * t_star_per_t, z * a / h))
        .collect()
}

fn dam_break_front(runs: &[Run], out: &Path, report: &mut Report) {
    let mut series: Vec<Series> = runs
        .iter()
        .filter_map(|r| {
            let (ts, h) = (r.t_star_per_s(), r.h());
            r.series("front_x")
                .map(|f| line(r.label.clone(), map(&f, |t, x| (t * ts, x / h))))
        })
        .collect();
    if series.is_empty() {
        report
            .notes
            .push("front.png skipped: no run has a `front_x` column".into());
        return;
    }
    let p = &runs[0];
    let refs = [
        (refdata::KO_EXP_FRONT, "Koshizuka & Oka 1996 exp."),
        (refdata::MM_LARGE, "Martin & Moyce 1952, a = 2.25 in"),
        (refdata::MM_SMALL, "Martin & Moyce 1952, a = 1.125 in"),
    ];
    for (data, name) in refs {
        series.push(markers(
            format!("{name} (height 2a, rescaled)"),
            rescaled_front(p, data),
        ));
    }
    let wall = p.tank_width / p.h();
    let wall_line = horizontal(format!("right wall, x/H = {wall:.3}"), wall, &series);
    series.push(wall_line);
    write_plot(
        report,
        out.join("front.png"),
        &Layout {
            title: "Surge front; references: columns of height 2a, rescaled (indicative)",
            x_label: "t √(g/H)",
            y_label: "front x / H",
            legend: LegendCorner::LowerRight,
        },
        &series,
    )
}

fn dam_break_pressure(runs: &[Run], out: &Path, report: &mut Report, probe: &str) {
    let clip = |s: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        s.into_iter()
            .filter(|(t, _)| *t <= PRESSURE_T_STAR_MAX)
            .collect()
    };
    let mut series: Vec<Series> = Vec::new();
    for r in runs {
        // A missing P1 was noted with the metrics.
        let signal = if probe == "P1" {
            r.series(probe)
        } else {
            r.series_or_note(probe, &format!("no {probe} curve"), &mut report.notes)
        };
        if let Some(s) = signal {
            series.push(line(r.label.clone(), clip(p_star(r, &s))));
        }
    }
    if series.is_empty() {
        report.notes.push(format!(
            "{}.png skipped: no run has a `{probe}` column",
            probe.to_lowercase()
        ));
        return;
    }
    let p = &runs[0];
    let (title, data) = if probe == "P1" {
        if runs.len() == 1 {
            let smooth = moving_average(&series[0].points, SMOOTH_WIDTH);
            series.push(line(
                format!("moving average over {SMOOTH_WIDTH} in t*"),
                smooth,
            ));
        }
        (
            "P1 (right wall, y = 0.160 m): pressure against time",
            refdata::BUCHNER_P1,
        )
    } else {
        (
            "P2 (right wall, y = 0.584 m): pressure against time",
            refdata::BUCHNER_P2,
        )
    };
    series.push(markers("Buchner 2002 experiment", refdata::load(data).rows));
    if probe == "P1" {
        let (ts, ps) = (p.t_star_per_s(), p.p_scale());
        let t0 = refdata::ZHOU_T0_FIXED;
        let zhou = refdata::load(refdata::ZHOU_P1)
            .rows
            .into_iter()
            .filter(|(t, _)| *t >= refdata::ZHOU_P1_NOISE_BEFORE)
            .map(|(t, pa)| ((t - t0) * ts, pa / ps))
            .collect();
        series.push(markers(
            format!("Zhou et al. 1999 raw record, t0 = {t0} s"),
            clip(zhou),
        ));
    }
    write_plot(
        report,
        out.join(format!("{}.png", probe.to_lowercase())),
        &Layout {
            title,
            x_label: "t √(g/H)",
            y_label: "p / (ρ g H)",
            legend: LegendCorner::UpperLeft,
        },
        &series,
    )
}

fn dam_break_h1(runs: &[Run], m: &[DamBreakRun], out: &Path, report: &mut Report) {
    let mut series: Vec<Series> = runs
        .iter()
        .filter_map(|r| r.series("H1").map(|s| line(r.label.clone(), s)))
        .collect();
    if series.is_empty() {
        report
            .notes
            .push("h1.png skipped: no run has an `H1` column".into());
        return;
    }
    let t_end = runs.iter().map(Run::t_end).fold(0.0, f64::max);
    let zhou = refdata::load(refdata::ZHOU_H1).rows;
    let shifted = |t0: f64| -> Vec<(f64, f64)> {
        zhou.iter()
            .map(|&(t, h)| (t - t0, h))
            .filter(|(t, _)| *t >= 0.0 && *t <= t_end)
            .collect()
    };
    // The aligned shift of the first run that has one.
    match runs
        .iter()
        .zip(m)
        .find_map(|(r, m)| m.h1_t0.map(|t0| (r, t0)))
    {
        Some((r, t0)) => {
            let whose = if runs.len() > 1 {
                format!(", aligned with {}", r.label)
            } else {
                String::new()
            };
            series.push(markers(
                format!(
                    "Zhou et al. 1999, t0 = {t0:.3} s (first h > {H1_ARRIVAL} m aligned{whose})"
                ),
                shifted(t0),
            ));
        }
        None => report.notes.push(format!(
            "h1.png: no aligned Zhou et al. curve: no run's H1 reaches {H1_ARRIVAL} m"
        )),
    }
    let t0 = refdata::ZHOU_T0_FIXED;
    series.push(markers(
        format!("Zhou et al. 1999, t0 = {t0} s (fixed)"),
        shifted(t0),
    ));
    write_plot(
        report,
        out.join("h1.png"),
        &Layout {
            title: "H1 (x = 2.725 m): water height; experiment time = raw time − t0",
            x_label: "t [s]",
            y_label: "h [m]",
            legend: LegendCorner::UpperLeft,
        },
        &series,
    )
}

/// The index of the frame whose time (t*) is nearest `target`, provided
/// the run got there: the last frame is at least `target` less half the
/// median frame interval. `None` otherwise (or with no frames).
fn pick_frame(times: &[f64], target: f64) -> Option<usize> {
    let last = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut gaps: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    gaps.sort_by(f64::total_cmp);
    let half_gap = gaps.get(gaps.len() / 2).map_or(0.0, |g| 0.5 * g);
    // (Also false for no frames, where `last` is −∞.)
    let reached = last >= target - half_gap - 1e-9;
    if !reached {
        return None;
    }
    times
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - target).abs().total_cmp(&(b.1 - target).abs()))
        .map(|(i, _)| i)
}

/// `snapshot_t<target>.png`: the p* field of the frame nearest t* = target,
/// fluid coloured on [0, 1], wall and dummy particles grey.
fn snapshot(run: &Run, target: f64, out: &Path, report: &mut Report) {
    let name = format!("snapshot_t{target:.2}.png");
    let (t, t_star, vtu_path, data) = match frame_near(run, target) {
        Ok(f) => f,
        Err(why) => {
            report.notes.push(format!("{name} skipped: {why}"));
            return;
        }
    };
    let n = data.positions.len();
    let scalars = |array: &str| {
        data.array(array)
            .and_then(|a| a.to_scalars())
            .filter(|v| v.len() == n)
    };
    let Some(pressure) = scalars("pressure") else {
        report.notes.push(format!(
            "{name} skipped: {}: no scalar `pressure` array",
            vtu_path.display()
        ));
        return;
    };
    let kind = scalars("kind").unwrap_or_else(|| vec![0.0; n]);
    let spacing = scalars("spacing");
    let ps = run.p_scale();
    let (mut pos, mut val, mut grey, mut sizes) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (i, ((q, p), k)) in data.positions.iter().zip(&pressure).zip(&kind).enumerate() {
        if *k == 0.0 {
            pos.push(*q);
            val.push(p / ps);
            if let Some(s) = &spacing {
                sizes.push(s[i]);
            }
        } else {
            grey.push(*q);
        }
    }
    let path = out.join(name);
    let title = format!(
        "p/(ρgH) at t√(g/H) = {:.3} (t = {t:.3} s), {}",
        t_star, run.label
    );
    report.figures.push(Figure::Field(FieldFigure {
        path,
        title,
        positions: pos,
        values: val,
        grey,
        sizes: spacing.is_some().then_some(sizes),
        value_label: "p / (ρ g H)".into(),
        range: Some((0.0, 1.0)),
    }));
}

fn dam_break_table(runs: &[Run], m: &[DamBreakRun], exp: &Experiment) -> String {
    let row = |name: &str, f: &dyn Fn(&DamBreakRun) -> Option<f64>, e: Option<Option<f64>>| {
        let mut cells = vec![name.to_string()];
        cells.extend(m.iter().map(|m| fmt(f(m))));
        cells.push(e.map_or(String::new(), fmt));
        cells
    };
    let rows = vec![
        row(
            "front reaches right wall, t*",
            &|m| m.front_at_wall,
            Some(None),
        ),
        row("P1 first >= 0.1, t*", &|m| m.p1_rise, Some(exp.p1_rise)),
        row(
            "P1 mean p*, t* in [3, 5.5]",
            &|m| m.p1_plateau,
            Some(exp.p1_plateau),
        ),
        row(
            "P1 second peak (smoothed), t* in [5, 7]",
            &|m| m.p1_peak,
            Some(exp.p1_peak),
        ),
        row("P1 RMS smoothed - exp., t* in [2, 7]", &|m| m.p1_rms, None),
        row(
            "P1 RMS smoothed - run [1], t* in [2, 7]",
            &|m| m.p1_rms_vs_first,
            None,
        ),
        row(
            "H1 first >= 0.02 m, t [s] (exp.: raw axis)",
            &|m| m.h1_arrival,
            Some(exp.h1_arrival_raw),
        ),
        row("H1 t0 aligned [s]", &|m| m.h1_t0, None),
        row("H1 t0 fixed [s]", &|_| Some(refdata::ZHOU_T0_FIXED), None),
    ];
    let mut rows = rows;
    rows.extend(noise_rows(m));
    table(runs, rows)
}

/// The pressure-noise rows: per wall sensor, then the field at each snapshot.
fn noise_rows(m: &[DamBreakRun]) -> Vec<Vec<String>> {
    let sensors: Vec<String> = m
        .iter()
        .flat_map(|m| m.noise.sensors.iter().map(|s| s.probe.clone()))
        .fold(Vec::new(), |mut v, p| {
            if !v.contains(&p) {
                v.push(p);
            }
            v
        });
    type Figure = fn(&noise::SensorNoise) -> Option<f64>;
    let figures: [(&str, Figure); 4] = [
        ("raw scatter (sd about 0.1 t* mean), t* in [3, 5.5]", |s| {
            s.raw_scatter
        }),
        ("share of negative samples after 0.1", |s| s.negative_share),
        ("impact peak p* (smoothed), t* in [2.3, 3.2]", |s| {
            s.impact_peak
        }),
        ("impact peak t*", |s| s.impact_peak_t_star),
    ];
    let mut rows = Vec::new();
    for probe in &sensors {
        for (what, f) in figures {
            let mut cells = vec![format!("{probe} {what}")];
            cells.extend(m.iter().map(|m| {
                fmt(m
                    .noise
                    .sensors
                    .iter()
                    .find(|s| &s.probe == probe)
                    .and_then(f))
            }));
            cells.push(String::new());
            rows.push(cells);
        }
    }
    for target in SNAPSHOT_T_STAR {
        let mut cells = vec![format!("field noise RMS p*, t* ~ {target}")];
        cells.extend(m.iter().map(|m| {
            fmt(m
                .noise
                .field
                .iter()
                .find(|f| (f.t_star - target).abs() < 0.5)
                .and_then(|f| f.rms))
        }));
        cells.push(String::new());
        rows.push(cells);
    }
    rows
}

// ---------------------------------------------------------------------------
// Koshizuka & Oka 1996
// ---------------------------------------------------------------------------

/// The Koshizuka-Oka measurements of one run.
#[derive(Debug, Clone, Default)]
struct KoRun {
    rms_exp: Option<f64>,
    n_exp: usize,
    rms_mps: Option<f64>,
    n_mps: usize,
}

fn koshizuka_oka(runs: &[Run], out: &Path, report: &mut Report) -> Vec<KoMetrics> {
    let exp = refdata::load(refdata::KO_EXP_FRONT).rows;
    let mps = refdata::load(refdata::KO_MPS_FRONT).rows;
    let mut series = Vec::new();
    let mut ms = Vec::new();
    for r in runs {
        let mut m = KoRun::default();
        if let Some(f) = r.series_or_note("front_x", "no front curve or metrics", &mut report.notes)
        {
            let a = r.a();
            let per_s = (2.0 * r.g / a).sqrt();
            let tz = map(&f, |t, x| (t * per_s, x / a));
            (m.rms_exp, m.n_exp) = rms_at_reference(&tz, &exp);
            (m.rms_mps, m.n_mps) = rms_at_reference(&tz, &mps);
            series.push(line(r.label.clone(), tz));
        }
        ms.push(m);
    }
    if series.is_empty() {
        report
            .notes
            .push("front.png skipped: no run has a `front_x` column".into());
    } else {
        let p = &runs[0];
        let wall = p.tank_width / p.a();
        let clip = |rows: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
            rows.into_iter()
                .filter(|(_, z)| *z <= REFERENCE_CLIP * wall)
                .collect()
        };
        series.push(markers("Koshizuka & Oka 1996 experiment", clip(exp)));
        series.push(line("Koshizuka & Oka 1996 MPS", clip(mps)));
        series.push(markers(
            "Martin & Moyce 1952, a = 2.25 in",
            clip(refdata::load(refdata::MM_LARGE).rows),
        ));
        series.push(markers(
            "Martin & Moyce 1952, a = 1.125 in",
            clip(refdata::load(refdata::MM_SMALL).rows),
        ));
        let wall_line = horizontal(format!("right wall, Z = {wall:.3}"), wall, &series);
        series.push(wall_line);
        write_plot(
            report,
            out.join("front.png"),
            &Layout {
                title: "Surge front of a column a wide and 2a high",
                x_label: "T = t √(2g/a)",
                y_label: "Z = front x / a",
                legend: LegendCorner::LowerRight,
            },
            &series,
        );
    }
    let rows = vec![
        ko_row("front RMS Z - K&O exp.", &ms, |m| fmt(m.rms_exp)),
        ko_row("K&O exp. points compared", &ms, |m| m.n_exp.to_string()),
        ko_row("front RMS Z - K&O MPS", &ms, |m| fmt(m.rms_mps)),
        ko_row("K&O MPS points compared", &ms, |m| m.n_mps.to_string()),
    ];
    report.table = table(runs, rows);
    ms.iter()
        .map(|m| KoMetrics {
            front_rms_z_vs_experiment: m.rms_exp,
            front_experiment_points: m.n_exp,
            front_rms_z_vs_ko_mps: m.rms_mps,
            front_ko_mps_points: m.n_mps,
        })
        .collect()
}

fn ko_row(name: &str, ms: &[KoRun], f: impl Fn(&KoRun) -> String) -> Vec<String> {
    let mut cells = vec![name.to_string()];
    cells.extend(ms.iter().map(f));
    cells.push(String::new());
    cells
}

// ---------------------------------------------------------------------------
// The printed table
// ---------------------------------------------------------------------------

/// A value with four significant decimals, or "n/a".
fn fmt(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.4}"),
        _ => "n/a".into(),
    }
}

/// Aligned columns: the metric, one column per run (`[1]`, `[2]`, …, keyed
/// above the table) and `experiment` (empty cells where none applies).
fn table(runs: &[Run], rows: Vec<Vec<String>>) -> String {
    let mut out = String::new();
    for (i, r) in runs.iter().enumerate() {
        let dir = format!("({})", r.dir.display());
        if r.label.ends_with(&dir) {
            out += &format!("[{}] {}\n", i + 1, r.label);
        } else {
            out += &format!("[{}] {} {dir}\n", i + 1, r.label);
        }
    }
    let mut header = vec!["metric".to_string()];
    header.extend((1..=runs.len()).map(|i| format!("[{i}]")));
    header.push("experiment".into());
    let has_exp = rows.iter().any(|r| r.last().is_some_and(|c| !c.is_empty()));
    let all: Vec<Vec<String>> = std::iter::once(header)
        .chain(rows)
        .map(|mut r| {
            if !has_exp {
                r.pop();
            }
            r
        })
        .collect();
    let ncols = all[0].len();
    let widths: Vec<usize> = (0..ncols)
        .map(|c| all.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    for r in &all {
        let mut line = String::new();
        for (c, cell) in r.iter().enumerate() {
            let pad = widths[c] - cell.chars().count();
            if c == 0 {
                line += &format!("{cell}{}", " ".repeat(pad));
            } else {
                line += &format!("  {}{cell}", " ".repeat(pad));
            }
        }
        out += line.trim_end();
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validation::figure::SeriesStyle;
    use mrmps::io::{write_vtu, ArrayData, PointArray};

    fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("mrmps-validate-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create temp dir");
        dir
    }

    fn clean_up(dir: &Path) {
        if std::env::var_os("MRMPS_KEEP_TEST_PLOTS").is_none() {
            let _ = fs::remove_dir_all(dir);
        }
    }

    /// The report holds a figure to be drawn at `path`, with something in it.
    fn assert_figure(report: &Report, path: &Path) {
        let figure = report
            .figures
            .iter()
            .find(|f| f.path() == path)
            .unwrap_or_else(|| panic!("{}: no such figure", path.display()));
        let points = match figure {
            Figure::Line(l) => l.series.iter().map(|s| s.points.len()).sum(),
            Figure::Field(f) => f.positions.len(),
        };
        assert!(points > 0, "{}: an empty figure", path.display());
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// A case.toml as `mrmps run` writes it (with keys validate ignores).
    fn case_toml(name: &str, tank: f64, spacing: f64, column: [f64; 2]) -> String {
        format!(
            "name = \"{name}\"\ndescription = \"synthetic\"\n\n[geometry]\n\
             tank_width = {tank}\ntank_height = 1.0\nspacing = {spacing}\n\n\
             [[geometry.fluid]]\norigin = [0.0, 0.0]\nsize = [{}, {}]\n\n\
             [physics]\ndensity = 1000.0\nviscosity = 1e-6\ngravity = [0.0, -9.81]\n\n\
             [time]\nend = 2.0\n",
            column[0], column[1]
        )
    }

    fn write_timeseries(dir: &Path, header: &str, rows: &[Vec<f64>]) {
        let mut text = format!("{header}\n");
        for r in rows {
            let cells: Vec<String> = r.iter().map(|v| v.to_string()).collect();
            text += &(cells.join(",") + "\n");
        }
        fs::write(dir.join("timeseries.csv"), text).expect("timeseries");
    }

    const G: f64 = 9.81;

    /// A synthetic dam break with known metrics, sampled every 0.02 in t*
    /// up to t* = 8 (H = 0.6 m, a = 1.2 m, spacing 0.01 m):
    /// - front_x / H = 2 + t*, capped at the wall: reaches 3.22 − 0.015 m
    ///   at t* = 3.205 / 0.6 − 2;
    /// - P1* NaN before t* = 1, 0 to 2.4, a ramp of slope 1 (0.1 at
    ///   t* = 2.5), 0.5 from 2.9, a triangle peak 0.9 at t* = 6.0 on
    ///   [5.6, 6.4], 0.5 after: mean 0.5 on [3, 5.5], smoothed peak at 6.0;
    /// - H1 = 0 to t = 0.5 s, then 0.1 (t − 0.5): 0.02 m at t = 0.7 s.
    fn dam_break_rows() -> Vec<Vec<f64>> {
        let (h, ts) = (0.6, (G / 0.6f64).sqrt());
        let p_scale = 1000.0 * G * h;
        (0..=400)
            .map(|k| {
                let s = k as f64 * 0.02;
                let t = s / ts;
                let front = (h * (2.0 + s)).min(3.22);
                let p1 = if s < 1.0 {
                    f64::NAN
                } else if s < 2.4 {
                    0.0
                } else if s < 2.9 {
                    s - 2.4
                } else if (5.6..=6.4).contains(&s) {
                    0.9 - (s - 6.0).abs()
                } else {
                    0.5
                };
                let h1 = (0.1 * (t - 0.5)).max(0.0);
                vec![
                    t,
                    1e-4,
                    1.0,
                    p1 * p_scale,
                    0.5 * p1 * p_scale,
                    h1,
                    h1,
                    front,
                ]
            })
            .collect()
    }

    #[test]
    fn detects_case_kinds() {
        assert_eq!(detect_kind(3.22, 1.2, 0.6), Some(Kind::DamBreak));
        assert_eq!(detect_kind(3.23, 1.2, 0.601), Some(Kind::DamBreak));
        assert_eq!(detect_kind(0.4, 0.1, 0.2), Some(Kind::Ko));
        assert_eq!(detect_kind(1.0, 0.25, 0.5), Some(Kind::Ko));
        assert_eq!(detect_kind(1.0, 1.0, 1.0), Some(Kind::Hydrostatic));
        assert_eq!(detect_kind(2.0, 1.0, 1.0), None);
        assert_eq!(detect_kind(3.22, 1.2, 0.5), None);
        assert_eq!(detect_kind(3.0, 0.0, 0.5), None);
    }

    #[test]
    fn experiment_metrics_match_the_documented_values() {
        let e = Experiment::new();
        let rise = e.p1_rise.expect("rise");
        assert!(close(rise, 2.47, 0.03), "{rise}");
        let peak = e.p1_peak.expect("peak");
        assert!(close(peak, 5.8, 0.1), "{peak}");
        let plateau = e.p1_plateau.expect("plateau");
        assert!(plateau > 0.2 && plateau < 0.7, "{plateau}");
        let arrival = e.h1_arrival_raw.expect("arrival");
        assert!(arrival > 3.85 && arrival < 3.91, "{arrival}");
    }

    #[test]
    fn picks_the_nearest_frame_the_run_reached() {
        let times = [0.0, 0.4, 0.8, 1.2, 1.6];
        assert_eq!(pick_frame(&times, 1.35), Some(3));
        assert_eq!(pick_frame(&times, 1.45), Some(4));
        assert_eq!(pick_frame(&times, 1.5), Some(4));
        assert_eq!(pick_frame(&times, 1.8), Some(4), "within half an interval");
        assert_eq!(pick_frame(&times, 1.85), None);
        assert_eq!(pick_frame(&[], 1.0), None);
        assert_eq!(pick_frame(&[2.0], 1.0), Some(0));
    }

    #[test]
    fn dam_break_end_to_end() {
        let dir = temp_dir("dam-break");
        fs::write(
            dir.join("case.toml"),
            case_toml("dam_break_test", 3.22, 0.01, [1.2, 0.6]),
        )
        .expect("case");
        write_timeseries(
            &dir,
            "t,dt,kinetic_energy,P1,P2,H1,H2,front_x",
            &dam_break_rows(),
        );
        let report = validate(&Options {
            dir: dir.clone(),
            compare: vec![],
            kind: None,
        })
        .expect("validate");
        let out = dir.join("validation");
        for f in ["front.png", "p1.png", "p2.png", "h1.png"] {
            assert_figure(&report, &out.join(f));
            assert!(
                report.figure_paths().contains(&out.join(f)),
                "{f} not listed"
            );
        }
        assert!(!out.join("snapshot_t1.45.png").exists());
        assert!(
            report
                .notes
                .iter()
                .any(|n| n.starts_with("snapshot_t1.45.png skipped") && n.contains("frames.pvd")),
            "{:?}",
            report.notes
        );
        let text = fs::read_to_string(out.join("metrics.json")).expect("metrics.json");
        let v: serde_json::Value = serde_json::from_str(&text).expect("json");
        // (serde_json may round the last digit: compare the structure.)
        assert_eq!(
            v["runs"][0]["label"],
            report.metrics_value()["runs"][0]["label"]
        );
        assert_eq!(v["kind"], "dam-break");
        let run = &v["runs"][0];
        assert_eq!(run["case"], "dam_break_test");
        assert!(close(run["h_over_d"].as_f64().unwrap(), 60.0, 1e-9));
        let m = &run["metrics"];
        let get = |k: &str| m[k].as_f64().unwrap_or_else(|| panic!("{k}: {}", m[k]));
        let sim = |k: &str| m[k]["simulation"].as_f64().unwrap_or_else(|| panic!("{k}"));
        let exp = |k: &str| m[k]["experiment"].as_f64().unwrap_or_else(|| panic!("{k}"));
        assert!(close(get("front_at_wall_t_star"), 3.205 / 0.6 - 2.0, 1e-9));
        assert!(close(sim("p1_rise_t_star"), 2.5, 1e-9));
        assert!(close(sim("p1_plateau_mean"), 0.5, 1e-9));
        assert!(close(sim("p1_second_peak_t_star"), 6.0, 1e-9));
        assert!(close(exp("p1_rise_t_star"), 2.47, 0.03));
        assert!(close(exp("p1_second_peak_t_star"), 5.8, 0.1));
        let rms = get("p1_rms_error");
        assert!(rms > 0.0 && rms < 0.5, "{rms}");
        assert!(close(
            m["h1_arrival_s"]["simulation"].as_f64().unwrap(),
            0.7,
            1e-9
        ));
        let arrival = m["h1_arrival_s"]["experiment_raw"].as_f64().unwrap();
        assert!(close(get("h1_t0_aligned_s"), arrival - 0.7, 1e-9));
        assert_eq!(get("h1_t0_fixed_s"), 3.43);
        assert!(
            report.table.contains("P1 first >= 0.1, t*"),
            "{}",
            report.table
        );
        assert!(report.table.contains("2.5000"), "{}", report.table);
        clean_up(&dir);
    }

    #[test]
    fn short_run_gives_nulls_and_compare_overlays() {
        let dir = temp_dir("short");
        let (a, b) = (dir.join("coarse"), dir.join("fine"));
        for (d, spacing) in [(&a, 0.02), (&b, 0.01)] {
            fs::create_dir_all(d).expect("dir");
            fs::write(
                d.join("case.toml"),
                case_toml("db", 3.22, spacing, [1.2, 0.6]),
            )
            .expect("case");
        }
        // The coarse run stops at t* = 4 and has no H1, H2 or P2.
        let rows: Vec<Vec<f64>> = dam_break_rows()
            .into_iter()
            .filter(|r| r[0] * (G / 0.6f64).sqrt() <= 4.0)
            .map(|r| vec![r[0], r[1], r[2], r[3], r[7]])
            .collect();
        write_timeseries(&a, "t,dt,kinetic_energy,P1,front_x", &rows);
        write_timeseries(
            &b,
            "t,dt,kinetic_energy,P1,P2,H1,H2,front_x",
            &dam_break_rows(),
        );
        // Two frames of the coarse run, at t* ≈ 1.4 and 1.5.
        fs::create_dir_all(a.join("frames")).expect("frames");
        let ts = (G / 0.6f64).sqrt();
        let mut pvd = PvdSeries::new(&a.join("frames.pvd"));
        for (i, s) in [1.4, 1.5].iter().enumerate() {
            let pos: Vec<[f64; 2]> = (0..400)
                .map(|k| [0.01 + 0.02 * (k % 20) as f64, 0.01 + 0.02 * (k / 20) as f64])
                .chain((0..20).map(|k| [0.02 * k as f64, -0.01]))
                .collect();
            let p: Vec<f64> = pos.iter().map(|q| 1000.0 * G * (0.4 - q[1])).collect();
            let kind: Vec<u8> = (0..pos.len()).map(|k| u8::from(k >= 400)).collect();
            let file = format!("frames/frame_{i:05}.vtu");
            let arrays = [
                PointArray {
                    name: "pressure",
                    data: ArrayData::F64(&p),
                },
                PointArray {
                    name: "kind",
                    data: ArrayData::U8(&kind),
                },
            ];
            write_vtu(&a.join(&file), &pos, &arrays).expect("vtu");
            pvd.push(s / ts, &file).expect("pvd");
        }
        let report = validate(&Options {
            dir: a.clone(),
            compare: vec![b.clone()],
            kind: Some(Kind::DamBreak),
        })
        .expect("validate");
        let out = a.join("validation");
        for f in [
            "front.png",
            "p1.png",
            "p2.png",
            "h1.png",
            "snapshot_t1.45.png",
        ] {
            assert_figure(&report, &out.join(f));
        }
        assert!(!out.join("snapshot_t5.70.png").exists());
        let notes = report.notes.join("\n");
        assert!(notes.contains("snapshot_t5.70.png skipped"), "{notes}");
        assert!(notes.contains("no column `H1`"), "{notes}");
        let v: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("metrics.json")).expect("read"))
                .expect("json");
        let runs = v["runs"].as_array().expect("array");
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0]["dir"], a.display().to_string());
        assert_eq!(runs[1]["dir"], b.display().to_string());
        assert_eq!(runs[0]["label"], "db, H/d = 30");
        assert_eq!(runs[1]["label"], "db, H/d = 60");
        let m0 = &runs[0]["metrics"];
        assert!(close(
            m0["p1_rise_t_star"]["simulation"].as_f64().unwrap(),
            2.5,
            1e-9
        ));
        assert!(m0["p1_plateau_mean"]["simulation"].is_null());
        assert!(m0["p1_second_peak_t_star"]["simulation"].is_null());
        assert!(m0["p1_rms_error"].is_null());
        assert!(m0["h1_t0_aligned_s"].is_null());
        assert!(m0["p1_plateau_mean"]["experiment"].is_number());
        let m1 = &runs[1]["metrics"];
        assert!(close(
            m1["p1_plateau_mean"]["simulation"].as_f64().unwrap(),
            0.5,
            1e-9
        ));
        assert!(report.table.contains("n/a"), "{}", report.table);
        assert!(
            report.table.contains("[2] db, H/d = 60"),
            "{}",
            report.table
        );
        clean_up(&dir);
    }

    #[test]
    fn noise_convergence_plots_each_figure_against_hd() {
        let dir = temp_dir("convergence");
        let probe = "\n[[probes]]\nkind = \"wall_pressure\"\nname = \"P1\"\n";
        // Three single-resolution runs and one with two sizes, each with
        // P1 noise of a different size on t* 3-5.5 (+a, −a, +a, ... at
        // every sample); H/d 120 has the least.
        let runs = [
            ("hd30", 0.02, None, 0.10),
            ("hd120", 0.005, None, 0.02),
            ("hd60", 0.01, None, 0.05),
            ("multi", 0.01, Some(0.005), 0.08),
        ];
        let mut dirs = Vec::new();
        for (name, spacing, zone, a) in runs {
            let d = dir.join(name);
            fs::create_dir_all(&d).expect("dir");
            let mut case = case_toml("db", 3.22, spacing, [1.2, 0.6]) + probe;
            if let Some(z) = zone {
                case += &format!(
                    "\n[[geometry.zones]]\norigin = [0.4, 0.0]\nsize = [0.8, 0.3]\nspacing = {z}\n"
                );
            }
            fs::write(d.join("case.toml"), case).expect("case");
            let ts = (G / 0.6f64).sqrt();
            let rows: Vec<Vec<f64>> = dam_break_rows()
                .into_iter()
                .enumerate()
                .map(|(k, mut r)| {
                    let s = r[0] * ts;
                    if (2.95..5.55).contains(&s) {
                        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                        r[3] += sign * a * 1000.0 * G * 0.6;
                    }
                    r
                })
                .collect();
            write_timeseries(&d, "t,dt,kinetic_energy,P1,P2,H1,H2,front_x", &rows);
            dirs.push(d);
        }
        let report = validate(&Options {
            dir: dirs[0].clone(),
            compare: dirs[1..].to_vec(),
            kind: Some(Kind::DamBreak),
        })
        .expect("validate");
        let path = dirs[0].join("validation/noise_convergence.png");
        assert_figure(&report, &path);
        let Some(Figure::Line(fig)) = report.figures.iter().find(|f| f.path() == path) else {
            panic!("no line figure at {}", path.display());
        };
        // The scatter each run's metrics report, by H/d.
        let metrics = report.metrics_value();
        let scatter = |i: usize| {
            metrics["runs"][i]["metrics"]["pressure_noise"]["sensors"][0]["raw_scatter"]
                .as_f64()
                .expect("scatter")
        };
        let line = fig
            .series
            .iter()
            .find(|s| s.label == "P1 raw scatter, t* 3-5.5")
            .expect("the single-resolution line");
        assert_eq!(line.style, SeriesStyle::Line);
        assert_eq!(
            line.points,
            vec![(30.0, scatter(0)), (60.0, scatter(2)), (120.0, scatter(1))]
        );
        // Noise of ±a reads as a scatter of 4a/5: the 0.1 t* moving average
        // holds five samples 0.02 t* apart, whose mean is ±a/5.
        assert!(close(scatter(0), 0.08, 1e-6), "{}", scatter(0));
        assert!(close(scatter(2), 0.04, 1e-6), "{}", scatter(2));
        assert!(close(scatter(1), 0.016, 1e-6), "{}", scatter(1));
        let multi = fig
            .series
            .iter()
            .find(|s| s.label == "P1 raw scatter, t* 3-5.5, multi-resolution")
            .expect("the multi-resolution marker");
        assert_eq!(multi.style, SeriesStyle::Markers);
        assert_eq!(multi.points, vec![(120.0, scatter(3))]);
        // One H/d (an ensemble): no figure, and no note about it.
        let one = validate(&Options {
            dir: dirs[0].clone(),
            compare: vec![],
            kind: Some(Kind::DamBreak),
        })
        .expect("validate");
        assert!(!one.figure_paths().contains(&path));
        assert!(!one.notes.iter().any(|n| n.contains("noise_convergence")));
        clean_up(&dir);
    }

    #[test]
    fn koshizuka_oka_end_to_end() {
        let dir = temp_dir("ko");
        let a = 0.1;
        fs::write(
            dir.join("case.toml"),
            case_toml("ko_test", 0.4, 0.005, [a, 2.0 * a]),
        )
        .expect("case");
        // The front follows the experiment exactly (sampled at its times):
        // the RMS difference is zero.
        let per_s = (2.0 * G / a).sqrt();
        let rows: Vec<Vec<f64>> = refdata::load(refdata::KO_EXP_FRONT)
            .rows
            .iter()
            .map(|&(t, z)| vec![t / per_s, 1e-4, 0.0, z * a])
            .collect();
        write_timeseries(&dir, "t,dt,kinetic_energy,front_x", &rows);
        let report = validate(&Options {
            dir: dir.clone(),
            compare: vec![],
            kind: None,
        })
        .expect("validate");
        assert_figure(&report, &dir.join("validation/front.png"));
        let m = &report.metrics_value()["runs"][0]["metrics"];
        assert_eq!(report.metrics_value()["kind"], "ko");
        assert!(
            m["front_rms_z_vs_experiment"].as_f64().unwrap() < 1e-9,
            "{m}"
        );
        assert_eq!(m["front_experiment_points"], 9);
        assert!(m["front_rms_z_vs_ko_mps"].as_f64().unwrap() > 0.0);
        clean_up(&dir);
    }

    #[test]
    fn errors_name_the_file() {
        let dir = temp_dir("errors");
        let opts = Options {
            dir: dir.clone(),
            compare: vec![],
            kind: None,
        };
        let err = validate(&opts).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("case.toml: no such file"), "{err}");
        fs::write(dir.join("case.toml"), "name = 3\n[geometry]\n").expect("case");
        let err = validate(&opts).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(
            err.to_string().contains("case.toml: cannot read the case"),
            "{err}"
        );
        fs::write(
            dir.join("case.toml"),
            case_toml("x", 3.22, 0.01, [1.2, 0.6]),
        )
        .expect("case");
        let err = validate(&opts).unwrap_err();
        assert_eq!(
            err,
            Error::BadInput(format!(
                "{}: no such file",
                dir.join("timeseries.csv").display()
            ))
        );
        fs::write(dir.join("timeseries.csv"), "time,front_x\n0,1\n").expect("ts");
        let err = validate(&opts).unwrap_err();
        assert!(
            err.to_string().contains("timeseries.csv: no column `t`"),
            "{err}"
        );
        fs::write(dir.join("timeseries.csv"), "t,front_x\n0,abc\n").expect("ts");
        let err = validate(&opts).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("timeseries.csv"), "{err}");
        fs::write(dir.join("case.toml"), case_toml("x", 2.0, 0.01, [1.0, 1.0])).expect("case");
        fs::write(dir.join("timeseries.csv"), "t,front_x\n0,1\n").expect("ts");
        let err = validate(&opts).unwrap_err();
        assert!(err.to_string().contains("pass --kind"), "{err}");
        // A still tank without frames: the error names frames.pvd.
        fs::write(dir.join("case.toml"), case_toml("x", 1.0, 0.01, [1.0, 1.0])).expect("case");
        let err = validate(&opts).unwrap_err();
        assert!(err.to_string().contains("frames.pvd"), "{err}");
        clean_up(&dir);
    }
}
