//! Free-surface detection: the asymmetry vector F of eq. 13,
//! F_i = (d/n⁰) Σ (r_i − r_j) W(r_ij) / |r_i − r_j|, optionally with the
//! number-density pre-test of eq. 12.

use crate::neighbors::NeighborList;
use crate::operators::{collect_into, offset, offset_within, DIM};
use crate::params::SurfaceDetection;
use crate::reference::ReferenceValues;
use crate::resolution::Pairs;

/// Thresholds of the test, in units of the particle's own reference lattice.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceTest {
    /// Which test.
    pub method: SurfaceDetection,
    /// Surface when |F| > `alpha`·|F|⁰.
    pub alpha: f64,
    /// n < `beta_low`·n⁰: surface.
    pub beta_low: f64,
    /// n > `beta_high`·n⁰: interior.
    pub beta_high: f64,
    /// Relative shift of the thresholds in favour of the particle's last flag
    /// (0: none): see [`SurfaceTest::is_surface_after`].
    pub hysteresis: f64,
}

/// |F_i| of eq. 13 at the pair radius for every particle (all kinds as
/// neighbours), each neighbour with the pair's divergence weight.
pub fn asymmetry(pos: &[[f64; 2]], list: &NeighborList, pairs: &Pairs) -> Vec<f64> {
    let mut out = Vec::new();
    asymmetry_into(&mut out, pos, list, pairs);
    out
}

/// [`asymmetry`] written into `out`, reusing its allocation.
pub fn asymmetry_into(out: &mut Vec<f64>, pos: &[[f64; 2]], list: &NeighborList, pairs: &Pairs) {
    let kernel = pairs.kernel();
    collect_into(out, pos.len(), |i| {
        let mut f = [0.0; 2];
        for &j in list.of(i) {
            let j = j as usize;
            let c = pairs.pair(i, j);
            let Some((d, r)) = offset_within(pos, i, j, c.re) else {
                continue;
            };
            let w = c.divergence * kernel.weight(r, c.re) / r;
            f[0] -= d[0] * w;
            f[1] -= d[1] * w;
        }
        // √(x² + y²), not libm's `hypot` (0.9 % of a late step in a profile,
        // docs/PERFORMANCE.md): |F| is only compared with the thresholds of
        // eq. 13, and F never comes near overflow.
        DIM / pairs.own(i).n0 * (f[0] * f[0] + f[1] * f[1]).sqrt()
    });
}

impl SurfaceTest {
    /// Is a particle with number density `n` and asymmetry `f` on the free
    /// surface? `own` holds n⁰ and |F|⁰ of its size.
    pub fn is_surface(&self, n: f64, f: f64, own: &ReferenceValues) -> bool {
        self.with_shift(0.0, n, f, own)
    }

    /// [`is_surface`](Self::is_surface) for a particle whose last flag was
    /// `was`, with every threshold moved by the factor `hysteresis` in favour
    /// of that flag (|F| > α(1 ± h)|F|⁰, n < β_low(1 ∓ h)n⁰, n > β_high(1 ∓ h)n⁰),
    /// so that a particle that sits at a threshold does not flip every step.
    pub fn is_surface_after(&self, was: bool, n: f64, f: f64, own: &ReferenceValues) -> bool {
        let h = if was {
            -self.hysteresis
        } else {
            self.hysteresis
        };
        self.with_shift(h, n, f, own)
    }

    fn with_shift(&self, h: f64, n: f64, f: f64, own: &ReferenceValues) -> bool {
        let by_vector = f > self.alpha * (1.0 + h) * own.f0;
        match self.method {
            SurfaceDetection::Vector => by_vector,
            SurfaceDetection::VectorAndDensity => {
                if n < self.beta_low * (1.0 - h) * own.n0 {
                    true
                } else if n > self.beta_high * (1.0 - h) * own.n0 {
                    false
                } else {
                    by_vector
                }
            }
        }
    }
}

/// The factor P of the free-surface band (`solver.surface_band` = δ): a
/// particle that is not free surface and whose number density is
/// x = n/n⁰ < β_low + δ gets its PPE row's diagonal (the Laplacian's part)
/// multiplied by 1 + P with σ = (β_low + δ − x)/(2δ) and P = σ/(1 − σ): 0 at
/// x = β_low + δ, 1 at β_low, growing without bound towards β_low − δ, where
/// the particle becomes free surface (P = 0 imposed). Its pressure then falls
/// to zero continuously as the particle thins out, where the test alone
/// switches it between a solved pressure and zero in one step. The matrix
/// changes on its diagonal only, so it stays symmetric positive definite.
/// Written for this code (a continuous Dirichlet switch); σ stops at
/// 1 − 1e-6, so P ≤ 1e6.
pub fn band_penalty(x: f64, beta_low: f64, band: f64) -> f64 {
    if band <= 0.0 {
        return 0.0;
    }
    let sigma = ((beta_low + band - x) / (2.0 * band)).clamp(0.0, 0.999_999);
    sigma / (1.0 - sigma)
}

/// Particles that are on the free surface or have a free-surface particle
/// within their pair radius r_e,ij.
pub fn near_surface(
    pos: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    free_surface: &[bool],
) -> Vec<bool> {
    let mut out = Vec::new();
    near_surface_into(&mut out, pos, list, pairs, free_surface);
    out
}

/// [`near_surface`] written into `out`, reusing its allocation.
pub fn near_surface_into(
    out: &mut Vec<bool>,
    pos: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    free_surface: &[bool],
) {
    collect_into(out, pos.len(), |i| {
        free_surface[i]
            || list.of(i).iter().any(|&j| {
                let j = j as usize;
                free_surface[j] && offset(pos, i, j).1 < pairs.pair(i, j).re
            })
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::operators::{lattice, number_density};
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    /// P of the band: 0 above β_low + δ, 1 at β_low, growing without bound
    /// towards β_low − δ and never decreasing as n falls; 0 without a band.
    #[test]
    fn band_penalty_rises_continuously_from_the_interior_to_the_surface() {
        let (low, band) = (0.8, 0.03);
        assert_eq!(band_penalty(0.84, low, band), 0.0);
        assert_eq!(band_penalty(low + band, low, band), 0.0);
        assert!((band_penalty(low, low, band) - 1.0).abs() < 1e-12);
        assert!(band_penalty(low - band + 1e-4, low, band) > 100.0);
        assert!(band_penalty(low - 0.1, low, band) <= 1e6);
        let xs: Vec<f64> = (0..=100)
            .map(|k| low + band - k as f64 * 2.0 * band / 100.0)
            .collect();
        for w in xs.windows(2) {
            assert!(band_penalty(w[1], low, band) >= band_penalty(w[0], low, band));
        }
        // Continuous: no jump between neighbouring densities inside the band.
        let (a, b) = (
            band_penalty(0.805, low, band),
            band_penalty(0.8051, low, band),
        );
        assert!((a - b).abs() < 1e-2);
        assert_eq!(band_penalty(0.5, low, 0.0), 0.0);
    }

    #[test]
    fn hysteresis_moves_the_thresholds_towards_the_last_flag() {
        let own = ReferenceValues::from_lattice(KernelKind::Zhang2012, 0.1, 2.1, 4.0);
        let t = SurfaceTest {
            method: SurfaceDetection::VectorAndDensity,
            alpha: 0.9,
            beta_low: 0.8,
            beta_high: 0.97,
            hysteresis: 0.1,
        };
        let n_mid = 0.9 * own.n0;
        // |F| just above α|F|⁰: surface for a particle that was surface, not
        // for one that was interior (its threshold is α·1.1).
        let f = 0.95 * own.f0;
        assert!(t.is_surface(n_mid, f, &own));
        assert!(t.is_surface_after(true, n_mid, f, &own));
        assert!(!t.is_surface_after(false, n_mid, f, &own));
        // |F| just below α|F|⁰ stays surface for a surface particle (α·0.9).
        let f = 0.85 * own.f0;
        assert!(!t.is_surface(n_mid, f, &own));
        assert!(t.is_surface_after(true, n_mid, f, &own));
        assert!(!t.is_surface_after(false, n_mid, f, &own));
        // n just below β_low n⁰: surface by density unless it was interior
        // (β_low·0.9); just above β_high n⁰: interior unless it was surface.
        assert!(!t.is_surface_after(false, 0.79 * own.n0, 0.0, &own));
        assert!(t.is_surface_after(true, 0.79 * own.n0, 0.0, &own));
        assert!(t.is_surface_after(true, 0.98 * own.n0, 10.0 * own.f0, &own));
        assert!(!t.is_surface_after(false, 0.98 * own.n0, 10.0 * own.f0, &own));
        // Without hysteresis the last flag does not matter.
        let plain = SurfaceTest {
            hysteresis: 0.0,
            ..t
        };
        for (n, f) in [
            (n_mid, 0.95 * own.f0),
            (n_mid, 0.85 * own.f0),
            (0.79 * own.n0, 0.0),
        ] {
            assert_eq!(
                plain.is_surface_after(true, n, f, &own),
                plain.is_surface(n, f, &own)
            );
            assert_eq!(
                plain.is_surface_after(false, n, f, &own),
                plain.is_surface(n, f, &own)
            );
        }
    }

    #[test]
    fn flags_exactly_the_top_rows_of_a_block() {
        let l = 0.1;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = lattice::square(12, l, r.re_lap);
        let n = number_density(&pos, &list, &Resolution::uniform(k, r).bind(&[]));
        let f = asymmetry(&pos, &list, &Resolution::uniform(k, r).bind(&[]));
        for method in [SurfaceDetection::Vector, SurfaceDetection::VectorAndDensity] {
            let t = SurfaceTest {
                method,
                alpha: 0.9,
                beta_low: 0.8,
                beta_high: 0.97,
                hysteresis: 0.0,
            };
            for (i, q) in pos.iter().enumerate() {
                let edge = q[0] < 0.5 * l || q[1] < 0.5 * l || q[0] > 10.5 * l || q[1] > 10.5 * l;
                let deep = q[0] > 2.5 * l && q[1] > 2.5 * l && q[0] < 8.5 * l && q[1] < 8.5 * l;
                if edge {
                    assert!(t.is_surface(n[i], f[i], &r), "{method:?} edge {q:?}");
                }
                if deep {
                    assert!(!t.is_surface(n[i], f[i], &r), "{method:?} interior {q:?}");
                }
            }
        }
        // On the flat top row (not a corner) |F| equals |F|⁰.
        let top_middle = 11 * 12 + 6;
        assert!((f[top_middle] - r.f0).abs() < 1e-12);
    }

    #[test]
    fn near_surface_marks_the_rows_within_the_radius_of_the_surface() {
        let l = 0.1;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = lattice::square(12, l, r.re_lap);
        // Only the top row (y = 11 L) is surface: rows 9 and 10 are within
        // r_e = 2.1 L of it (distances 2 L and L straight up), row 8 is not
        // (3 L up, √10 L diagonally).
        let surface: Vec<bool> = pos.iter().map(|q| q[1] > 10.5 * l).collect();
        let near = near_surface(&pos, &list, &Resolution::uniform(k, r).bind(&[]), &surface);
        for (i, q) in pos.iter().enumerate() {
            let row = (q[1] / l).round() as i64;
            assert_eq!(near[i], row >= 9, "row {row} at {q:?}");
        }
    }
}
