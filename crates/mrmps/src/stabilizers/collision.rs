//! Dynamic particle collision (Koshizuka et al. 1998; MPS-Basic): an approaching
//! pair closer than α·(L_i + L_j)/2 exchanges normal momentum with restitution e.

use crate::neighbors::NeighborList;
use crate::operators::{collect_into, offset_within};
use crate::params::Collision;
use crate::particles::Kind;

/// Velocity changes of the fluid particles (zero for walls), from the velocities before.
pub fn collide(
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    kind: &[Kind],
    spacing: &[f64],
    list: &NeighborList,
    c: &Collision,
) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    collide_into(&mut out, pos, vel, kind, spacing, list, c);
    out
}

/// [`collide`] written into `out`, reusing its allocation.
pub fn collide_into(
    out: &mut Vec<[f64; 2]>,
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    kind: &[Kind],
    spacing: &[f64],
    list: &NeighborList,
    c: &Collision,
) {
    collect_into(out, pos.len(), |i| {
        let mut dv = [0.0; 2];
        if kind[i] != Kind::Fluid {
            return dv;
        }
        let mi = spacing[i] * spacing[i];
        for &j in list.of(i) {
            let j = j as usize;
            let limit = c.distance * 0.5 * (spacing[i] + spacing[j]);
            let Some((d, r)) = offset_within(pos, i, j, limit) else {
                continue;
            };
            let e = [d[0] / r, d[1] / r];
            let approach = (vel[i][0] - vel[j][0]) * e[0] + (vel[i][1] - vel[j][1]) * e[1];
            if approach <= 0.0 {
                continue;
            }
            // Fixed particles have infinite mass.
            let share = if kind[j] == Kind::Fluid {
                let mj = spacing[j] * spacing[j];
                mj / (mi + mj)
            } else {
                1.0
            };
            let k = (1.0 + c.restitution) * share * approach;
            dv[0] -= k * e[0];
            dv[1] -= k * e[1];
        }
        dv
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbors;

    #[test]
    fn head_on_pair_conserves_momentum_and_separates() {
        let pos = vec![[0.0, 0.0], [0.3, 0.0]];
        let vel = vec![[1.0, 0.0], [-1.0, 0.0]];
        let kind = vec![Kind::Fluid; 2];
        let spacing = vec![1.0; 2];
        let list = neighbors::build(&pos, 1.0);
        let c = Collision {
            enabled: true,
            distance: 0.5,
            restitution: 0.2,
        };
        let dv = collide(&pos, &vel, &kind, &spacing, &list, &c);
        let after = [vel[0][0] + dv[0][0], vel[1][0] + dv[1][0]];
        assert!((after[0] + after[1]).abs() < 1e-12);
        assert!((after[0] + 0.2).abs() < 1e-12, "{after:?}");
    }

    #[test]
    fn separating_pairs_are_left_alone() {
        let pos = vec![[0.0, 0.0], [0.3, 0.0]];
        let vel = vec![[-1.0, 0.0], [1.0, 0.0]];
        let list = neighbors::build(&pos, 1.0);
        let c = Collision {
            enabled: true,
            distance: 0.5,
            restitution: 0.2,
        };
        let dv = collide(&pos, &vel, &[Kind::Fluid; 2], &[1.0; 2], &list, &c);
        assert_eq!(dv, vec![[0.0; 2]; 2]);
    }
}
