//! `mrmps run`: the time loop with outputs (VTU frames + PVD, timeseries.csv,
//! summary.json) and a progress bar. Every file is written atomically or line by line.

use crate::case::Case;
use indicatif::{ProgressBar, ProgressStyle};
use mrmps::analysis::{hydrostatic_report, HydrostaticReport};
use mrmps::io::csv::CsvWriter;
use mrmps::io::pvd::PvdSeries;
use mrmps::io::vtu::{write_vtu, ArrayData, PointArray};
use mrmps::{Kind, SimError, Simulation};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Particle counts by kind.
#[derive(Debug, Serialize)]
pub struct Counts {
    fluid: usize,
    wall: usize,
    dummy: usize,
}

/// PPE iteration statistics.
#[derive(Debug, Serialize)]
pub struct PpeSummary {
    iterations_mean: f64,
    iterations_max: usize,
}

/// Wall seconds per phase.
#[derive(Debug, Serialize)]
pub struct Phases {
    neighbor_search: f64,
    ppe_assembly: f64,
    ppe_solve: f64,
    other: f64,
}

/// The summary.json contract (README, docs/CASES.md).
#[derive(Debug, Serialize)]
pub struct Summary {
    case: String,
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
    particles: Counts,
    steps: u64,
    simulated_time: f64,
    wall_seconds: f64,
    ppe: PpeSummary,
    phase_seconds: Phases,
    #[serde(skip_serializing_if = "Option::is_none")]
    hydrostatic: Option<HydrostaticReport>,
}

/// How a run ended, for the exit code.
pub enum Outcome {
    /// Reached the end time.
    Completed,
    /// Stopped by an instability or a failed solve.
    Failed(SimError),
}

struct Writers {
    dir: PathBuf,
    csv: CsvWriter,
    pvd: PvdSeries,
    frame: usize,
}

impl Writers {
    fn open(dir: &Path, case: &Case) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("frames"))?;
        let mut columns = vec!["t".to_string(), "dt".into(), "kinetic_energy".into()];
        columns.extend(case.probes.iter().map(|p| p.name().to_string()));
        Ok(Self {
            dir: dir.to_path_buf(),
            csv: CsvWriter::create(&dir.join("timeseries.csv"), &columns)?,
            pvd: PvdSeries::new(&dir.join("frames.pvd")),
            frame: 0,
        })
    }

    fn row(&mut self, sim: &Simulation, case: &Case, dt: f64) -> std::io::Result<()> {
        let mut row = vec![
            sim.time,
            dt,
            sim.particles.kinetic_energy(sim.physics.density),
        ];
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

/// Runs a case into `dir`; returns how it ended. I/O errors are returned as Err.
pub fn run(case: &Case, dir: &Path, quiet: bool) -> Result<Outcome, String> {
    let started = Instant::now();
    let io_err = |e: std::io::Error| format!("{}: {e}", dir.display());
    let mut sim = Simulation::new(
        case.particles(),
        case.physics,
        case.solver,
        case.time,
        case.domain(),
    )
    .map_err(|e| format!("case {}: {e}", case.name))?;
    let mut out = Writers::open(dir, case).map_err(io_err)?;
    // The case as run (overrides and --spacing-scale applied), for reproducibility
    // and for post-processing (`mrmps validate` reads the geometry from it).
    let resolved = toml::to_string(case).map_err(|e| format!("case {}: {e}", case.name))?;
    write_text_atomic(&dir.join("case.toml"), &resolved).map_err(io_err)?;
    out.row(&sim, case, sim.dt).map_err(io_err)?;
    out.frame(&sim).map_err(io_err)?;
    let end = case.time.end;
    let (mut next_row, mut next_frame) = (case.time.output_interval, case.time.frame_interval);
    let (mut iters_sum, mut iters_max) = (0usize, 0usize);
    let bar = progress_bar(end, quiet);
    let mut last_report = Instant::now();
    let mut steps_at_report = 0u64;
    let mut failure = None;
    while sim.time < end - 1e-12 {
        match sim.step() {
            Ok(rep) => {
                iters_sum += rep.ppe.iterations;
                iters_max = iters_max.max(rep.ppe.iterations);
                if sim.time >= next_row - 1e-12 {
                    out.row(&sim, case, rep.dt).map_err(io_err)?;
                    next_row += case.time.output_interval;
                }
                if sim.time >= next_frame - 1e-12 {
                    out.frame(&sim).map_err(io_err)?;
                    next_frame += case.time.frame_interval;
                }
                let since = last_report.elapsed().as_secs_f64();
                if since > 0.5 {
                    let rate = (sim.step_count - steps_at_report) as f64 / since;
                    bar.set_position((sim.time / end * 1000.0) as u64);
                    bar.set_message(format!(
                        "{:.4} / {end} s, dt {:.2e} s, {rate:.1} steps/s, PPE {} it",
                        sim.time, rep.dt, rep.ppe.iterations
                    ));
                    last_report = Instant::now();
                    steps_at_report = sim.step_count;
                }
            }
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    bar.finish_and_clear();
    if failure.is_some() {
        // Keep the last state for inspection.
        out.frame(&sim).map_err(io_err)?;
    }
    let p = &sim.particles;
    let summary = Summary {
        case: case.name.clone(),
        status: if failure.is_some() {
            "failed"
        } else {
            "completed"
        },
        reason: failure.as_ref().map(|e| e.to_string()),
        particles: Counts {
            fluid: p.count(Kind::Fluid),
            wall: p.count(Kind::Wall),
            dummy: p.count(Kind::Dummy),
        },
        steps: sim.step_count,
        simulated_time: sim.time,
        wall_seconds: started.elapsed().as_secs_f64(),
        ppe: PpeSummary {
            iterations_mean: iters_sum as f64 / sim.step_count.max(1) as f64,
            iterations_max: iters_max,
        },
        phase_seconds: Phases {
            neighbor_search: sim.timers.neighbor_search,
            ppe_assembly: sim.timers.ppe_assembly,
            ppe_solve: sim.timers.ppe_solve,
            other: sim.timers.other,
        },
        hydrostatic: case.output.hydrostatic_report.then(|| {
            let g = sim.physics.gravity[0].hypot(sim.physics.gravity[1]);
            hydrostatic_report(p, sim.physics.density, g, 10)
        }),
    };
    write_json_atomic(&dir.join("summary.json"), &summary).map_err(io_err)?;
    Ok(match failure {
        Some(e) => Outcome::Failed(e),
        None => Outcome::Completed,
    })
}

fn write_text_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}

fn write_json_atomic(path: &Path, value: &impl Serialize) -> std::io::Result<()> {
    let tmp = path.with_extension("json.tmp");
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    std::fs::write(&tmp, text + "\n")?;
    std::fs::rename(&tmp, path)
}
