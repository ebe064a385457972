//! Tests of the step as a whole.

use super::*;
use crate::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
use crate::params::{CourantSpacing, LeavePolicy};

/// Spacing of the test tanks.
const L: f64 = 0.05;

/// A column of fluid `side` wide and high filling a tank `side` wide and
/// `tank_height` high (4 dummy layers), the domain reaching up to `top`;
/// `edit` changes the fluid before the walls are added.
fn tank(
    side: f64,
    tank_height: f64,
    top: f64,
    edit: impl FnOnce(&mut Particles),
    solver: SolverParams,
    time: TimeParams,
) -> Simulation {
    let mut p = Particles::default();
    fill_block(
        &mut p,
        &FluidBlock {
            origin: [0.0, 0.0],
            size: [side, side],
        },
        L,
    );
    edit(&mut p);
    add_tank_walls(
        &mut p,
        &Tank {
            width: side,
            height: tank_height,
        },
        L,
        4,
    );
    let m = 5.0 * L;
    Simulation::new(
        p,
        Physics::default(),
        solver,
        time,
        [[-m, -m], [side + m, top]],
    )
    .unwrap()
}

/// A column 0.3 m wide and 0.4 m high at the left of a tank 0.6 m wide and
/// high (4 dummy layers), at spacing `l`; the domain reaches up to 1.2 m.
pub(crate) fn dam_break_column(l: f64, solver: SolverParams, time: TimeParams) -> Simulation {
    let mut p = Particles::default();
    fill_block(
        &mut p,
        &FluidBlock {
            origin: [0.0, 0.0],
            size: [0.3, 0.4],
        },
        l,
    );
    add_tank_walls(
        &mut p,
        &Tank {
            width: 0.6,
            height: 0.6,
        },
        l,
        4,
    );
    let m = 5.0 * l;
    Simulation::new(
        p,
        Physics::default(),
        solver,
        time,
        [[-m, -m], [0.6 + m, 1.2]],
    )
    .expect("set-up")
}

/// A small still tank with one extra fluid particle far above the domain.
fn tank_with_a_stray_particle(on_leave: LeavePolicy) -> Simulation {
    tank(
        0.3,
        0.5,
        1.0,
        |p| p.push([0.15, 5.0], Kind::Fluid, L),
        SolverParams {
            on_leave,
            ..SolverParams::default()
        },
        TimeParams {
            dt_max: Some(2e-3),
            ..TimeParams::default()
        },
    )
}

#[test]
fn a_particle_outside_the_domain_stops_the_run_or_is_removed() {
    let mut stop = tank_with_a_stray_particle(LeavePolicy::Stop);
    match stop.step() {
        Err(SimError::LeftDomain { particle, .. }) => assert_eq!(particle, 36),
        other => panic!("expected LeftDomain, got {other:?}"),
    }

    let mut remove = tank_with_a_stray_particle(LeavePolicy::Remove);
    let (fluid, walls) = (
        remove.particles.count(Kind::Fluid),
        remove.particles.count(Kind::Wall),
    );
    remove.step().unwrap();
    assert_eq!(remove.removed, 1);
    assert_eq!(remove.particles.count(Kind::Fluid), fluid - 1);
    assert_eq!(remove.particles.count(Kind::Wall), walls);
    // Every dummy still mirrors a wall particle after the indices moved.
    let p = &remove.particles;
    for i in 0..p.len() {
        if p.kind[i] == Kind::Dummy && p.wall_ref[i] != u32::MAX {
            assert_eq!(p.kind[p.wall_ref[i] as usize], Kind::Wall);
        }
    }
    remove.step().unwrap();
    assert_eq!(remove.removed, 1);
}

/// A still tank 0.3 m wide with walls `tank_height` high and one drop of
/// spacing `spacing` at `at`, rising at 10 m/s; after one step, the next
/// time step and the drop's speed.
fn drop_above_a_tank(tank_height: f64, at: [f64; 2], spacing: f64, time: TimeParams) -> (f64, f64) {
    let mut drop = 0;
    let mut sim = tank(
        0.3,
        tank_height,
        3.0,
        |p| {
            drop = p.len();
            p.push(at, Kind::Fluid, spacing);
            p.vel[drop] = [0.0, 10.0];
        },
        SolverParams::default(),
        time,
    );
    sim.step().unwrap();
    (sim.dt, sim.particles.vel[drop][1].abs())
}

#[test]
fn isolated_spray_is_limited_by_its_own_courant_number() {
    // A still tank and one drop far above it, rising at 10 m/s.
    let build = |courant_isolated: f64| {
        drop_above_a_tank(
            1.5,
            [0.15, 0.8],
            L,
            TimeParams {
                dt_max: Some(1e-2),
                courant_isolated,
                ..TimeParams::default()
            },
        )
    };
    let (dt, u) = build(0.5);
    assert!(
        (dt - 0.5 * L / u).abs() < 1e-12 * dt,
        "{dt} vs {}",
        0.5 * L / u
    );
    // With the classic rule (the same C for all) the drop sets C·L/u.
    let (dt, u) = build(0.2);
    assert!(
        (dt - 0.2 * L / u).abs() < 1e-12 * dt,
        "{dt} vs {}",
        0.2 * L / u
    );
}

#[test]
fn courant_spacing_own_lets_a_coarse_drop_move_its_own_spacing() {
    // A fine still tank (spacing L) and one coarse drop (2L) far above it,
    // rising at 10 m/s: "finest" limits the step to 0.5·L/u, "own" to
    // 0.5·2L/u.
    // The walls end at 0.5 m: the drop has no neighbour within its
    // radius 2.1·2L + L.
    let build = |courant_spacing: CourantSpacing| {
        drop_above_a_tank(
            0.5,
            [0.15, 1.5],
            2.0 * L,
            TimeParams {
                dt_max: Some(1e-2),
                courant_spacing,
                ..TimeParams::default()
            },
        )
    };
    let (dt, u) = build(CourantSpacing::Finest);
    let want = 0.5 * L / u;
    assert!((dt - want).abs() < 1e-12 * dt, "finest: {dt} vs {want}");
    let (dt, u) = build(CourantSpacing::Own);
    let want = 0.5 * 2.0 * L / u;
    assert!((dt - want).abs() < 1e-12 * dt, "own: {dt} vs {want}");
}

#[test]
fn a_clone_steps_like_the_original_and_every_phase_is_timed() {
    // A collapsing column, so that every buffer of the scratch is in use.
    let mut sim = tank(
        0.3,
        0.6,
        1.0,
        |p| p.pos.iter_mut().for_each(|q| q[0] *= 0.5),
        SolverParams::default(),
        TimeParams {
            dt_max: Some(2e-3),
            ..TimeParams::default()
        },
    );
    for _ in 0..3 {
        sim.step().unwrap();
    }
    let t = sim.timers;
    for (name, v) in [
        ("neighbor_search", t.neighbor_search),
        ("ppe_assembly", t.ppe_assembly),
        ("ppe_solve", t.ppe_solve),
        ("other", t.other),
    ] {
        assert!(v > 0.0, "{name} {v}");
    }
    // The clone starts with empty buffers; the state it steps from is the same.
    let mut copy = sim.clone();
    assert!(format!("{copy:?}").contains("StepScratch"));
    for _ in 0..3 {
        sim.step().unwrap();
        copy.step().unwrap();
    }
    let bits = |v: &[[f64; 2]]| -> Vec<[u64; 2]> {
        v.iter().map(|q| [q[0].to_bits(), q[1].to_bits()]).collect()
    };
    assert_eq!(bits(&sim.particles.pos), bits(&copy.particles.pos));
    assert_eq!(bits(&sim.particles.vel), bits(&copy.particles.vel));
    assert_eq!(sim.particles.pressure, copy.particles.pressure);
    assert_eq!(sim.particles.free_surface, copy.particles.free_surface);
    assert!(sim.particles.max_speed() > 0.01, "the column must move");
}

#[test]
fn no_particle_outruns_the_neighbour_skin_at_courant_0_3() {
    // A column released against the right wall of a wider tank: the front runs
    // at the Courant limit, hits the wall and turns up it. The skin (2C + 0.1)
    // assumes that no particle moves more than C + 0.05 of its spacings from
    // r^k to r* (gravity and viscosity add to the speed the step was sized on).
    let courant = 0.3;
    let time = TimeParams {
        courant,
        ..TimeParams::default()
    };
    assert_eq!(time.skin(), 0.7);
    assert_eq!(
        TimeParams::default().skin(),
        0.5,
        "half a spacing at C = 0.2"
    );
    let mut sim = dam_break_column(0.025, SolverParams::default(), time);
    let mut largest: f64 = 0.0;
    while sim.time < 0.5 {
        let report = sim.step().expect("step");
        assert!(
            report.largest_move <= courant + 0.05,
            "step {}: a particle moved {} spacings",
            sim.step_count,
            report.largest_move
        );
        largest = largest.max(report.largest_move);
    }
    assert_eq!(sim.skin_overruns, 0);
    assert_eq!(sim.largest_move, largest);
    // The Courant limit did bind: the check was made on the fastest flow.
    assert!(largest > 0.9 * courant, "largest move {largest}");
}

#[test]
fn a_courant_number_above_one_half_is_refused() {
    let time = TimeParams {
        courant: 0.6,
        ..TimeParams::default()
    };
    let issues = time.issues();
    assert_eq!(issues.len(), 1);
    assert_eq!(issues[0].key, "time.courant");
    assert!(issues[0].message.starts_with("0.6: must be at most 0.5"));
}

#[test]
fn isolated_spray_is_measured_apart_from_the_bulk() {
    // Still water and one drop falling at 2 m/s, four spacings above the surface
    // (beyond r_e plus the skin): the drop's move is the isolated one.
    let mut sim = tank(
        0.3,
        0.6,
        1.0,
        |p| {
            p.push([0.15, 0.5], Kind::Fluid, L);
            let drop = p.len() - 1;
            p.vel[drop] = [0.0, -2.0];
        },
        SolverParams::default(),
        TimeParams {
            dt_max: Some(2e-3),
            ..TimeParams::default()
        },
    );
    // The first step finds the drop isolated; the second, sized with it as
    // spray, judges its move as spray.
    let first = sim.step().expect("step");
    assert_eq!(
        first.largest_isolated_move, 0.0,
        "no step has sized this one"
    );
    assert_eq!(sim.sized_isolated.iter().filter(|&&s| s).count(), 1);
    let report = sim.step().expect("step");
    // Δt = 2 ms (dt_max): u* = 2 m/s + 2 g Δt after two steps of gravity.
    let want = 2e-3 * (2.0 + 2.0 * 9.81 * 2e-3) / L;
    assert!(
        (report.largest_isolated_move - want).abs() < 1e-6 * want,
        "{} against {want}",
        report.largest_isolated_move
    );
    assert!(
        report.largest_move < 0.01,
        "still water: {}",
        report.largest_move
    );
    assert_eq!(sim.largest_isolated_move, report.largest_isolated_move);
    assert_eq!(sim.skin_overruns, 0);
}

/// Putting the particles back in spatial order every step changes the order
/// of the sums only: after 40 steps of a collapsing column the particles,
/// matched by id, are where they are without it to round-off, the PPE takes
/// the same iterations (the kept AMG hierarchy follows the new numbering), and
/// the dummies still mirror their own wall particles.
#[test]
fn reordering_changes_the_round_off_only() {
    let time = TimeParams {
        dt_max: Some(2e-3),
        ..TimeParams::default()
    };
    let run = |every: usize| {
        let solver = SolverParams {
            reorder_every: every,
            ..SolverParams::default()
        };
        let mut sim = dam_break_column(0.02, solver, time);
        let iterations: usize = (0..40)
            .map(|_| sim.step().expect("step").ppe.iterations)
            .sum();
        (sim, iterations)
    };
    let (plain, plain_iterations) = run(0);
    let (sorted, sorted_iterations) = run(1);
    let (p, q) = (&plain.particles, &sorted.particles);
    assert_eq!(p.id, (0..p.len() as u32).collect::<Vec<_>>());
    assert_ne!(q.id, p.id, "the column's flow must have changed the order");
    let at = |id: u32| q.id.iter().position(|&k| k == id).expect("every id once");
    let (mut worst_pos, mut worst_p) = (0.0f64, 0.0f64);
    for i in 0..p.len() {
        let k = at(p.id[i]);
        assert_eq!(q.kind[k], p.kind[i]);
        worst_pos = worst_pos
            .max((q.pos[k][0] - p.pos[i][0]).abs())
            .max((q.pos[k][1] - p.pos[i][1]).abs());
        worst_p = worst_p.max((q.pressure[k] - p.pressure[i]).abs());
        if p.wall_ref[i] != u32::MAX {
            let wall = q.wall_ref[k] as usize;
            assert_eq!(q.id[wall], p.id[p.wall_ref[i] as usize], "dummy {i}'s wall");
        }
    }
    let scale = p.pressure.iter().fold(0.0f64, |m, &x| m.max(x.abs()));
    assert!(
        plain.particles.max_speed() > 0.3,
        "the column must move: {}",
        plain.particles.max_speed()
    );
    // Measured: 4.5e-9 m and 7e-8 of the largest pressure (4 kPa), as two
    // PPE solves to the tolerance 1e-6 from data that differ in round-off
    // give (a pressure 1e-6 off moves a particle by about 1e-9 m a step
    // here; 1.3e-10 m with the source's divergence within r_e, before
    // 2026-12-23). The bound is 1e-6 of the spacing: a permutation that mixed
    // up two particles' arrays would move them by a spacing.
    assert!(worst_pos < 1e-6 * 0.02, "positions differ by {worst_pos} m");
    assert!(
        worst_p < 1e-6 * scale,
        "pressures differ by {worst_p} Pa of {scale}"
    );
    assert!(
        sorted_iterations <= plain_iterations + 4,
        "{sorted_iterations} iterations against {plain_iterations}"
    );
}

/// The free-surface band acts on the particles coarser than the finest size
/// only: a one-size run steps bit for bit alike with any band.
#[test]
fn the_surface_band_leaves_a_one_size_run_as_it_is() {
    let run = |surface_band: f64| {
        let solver = SolverParams {
            surface_band,
            ..SolverParams::default()
        };
        let mut sim = dam_break_column(0.02, solver, TimeParams::default());
        for _ in 0..12 {
            sim.step().expect("step");
        }
        sim
    };
    let (without, with) = (run(0.0), run(0.1));
    assert!(without.particles.max_speed() > 0.05, "the column must move");
    let bits = |s: &Simulation| -> Vec<u64> {
        s.particles
            .pos
            .iter()
            .flatten()
            .chain(&s.particles.pressure)
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&without), bits(&with));
}

/// The AMG smoother's weight (pressure/amg.rs, 0.95) is safe because the PPE
/// matrix is an M-matrix (no positive off-diagonal entry) with diagonally
/// dominant rows: checked at every step of a collapsing column, through the
/// impact on the far wall.
#[test]
fn the_ppe_matrix_stays_a_diagonally_dominant_m_matrix_as_the_column_collapses() {
    let mut sim = dam_break_column(0.02, SolverParams::default(), TimeParams::default());
    let mut least = f64::INFINITY;
    while sim.time < 0.5 {
        sim.step().expect("step");
        let margin = sim.system.matrix.least_dominance();
        assert!(
            margin >= -1e-12,
            "step {}: a row is short of dominance by {margin}",
            sim.step_count
        );
        least = least.min(margin);
        let a = &sim.system.matrix;
        for i in 0..a.n() {
            for k in a.row_start[i]..a.row_start[i + 1] {
                let off = a.col[k] as usize != i;
                assert!(
                    !off || a.val[k] <= 0.0,
                    "row {i}: off-diagonal {}",
                    a.val[k]
                );
            }
        }
    }
    // Rows away from the surface are exactly balanced (a Laplacian's row sums).
    assert!(least < 1e-9, "{least}");
}

/// The dummies' number density reads 0 in the output from the first frame on
/// (no operator reads their own sums, so the step computes none), and the
/// other particles' is the lattice's.
#[test]
fn dummies_show_no_number_density_from_the_start() {
    let mut sim = dam_break_column(0.02, SolverParams::default(), TimeParams::default());
    for step in 0..3 {
        let p = &sim.particles;
        for i in 0..p.len() {
            let n = p.number_density[i];
            match p.kind[i] {
                Kind::Dummy => assert_eq!(n, 0.0, "step {step}, dummy {i}"),
                _ => assert!(n > 0.0, "step {step}, particle {i}: {n}"),
            }
        }
        sim.step().expect("step");
    }
}
