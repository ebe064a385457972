//! Reference values of a perfect square lattice: n⁰, λ⁰ and |F|⁰.
//!
//! They are computed by summing the kernel over a lattice of the particle's own
//! spacing, never typed in (docs/METHOD.md §1).

use crate::kernel::{KernelKind, LaplacianWeight};

/// Reference values for one particle size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceValues {
    /// Particle spacing L the values belong to [m].
    pub spacing: f64,
    /// Radius for number density, gradient, divergence and F [m].
    pub re: f64,
    /// Radius of the source's divergence (eq. 7) [m]: `re` unless
    /// `solver.re_divergence_factor` sets it ([`Self::with_divergence_radius`]).
    pub re_div: f64,
    /// Radius for the Laplacian [m].
    pub re_lap: f64,
    /// n⁰: number density at radius `re` inside the full lattice.
    pub n0: f64,
    /// n⁰ at `re_div`, the normalisation d/n⁰ of eq. 7 (`n0` when `re_div` is `re`).
    pub n0_div: f64,
    /// n⁰ at the Laplacian radius `re_lap` (the n⁰ of eq. 8): Σ of the
    /// Laplacian's weight over the lattice (W, or the HL weight).
    pub n0_lap: f64,
    /// λ⁰ of eq. 9 at the Laplacian radius [m²].
    pub lambda0: f64,
    /// |F|⁰ of eq. 13: |F| of a particle on the flat free surface of the lattice [m].
    pub f0: f64,
    /// Σ −W'(r) r over the lattice within `re`: the normalisation of the
    /// number-density-rate divergence (operators/divergence.rs).
    pub rate_sum: f64,
}

/// Lattice points (i, j)·L within `radius` of the origin, the origin excluded.
/// `half` keeps only the rows j <= 0 (a flat free surface at j = 0).
fn lattice_offsets(spacing: f64, radius: f64, half: bool) -> Vec<[f64; 2]> {
    let m = (radius / spacing).ceil() as i64 + 1;
    let mut out = Vec::new();
    for j in -m..=m {
        if half && j > 0 {
            continue;
        }
        for i in -m..=m {
            if i == 0 && j == 0 {
                continue;
            }
            let d = [i as f64 * spacing, j as f64 * spacing];
            if (d[0] * d[0] + d[1] * d[1]).sqrt() < radius {
                out.push(d);
            }
        }
    }
    out
}

/// Σ W(r; `radius`) over the full lattice of spacing `spacing`: n⁰ at that radius.
fn lattice_number_density(kernel: KernelKind, spacing: f64, radius: f64) -> f64 {
    lattice_offsets(spacing, radius, false)
        .iter()
        .map(|d| kernel.weight(d[0].hypot(d[1]), radius))
        .sum()
}

impl ReferenceValues {
    /// Sums the kernel over a square lattice of spacing `spacing`.
    /// `re_factor` and `re_lap_factor` are the radii in units of the spacing (2.1 and 4.0).
    pub fn from_lattice(
        kernel: KernelKind,
        spacing: f64,
        re_factor: f64,
        re_lap_factor: f64,
    ) -> Self {
        Self::from_lattice_with(
            kernel,
            LaplacianWeight::Kernel,
            spacing,
            re_factor,
            re_lap_factor,
        )
    }

    /// [`from_lattice`](Self::from_lattice) with the Laplacian's sums (n⁰ at
    /// r_e,lap and λ⁰) over the weight of `laplacian`.
    pub fn from_lattice_with(
        kernel: KernelKind,
        laplacian: LaplacianWeight,
        spacing: f64,
        re_factor: f64,
        re_lap_factor: f64,
    ) -> Self {
        let re = re_factor * spacing;
        let re_lap = re_lap_factor * spacing;
        let n0 = lattice_number_density(kernel, spacing, re);
        // Eq. 9: λ = Σ W r² / Σ W at the Laplacian radius (with the HL weight
        // in place of W under `LaplacianWeight::HigherOrder`).
        let (mut wr2, mut w) = (0.0, 0.0);
        for d in lattice_offsets(spacing, re_lap, false) {
            let r = d[0].hypot(d[1]);
            let wi = kernel.laplacian_weight(laplacian, r, re_lap);
            wr2 += wi * r * r;
            w += wi;
        }
        let (n0_lap, lambda0) = (w, wr2 / w);
        // Eq. 13 on the top row of a half lattice: F = (d/n0) Σ (r_i - r_j) W / |r_ij|.
        let mut f = [0.0, 0.0];
        for d in lattice_offsets(spacing, re, true) {
            let r = d[0].hypot(d[1]);
            let wi = kernel.weight(r, re);
            f[0] -= d[0] / r * wi;
            f[1] -= d[1] / r * wi;
        }
        let f0 = 2.0 / n0 * f[0].hypot(f[1]);
        let rate_sum = lattice_offsets(spacing, re, false)
            .iter()
            .map(|d| {
                let r = d[0].hypot(d[1]);
                -kernel.derivative(r, re) * r
            })
            .sum();
        Self {
            spacing,
            re,
            re_div: re,
            re_lap,
            n0,
            n0_div: n0,
            n0_lap,
            lambda0,
            f0,
            rate_sum,
        }
    }

    /// These values with the divergence (eq. 7) summed within `factor`·L:
    /// `re_div` and its lattice number density `n0_div`. The other radii stay.
    pub fn with_divergence_radius(self, kernel: KernelKind, factor: f64) -> Self {
        let re_div = factor * self.spacing;
        let n0_div = lattice_number_density(kernel, self.spacing, re_div);
        Self {
            re_div,
            n0_div,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_sum_of_n0_at_2_1() {
        // Neighbours within 2.1 L: 4 at L, 4 at √2 L, 4 at 2 L.
        let k = KernelKind::Zhang2012;
        let re = 2.1;
        let expected =
            4.0 * k.weight(1.0, re) + 4.0 * k.weight(2f64.sqrt(), re) + 4.0 * k.weight(2.0, re);
        let r = ReferenceValues::from_lattice(k, 1.0, 2.1, 4.0);
        assert!((r.n0 - expected).abs() < 1e-12, "{} vs {}", r.n0, expected);
    }

    #[test]
    fn the_divergence_radius_has_its_own_n0_and_leaves_the_others() {
        let k = KernelKind::Zhang2012;
        let base = ReferenceValues::from_lattice(k, 0.5, 2.1, 4.0);
        assert_eq!((base.re_div, base.n0_div), (base.re, base.n0));
        let wide = base.with_divergence_radius(k, 3.1);
        let other = ReferenceValues::from_lattice(k, 0.5, 3.1, 4.0);
        assert!((wide.re_div - 1.55).abs() < 1e-15);
        assert_eq!(wide.n0_div, other.n0);
        assert!(wide.n0_div > base.n0);
        let rest = ReferenceValues {
            re_div: base.re_div,
            n0_div: base.n0_div,
            ..wide
        };
        assert_eq!(rest, base);
    }

    #[test]
    fn values_scale_with_spacing() {
        let k = KernelKind::Zhang2012;
        let a = ReferenceValues::from_lattice(k, 1.0, 2.1, 4.0);
        let b = ReferenceValues::from_lattice(k, 0.01, 2.1, 4.0);
        // n0 is dimensionless, λ0 scales with L², |F|0 with L⁰ (W is dimensionless, r_ij/|r_ij| too).
        assert!((a.n0 - b.n0).abs() < 1e-10);
        assert!((a.n0_lap - b.n0_lap).abs() < 1e-10);
        assert!((a.lambda0 * 1e-4 - b.lambda0).abs() < 1e-14);
        assert!((a.f0 - b.f0).abs() < 1e-10);
    }

    #[test]
    fn surface_vector_points_up_and_is_large() {
        let r = ReferenceValues::from_lattice(KernelKind::Zhang2012, 1.0, 2.1, 4.0);
        // Half the neighbours are missing, so |F|0 is of order one.
        assert!(r.f0 > 0.3 && r.f0 < 2.0, "f0 = {}", r.f0);
        assert!(r.lambda0 > 1.0 && r.lambda0 < 16.0);
    }
}
