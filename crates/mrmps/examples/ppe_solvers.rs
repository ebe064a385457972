//! Compares the PPE preconditioners on the pressure equation of a still tank
//! (a column 2H wide and H high, H/d given), cold-started from zero on the
//! hydrostatic right-hand side −ρ|g|·(Laplacian of the hydrostatic field), so the
//! solve has to build the whole smooth pressure field.
//!
//! `cargo run --release -p mrmps --example ppe_solvers -- 30 60 120 240`
//! prints, per size and preconditioner: unknowns, set-up and solve time, iterations,
//! and the solve time in mat-vecs of the PPE matrix (the measure of issue 5).

use mrmps::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
use mrmps::kernel::KernelKind;
use mrmps::neighbors;
use mrmps::params::Preconditioner;
use mrmps::particles::{Kind, Particles};
use mrmps::pressure::amg::{AmgHierarchy, AmgSettings};
use mrmps::pressure::assemble::PpeCoefficients;
use mrmps::pressure::{assemble_ppe, solve_pcg_with, Preconditioning};
use mrmps::reference::ReferenceValues;
use mrmps::resolution::Resolution;
use std::time::Instant;

fn main() {
    // Run on a rayon worker: a parallel loop called from outside the pool pays a
    // thread hand-over each time.
    rayon::scope(|_| compare());
}

fn compare() {
    let sizes: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("H/d values"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![30.0, 60.0, 120.0]
    } else {
        sizes
    };
    println!(
        "{:>6} {:>8} {:>7} {:>9} {:>9} {:>6} {:>10} {:>8}",
        "H/d", "unknowns", "precond", "setup ms", "solve ms", "iter", "mat-vecs", "levels"
    );
    for hd in sizes {
        let h = 0.6;
        let l = h / hd;
        let mut p = Particles::default();
        fill_block(
            &mut p,
            &FluidBlock {
                origin: [0.0, 0.0],
                size: [2.0 * h, h],
            },
            l,
        );
        add_tank_walls(
            &mut p,
            &Tank {
                width: 2.0 * h,
                height: 1.5 * h,
            },
            l,
            4,
        );
        let r = ReferenceValues::from_lattice(KernelKind::Zhang2012, l, 2.1, 4.0);
        let list = neighbors::build(&p.pos, r.re_lap);
        let surface: Vec<bool> = (0..p.len())
            .map(|i| p.pos[i][1] > h - 1.5 * l && p.kind[i] != Kind::Dummy)
            .collect();
        let source = vec![-1000.0 * 9.81 / l; p.len()];
        let res = Resolution::uniform(KernelKind::Zhang2012, r);
        let c = PpeCoefficients {
            pairs: res.bind(&[]),
            compressibility_diagonal: 0.0,
            surface_penalty: &[],
        };
        let sys = assemble_ppe(&p.pos, &p.kind, &surface, &list, &source, &c);
        let n = sys.rhs.len();
        // Time of one mat-vec, the unit of the comparison.
        let mut y = vec![0.0; n];
        let reps = 20;
        let t = Instant::now();
        for _ in 0..reps {
            sys.matrix.mul_into(&sys.rhs, &mut y);
        }
        let matvec = t.elapsed().as_secs_f64() / reps as f64;
        let kinds = if std::env::var("AMG").is_ok() {
            vec![Preconditioner::Amg]
        } else {
            vec![
                Preconditioner::Jacobi,
                Preconditioner::Ic0,
                Preconditioner::Amg,
            ]
        };
        for kind in kinds {
            let t0 = Instant::now();
            let m = match (kind, std::env::var("AMG")) {
                // AMG="θ,scale,sweeps,ω[,k-cycle 0|1]" tries other settings.
                (Preconditioner::Amg, Ok(v)) => {
                    let f: Vec<f64> = v.split(',').map(|x| x.parse().unwrap()).collect();
                    let s = AmgSettings {
                        strength: f[0],
                        coarse_scale: f[1],
                        sweeps: f[2] as usize,
                        jacobi_weight: f[3],
                        k_cycle: f.get(4).is_none_or(|&k| k != 0.0),
                        ..AmgSettings::default()
                    };
                    Preconditioning::Amg(AmgHierarchy::build(&sys.matrix, s))
                }
                _ => Preconditioning::new(&sys.matrix, kind),
            };
            let t1 = Instant::now();
            let mut x = vec![0.0; n];
            let s = solve_pcg_with(&sys.matrix, &sys.rhs, &mut x, 1e-8, 50_000, &m);
            let t2 = Instant::now();
            let levels = match &m {
                Preconditioning::Amg(h) => format!("{:?} oc {:.2}", h.sizes, h.operator_complexity),
                _ => String::new(),
            };
            let (setup, solve) = ((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64());
            println!(
                "{:>6} {:>8} {:>7} {:>9.1} {:>9.1} {:>6} {:>10.1} {}",
                hd,
                n,
                format!("{kind:?}"),
                setup * 1e3,
                solve * 1e3,
                s.iterations,
                (setup + solve) / matvec,
                levels
            );
            assert!(s.converged);
        }
    }
}
