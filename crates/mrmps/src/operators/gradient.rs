//! Pressure gradient models:
//! - eq. 6 (conservative): (d/n⁰) Σ (P_j + P_i)(r_j − r_i) W / |r_j − r_i|²,
//! - eq. 5 (difference):   (d/n⁰) Σ (P_j − P_i)(r_j − r_i) W / |r_j − r_i|²,
//! - P_min:                (d/n⁰) Σ (P_j − P̂_i)(r_j − r_i) W / |r_j − r_i|², P̂_i = min(P_i, P_j).

use super::{collect_into, offset_within, DIM};
use crate::neighbors::NeighborList;
use crate::params::GradientForm;
use crate::resolution::Pairs;

/// Pressure gradient at every particle with `want(i)`, over every neighbour
/// within r_e,ij (dummies with their mirrored pressure).
pub fn pressure_gradient(
    pos: &[[f64; 2]],
    p: &[f64],
    list: &NeighborList,
    pairs: &Pairs,
    form: GradientForm,
    want: impl Fn(usize) -> bool + Sync,
) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    pressure_gradient_into(&mut out, pos, p, list, pairs, form, want);
    out
}

/// [`pressure_gradient`] written into `out`, reusing its allocation.
pub fn pressure_gradient_into(
    out: &mut Vec<[f64; 2]>,
    pos: &[[f64; 2]],
    p: &[f64],
    list: &NeighborList,
    pairs: &Pairs,
    form: GradientForm,
    want: impl Fn(usize) -> bool + Sync,
) {
    let kernel = pairs.kernel();
    collect_into(out, pos.len(), |i| {
        let mut g = [0.0; 2];
        if !want(i) {
            return g;
        }
        let in_range = |j: usize| offset_within(pos, i, j, pairs.pair(i, j).re).is_some();
        let reference = match form {
            GradientForm::Conservative => -p[i],
            GradientForm::Difference => p[i],
            GradientForm::PMin => list
                .of(i)
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| in_range(j))
                .fold(p[i], |m, j| m.min(p[j])),
        };
        for &j in list.of(i) {
            let j = j as usize;
            let pc = pairs.pair(i, j);
            let Some((d, r)) = offset_within(pos, i, j, pc.re) else {
                continue;
            };
            // Eq. 16: the pair term of eq. 6 times the pair's gradient weight.
            let c = pc.gradient * (p[j] - reference) / (r * r) * kernel.weight(r, pc.re);
            g[0] += c * d[0];
            g[1] += c * d[1];
        }
        let n0 = pairs.own(i).n0;
        [DIM / n0 * g[0], DIM / n0 * g[1]]
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::operators::lattice;
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    #[test]
    fn gradient_of_a_linear_field_inside_a_lattice() {
        let l = 0.05;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (pos, list) = lattice::square(16, l, r.re_lap);
        // P = 3x − 7y + 100: ∇P = (3, −7), exact on the lattice for every form.
        let p: Vec<f64> = pos
            .iter()
            .map(|q| 3.0 * q[0] - 7.0 * q[1] + 100.0)
            .collect();
        for form in [
            GradientForm::Conservative,
            GradientForm::Difference,
            GradientForm::PMin,
        ] {
            let g = pressure_gradient(
                &pos,
                &p,
                &list,
                &Resolution::uniform(k, r).bind(&[]),
                form,
                |_| true,
            );
            for i in lattice::interior(16, l, r.re) {
                assert!((g[i][0] - 3.0).abs() < 1e-9, "{form:?} {:?}", g[i]);
                assert!((g[i][1] + 7.0).abs() < 1e-9, "{form:?} {:?}", g[i]);
            }
        }
    }

    #[test]
    fn conservative_form_is_antisymmetric_in_pairs() {
        // Σ_i ∇P_i = 0 for eq. 6 over a closed set (momentum conservation).
        let l = 0.1;
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let (mut pos, _) = lattice::square(8, l, r.re_lap);
        for (n, q) in pos.iter_mut().enumerate() {
            q[0] += 0.01 * ((n * 7 % 11) as f64 - 5.0) * l;
            q[1] += 0.01 * ((n * 3 % 13) as f64 - 6.0) * l;
        }
        let list = crate::neighbors::build(&pos, r.re_lap);
        let p: Vec<f64> = (0..pos.len())
            .map(|n| (n as f64 * 0.37).sin() + 2.0)
            .collect();
        let g = pressure_gradient(
            &pos,
            &p,
            &list,
            &Resolution::uniform(k, r).bind(&[]),
            GradientForm::Conservative,
            |_| true,
        );
        let s = g.iter().fold([0.0, 0.0], |a, b| [a[0] + b[0], a[1] + b[1]]);
        assert!(s[0].abs() < 1e-9 && s[1].abs() < 1e-9, "{s:?}");
    }
}
