//! Corrected gradient (Khayyer & Gotoh 2011; Randles & Libersky 1996): the
//! moment matrix M_i = (d/n⁰) Σ_j W_ij r̂_ij r̂_ijᵀ is the identity on a perfect
//! square lattice and drifts from it as the lattice deforms. Multiplying a
//! particle's gradient by M_i⁻¹ makes it exact for every linear field on any
//! neighbourhood, so a hydrostatic pressure balances gravity however the
//! particles sit (docs/STABILITY.md §4: without it, the gradient error of the
//! hydrostatic field is a force proportional to ρ g × the local strain, which
//! feeds growing shear waves).

use super::{collect_into, offset_within, DIM};
use crate::neighbors::NeighborList;
use crate::resolution::Pairs;

/// A 2×2 matrix, row-major.
pub type Mat2 = [[f64; 2]; 2];

/// The identity, which leaves a gradient unchanged.
pub const IDENTITY: Mat2 = [[1.0, 0.0], [0.0, 1.0]];

/// M_i⁻¹ for every particle with `want(i)`, summed over the neighbours inside
/// r_e,ij. Where M_i is ill-conditioned (a particle with a
/// one-sided or sparse neighbourhood: smallest eigenvalue of M_i below
/// `min_eigenvalue`), or `want(i)` is false, the
/// identity is returned and the gradient is left as it is.
pub fn inverse_moment_matrices(
    pos: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    min_eigenvalue: f64,
    want: impl Fn(usize) -> bool + Sync,
) -> Vec<Mat2> {
    let mut out = Vec::new();
    inverse_moment_matrices_into(&mut out, pos, list, pairs, min_eigenvalue, want);
    out
}

/// [`inverse_moment_matrices`] written into `out`, reusing its allocation.
pub fn inverse_moment_matrices_into(
    out: &mut Vec<Mat2>,
    pos: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    min_eigenvalue: f64,
    want: impl Fn(usize) -> bool + Sync,
) {
    let kernel = pairs.kernel();
    collect_into(out, pos.len(), |i| {
        if !want(i) {
            return IDENTITY;
        }
        let n0 = pairs.own(i).n0;
        let mut m = [[0.0; 2]; 2];
        for &j in list.of(i) {
            let j = j as usize;
            let c = pairs.pair(i, j);
            let Some((d, r)) = offset_within(pos, i, j, c.re) else {
                continue;
            };
            let w = DIM / n0 * c.gradient * kernel.weight(r, c.re) / (r * r);
            m[0][0] += w * d[0] * d[0];
            m[0][1] += w * d[0] * d[1];
            m[1][1] += w * d[1] * d[1];
        }
        m[1][0] = m[0][1];
        let half_trace = 0.5 * (m[0][0] + m[1][1]);
        let smallest = half_trace - (half_trace * half_trace - det(&m)).max(0.0).sqrt();
        if smallest < min_eigenvalue {
            return IDENTITY;
        }
        inverse(&m)
    });
}

/// The determinant of `m`.
#[inline]
pub fn det(m: &Mat2) -> f64 {
    m[0][0] * m[1][1] - m[0][1] * m[1][0]
}

/// M⁻¹, for a matrix the caller has checked is far enough from singular.
#[inline]
pub fn inverse(m: &Mat2) -> Mat2 {
    let d = det(m);
    [[m[1][1] / d, -m[0][1] / d], [-m[1][0] / d, m[0][0] / d]]
}

/// y = M x.
#[inline]
pub fn apply(m: &Mat2, x: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * x[0] + m[0][1] * x[1],
        m[1][0] * x[0] + m[1][1] * x[1],
    ]
}

/// Each vector of `v` multiplied by its matrix of `m` ([`apply`]): a corrected
/// gradient from the plain one and the M_i⁻¹ of the same particles.
pub fn apply_each(v: &mut [[f64; 2]], m: &[Mat2]) {
    for (x, m) in v.iter_mut().zip(m) {
        *x = apply(m, *x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::neighbors;
    use crate::operators::pressure_gradient;
    use crate::params::GradientForm;
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    /// A lattice with every particle displaced at random by up to 0.2 L.
    fn jittered(n: usize, l: f64, radius: f64) -> (Vec<[f64; 2]>, NeighborList) {
        let mut seed = 12345u64;
        let mut rand = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut pos = Vec::new();
        for j in 0..n {
            for i in 0..n {
                pos.push([(i as f64 + 0.4 * rand()) * l, (j as f64 + 0.4 * rand()) * l]);
            }
        }
        let list = neighbors::build(&pos, radius);
        (pos, list)
    }

    #[test]
    fn identity_on_a_perfect_lattice() {
        let l = 0.1;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = crate::operators::lattice::square(12, l, r.re);
        let inv = inverse_moment_matrices(
            &pos,
            &list,
            &Resolution::uniform(k, r).bind(&[]),
            0.5,
            |_| true,
        );
        for i in crate::operators::lattice::interior(12, l, 2.5 * l) {
            for a in 0..2 {
                for b in 0..2 {
                    assert!(
                        (inv[i][a][b] - IDENTITY[a][b]).abs() < 1e-12,
                        "{:?}",
                        inv[i]
                    );
                }
            }
        }
    }

    #[test]
    fn corrected_gradient_is_exact_for_a_linear_field_on_a_disordered_lattice() {
        let l = 0.1;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let n = 14;
        let (pos, list) = jittered(n, l, r.re);
        let p: Vec<f64> = pos
            .iter()
            .map(|q| 3.0 * q[0] - 7.0 * q[1] + 100.0)
            .collect();
        let inner = |i: usize| {
            let q = pos[i];
            let (lo, hi) = (2.5 * l, (n as f64 - 3.5) * l);
            q[0] > lo && q[0] < hi && q[1] > lo && q[1] < hi
        };
        let g = pressure_gradient(
            &pos,
            &p,
            &list,
            &Resolution::uniform(k, r).bind(&[]),
            GradientForm::Difference,
            |_| true,
        );
        let inv = inverse_moment_matrices(
            &pos,
            &list,
            &Resolution::uniform(k, r).bind(&[]),
            0.5,
            |_| true,
        );
        let mut worst_raw: f64 = 0.0;
        for i in (0..pos.len()).filter(|&i| inner(i)) {
            let c = apply(&inv[i], g[i]);
            assert!(
                (c[0] - 3.0).abs() < 1e-9 && (c[1] + 7.0).abs() < 1e-9,
                "{c:?}"
            );
            worst_raw = worst_raw.max((g[i][1] + 7.0).abs());
        }
        // The uncorrected gradient is visibly wrong there: the test has teeth.
        assert!(worst_raw > 0.5, "raw error {worst_raw}");
    }
}
