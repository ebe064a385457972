//! Steps a run from its checkpoint and prints, for every step whose kinetic
//! energy grows, where the energy came from: the particle whose kinetic energy
//! grew most, its pressure, number density and surface flag, and its
//! neighbourhood. A tool for the dam-break instabilities (docs/VALIDATION.md).
//!
//! `cargo run --release -p mrmps --example diagnose_steps -- RUN_DIR STEPS [KEY=VALUE ...]`
//! where KEY is a `solver.*` key, e.g. `solver.compressibility=4.5e-10`.

use mrmps::io::checkpoint;
use mrmps::params::{Physics, SolverParams, TimeParams};
use mrmps::Kind;
use std::path::PathBuf;

fn table<T: serde::de::DeserializeOwned + Default>(case: &toml::Table, key: &str) -> T {
    case.get(key)
        .map(|v| v.clone().try_into().expect("a valid table"))
        .unwrap_or_default()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let steps: usize = args[2].parse().expect("a step count");
    let ck = checkpoint::load(&dir.join("checkpoint.bin")).expect("checkpoint");
    let mut case: toml::Table = ck.case_toml.parse().expect("case");
    for kv in &args[3..] {
        let (k, v) = kv.split_once('=').expect("KEY=VALUE");
        let value: toml::Value = format!("x = {v}").parse::<toml::Table>().unwrap()["x"].clone();
        let path: Vec<&str> = k.split('.').collect();
        let mut t = &mut case;
        for part in &path[..path.len() - 1] {
            t = t
                .entry(part.to_string())
                .or_insert(toml::Value::Table(Default::default()))
                .as_table_mut()
                .expect("a table");
        }
        t.insert(path[path.len() - 1].to_string(), value);
    }
    let physics: Physics = table(&case, "physics");
    let solver: SolverParams = table(&case, "solver");
    let time: TimeParams = table(&case, "time");
    let domain = [[-1e3, -1e3], [1e3, 1e3]];
    let mut sim = ck
        .state
        .restore(physics, solver, time, domain)
        .expect("restore");
    let rho = sim.physics.density;
    let ke_of = |p: &mrmps::Particles, i: usize| {
        0.5 * p.mass(i, rho) * (p.vel[i][0].powi(2) + p.vel[i][1].powi(2))
    };
    // REGION=x0,x1,y0,y1 prints the fluid pressure there at every step instead.
    let region: Option<Vec<f64>> = std::env::var("REGION").ok().map(|r| {
        r.split(',')
            .map(|v| v.parse().expect("REGION=x0,x1,y0,y1"))
            .collect()
    });
    for _ in 0..steps {
        if let Some(b) = &region {
            let report = sim.step().expect("step");
            let p = &sim.particles;
            let inside: Vec<usize> = (0..p.len())
                .filter(|&i| {
                    let q = p.pos[i];
                    p.kind[i] == Kind::Fluid
                        && q[0] > b[0]
                        && q[0] < b[1]
                        && q[1] > b[2]
                        && q[1] < b[3]
                })
                .collect();
            let zero = inside.iter().filter(|&&i| p.pressure[i] == 0.0).count();
            let mean =
                inside.iter().map(|&i| p.pressure[i]).sum::<f64>() / inside.len().max(1) as f64;
            println!(
                "t {:.5} dt {:.2e} region: {} fluid, {:.0} % at p = 0, mean p {mean:.0} Pa; PPE its {}",
                sim.time,
                report.dt,
                inside.len(),
                100.0 * zero as f64 / inside.len().max(1) as f64,
                report.ppe.iterations
            );
            continue;
        }
        let before = sim.particles.clone();
        let ke0 = before.kinetic_energy(rho);
        let report = match sim.step() {
            Ok(r) => r,
            Err(e) => {
                println!("stopped: {e}");
                return;
            }
        };
        let p = &sim.particles;
        let ke1 = p.kinetic_energy(rho);
        if ke1 <= ke0 + 1e-3 * ke0 {
            continue;
        }
        let (mut best, mut gain) = (0, f64::MIN);
        for i in 0..p.len().min(before.len()) {
            if p.kind[i] == Kind::Fluid {
                let g = ke_of(p, i) - ke_of(&before, i);
                if g > gain {
                    (best, gain) = (i, g);
                }
            }
        }
        let q = p.pos[best];
        let (mut sizes, mut surf, mut pmax) = (std::collections::BTreeMap::new(), 0, 0.0f64);
        for j in 0..p.len() {
            let r = (p.pos[j][0] - q[0]).hypot(p.pos[j][1] - q[1]);
            if j != best && r < 4.0 * p.spacing[best] {
                *sizes.entry(format!("{}", p.spacing[j])).or_insert(0) += 1;
                surf += p.free_surface[j] as usize;
                pmax = pmax.max(p.pressure[j]);
            }
        }
        println!(
            "t {:.5} dt {:.2e} KE {ke0:.1} -> {ke1:.1} (+{:.1}); most: particle {best} at ({:.3}, {:.3}) L {} gained {gain:.2} J/m, |u| {:.2} -> {:.2}, p {:.0}, n {:.2}, surface {}; within 4 L: {sizes:?}, {surf} surface, max p {pmax:.0}; PPE its {}",
            sim.time - report.dt,
            report.dt,
            ke1 - ke0,
            q[0],
            q[1],
            p.spacing[best],
            before.vel[best][0].hypot(before.vel[best][1]),
            p.vel[best][0].hypot(p.vel[best][1]),
            p.pressure[best],
            p.number_density[best],
            p.free_surface[best],
            report.ppe.iterations,
        );
    }
}
