//! The result does not depend on the number of threads, bit for bit: a small dam
//! break (a column collapsing in a tank) run for 30 steps on 1, 2 and 3 rayon
//! threads gives identical positions, velocities, pressures and PPE iteration
//! counts, with every preconditioner, the particles reordered every 7 steps.
//!
//! The case has about 5,000 particles and 3,600 pressure unknowns, more than the
//! 2,048-element chunks of the parallel reductions (pressure/vector.rs), so that the
//! work is really split between threads.

use mrmps::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
use mrmps::params::{Physics, Preconditioner, SolverParams, TimeParams};
use mrmps::{Kind, Particles, Simulation};

const STEPS: usize = 30;

/// A 0.8 m × 0.4 m column at the left of a 1.6 m × 1.0 m tank, L = 0.01 m
/// (3,200 fluid particles).
fn dam_break(preconditioner: Preconditioner) -> Simulation {
    let l = 0.01;
    let (width, height) = (1.6, 1.0);
    let mut p = Particles::default();
    fill_block(
        &mut p,
        &FluidBlock {
            origin: [0.0, 0.0],
            size: [0.8, 0.4],
        },
        l,
    );
    add_tank_walls(&mut p, &Tank { width, height }, l, 4);
    // Reordered every 7 steps, so that the permutation is checked too.
    let solver = SolverParams {
        ppe_preconditioner: preconditioner,
        reorder_every: 7,
        ..SolverParams::default()
    };
    // A larger step than the default cap, so that the column moves visibly in
    // 30 steps (C·L/√(2gH) ≈ 0.7 ms).
    let time = TimeParams {
        dt_max: Some(1.5e-3),
        ..TimeParams::default()
    };
    let m = 5.0 * l;
    Simulation::new(
        p,
        Physics::default(),
        solver,
        time,
        [[-m, -m], [width + m, 2.0 * height]],
    )
    .expect("set-up")
}

/// The state after each step that matters for the comparison, as bits.
#[derive(Debug, PartialEq)]
struct Trace {
    iterations: Vec<usize>,
    dt: Vec<u64>,
    pos: Vec<[u64; 2]>,
    vel: Vec<[u64; 2]>,
    pressure: Vec<u64>,
    id: Vec<u32>,
    time: u64,
    removed: usize,
}

fn run(preconditioner: Preconditioner, threads: usize) -> Trace {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let mut sim = dam_break(preconditioner);
        let mut iterations = Vec::new();
        let mut dt = Vec::new();
        for s in 0..STEPS {
            let report = sim
                .step()
                .unwrap_or_else(|e| panic!("{preconditioner:?}, {threads} threads, step {s}: {e}"));
            iterations.push(report.ppe.iterations);
            dt.push(report.dt.to_bits());
        }
        let p = &sim.particles;
        Trace {
            iterations,
            dt,
            pos: p
                .pos
                .iter()
                .map(|q| [q[0].to_bits(), q[1].to_bits()])
                .collect(),
            vel: p
                .vel
                .iter()
                .map(|v| [v[0].to_bits(), v[1].to_bits()])
                .collect(),
            pressure: p.pressure.iter().map(|x| x.to_bits()).collect(),
            id: p.id.clone(),
            time: sim.time.to_bits(),
            removed: sim.removed,
        }
    })
}

/// The first particle whose field differs, for the failure message.
fn first_difference<T: PartialEq + std::fmt::Debug>(a: &[T], b: &[T]) -> String {
    if a.len() != b.len() {
        return format!("{} particles against {}", a.len(), b.len());
    }
    match a.iter().zip(b).position(|(x, y)| x != y) {
        Some(i) => format!("particle {i}: {:?} against {:?}", a[i], b[i]),
        None => "none".to_string(),
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let probe = dam_break(Preconditioner::Jacobi);
    assert!(probe.particles.count(Kind::Fluid) == 3200);
    assert!(
        probe.particles.len() > 2 * 2048,
        "too few particles to split the chunks"
    );
    for preconditioner in [
        Preconditioner::Jacobi,
        Preconditioner::Ic0,
        Preconditioner::Amg,
    ] {
        let reference = run(preconditioner, 1);
        // The column has started to fall: the comparison is not of a still state.
        let start = dam_break(preconditioner);
        // (The particles were reordered: each is compared with where its id began.)
        assert!(reference
            .id
            .iter()
            .enumerate()
            .any(|(k, &i)| k != i as usize));
        let moved = reference
            .pos
            .iter()
            .zip(&reference.id)
            .map(|(a, &i)| (a, start.particles.pos[i as usize]))
            .filter(|(a, b)| f64::from_bits(a[0]) != b[0] || f64::from_bits(a[1]) != b[1])
            .count();
        assert!(
            moved > 1000,
            "{preconditioner:?}: only {moved} particles moved"
        );
        assert!(reference.iterations.iter().all(|&it| it > 0));
        for threads in [2, 3] {
            let other = run(preconditioner, threads);
            let what = format!("{preconditioner:?}, 1 thread against {threads}");
            assert_eq!(
                reference.iterations, other.iterations,
                "{what}: PPE iterations per step"
            );
            assert_eq!(reference.dt, other.dt, "{what}: time steps");
            assert!(
                reference.pos == other.pos,
                "{what}: positions differ, first at {}",
                first_difference(&reference.pos, &other.pos)
            );
            assert!(
                reference.vel == other.vel,
                "{what}: velocities differ, first at {}",
                first_difference(&reference.vel, &other.vel)
            );
            assert!(
                reference.pressure == other.pressure,
                "{what}: pressures differ, first at {}",
                first_difference(&reference.pressure, &other.pressure)
            );
            assert_eq!(reference, other, "{what}");
        }
    }
}
