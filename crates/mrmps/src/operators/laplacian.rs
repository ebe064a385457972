//! Laplacian model, eq. 8 with λ of eq. 9:
//! ⟨∇²φ⟩_i = (2d / (n⁰ λ)) Σ (φ_j − φ_i) W(r_ij), at the Laplacian radius.

use super::{offset, DIM};
use crate::kernel::KernelKind;
use crate::neighbors::NeighborList;
use rayon::prelude::*;

/// What eq. 8 needs: the kernel, the Laplacian radius, n⁰ and λ⁰ at that radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaplacianModel {
    /// Weight function.
    pub kernel: KernelKind,
    /// Laplacian radius r_e,lap [m].
    pub re_lap: f64,
    /// n⁰ at the Laplacian radius.
    pub n0_lap: f64,
    /// λ⁰ of eq. 9 [m²].
    pub lambda0: f64,
}

impl LaplacianModel {
    /// The coefficient 2d/(n⁰λ)·W(r) of one pair in eq. 8, 0 outside `re_lap`.
    #[inline]
    pub fn pair_coefficient(&self, r: f64) -> f64 {
        2.0 * DIM / (self.n0_lap * self.lambda0) * self.kernel.weight(r, self.re_lap)
    }
}

/// Laplacian of a scalar field for particles with `want(i)`.
pub fn laplacian_scalar(
    pos: &[[f64; 2]],
    phi: &[f64],
    list: &NeighborList,
    m: &LaplacianModel,
    want: impl Fn(usize) -> bool + Sync,
) -> Vec<f64> {
    (0..pos.len())
        .into_par_iter()
        .map(|i| {
            if !want(i) {
                return 0.0;
            }
            list.of(i)
                .iter()
                .map(|&j| {
                    let j = j as usize;
                    let r = offset(pos, i, j).1;
                    m.pair_coefficient(r) * (phi[j] - phi[i])
                })
                .sum()
        })
        .collect()
}

/// Laplacian of a vector field (each component by eq. 8) for particles with `want(i)`.
pub fn laplacian_vector(
    pos: &[[f64; 2]],
    v: &[[f64; 2]],
    list: &NeighborList,
    m: &LaplacianModel,
    want: impl Fn(usize) -> bool + Sync,
) -> Vec<[f64; 2]> {
    (0..pos.len())
        .into_par_iter()
        .map(|i| {
            let mut s = [0.0; 2];
            if !want(i) {
                return s;
            }
            for &j in list.of(i) {
                let j = j as usize;
                let r = offset(pos, i, j).1;
                let c = m.pair_coefficient(r);
                s[0] += c * (v[j][0] - v[i][0]);
                s[1] += c * (v[j][1] - v[i][1]);
            }
            s
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operators::lattice;
    use crate::reference::ReferenceValues;

    fn model(kernel: KernelKind, r: &ReferenceValues) -> LaplacianModel {
        LaplacianModel {
            kernel,
            re_lap: r.re_lap,
            n0_lap: r.n0_lap,
            lambda0: r.lambda0,
        }
    }

    #[test]
    fn laplacian_of_a_quadratic_field_inside_a_lattice() {
        let l = 0.05;
        for k in [KernelKind::Zhang2012, KernelKind::Koshizuka1998] {
            let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
            let (pos, list) = lattice::square(24, l, r.re_lap);
            // φ = x² + 2y² + xy + x: ∇²φ = 6, exact for eq. 8 with λ⁰ on a lattice.
            let phi: Vec<f64> = pos
                .iter()
                .map(|p| p[0] * p[0] + 2.0 * p[1] * p[1] + p[0] * p[1] + p[0])
                .collect();
            let lap = laplacian_scalar(&pos, &phi, &list, &model(k, &r), |_| true);
            let inner = lattice::interior(24, l, r.re_lap);
            assert!(!inner.is_empty());
            for i in inner {
                assert!((lap[i] - 6.0).abs() < 1e-8, "{:?}: {}", k, lap[i]);
            }
        }
    }

    #[test]
    fn vector_laplacian_matches_scalar_componentwise() {
        let l = 0.1;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = lattice::square(12, l, r.re_lap);
        let v: Vec<[f64; 2]> = pos.iter().map(|p| [p[0].sin(), p[1] * p[0]]).collect();
        let vx: Vec<f64> = v.iter().map(|a| a[0]).collect();
        let lv = laplacian_vector(&pos, &v, &list, &model(k, &r), |_| true);
        let lx = laplacian_scalar(&pos, &vx, &list, &model(k, &r), |_| true);
        for i in 0..pos.len() {
            assert!((lv[i][0] - lx[i]).abs() < 1e-12);
        }
    }
}
