//! Stage 1 of the step: the explicit prediction u*, r* and the collision.

use super::scratch::StepScratch;
use super::StepInputs;
use crate::operators::laplacian_vector_into;
use crate::stabilizers::{collide_into, pair_stabilizer_acceleration_into};

impl StepInputs<'_> {
    /// Prediction (docs/METHOD.md §2, step 1): the explicit terms of eq. 2,
    /// u* = u^k + Δt (ν ⟨∇²u⟩^k + g) and r* = r^k + Δt u*, for fluid particles;
    /// ⟨∇²u⟩ is eq. 8 with λ⁰ of eq. 9 (eq. 17 between sizes) at r^k. Walls and
    /// dummies keep their velocity and position.
    pub(super) fn predict(&self, s: &mut StepScratch) {
        let p = self.particles;
        let (nu, g, dt) = (self.physics.viscosity, self.physics.gravity, self.dt);
        laplacian_vector_into(
            &mut s.lap_u,
            &p.pos,
            &p.vel,
            self.long(),
            &self.pairs,
            |i| self.is_fluid(i),
        );
        s.vel_star.clone_from(&p.vel);
        s.pos_star.clone_from(&p.pos);
        for i in 0..p.len() {
            if self.is_fluid(i) {
                for (d, g) in g.into_iter().enumerate() {
                    s.vel_star[i][d] += dt * (nu * s.lap_u[i][d] + g);
                    s.pos_star[i][d] += dt * s.vel_star[i][d];
                }
            }
        }
    }

    /// Collision at r* (docs/METHOD.md §2b; Koshizuka et al. 1998, not in the paper):
    /// approaching pairs closer than `collision.distance` mean spacings exchange
    /// normal momentum; u* and r* take the velocity change.
    pub(super) fn collide(&self, s: &mut StepScratch) {
        if !self.solver.collision.enabled {
            return;
        }
        let p = self.particles;
        collide_into(
            &mut s.velocity_change,
            &s.pos_star,
            &s.vel_star,
            &p.kind,
            &p.spacing,
            self.short(),
            &self.solver.collision,
        );
        for i in 0..p.len() {
            for d in 0..2 {
                s.vel_star[i][d] += s.velocity_change[i][d];
                s.pos_star[i][d] += self.dt * s.velocity_change[i][d];
            }
        }
    }

    /// The lattice-restoring pair force (docs/STABILITY.md) at `pos` into `out`.
    pub(super) fn pair_force_at(&self, pos: &[[f64; 2]], out: &mut Vec<[f64; 2]>) {
        let g = self.physics.gravity;
        pair_stabilizer_acceleration_into(
            out,
            pos,
            &self.particles.kind,
            &self.particles.spacing,
            self.at_star(),
            &self.solver.pair_stabilizer,
            g[0].hypot(g[1]),
            &self.pairs,
        );
    }
}
