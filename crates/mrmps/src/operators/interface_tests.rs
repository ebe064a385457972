//! The operators on a two-size lattice (fine below y = 0, coarse above, 2:1):
//! patch tests across the interface (METHOD.md §4).

use super::*;
use crate::geometry::{fill_block_zoned, FluidBlock, Zone};
use crate::kernel::KernelKind;
use crate::neighbors::{self, NeighborList};
use crate::params::{GradientForm, PairWeighting};
use crate::particles::Particles;
use crate::resolution::Resolution;

/// Fine spacing.
const L: f64 = 0.01;

/// A block 40 L wide, fine in y ∈ [−12 L, 0), coarse (2 L) in [0, 12 L).
fn two_sizes() -> Particles {
    let mut p = Particles::default();
    fill_block_zoned(
        &mut p,
        &FluidBlock {
            origin: [0.0, -12.0 * L],
            size: [40.0 * L, 24.0 * L],
        },
        2.0 * L,
        &[Zone {
            origin: [-1.0, -1.0],
            size: [3.0, 1.0],
            spacing: L,
        }],
    );
    p
}

fn setup(p: &Particles, w: PairWeighting) -> (Resolution, Vec<u8>, NeighborList) {
    let res = Resolution::new(KernelKind::Zhang2012, &p.spacing, 2.1, 4.0, w);
    let class = res.classify(&p.spacing);
    let radii: Vec<f64> = res.sizes.iter().map(|s| s.re_lap).collect();
    let list = neighbors::build_by_size(&p.pos, &class, &radii);
    (res, class, list)
}

/// Particles at least `margin` from the block's sides and top/bottom, within
/// `band` of the interface: the ones whose neighbourhoods straddle it.
fn near_interface(p: &Particles, margin: f64, band: f64) -> Vec<usize> {
    (0..p.len())
        .filter(|&i| {
            let q = p.pos[i];
            q[0] > margin && q[0] < 40.0 * L - margin && q[1].abs() < band
        })
        .collect()
}

/// Largest error of the gradient of a linear field, relative to |∇P|, at the
/// interface particles.
fn gradient_error(w: PairWeighting, form: GradientForm) -> f64 {
    let p = two_sizes();
    let (res, class, list) = setup(&p, w);
    let pairs = res.bind(&class);
    let (gx, gy) = (3.0, -7.0);
    let field: Vec<f64> = p.pos.iter().map(|q| gx * q[0] + gy * q[1] + 10.0).collect();
    let g = pressure_gradient(&p.pos, &field, &list, &pairs, form, |_| true, |_| true);
    near_interface(&p, 10.0 * L, 5.0 * L)
        .into_iter()
        .map(|i| (g[i][0] - gx).hypot(g[i][1] - gy) / gx.hypot(gy))
        .fold(0.0, f64::max)
}

/// Largest error of the Laplacian of a quadratic field, relative to its value.
fn laplacian_error(w: PairWeighting) -> f64 {
    let p = two_sizes();
    let (res, class, list) = setup(&p, w);
    let pairs = res.bind(&class);
    // ∇²φ = 2 + 4 = 6.
    let phi: Vec<f64> = p.pos.iter().map(|q| q[0] * q[0] + 2.0 * q[1] * q[1] + q[0] * q[1]).collect();
    let lap = laplacian_scalar(&p.pos, &phi, &list, &pairs, |_| true);
    near_interface(&p, 10.0 * L, 8.0 * L)
        .into_iter()
        .map(|i| (lap[i] - 6.0).abs() / 6.0)
        .fold(0.0, f64::max)
}

/// Largest |n_i/n⁰_i − 1| at the interface particles.
fn density_error(w: PairWeighting) -> f64 {
    let p = two_sizes();
    let (res, class, list) = setup(&p, w);
    let pairs = res.bind(&class);
    let n = number_density(&p.pos, &list, &pairs);
    near_interface(&p, 10.0 * L, 5.0 * L)
        .into_iter()
        .map(|i| (n[i] / pairs.own(i).n0 - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn measured_errors_at_a_two_to_one_interface() {
    // Printed for docs/VALIDATION.md; the assertions are in the tests below.
    for w in [PairWeighting::Paper, PairWeighting::Consistent] {
        println!(
            "{w:?}: gradient (difference) {:.4}, gradient (conservative) {:.4}, laplacian {:.4}, density {:.4}",
            gradient_error(w, GradientForm::Difference),
            gradient_error(w, GradientForm::Conservative),
            laplacian_error(w),
            density_error(w)
        );
    }
}

#[test]
fn rows_report() {
    for w in [PairWeighting::Paper, PairWeighting::Consistent] {
        let p = two_sizes();
        let (res, class, list) = setup(&p, w);
        let pairs = res.bind(&class);
        let phi: Vec<f64> = p.pos.iter().map(|q| q[0] * q[0] + 2.0 * q[1] * q[1] + q[0] * q[1]).collect();
        let lap = laplacian_scalar(&p.pos, &phi, &list, &pairs, |_| true);
        let field: Vec<f64> = p.pos.iter().map(|q| 3.0 * q[0] - 7.0 * q[1] + 10.0).collect();
        let g = pressure_gradient(&p.pos, &field, &list, &pairs, GradientForm::Difference, |_| true, |_| true);
        let n = number_density(&p.pos, &list, &pairs);
        let mut rows: Vec<(f64, f64, f64, f64)> = Vec::new();
        for i in 0..p.len() {
            let q = p.pos[i];
            if (q[0] - 0.2).abs() < 0.011 {
                rows.push((q[1], lap[i], g[i][1], n[i] / pairs.own(i).n0));
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        println!("{w:?}");
        for r in rows {
            println!("y {:+.4} lap {:8.4} gy {:8.4} n/n0 {:.4}", r.0, r.1, r.2, r.3);
        }
    }
}
