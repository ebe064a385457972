//! Divergence model, eq. 7:
//! ⟨∇·v⟩_i = (d/n⁰) Σ (v_j − v_i)·(r_j − r_i) W(r_ij) / |r_j − r_i|².
//!
//! Eq. 7 sums within r_e, or within its own radius r_e,div with n⁰ at that
//! radius ([`DivergenceRadius`]; `solver.re_divergence_factor`); the corrected
//! and the number-density-rate forms sum within r_e.

use super::{collect_into, offset_within, DIM};
use crate::neighbors::NeighborList;
use crate::resolution::{PairConstants, Pairs};

/// The radius eq. 7 sums within.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DivergenceRadius {
    /// r_e,ij (eq. 14) with n⁰, as the paper writes it.
    Operators,
    /// The divergence's own r_e,div,ij with n⁰ at that radius
    /// ([`crate::resolution::Resolution::with_divergence_radius`]); the same
    /// as `Operators` when r_e,div is r_e. `list` must hold the pairs within it.
    Own,
}

/// Divergence of `vel` (eq. 7) within r_e at every particle for which
/// `want(i)` holds (0 elsewhere).
pub fn divergence(
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    want: impl Fn(usize) -> bool + Sync,
) -> Vec<f64> {
    let mut out = Vec::new();
    let radius = DivergenceRadius::Operators;
    divergence_into(&mut out, pos, vel, list, pairs, radius, want);
    out
}

/// Eq. 7 within `radius`, written into `out` (reusing its allocation), at
/// every particle for which `want(i)` holds (0 elsewhere).
pub fn divergence_into(
    out: &mut Vec<f64>,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    radius: DivergenceRadius,
    want: impl Fn(usize) -> bool + Sync,
) {
    let kernel = pairs.kernel();
    let own = radius == DivergenceRadius::Own;
    collect_into(out, pos.len(), |i| {
        if !want(i) {
            return 0.0;
        }
        let mut s = 0.0;
        for_velocity_pairs(i, pos, vel, list, pairs, radius, |d, r, c, dv| {
            let re = if own { c.re_div } else { c.re };
            s += c.divergence * (dv[0] * d[0] + dv[1] * d[1]) / (r * r) * kernel.weight(r, re);
        });
        let r = pairs.own(i);
        DIM / if own { r.n0_div } else { r.n0 } * s
    });
}

/// Calls `f(r_j − r_i, r_ij, pair constants, v_j − v_i)` for each neighbour j
/// of i within the pair radius `radius` (j ≠ i): the sum every divergence form
/// runs over.
#[inline]
fn for_velocity_pairs(
    i: usize,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    radius: DivergenceRadius,
    mut f: impl FnMut([f64; 2], f64, &PairConstants, [f64; 2]),
) {
    for &j in list.of(i) {
        let j = j as usize;
        let c = pairs.pair(i, j);
        let reach = match radius {
            DivergenceRadius::Operators => c.re,
            DivergenceRadius::Own => c.re_div,
        };
        if let Some((d, r)) = offset_within(pos, i, j, reach) {
            f(d, r, c, [vel[j][0] - vel[i][0], vel[j][1] - vel[i][1]]);
        }
    }
}

/// The corrected divergence tr(G_i M_i⁻¹) (Randles & Libersky 1996; the
/// corrective-matrix MPS of Duan et al.): G_i = (d/n⁰) Σ (v_j − v_i) ⊗ r_ij
/// W_ij/r_ij² is the velocity gradient as eq. 7 sums it, and M_i⁻¹ (from
/// [`inverse_moment_matrices_into`](super::correction::inverse_moment_matrices_into))
/// makes it exact for every linear field on any neighbourhood. With the
/// identity for M_i⁻¹ it is eq. 7 again.
pub fn corrected_divergence_into(
    out: &mut Vec<f64>,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    inverse_moments: &[super::correction::Mat2],
    want: impl Fn(usize) -> bool + Sync,
) {
    let kernel = pairs.kernel();
    collect_into(out, pos.len(), |i| {
        if !want(i) {
            return 0.0;
        }
        let mut g = [[0.0; 2]; 2];
        for_velocity_pairs(
            i,
            pos,
            vel,
            list,
            pairs,
            DivergenceRadius::Operators,
            |d, r, c, dv| {
                let w = c.divergence * kernel.weight(r, c.re) / (r * r);
                for a in 0..2 {
                    for b in 0..2 {
                        g[a][b] += w * dv[a] * d[b];
                    }
                }
            },
        );
        let m = &inverse_moments[i];
        // tr(G M⁻¹) = Σ_ab G_ab M⁻¹_ba.
        let trace = g[0][0] * m[0][0] + g[0][1] * m[1][0] + g[1][0] * m[0][1] + g[1][1] * m[1][1];
        DIM / pairs.own(i).n0 * trace
    });
}

/// The divergence as the rate of the number density (Khayyer & Gotoh 2009, the
/// higher-order source HS): Dn_i/Dt = Σ W'(r_ij) (r_ij·v_ij)/r_ij is the exact
/// time derivative of n_i, and −Dn_i/Dt/n_i is ∇·v; here scaled by the lattice
/// sum d/Σ(−W'(r) r) (`rate_sum`) so that a linear field's divergence is exact inside a
/// perfect lattice (the same normalisation as eq. 7's d/n⁰).
pub fn density_rate_divergence_into(
    out: &mut Vec<f64>,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
    want: impl Fn(usize) -> bool + Sync,
) {
    let kernel = pairs.kernel();
    collect_into(out, pos.len(), |i| {
        if !want(i) {
            return 0.0;
        }
        let mut s = 0.0;
        for_velocity_pairs(
            i,
            pos,
            vel,
            list,
            pairs,
            DivergenceRadius::Operators,
            |d, r, c, dv| {
                s -= c.divergence * kernel.derivative(r, c.re) * (dv[0] * d[0] + dv[1] * d[1]) / r;
            },
        );
        DIM / pairs.own(i).rate_sum * s
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::operators::lattice;
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    /// v = (2x + y, 3y − x): ∇·v = 5.
    fn linear(pos: &[[f64; 2]]) -> Vec<[f64; 2]> {
        pos.iter()
            .map(|p| [2.0 * p[0] + p[1], 3.0 * p[1] - p[0]])
            .collect()
    }

    #[test]
    fn density_rate_divergence_of_a_linear_field_is_exact_inside_a_lattice() {
        let l = 0.05;
        for k in [KernelKind::Zhang2012, KernelKind::Koshizuka1998] {
            let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
            let (pos, list) = lattice::square(16, l, r.re_lap);
            let mut div = Vec::new();
            let resolution = Resolution::uniform(k, r);
            let pairs = resolution.bind(&[]);
            density_rate_divergence_into(&mut div, &pos, &linear(&pos), &list, &pairs, |_| true);
            for i in lattice::interior(16, l, r.re) {
                assert!((div[i] - 5.0).abs() < 1e-9, "{k:?}: {}", div[i]);
            }
        }
    }

    #[test]
    fn corrected_divergence_is_exact_on_a_jittered_lattice_where_eq_7_is_not() {
        use crate::operators::correction::inverse_moment_matrices;
        let l = 0.05;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (mut pos, _) = lattice::square(16, l, r.re_lap);
        let mut seed = 99u64;
        for p in &mut pos {
            for x in p.iter_mut() {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *x += 0.3 * l * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
            }
        }
        let list = crate::neighbors::build(&pos, r.re_lap);
        let resolution = Resolution::uniform(k, r);
        let pairs = resolution.bind(&[]);
        let vel = linear(&pos);
        let minv = inverse_moment_matrices(&pos, &list, &pairs, 0.0, |_| true);
        let mut corrected = Vec::new();
        corrected_divergence_into(&mut corrected, &pos, &vel, &list, &pairs, &minv, |_| true);
        let plain = divergence(&pos, &vel, &list, &pairs, |_| true);
        let interior = lattice::interior(16, l, r.re + 0.3 * l);
        let worst_plain = interior
            .iter()
            .map(|&i| (plain[i] - 5.0).abs())
            .fold(0.0, f64::max);
        for &i in &interior {
            assert!((corrected[i] - 5.0).abs() < 1e-9, "{}", corrected[i]);
        }
        assert!(
            worst_plain > 0.1,
            "eq. 7 error {worst_plain}: the jitter is too small to test"
        );
    }

    #[test]
    fn divergence_of_a_linear_field_is_exact_inside_a_lattice() {
        let l = 0.05;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = lattice::square(16, l, r.re_lap);
        // v = (2x + y, 3y - x): ∇·v = 5.
        let vel: Vec<[f64; 2]> = pos
            .iter()
            .map(|p| [2.0 * p[0] + p[1], 3.0 * p[1] - p[0]])
            .collect();
        let div = divergence(
            &pos,
            &vel,
            &list,
            &Resolution::uniform(k, r).bind(&[]),
            |_| true,
        );
        for i in lattice::interior(16, l, r.re) {
            assert!((div[i] - 5.0).abs() < 1e-10, "{}", div[i]);
        }
    }

    #[test]
    fn the_divergence_at_its_own_radius_is_exact_for_a_linear_field_and_reaches_further() {
        let l = 0.05;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = lattice::square(20, l, r.re_lap);
        let narrow = Resolution::uniform(k, r);
        let wide = narrow.clone().with_divergence_radius(3.1);
        assert!(wide.divergence_is_wide() && !narrow.divergence_is_wide());
        let own = DivergenceRadius::Own;
        let mut div = Vec::new();
        divergence_into(
            &mut div,
            &pos,
            &linear(&pos),
            &list,
            &wide.bind(&[]),
            own,
            |_| true,
        );
        for i in lattice::interior(20, l, 3.1 * l) {
            assert!((div[i] - 5.0).abs() < 1e-10, "{}", div[i]);
        }
        // One neighbour moving, 3 L to the right of an interior particle: only
        // the sum within 3.1 L sees it, with the weight W(3L; 3.1L)/(3L)·(d/n⁰_div).
        let i = lattice::interior(20, l, 3.1 * l)[0];
        let j = (0..pos.len())
            .find(|&j| {
                (pos[j][0] - pos[i][0] - 3.0 * l).abs() < 1e-9
                    && (pos[j][1] - pos[i][1]).abs() < 1e-9
            })
            .expect("a lattice point 3 L to the right");
        let mut vel = vec![[0.0; 2]; pos.len()];
        vel[j] = [1.0, 0.0];
        let near = divergence(&pos, &vel, &list, &wide.bind(&[]), |_| true);
        let mut far = Vec::new();
        divergence_into(&mut far, &pos, &vel, &list, &wide.bind(&[]), own, |_| true);
        let mut narrow_own = Vec::new();
        divergence_into(
            &mut narrow_own,
            &pos,
            &vel,
            &list,
            &narrow.bind(&[]),
            own,
            |_| true,
        );
        // Within r_e (by choice, or because r_e,div is r_e) it does not see j.
        assert_eq!((near[i], narrow_own[i]), (0.0, 0.0));
        let rv = wide.sizes[0];
        let expected = DIM / rv.n0_div * k.weight(3.0 * l, rv.re_div) / (3.0 * l);
        assert!(
            (far[i] - expected).abs() < 1e-9 * expected,
            "{} vs {expected}",
            far[i]
        );
    }
}
