//! Checkpoints: everything needed to continue a run exactly where it stopped.
//!
//! A checkpoint holds the whole particle state, the clock of the [`Simulation`]
//! (`time`, `step_count`, `dt`, `dt_max`, `timers`), the case file as run (TOML text,
//! which the front end parses again to rebuild the parameters) and the front end's
//! loop state ([`RunLoopState`]). Restoring it and stepping on gives the same state,
//! bit for bit, as never having stopped: the step depends on nothing else (the
//! reference values are recomputed from the spacing and the solver parameters, and
//! the neighbour lists are rebuilt every step). Should [`Simulation`] gain state
//! that the step reads, it must be added here: the test
//! `restart_is_exact_bit_for_bit` fails until it is. The step's scratch buffers
//! (step/scratch.rs) are not such state: each step overwrites them before it
//! reads them, so they are not stored and a restored run starts with empty ones.
//!
//! # Format (version 5)
//!
//! Little-endian throughout:
//!
//! | offset | size | content |
//! | --- | --- | --- |
//! | 0 | 8 | magic `MRMPSCKP` |
//! | 8 | 4 | format version, u32 (5; versions 1 to 4 are still read) |
//! | 12 | 8 | payload length in bytes, u64 |
//! | 20 | 4 | CRC-32 (IEEE) of the payload, u32 |
//! | 24 | … | payload |
//!
//! The payload, in order: the writing library's version (string), `time` f64,
//! `step_count` u64, `dt` f64, `dt_max` f64, the four phase timers f64, the
//! removed fluid count u64 (version 2 on; 0 for a version 1 file), the
//! particle count n u64, then the arrays `pos` (2n f64, x y interleaved), `vel`
//! (2n f64), `pressure` (n f64), `kind` (n u8), `spacing` (n f64), `wall_ref`
//! (n u32), `number_density` (n f64), `free_surface` (n u8, 0/1), the case TOML
//! (string), and the loop state (`next_row`, `next_frame`, `next_checkpoint`,
//! `checkpoint_every` f64, `frames_written`, `ppe_iterations_sum`,
//! `ppe_iterations_max` u64, `wall_seconds` f64), then (version 3 on) the
//! kept AMG hierarchy (`solver.ppe_amg_reuse` > 1, step/kept_preconditioner.rs):
//! a u8 flag, 0 for none, else `age`, `first_iterations`, `last_iterations`
//! u64, `unknown_of` and `aggregate` (each a u64 count and u32 values), and the
//! matrix it was built for: rows u64, entries u64, `row_start` (rows + 1 u64),
//! `col` (u32), `val` (f64), then (version 4 on) the neighbour-skin check
//! (`Simulation::skin_overruns` u64, `Simulation::largest_move` and
//! `largest_isolated_move` f64, `sized_isolated` as a u64 count and u8 0/1
//! flags; 0 and none for an
//! older file), then (version 5 on) the particles' ids (`Particles::id`, n
//! u32; 0 to n − 1 in order for an older file, which was written before the
//! step reordered particles). A string is a u64 byte length and UTF-8 bytes.
//!
//! A file shorter or longer than its header says is reported as truncated (or
//! trailing data), a payload whose CRC differs as corrupt.
//!
//! The arrays are written by hand rather than through serde and a format crate:
//! the state types ([`Particles`], [`PhaseTimes`], [`Kind`]) carry no serde
//! derives, the layout is a handful of flat arrays, and a format fixed here does
//! not change when a dependency does. f64 values are stored as their bit patterns
//! (`to_le_bytes`), so NaN payloads and signed zeros survive.

use super::{invalid_data, write_atomic};
use crate::error::SimError;
use crate::params::{Physics, SolverParams, TimeParams};
use crate::particles::{Kind, Particles};
use crate::pressure::CsrMatrix;
use crate::step::{KeptHierarchy, PhaseTimes, Simulation};
use std::fs;
use std::io::{self, Write};
use std::path::Path;

/// The first eight bytes of every checkpoint file.
pub const MAGIC: &[u8; 8] = b"MRMPSCKP";
/// The format version this build writes and reads.
pub const VERSION: u32 = 5;
const HEADER_LEN: usize = 24;

/// The front end's time-loop state, stored so that a resumed run writes its
/// outputs on the same schedule. The library does not interpret it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunLoopState {
    /// Simulated time of the next timeseries row [s].
    pub next_row: f64,
    /// Simulated time of the next frame [s].
    pub next_frame: f64,
    /// Simulated time of the next checkpoint [s] (infinite: none planned).
    pub next_checkpoint: f64,
    /// Checkpoint interval [s] (0: no periodic checkpoints).
    pub checkpoint_every: f64,
    /// Frames written so far (the next frame's number).
    pub frames_written: u64,
    /// Sum of PPE iterations over all steps so far.
    pub ppe_iterations_sum: u64,
    /// Largest PPE iteration count of a step so far.
    pub ppe_iterations_max: u64,
    /// Wall-clock seconds spent so far, over all sessions of the run.
    pub wall_seconds: f64,
}

/// The part of a [`Simulation`] that changes as it runs.
#[derive(Debug, Clone)]
pub struct SimState {
    /// The particles.
    pub particles: Particles,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub step_count: u64,
    /// The next time step [s].
    pub dt: f64,
    /// The time-step ceiling [s].
    pub dt_max: f64,
    /// Phase timers.
    pub timers: PhaseTimes,
    /// Fluid particles removed so far (`Simulation::removed`).
    pub removed: usize,
    /// The AMG hierarchy kept for the next step, if any.
    pub kept_hierarchy: Option<KeptHierarchy>,
    /// `Simulation::skin_overruns`.
    pub skin_overruns: u64,
    /// `Simulation::largest_move`.
    pub largest_move: f64,
    /// `Simulation::largest_isolated_move`.
    pub largest_isolated_move: f64,
    /// `Simulation::sized_isolated`.
    pub sized_isolated: Vec<bool>,
}

impl SimState {
    /// Rebuilds a simulation with this state and the given parameters (those of
    /// the case stored with it). The particle state, clock and timers are those
    /// saved, exactly.
    pub fn restore(
        self,
        physics: Physics,
        solver: SolverParams,
        time_params: TimeParams,
        domain: [[f64; 2]; 2],
    ) -> Result<Simulation, SimError> {
        let SimState {
            mut particles,
            time,
            step_count,
            dt,
            dt_max,
            timers,
            removed,
            kept_hierarchy,
            skin_overruns,
            largest_move,
            largest_isolated_move,
            sized_isolated,
        } = self;
        let number_density = std::mem::take(&mut particles.number_density);
        let mut sim = Simulation::new(particles, physics, solver, time_params, domain)?;
        sim.particles.number_density = number_density;
        sim.time = time;
        sim.step_count = step_count;
        sim.dt = dt;
        sim.dt_max = dt_max;
        sim.timers = timers;
        sim.removed = removed;
        sim.skin_overruns = skin_overruns;
        sim.largest_move = largest_move;
        sim.largest_isolated_move = largest_isolated_move;
        sim.sized_isolated = sized_isolated;
        if let Some(kept) = kept_hierarchy {
            sim.restore_kept_hierarchy(kept);
        }
        Ok(sim)
    }
}

/// A decoded checkpoint.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// Version of the library that wrote it.
    pub written_by: String,
    /// The simulation state.
    pub state: SimState,
    /// The case as run (TOML text).
    pub case_toml: String,
    /// The front end's loop state.
    pub run_loop: RunLoopState,
}

/// Serialises a checkpoint of `sim` (header and payload).
pub fn encode(sim: &Simulation, case_toml: &str, run_loop: &RunLoopState) -> Vec<u8> {
    let p = &sim.particles;
    let n = p.len();
    let mut w = Vec::with_capacity(256 + case_toml.len() + n * 62);
    put_str(&mut w, env!("CARGO_PKG_VERSION"));
    put_f64(&mut w, sim.time);
    put_u64(&mut w, sim.step_count);
    put_f64(&mut w, sim.dt);
    put_f64(&mut w, sim.dt_max);
    let t = &sim.timers;
    for v in [t.neighbor_search, t.ppe_assembly, t.ppe_solve, t.other] {
        put_f64(&mut w, v);
    }
    put_u64(&mut w, sim.removed as u64);
    put_u64(&mut w, n as u64);
    for v in p.pos.iter().chain(&p.vel) {
        put_f64(&mut w, v[0]);
        put_f64(&mut w, v[1]);
    }
    p.pressure.iter().for_each(|&v| put_f64(&mut w, v));
    w.extend(p.kind.iter().map(|&k| k as u8));
    p.spacing.iter().for_each(|&v| put_f64(&mut w, v));
    w.extend(p.wall_ref.iter().flat_map(|v| v.to_le_bytes()));
    p.number_density.iter().for_each(|&v| put_f64(&mut w, v));
    w.extend(p.free_surface.iter().map(|&s| u8::from(s)));
    put_str(&mut w, case_toml);
    let r = run_loop;
    for v in [
        r.next_row,
        r.next_frame,
        r.next_checkpoint,
        r.checkpoint_every,
    ] {
        put_f64(&mut w, v);
    }
    for v in [r.frames_written, r.ppe_iterations_sum, r.ppe_iterations_max] {
        put_u64(&mut w, v);
    }
    put_f64(&mut w, r.wall_seconds);
    match sim.kept_hierarchy() {
        None => w.push(0),
        Some(k) => {
            w.push(1);
            for v in [k.age, k.first_iterations, k.last_iterations] {
                put_u64(&mut w, v);
            }
            for list in [&k.unknown_of, &k.aggregate, &k.matrix.col] {
                put_u64(&mut w, list.len() as u64);
                w.extend(list.iter().flat_map(|v| v.to_le_bytes()));
            }
            put_u64(&mut w, k.matrix.val.len() as u64);
            k.matrix.val.iter().for_each(|&v| put_f64(&mut w, v));
            put_u64(&mut w, k.matrix.row_start.len() as u64);
            k.matrix
                .row_start
                .iter()
                .for_each(|&v| put_u64(&mut w, v as u64));
        }
    }
    put_u64(&mut w, sim.skin_overruns);
    put_f64(&mut w, sim.largest_move);
    put_f64(&mut w, sim.largest_isolated_move);
    put_u64(&mut w, sim.sized_isolated.len() as u64);
    w.extend(sim.sized_isolated.iter().map(|&s| u8::from(s)));
    w.extend(p.id.iter().flat_map(|v| v.to_le_bytes()));

    let mut out = Vec::with_capacity(HEADER_LEN + w.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(w.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&w).to_le_bytes());
    out.extend_from_slice(&w);
    out
}

/// Decodes a checkpoint; the error says what is wrong (not a checkpoint, another
/// format version, truncated, corrupt).
pub fn decode(bytes: &[u8]) -> Result<Checkpoint, String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err("not an mrmps checkpoint (wrong magic bytes)".into());
    }
    if bytes.len() < HEADER_LEN {
        return Err(format!(
            "truncated: {} bytes, shorter than the {HEADER_LEN}-byte header",
            bytes.len()
        ));
    }
    let mut h = Reader(&bytes[MAGIC.len()..HEADER_LEN]);
    let version = h.u32()?;
    if !(1..=VERSION).contains(&version) {
        return Err(format!(
            "checkpoint format version {version}; this build reads versions 1 to {VERSION}"
        ));
    }
    let len = h.u64()?;
    let crc = h.u32()?;
    let body = &bytes[HEADER_LEN..];
    if (body.len() as u64) < len {
        return Err(format!(
            "truncated: the header announces {} bytes, the file has {}",
            len + HEADER_LEN as u64,
            bytes.len()
        ));
    }
    if (body.len() as u64) > len {
        return Err(format!(
            "{} bytes of trailing data after the announced {} bytes",
            body.len() as u64 - len,
            len + HEADER_LEN as u64
        ));
    }
    if crc32fast::hash(body) != crc {
        return Err("corrupt: the payload checksum (CRC-32) does not match".into());
    }
    decode_payload(&mut Reader(body), version)
}

fn decode_payload(r: &mut Reader, version: u32) -> Result<Checkpoint, String> {
    let written_by = r.string()?;
    let time = r.f64()?;
    let step_count = r.u64()?;
    let dt = r.f64()?;
    let dt_max = r.f64()?;
    let timers = PhaseTimes {
        neighbor_search: r.f64()?,
        ppe_assembly: r.f64()?,
        ppe_solve: r.f64()?,
        other: r.f64()?,
    };
    let removed = if version >= 2 {
        usize::try_from(r.u64()?).map_err(|_| "removed count too large".to_string())?
    } else {
        0
    };
    let n = usize::try_from(r.u64()?).map_err(|_| "particle count too large".to_string())?;
    // Each particle takes 62 bytes: refuse a count the payload cannot hold
    // before allocating for it.
    if n.checked_mul(62).is_none_or(|b| b > r.0.len()) {
        return Err(format!(
            "{n} particles announced, more than the payload holds"
        ));
    }
    let pairs = |r: &mut Reader| -> Result<Vec<[f64; 2]>, String> {
        (0..n).map(|_| Ok([r.f64()?, r.f64()?])).collect()
    };
    let pos = pairs(r)?;
    let vel = pairs(r)?;
    let pressure = r.f64s(n)?;
    let kind = r
        .take(n)?
        .iter()
        .map(|&k| match k {
            0 => Ok(Kind::Fluid),
            1 => Ok(Kind::Wall),
            2 => Ok(Kind::Dummy),
            other => Err(format!("invalid particle kind {other}")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let spacing = r.f64s(n)?;
    let wall_ref = r.u32s(n)?;
    if let Some(w) = wall_ref.iter().find(|&&w| w != u32::MAX && w as usize >= n) {
        return Err(format!("wall reference {w} out of range ({n} particles)"));
    }
    let number_density = r.f64s(n)?;
    let free_surface = r.flags(n, "free-surface")?;
    let case_toml = r.string()?;
    let run_loop = RunLoopState {
        next_row: r.f64()?,
        next_frame: r.f64()?,
        next_checkpoint: r.f64()?,
        checkpoint_every: r.f64()?,
        frames_written: r.u64()?,
        ppe_iterations_sum: r.u64()?,
        ppe_iterations_max: r.u64()?,
        wall_seconds: r.f64()?,
    };
    let kept_hierarchy = if version >= 3 {
        kept_hierarchy(r)?
    } else {
        None
    };
    let (skin_overruns, largest_move, largest_isolated_move, sized_isolated) = if version >= 4 {
        let (o, m, mi) = (r.u64()?, r.f64()?, r.f64()?);
        let count = r.count(1)?;
        (o, m, mi, r.flags(count, "isolated-spray")?)
    } else {
        (0, 0.0, 0.0, Vec::new())
    };
    let id = if version >= 5 {
        r.u32s(n)?
    } else {
        (0..n as u32).collect()
    };
    if !r.0.is_empty() {
        return Err(format!("{} unexpected bytes at the end", r.0.len()));
    }
    Ok(Checkpoint {
        written_by,
        state: SimState {
            particles: Particles {
                pos,
                vel,
                pressure,
                kind,
                spacing,
                wall_ref,
                number_density,
                free_surface,
                id,
            },
            time,
            step_count,
            dt,
            dt_max,
            timers,
            removed,
            kept_hierarchy,
            skin_overruns,
            largest_move,
            largest_isolated_move,
            sized_isolated,
        },
        case_toml,
        run_loop,
    })
}

/// The kept AMG hierarchy of a version 3 payload, checked for consistency.
fn kept_hierarchy(r: &mut Reader) -> Result<Option<KeptHierarchy>, String> {
    match r.take(1)?[0] {
        0 => return Ok(None),
        1 => {}
        other => return Err(format!("invalid kept-hierarchy flag {other}")),
    }
    let (age, first_iterations, last_iterations) = (r.u64()?, r.u64()?, r.u64()?);
    let u32s = |r: &mut Reader| -> Result<Vec<u32>, String> {
        let n = r.count(4)?;
        r.u32s(n)
    };
    let unknown_of = u32s(r)?;
    let aggregate = u32s(r)?;
    let col = u32s(r)?;
    let val = {
        let n = r.count(8)?;
        r.f64s(n)?
    };
    let row_start = {
        let n = r.count(8)?;
        (0..n)
            .map(|_| usize::try_from(r.u64()?).map_err(|_| "row start too large".to_string()))
            .collect::<Result<Vec<_>, _>>()?
    };
    let rows = row_start.len().saturating_sub(1);
    let sound = !row_start.is_empty()
        && row_start[0] == 0
        && row_start.windows(2).all(|w| w[0] <= w[1])
        && row_start[rows] == col.len()
        && col.len() == val.len()
        && col.iter().all(|&c| (c as usize) < rows);
    // The aggregates are those of the last system's unknowns, which may be more
    // or fewer than the rows of the matrix the hierarchy was built for (they
    // were carried over, `AmgHierarchy::carry_over`); an index beyond the
    // coarse level is left out when they are set back
    // (`AmgHierarchy::set_finest_aggregates`).
    if !sound {
        return Err("the kept AMG hierarchy's matrix is inconsistent".into());
    }
    Ok(Some(KeptHierarchy {
        matrix: CsrMatrix {
            row_start,
            col,
            val,
        },
        aggregate,
        unknown_of,
        age,
        first_iterations,
        last_iterations,
    }))
}

/// Writes a checkpoint of `sim` to `path` atomically (a temporary sibling,
/// synced, then renamed over `path`): a killed process leaves the previous
/// checkpoint or the new one, never a mix.
pub fn save(
    path: &Path,
    sim: &Simulation,
    case_toml: &str,
    run_loop: &RunLoopState,
) -> io::Result<()> {
    let bytes = encode(sim, case_toml, run_loop);
    write_atomic(path, |out| out.write_all(&bytes))
}

/// Reads and decodes a checkpoint file. A malformed file gives `InvalidData`
/// with a message naming the file and the problem.
pub fn load(path: &Path) -> io::Result<Checkpoint> {
    let bytes = fs::read(path)?;
    decode(&bytes).map_err(|m| invalid_data(path, m))
}

fn put_u64(w: &mut Vec<u8>, v: u64) {
    w.extend_from_slice(&v.to_le_bytes());
}

fn put_f64(w: &mut Vec<u8>, v: f64) {
    w.extend_from_slice(&v.to_le_bytes());
}

fn put_str(w: &mut Vec<u8>, s: &str) {
    put_u64(w, s.len() as u64);
    w.extend_from_slice(s.as_bytes());
}

/// Reads little-endian values off the front of a byte slice.
struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err("payload ends early".into());
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.array().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, String> {
        self.array().map(u64::from_le_bytes)
    }

    fn f64(&mut self) -> Result<f64, String> {
        self.array().map(f64::from_le_bytes)
    }

    /// A u64 count of values of `size` bytes each, refused when the payload
    /// cannot hold them (before anything is allocated for them).
    /// `n` booleans stored as u8 0/1; `what` names them in the error.
    fn flags(&mut self, n: usize, what: &str) -> Result<Vec<bool>, String> {
        self.take(n)?
            .iter()
            .map(|&b| match b {
                0 => Ok(false),
                1 => Ok(true),
                other => Err(format!("invalid {what} flag {other}")),
            })
            .collect()
    }

    fn count(&mut self, size: usize) -> Result<usize, String> {
        let n = usize::try_from(self.u64()?).map_err(|_| "count too large".to_string())?;
        if n.checked_mul(size).is_none_or(|b| b > self.0.len()) {
            return Err(format!("{n} values announced, more than the payload holds"));
        }
        Ok(n)
    }

    fn f64s(&mut self, n: usize) -> Result<Vec<f64>, String> {
        (0..n).map(|_| self.f64()).collect()
    }

    fn u32s(&mut self, n: usize) -> Result<Vec<u32>, String> {
        (0..n).map(|_| self.u32()).collect()
    }

    fn string(&mut self) -> Result<String, String> {
        let len = usize::try_from(self.u64()?).map_err(|_| "string too long".to_string())?;
        let bytes = self.take(len)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| "a string is not UTF-8".to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_util::TempDir;

    /// A collapsing column (0.3 m × 0.4 m in a 0.6 m tank, L = 0.05 m), so that
    /// velocities, pressures and free-surface flags all change from step to step.
    /// Reordered every 4 steps: the ids and the permuted state travel too.
    fn small_dam_break() -> Simulation {
        let solver = SolverParams {
            reorder_every: 4,
            ..SolverParams::default()
        };
        dam_break_at(0.05, solver)
    }

    /// The column of [`small_dam_break`] at spacing `l` with `solver`.
    fn dam_break_at(l: f64, solver: SolverParams) -> Simulation {
        let time = TimeParams {
            dt_max: Some(2e-3),
            ..TimeParams::default()
        };
        crate::step::tests::dam_break_column(l, solver, time)
    }

    fn assert_same_bits(a: &Simulation, b: &Simulation) {
        let bits2 = |v: &[[f64; 2]]| -> Vec<[u64; 2]> {
            v.iter().map(|q| [q[0].to_bits(), q[1].to_bits()]).collect()
        };
        let bits = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
        let (p, q) = (&a.particles, &b.particles);
        assert_eq!(bits2(&p.pos), bits2(&q.pos), "positions");
        assert_eq!(bits2(&p.vel), bits2(&q.vel), "velocities");
        assert_eq!(bits(&p.pressure), bits(&q.pressure), "pressures");
        assert_eq!(
            bits(&p.number_density),
            bits(&q.number_density),
            "number densities"
        );
        assert_eq!(p.free_surface, q.free_surface, "free-surface flags");
        assert_eq!(p.kind, q.kind);
        assert_eq!(p.wall_ref, q.wall_ref);
        assert_eq!(p.id, q.id, "ids");
        assert_eq!(a.time.to_bits(), b.time.to_bits(), "time");
        assert_eq!(a.dt.to_bits(), b.dt.to_bits(), "dt");
        assert_eq!(a.dt_max.to_bits(), b.dt_max.to_bits(), "dt_max");
        assert_eq!(a.step_count, b.step_count);
        assert_eq!(a.removed, b.removed, "removed");
        assert_eq!(a.skin_overruns, b.skin_overruns, "skin overruns");
        assert_eq!(a.sized_isolated, b.sized_isolated, "isolated flags");
        assert_eq!(
            a.largest_move.to_bits(),
            b.largest_move.to_bits(),
            "largest move"
        );
    }

    #[test]
    fn restart_is_exact_bit_for_bit() {
        let n = 15;
        let mut straight = small_dam_break();
        for _ in 0..2 * n {
            straight.step().expect("step");
        }
        let mut first = small_dam_break();
        for _ in 0..n {
            first.step().expect("step");
        }
        // The removed-spray count and the skin check travel with the state.
        first.removed = 3;
        straight.removed = 3;
        first.skin_overruns += 2;
        straight.skin_overruns += 2;
        let run_loop = RunLoopState {
            next_row: 0.05,
            next_frame: 0.1,
            next_checkpoint: f64::INFINITY,
            checkpoint_every: 0.0,
            frames_written: 3,
            ppe_iterations_sum: 1234,
            ppe_iterations_max: 99,
            wall_seconds: 1.5,
        };
        let tmp = TempDir::new("restart.ckp");
        let path = tmp.file("checkpoint.bin");
        save(&path, &first, "name = \"x\"\n", &run_loop).expect("save");
        assert!(!tmp.file("checkpoint.bin.tmp").exists());
        let back = load(&path).expect("load");
        assert_eq!(back.case_toml, "name = \"x\"\n");
        assert_eq!(back.run_loop, run_loop);
        assert_eq!(back.written_by, env!("CARGO_PKG_VERSION"));
        assert_eq!(back.state.timers, first.timers);
        let mut resumed = back
            .state
            .restore(first.physics, first.solver, first.time_params, first.domain)
            .expect("restore");
        assert_same_bits(&resumed, &first);
        for _ in 0..n {
            resumed.step().expect("step");
        }
        assert_same_bits(&resumed, &straight);
        assert!(straight.particles.max_speed() > 0.1, "the column must move");
        let in_order = (0..straight.particles.len() as u32).collect::<Vec<_>>();
        assert_ne!(straight.particles.id, in_order, "reordered");
    }

    /// A checkpoint in the middle of a kept AMG hierarchy's life (several
    /// levels: 300 fluid particles) restores it exactly: the resumed run steps
    /// on as the straight one, which carries the hierarchy over.
    #[test]
    fn restart_with_a_kept_amg_hierarchy_is_exact_bit_for_bit() {
        // Reordered at step 10, in the middle of the restored hierarchy's life.
        let solver = SolverParams {
            ppe_amg_reuse: 6,
            reorder_every: 5,
            ..SolverParams::default()
        };
        let (before, after) = (8, 9);
        let mut straight = dam_break_at(0.02, solver);
        for _ in 0..before + after {
            straight.step().expect("step");
        }
        let mut first = dam_break_at(0.02, solver);
        for _ in 0..before {
            first.step().expect("step");
        }
        let kept = first.kept_hierarchy().expect("a kept hierarchy");
        assert_eq!(kept.age, 2, "built at step 7, carried over to step 8");
        assert!(!kept.aggregate.is_empty(), "more than one level");
        let bytes = encode(&first, "", &RunLoopState::default());
        let back = decode(&bytes).expect("decode");
        assert_eq!(back.state.kept_hierarchy.as_ref(), Some(&kept));
        let mut resumed = back
            .state
            .restore(first.physics, first.solver, first.time_params, first.domain)
            .expect("restore");
        assert_eq!(resumed.kept_hierarchy(), Some(kept));
        for _ in 0..after {
            resumed.step().expect("step");
        }
        assert_same_bits(&resumed, &straight);
        // Without the kept hierarchy the resumed run would differ: the check
        // above can fail.
        let mut rebuilt = decode(&bytes)
            .expect("decode")
            .state
            .restore(first.physics, first.solver, first.time_params, first.domain)
            .expect("restore");
        rebuilt.restore_kept_hierarchy_for_test_none();
        for _ in 0..after {
            rebuilt.step().expect("step");
        }
        let same = rebuilt
            .particles
            .pos
            .iter()
            .zip(&straight.particles.pos)
            .all(|(a, b)| a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits());
        assert!(!same, "a rebuilt hierarchy gives other round-off");
    }

    /// A hierarchy carried over to a system with another number of unknowns
    /// (a particle joined or left the free surface since it was built): its
    /// aggregates then outnumber or undercount the rows of the matrix it was
    /// built for, and the checkpoint must still load and resume exactly (a
    /// consistency check that asked for equal lengths refused every such
    /// file, so a real run's checkpoint could not be resumed).
    #[test]
    fn restart_after_the_unknowns_changed_under_a_kept_hierarchy_is_exact() {
        let solver = SolverParams {
            ppe_amg_reuse: 6,
            ..SolverParams::default()
        };
        let after = 4;
        let mut first = dam_break_at(0.02, solver);
        let mut steps = 0;
        loop {
            first.step().expect("step");
            steps += 1;
            let kept = first.kept_hierarchy().expect("a kept hierarchy");
            if kept.aggregate.len() != kept.matrix.n() && !kept.aggregate.is_empty() {
                break;
            }
            assert!(
                steps < 200,
                "the unknowns never changed under a kept hierarchy"
            );
        }
        let mut straight = dam_break_at(0.02, solver);
        for _ in 0..steps + after {
            straight.step().expect("step");
        }
        let bytes = encode(&first, "", &RunLoopState::default());
        let back = decode(&bytes).expect("a carried-over hierarchy loads");
        let mut resumed = back
            .state
            .restore(first.physics, first.solver, first.time_params, first.domain)
            .expect("restore");
        assert_eq!(resumed.kept_hierarchy(), first.kept_hierarchy());
        for _ in 0..after {
            resumed.step().expect("step");
        }
        assert_same_bits(&resumed, &straight);
    }

    #[test]
    fn truncated_corrupt_and_foreign_files_are_refused() {
        let sim = small_dam_break();
        let bytes = encode(&sim, "name = \"x\"", &RunLoopState::default());
        assert!(decode(&bytes).is_ok());
        // Every truncation is detected, none panics.
        for len in 0..bytes.len() {
            let err = decode(&bytes[..len]).expect_err("truncated");
            assert!(
                err.contains("truncated") || err.contains("magic"),
                "{len}: {err}"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(decode(&longer).expect_err("trailing").contains("trailing"));
        let mut flipped = bytes.clone();
        let k = HEADER_LEN + bytes.len() / 2 % (bytes.len() - HEADER_LEN);
        flipped[k] ^= 0x10;
        assert!(decode(&flipped).expect_err("corrupt").contains("checksum"));
        let mut other = bytes.clone();
        other[8] = 7;
        assert!(decode(&other).expect_err("version").contains("version 7"));
        // A version 1 file (no removed count, no kept hierarchy), a version
        // 2 file (no kept hierarchy) and a version 3 file (no skin check) are
        // still read. The unstepped column keeps no hierarchy: its version 3
        // payload ends in the flag 0.
        let older = |version: u32, body: &[u8]| {
            let mut file = Vec::new();
            file.extend_from_slice(MAGIC);
            file.extend_from_slice(&version.to_le_bytes());
            file.extend_from_slice(&(body.len() as u64).to_le_bytes());
            file.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
            file.extend_from_slice(body);
            file
        };
        // (Version 4 adds 32 bytes here: three numbers and an empty flag list;
        // version 5 then 4 bytes a particle, the ids.)
        let ids = 4 * sim.particles.len();
        let v4 = decode(&older(4, &bytes[HEADER_LEN..bytes.len() - ids])).expect("version 4");
        let in_order: Vec<u32> = (0..sim.particles.len() as u32).collect();
        assert_eq!(v4.state.particles.id, in_order);
        let payload = &bytes[HEADER_LEN..bytes.len() - 32 - ids];
        assert_eq!(payload.last(), Some(&0));
        let v3 = decode(&older(3, payload)).expect("version 3");
        assert_eq!((v3.state.skin_overruns, v3.state.largest_move), (0, 0.0));
        let v2 = decode(&older(2, &payload[..payload.len() - 1])).expect("version 2");
        assert!(v2.state.kept_hierarchy.is_none());
        assert_eq!(v2.state.particles.len(), sim.particles.len());
        assert!(decode(&older(2, payload))
            .expect_err("a version 2 file has no flag")
            .contains("unexpected bytes"));
        let mut v1 = Vec::new();
        let mut r = Reader(payload);
        let head = {
            r.string().expect("version string");
            for _ in 0..8 {
                r.f64().expect("clock");
            }
            payload.len() - r.0.len()
        };
        let body: Vec<u8> = [&payload[..head], &payload[head + 8..payload.len() - 1]].concat();
        v1.extend_from_slice(MAGIC);
        v1.extend_from_slice(&1u32.to_le_bytes());
        v1.extend_from_slice(&(body.len() as u64).to_le_bytes());
        v1.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
        v1.extend_from_slice(&body);
        let old = decode(&v1).expect("version 1");
        assert_eq!(old.state.removed, 0);
        assert_eq!(old.state.particles.len(), sim.particles.len());
        assert!(decode(b"<?xml version")
            .expect_err("foreign")
            .contains("magic"));
        let tmp = TempDir::new("bad.ckp");
        let path = tmp.file("checkpoint.bin");
        fs::write(&path, &bytes[..bytes.len() - 10]).expect("write");
        let err = load(&path).expect_err("truncated file");
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert!(err.to_string().contains("checkpoint.bin"), "{err}");
    }

    #[test]
    fn a_consistent_payload_with_bad_values_is_refused() {
        // Valid header and checksum around a payload that lies about its contents.
        let mut w = Vec::new();
        put_str(&mut w, "0");
        for _ in 0..8 {
            put_f64(&mut w, 0.0);
        }
        put_u64(&mut w, 0); // removed
        put_u64(&mut w, u64::MAX);
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&(w.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&crc32fast::hash(&w).to_le_bytes());
        bytes.extend_from_slice(&w);
        let err = decode(&bytes).expect_err("huge count");
        assert!(err.contains("particles"), "{err}");
    }
}
