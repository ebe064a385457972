//! Still-tank stability probe (A1 geometry): prints kinetic energy, RMS velocity
//! and the hydrostatic figures as the run goes. A development tool for the
//! stabiliser study of docs/STABILITY.md.
//!
//! `cargo run --release --example still_tank -- H_OVER_D END GRADIENT STAB COLLISION [DT]`
//! e.g. `... -- 25 3 p_min 4 off`.

use mrmps::analysis::hydrostatic_report;
use mrmps::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
use mrmps::params::{GradientForm, Physics, SolverParams, TimeParams};
use mrmps::{Particles, Simulation};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let hd: f64 = a.get(1).map_or(25.0, |s| s.parse().unwrap());
    let end: f64 = a.get(2).map_or(3.0, |s| s.parse().unwrap());
    let mut solver = SolverParams::default();
    solver.gradient = match a.get(3).map_or("p_min", |s| s.as_str()) {
        "conservative" => GradientForm::Conservative,
        "difference" => GradientForm::Difference,
        _ => GradientForm::PMin,
    };
    solver.pair_stabilizer.strength = a.get(4).map_or(0.0, |s| s.parse().unwrap());
    solver.collision.enabled = a.get(5).is_some_and(|s| s == "on");
    let l = 1.0 / hd;
    let mut p = Particles::default();
    fill_block(&mut p, &FluidBlock { origin: [0.0, 0.0], size: [1.0, 1.0] }, l);
    add_tank_walls(&mut p, &Tank { width: 1.0, height: 1.2 }, l, 4);
    let time = TimeParams {
        end,
        dt_max: a.get(6).map(|s| s.parse().unwrap()),
        ..TimeParams::default()
    };
    let domain = [[-0.2, -0.2], [1.2, 1.5]];
    let mut sim = Simulation::new(p, Physics::default(), solver, time, domain).unwrap();
    println!("particles {} dt_max {:.2e}", sim.particles.len(), sim.dt_max);
    let mut next = 0.0;
    let mut iters = 0usize;
    let mut steps = 0usize;
    while sim.time < end {
        match sim.step() {
            Ok(rep) => {
                iters += rep.ppe.iterations;
                steps += 1;
                if sim.time >= next {
                    let ke = sim.particles.kinetic_energy(1000.0);
                    let h = hydrostatic_report(&sim.particles, 1000.0, 9.81, 10);
                    println!(
                        "t {:.2} KE {:.3e} rms {:.3e} vmax {:.3e} surf {} deep {} slope {:.4} bin {:.4} it {:.0}",
                        sim.time, ke, h.rms_velocity, rep.max_speed, rep.surface_count,
                        h.deep_surface_particles, h.slope_ratio, h.binned_error, iters as f64 / steps as f64
                    );
                    next += 0.1;
                    iters = 0;
                    steps = 0;
                }
            }
            Err(e) => {
                println!("FAILED: {e}");
                break;
            }
        }
    }
}
