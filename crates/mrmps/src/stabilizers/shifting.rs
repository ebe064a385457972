//! Fickian particle shifting (Xu, Stansby & Laurence 2009; Lind et al. 2012),
//! with the free-surface treatment of optimised shifting (Khayyer et al. 2017):
//! after each step a fluid particle moves down the gradient of the particle
//! concentration,
//!
//! δr_i = −A (L_i |u_i| Δt) G_i,  G_i = (d/n⁰) Σ_j (r_j − r_i) W_ij / |r_j − r_i|²,
//!
//! G_i being the MPS gradient of a unit field (zero on a perfect lattice, pointing
//! towards crowded neighbours). The velocity scaling of Lind et al. makes the
//! shift vanish in still water. On a free-surface particle, and on a particle
//! with a free-surface neighbour, the component along the particle's own
//! asymmetry vector F (eq. 13, the outward normal) is removed, so neither the
//! surface nor the rows under it are pushed outwards. Each shift is capped at `max_shift`·L_i.

use crate::neighbors::NeighborList;
use crate::operators::{collect_into, offset_within, DIM};
use crate::params::Shifting;
use crate::particles::Kind;
use crate::resolution::Pairs;

/// Inputs of the shift that describe the particles.
#[derive(Debug, Clone, Copy)]
pub struct ShiftInputs<'a> {
    /// Positions.
    pub pos: &'a [[f64; 2]],
    /// Velocities.
    pub vel: &'a [[f64; 2]],
    /// Kinds.
    pub kind: &'a [Kind],
    /// Spacings.
    pub spacing: &'a [f64],
    /// Free-surface flags.
    pub free_surface: &'a [bool],
}

/// Position shift of every fluid particle (zero for walls and dummies).
pub fn shift_displacements(
    p: ShiftInputs<'_>,
    list: &NeighborList,
    pairs: &Pairs,
    dt: f64,
    s: &Shifting,
) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    shift_displacements_into(&mut out, p, list, pairs, dt, s);
    out
}

/// [`shift_displacements`] written into `out`, reusing its allocation.
pub fn shift_displacements_into(
    out: &mut Vec<[f64; 2]>,
    p: ShiftInputs<'_>,
    list: &NeighborList,
    pairs: &Pairs,
    dt: f64,
    s: &Shifting,
) {
    let kernel = pairs.kernel();
    collect_into(out, p.pos.len(), |i| {
        if p.kind[i] != Kind::Fluid || !s.enabled {
            return [0.0; 2];
        }
        let (mut g, mut f) = ([0.0; 2], [0.0; 2]);
        let mut near_surface = p.free_surface[i];
        for &j in list.of(i) {
            let j = j as usize;
            let c = pairs.pair(i, j);
            let Some((d, r)) = offset_within(p.pos, i, j, c.re) else {
                continue;
            };
            near_surface |= p.free_surface[j];
            // Between sizes each neighbour counts by the area it stands
            // for, as in the number density: a perfect two-size lattice
            // then has (nearly) no concentration gradient to shift along.
            let w = c.density * kernel.weight(r, c.re);
            for k in 0..2 {
                g[k] += d[k] * w / (r * r);
                f[k] -= d[k] * w / r;
            }
        }
        let speed = p.vel[i][0].hypot(p.vel[i][1]);
        let l = p.spacing[i];
        let c = -s.coefficient * l * speed * dt * DIM / pairs.own(i).n0;
        let mut dr = [c * g[0], c * g[1]];
        if near_surface {
            let fm = f[0].hypot(f[1]);
            if fm > 0.0 {
                let nrm = [f[0] / fm, f[1] / fm];
                let along = dr[0] * nrm[0] + dr[1] * nrm[1];
                dr = [dr[0] - along * nrm[0], dr[1] - along * nrm[1]];
            }
        }
        let m = dr[0].hypot(dr[1]);
        let cap = s.max_shift * l;
        if m > cap {
            dr = [dr[0] * cap / m, dr[1] * cap / m];
        }
        dr
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::neighbors;
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    fn lattice(n: usize, l: f64) -> Vec<[f64; 2]> {
        (0..n * n)
            .map(|k| [(k % n) as f64 * l, (k / n) as f64 * l])
            .collect()
    }

    /// Shifting displacements of fluid particles of spacing `l` at `pos`, with
    /// the list at r_e of the square lattice (2.1 L, Zhang's kernel).
    fn shifts(
        pos: &[[f64; 2]],
        vel: &[[f64; 2]],
        free_surface: &[bool],
        l: f64,
        dt: f64,
    ) -> Vec<[f64; 2]> {
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, l, 2.1, 4.0);
        let list = neighbors::build(pos, r.re);
        let kind = vec![Kind::Fluid; pos.len()];
        let spacing = vec![l; pos.len()];
        let input = ShiftInputs {
            pos,
            vel,
            kind: &kind,
            spacing: &spacing,
            free_surface,
        };
        shift_displacements(
            input,
            &list,
            &Resolution::uniform(k, r).bind(&[]),
            dt,
            &on(),
        )
    }

    fn on() -> Shifting {
        Shifting {
            enabled: true,
            coefficient: 2.0,
            max_shift: 0.1,
        }
    }

    #[test]
    fn no_shift_on_a_perfect_lattice_or_at_rest() {
        let (l, n) = (0.1, 9);
        let pos = lattice(n, l);
        let surface = vec![false; pos.len()];
        let moving = vec![[1.0, 0.5]; pos.len()];
        let dr = shifts(&pos, &moving, &surface, l, 1e-3);
        let centre = 4 * n + 4;
        assert!(dr[centre][0].abs() < 1e-15 && dr[centre][1].abs() < 1e-15);
        // At rest nothing moves, even with a displaced particle.
        let mut pos2 = pos.clone();
        pos2[centre][0] += 0.3 * l;
        let still = vec![[0.0; 2]; pos.len()];
        let dr = shifts(&pos2, &still, &surface, l, 1e-3);
        assert!(dr.iter().all(|d| d[0] == 0.0 && d[1] == 0.0));
    }

    #[test]
    fn a_crowded_particle_moves_back_towards_its_site_and_the_surface_only_tangentially() {
        let (l, n) = (0.1, 9);
        let mut pos = lattice(n, l);
        let centre = 4 * n + 4;
        pos[centre][0] += 0.3 * l;
        let vel = vec![[1.0, 0.0]; pos.len()];
        // The top row is a free surface.
        let surface: Vec<bool> = (0..pos.len()).map(|k| k / n == n - 1).collect();
        let dr = shifts(&pos, &vel, &surface, l, 0.01);
        // Displaced to +x, it is pushed back to −x, by less than the cap.
        assert!(dr[centre][0] < 0.0, "{:?}", dr[centre]);
        assert!(dr[centre][1].abs() < 1e-12);
        assert!(dr[centre][0].abs() <= 0.1 * l + 1e-15);
        // The undisturbed top row (surface) and the row under it: no normal (y) shift.
        let top = (n - 1) * n + 4;
        assert!(dr[top][1].abs() < 1e-15, "{:?}", dr[top]);
        assert!(dr[top - n][1].abs() < 1e-15, "{:?}", dr[top - n]);
        // Without the surface rule it would be pushed out of the fluid (+y).
        let none = vec![false; pos.len()];
        let dr = shifts(&pos, &vel, &none, l, 0.01);
        assert!(dr[top][1] > 0.0, "{:?}", dr[top]);
    }
}
