//! Stage 2 of the step: free surface, the PPE (eq. 11), its solve and the
//! pressure of every particle.

use super::kept_preconditioner::KeptPreconditioner;
use super::scratch::StepScratch;
use super::StepInputs;
use crate::kernel::LaplacianWeight;
use crate::neighbors::NeighborList;
use crate::operators::correction::{self, inverse_moment_matrices_into};
use crate::operators::divergence::{corrected_divergence_into, density_rate_divergence_into};
use crate::operators::laplacian::chl_term_into;
use crate::operators::pressure_gradient_into;
use crate::operators::{collect_into, divergence_into, number_density_into};
use crate::params::{
    DummyPressure, GradientForm, SolverParams, SourceDivergence, SurfaceDetection, WallSlip,
    WallSurface,
};
use crate::particles::Kind;
use crate::pressure::assemble::PpeCoefficients;
use crate::pressure::{assemble_ppe_into, solve_pcg_with, PpeSystem, SolveStats};
use crate::resolution::Pairs;
use crate::surface::{asymmetry_into, band_penalty, near_surface_into, SurfaceTest};
use crate::walls::{
    fluid_pressure_gradient_into, free_slip_velocity_into, is_dry, wall_normals_into,
};

impl StepInputs<'_> {
    /// Free surface at r* (eq. 12-13): n*_i and |F_i|, then the test of
    /// `solver.surface` (|F_i| > α|F|⁰ of eq. 13, alone or inside the
    /// number-density bounds of eq. 12). Dummies are never surface; wall
    /// particles take the same test, or with `solver.wall_surface = "dry"` are
    /// surface only when no fluid particle is within r_e,ij.
    pub(super) fn free_surface(&self, s: &mut StepScratch) {
        let p = self.particles;
        number_density_into(&mut s.n_star, &s.pos_star, self.at_star(), &self.pairs);
        asymmetry_into(&mut s.asymmetry, &s.pos_star, self.at_star(), &self.pairs);
        let test = self.surface_test();
        let plain = SurfaceTest {
            hysteresis: 0.0,
            ..test
        };
        // The hysteresis and the band act on the particles coarser than the
        // finest size (the size classes run from the finest up).
        let band = match self.solver.surface {
            SurfaceDetection::VectorAndDensity => self
                .solver
                .surface_band
                .min(test.beta_low)
                .min(test.beta_high - test.beta_low)
                .max(0.0),
            SurfaceDetection::Vector => 0.0,
        };
        let coarser = SurfaceTest {
            beta_low: test.beta_low - band,
            ..test
        };
        let dry_walls = self.solver.wall_surface == WallSurface::Dry;
        let list = self.at_star();
        let (n_star, asymmetry) = (&s.n_star, &s.asymmetry);
        let pos_star = &s.pos_star;
        // In parallel: `is_dry` walks each wall particle's list.
        collect_into(&mut s.free_surface, p.len(), |i| {
            if dry_walls && p.kind[i] == Kind::Wall {
                return is_dry(i, &p.kind, pos_star, list, &self.pairs);
            }
            let test = if self.pairs.class_of(i) > 0 {
                &coarser
            } else {
                &plain
            };
            p.kind[i] != Kind::Dummy
                && test.is_surface_after(
                    p.free_surface[i],
                    n_star[i],
                    asymmetry[i],
                    self.pairs.own(i),
                )
        });
        s.surface_penalty.clear();
        if band > 0.0 && !self.pairs.is_uniform() {
            s.surface_penalty.extend((0..p.len()).map(|i| {
                if s.free_surface[i] || p.kind[i] == Kind::Dummy || self.pairs.class_of(i) == 0 {
                    return 0.0;
                }
                band_penalty(s.n_star[i] / self.pairs.own(i).n0, test.beta_low, band)
            }));
        }
    }

    fn surface_test(&self) -> SurfaceTest {
        SurfaceTest {
            method: self.solver.surface,
            alpha: self.solver.surface_alpha,
            beta_low: self.solver.surface_beta_low,
            beta_high: self.solver.surface_beta_high,
            hysteresis: self.solver.surface_hysteresis,
        }
    }

    /// The PPE source, the mixed form of eq. 11:
    /// b_i = (1 − γ) ρ/Δt ⟨∇·u*⟩_i − γ ρ/Δt² (n^k_i − n⁰)/n⁰,
    /// ⟨∇·u*⟩ by eq. 7 at r* (fluid and wall particles), n^k at r^k as eq. 11
    /// writes it; γ is `gamma_mixed` at particles with a neighbour of another
    /// size within r_e,ij and `gamma_near_surface` at those with a free-surface
    /// particle within r_e,ij, the smaller where both ([`density_term_gamma`]).
    pub(super) fn ppe_source(&self, s: &mut StepScratch) {
        let p = self.particles;
        let (rho, dt) = (self.physics.density, self.dt);
        number_density_into(&mut s.n_k, &p.pos, self.short(), &self.pairs);
        // At r^k: the sizes around a particle, not where it is going.
        mixed_neighbourhoods_into(&mut s.mixed, &p.pos, self.short(), &self.pairs);
        self.source_divergence(s);
        // The band under the surface, at r* as the clamp reads it (boundary_pressure).
        let near_gamma = self.solver.gamma_near_surface;
        let band = near_gamma != self.solver.gamma;
        if self.solver.clamp_negative_pressure || band {
            let (pos, list) = (&s.pos_star, self.at_star());
            near_surface_into(&mut s.near_surface, pos, list, &self.pairs, &s.free_surface);
        }
        let (mixed, near_surface) = (&s.mixed, &s.near_surface);
        let (divergence, n_k) = (&s.divergence, &s.n_k);
        collect_into(&mut s.source, p.len(), |i| {
            let n0 = self.pairs.own(i).n0;
            let gamma = density_term_gamma(self.solver, mixed[i], band && near_surface[i]);
            (1.0 - gamma) * rho / dt * divergence[i] - gamma * rho / (dt * dt) * (n_k[i] - n0) / n0
        });
        if self.solver.error_compensation {
            self.add_error_compensation(s);
        }
        if self.solver.laplacian == LaplacianWeight::CorrectedHigherOrder {
            self.subtract_chl_term(s);
        }
        // Quasi-compressibility κ ∂P/∂t = −∇·u, backward Euler: the diagonal
        // ρκ/Δt² P^{k+1} of the matrix (assemble) and ρκ/Δt² P^k here, so that
        // a pressure that the flow does not change stays where it is.
        let memory = rho * self.solver.compressibility / (dt * dt);
        if memory != 0.0 {
            for (b, &last) in s.source.iter_mut().zip(&p.pressure) {
                *b -= memory * last;
            }
        }
    }

    /// The error-compensating source of Khayyer & Gotoh (2011), ECS, in the
    /// sign of eq. 11 (∇·u = −(Dn/Dt)/n⁰, δ = (n^k − n⁰)/n⁰): the term
    /// |δ| ρ/Δt ⟨∇·u^k⟩ − |Δt ⟨∇·u^k⟩| ρ/Δt² δ, with ⟨∇·u^k⟩ the divergence of the velocity at r^k by the same
    /// operator as the source: the density term with a coefficient that grows
    /// where the particles are compressing or expanding fast and vanishes in
    /// calm water, and the divergence term scaled by the density error. Fluid
    /// particles with one particle size around them (the γ = `gamma_mixed`
    /// particles keep their source).
    fn add_error_compensation(&self, s: &mut StepScratch) {
        let p = self.particles;
        let (rho, dt) = (self.physics.density, self.dt);
        let fluid = |i: usize| p.kind[i] == Kind::Fluid;
        let (pos, pairs) = (&p.pos, &self.pairs);
        match self.solver.source_divergence {
            SourceDivergence::DensityRate => {
                let list = self.short();
                density_rate_divergence_into(&mut s.divergence_k, pos, &p.vel, list, pairs, fluid)
            }
            _ => {
                let (list, radius) = self.divergence_sum(Kind::Fluid, false);
                divergence_into(&mut s.divergence_k, pos, &p.vel, list, pairs, radius, fluid)
            }
        }
        for i in 0..p.len() {
            if !fluid(i) || s.mixed[i] {
                continue;
            }
            let n0 = self.pairs.own(i).n0;
            let delta = (s.n_k[i] - n0) / n0;
            let div = s.divergence_k[i];
            s.source[i] +=
                delta.abs() * rho / dt * div - (dt * div).abs() * rho / (dt * dt) * delta;
        }
    }

    /// CHL's first-order term (Khayyer & Gotoh 2012; operators/laplacian.rs)
    /// moved to the source: with it the PPE's Laplacian is
    /// Σ_j a_ij (P_j − P_i) + T_i, so each row reads Σ_j a_ij (P_j − P_i) =
    /// b_i − T_i. T_i takes ⟨∇P⟩_i of the last step's pressure at r* (eq. 5
    /// times M_i⁻¹, exact for a linear field), over the Laplacian's pairs with
    /// the dummies left out as the matrix leaves them: the new pressure's
    /// gradient would make the matrix unsymmetric, and CG needs it symmetric.
    fn subtract_chl_term(&self, s: &mut StepScratch) {
        let p = self.particles;
        let surface = &s.free_surface;
        let rows = |i: usize| p.kind[i] != Kind::Dummy && !surface[i];
        let (pos, list, pairs) = (&s.pos_star, self.at_star(), &self.pairs);
        let form = GradientForm::Difference;
        pressure_gradient_into(&mut s.chl_grad, pos, &p.pressure, list, pairs, form, rows);
        let min_eigenvalue = self.solver.correction_min_eigenvalue;
        inverse_moment_matrices_into(&mut s.chl_inverse, pos, list, pairs, min_eigenvalue, rows);
        correction::apply_each(&mut s.chl_grad, &s.chl_inverse);
        let couples = |j: usize| p.kind[j] != Kind::Dummy;
        chl_term_into(
            &mut s.chl_term,
            pos,
            &s.chl_grad,
            self.long(),
            pairs,
            couples,
            rows,
        );
        for (b, &t) in s.source.iter_mut().zip(&s.chl_term) {
            *b -= t;
        }
    }

    /// ⟨∇·u*⟩ at r* for the source, by `solver.source_divergence` (eq. 7, the
    /// number-density rate or the corrected form), over the velocity of
    /// `solver.wall_slip` at the wall and dummy particles (walls.rs). Fluid and
    /// wall rows off the free surface; 0 at dummies and on the surface.
    fn source_divergence(&self, s: &mut StepScratch) {
        let p = self.particles;
        let vel = match self.solver.wall_slip {
            WallSlip::NoSlip => &s.vel_star,
            WallSlip::FreeSlip => {
                wall_normals_into(&mut s.wall_normals, p);
                free_slip_velocity_into(
                    &mut s.vel_divergence,
                    p,
                    &s.wall_normals,
                    &s.pos_star,
                    &s.vel_star,
                    self.at_star(),
                    &self.pairs,
                );
                &s.vel_divergence
            }
        };
        let (pos, list, pairs) = (&s.pos_star, self.at_star(), &self.pairs);
        let method = self.solver.source_divergence;
        // Under free slip the fluid rows read the wall's slip velocity and the
        // wall rows keep u = 0 at the wall (with the slip velocity there too,
        // the wall particles read the passing fluid as expansion: P1's plateau
        // fell to −0.42 ρgH at H/d = 30, docs/VALIDATION.md).
        let slip = self.solver.wall_slip == WallSlip::FreeSlip;
        // The source is read only in the rows of the unknowns (assemble), so
        // the free-surface particles, whose pressure is 0, are left out: the
        // divergence within 2.6 L is the costliest of the step's sums at r*
        // (4 % fewer of the source's instructions at t = 1 s of the H/d 60
        // dam break, callgrind; more where more of the fluid is surface).
        let surface = &s.free_surface;
        let rows = |i: usize| {
            !surface[i]
                && match p.kind[i] {
                    Kind::Fluid => true,
                    Kind::Wall => !slip,
                    Kind::Dummy => false,
                }
        };
        match method {
            SourceDivergence::Eq7 => {
                let (fluid_list, fluid_radius) = self.divergence_sum(Kind::Fluid, true);
                let (wall_list, wall_radius) = self.divergence_sum(Kind::Wall, true);
                if fluid_radius == wall_radius {
                    divergence_into(
                        &mut s.divergence,
                        pos,
                        vel,
                        fluid_list,
                        pairs,
                        fluid_radius,
                        rows,
                    );
                } else {
                    // Two passes, so that the fluid rows walk the short list.
                    let fluid = |i: usize| p.kind[i] == Kind::Fluid && rows(i);
                    let walls = |i: usize| p.kind[i] == Kind::Wall && rows(i);
                    let (div, wall) = (&mut s.divergence, &mut s.wall_divergence);
                    divergence_into(div, pos, vel, fluid_list, pairs, fluid_radius, fluid);
                    divergence_into(wall, pos, vel, wall_list, pairs, wall_radius, walls);
                    for (d, &w) in div.iter_mut().zip(wall.iter()) {
                        *d += w;
                    }
                }
            }
            SourceDivergence::DensityRate => {
                density_rate_divergence_into(&mut s.divergence, pos, vel, list, pairs, rows)
            }
            SourceDivergence::Corrected => {
                // The gradient's correction (correct.rs) reuses these.
                inverse_moment_matrices_into(
                    &mut s.grad_inverse,
                    pos,
                    list,
                    pairs,
                    self.solver.correction_min_eigenvalue,
                    |i| p.kind[i] == Kind::Fluid && !s.free_surface[i],
                );
                corrected_divergence_into(
                    &mut s.divergence,
                    pos,
                    vel,
                    list,
                    pairs,
                    &s.grad_inverse,
                    rows,
                );
            }
        }
        if slip {
            let wall_rows = |i: usize| p.kind[i] == Kind::Wall && !surface[i];
            let wall = &mut s.wall_divergence;
            match method {
                SourceDivergence::DensityRate => {
                    density_rate_divergence_into(wall, pos, &s.vel_star, list, pairs, wall_rows)
                }
                _ => {
                    let (list, radius) = self.divergence_sum(Kind::Wall, true);
                    divergence_into(wall, pos, &s.vel_star, list, pairs, radius, wall_rows)
                }
            }
            for (d, &w) in s.divergence.iter_mut().zip(wall.iter()) {
                *d += w;
            }
        }
    }

    /// The PPE matrix at r*: eq. 8 (eq. 17 between sizes) applied to P, with the
    /// free-surface particles as P = 0 and `solver.compressibility` on the
    /// diagonal (pressure/assemble.rs), into `system`.
    pub(super) fn assemble(&self, s: &StepScratch, system: &mut PpeSystem) {
        let p = self.particles;
        let coefficients = PpeCoefficients {
            pairs: self.pairs,
            compressibility_diagonal: self.physics.density * self.solver.compressibility
                / (self.dt * self.dt),
            surface_penalty: &s.surface_penalty,
        };
        assemble_ppe_into(
            system,
            &s.pos_star,
            &p.kind,
            &s.free_surface,
            self.long(),
            &s.source,
            &coefficients,
        );
    }

    /// The PPE solve: preconditioned CG (`solver.ppe_preconditioner`), warm
    /// started from the last pressure, into `s.unknowns`.
    /// The preconditioner is `kept`'s (kept_preconditioner.rs).
    pub(super) fn solve_ppe(
        &self,
        system: &PpeSystem,
        s: &mut StepScratch,
        kept: &mut KeptPreconditioner,
    ) -> SolveStats {
        let last = &self.particles.pressure;
        s.unknowns.clear();
        s.unknowns
            .extend(system.particle_of.iter().map(|&i| last[i as usize]));
        let (kind, reuse) = (self.solver.ppe_preconditioner, self.solver.ppe_amg_reuse);
        let (tolerance, max_iterations) =
            (self.solver.ppe_tolerance, self.solver.ppe_max_iterations);
        kept.prepare(system, kind, reuse);
        let mut spent = 0;
        if kept.is_carried_over() {
            // A carried-over hierarchy gets a capped try; if it fails, a fresh
            // one goes on from where it stopped.
            let cap = kept.carried_over_cap().min(max_iterations);
            let (a, b, x) = (&system.matrix, &system.rhs, &mut s.unknowns);
            let first = solve_pcg_with(a, b, x, tolerance, cap, kept.get());
            if first.converged {
                kept.record(&first);
                return first;
            }
            spent = first.iterations;
            kept.rebuild(system, kind, reuse);
        }
        let mut stats = solve_pcg_with(
            &system.matrix,
            &system.rhs,
            &mut s.unknowns,
            tolerance,
            max_iterations - spent,
            kept.get(),
        );
        kept.record(&stats);
        stats.iterations += spent;
        stats
    }

    /// The pressure of every particle (docs/METHOD.md §2 step 3, §3): the solved
    /// values, 0 on the free surface (its Dirichlet condition), negative values
    /// clamped to 0 under `clamp_negative_pressure` at the particles with a
    /// free-surface particle within r_e,ij, and each dummy its wall particle's
    /// pressure plus ρ g·(r_d − r_w), or ρ (g − a)·(r_d − r_w) under
    /// `dummy_pressure = "accelerating"` (walls.rs), clamped with its wall.
    pub(super) fn boundary_pressure(&self, system: &PpeSystem, s: &mut StepScratch) {
        let p = self.particles;
        let (rho, g) = (self.physics.density, self.physics.gravity);
        // `s.near_surface` is this step's, from `ppe_source`.
        let clamp = self.solver.clamp_negative_pressure;
        let clamped = |i: usize| clamp && s.near_surface[i];
        s.pressure.clear();
        s.pressure.resize(p.len(), 0.0);
        for (u, &i) in system.particle_of.iter().enumerate() {
            let i = i as usize;
            let x = s.unknowns[u];
            s.pressure[i] = if clamped(i) { x.max(0.0) } else { x };
        }
        let accelerating = self.solver.dummy_pressure == DummyPressure::Accelerating;
        if accelerating {
            let (kind, pos) = (&p.kind, &s.pos_star);
            let list = self.at_star();
            fluid_pressure_gradient_into(
                &mut s.wall_gradient,
                kind,
                pos,
                &s.pressure,
                list,
                &self.pairs,
            );
        }
        for i in 0..p.len() {
            let w = p.wall_ref[i];
            if p.kind[i] == Kind::Dummy && w != u32::MAX {
                let w = w as usize;
                let d = [p.pos[i][0] - p.pos[w][0], p.pos[i][1] - p.pos[w][1]];
                // ρ (g − a)·Δr read from the fluid (walls.rs), or ρ g·Δr.
                let fluid = if accelerating {
                    s.wall_gradient[w]
                } else {
                    None
                };
                let step = match fluid {
                    Some(grad) => grad[0] * d[0] + grad[1] * d[1],
                    None => rho * (g[0] * d[0] + g[1] * d[1]),
                };
                s.pressure[i] = s.pressure[w] + step;
                if clamped(w) {
                    s.pressure[i] = s.pressure[i].max(0.0);
                }
            }
        }
    }
}

/// γ of eq. 11 at a particle: `gamma_mixed` where it has a neighbour of
/// another size, `gamma_near_surface` where it has a free-surface neighbour
/// (`near_surface` is false when that γ is the bulk's), the smaller of the two
/// where both hold (each exists to remove a spurious density error: the
/// two-size lattice's and the surface's), and `gamma` elsewhere.
fn density_term_gamma(solver: &SolverParams, mixed: bool, near_surface: bool) -> f64 {
    match (mixed, near_surface) {
        (true, true) => solver.gamma_mixed.min(solver.gamma_near_surface),
        (true, false) => solver.gamma_mixed,
        (false, true) => solver.gamma_near_surface,
        (false, false) => solver.gamma,
    }
}

/// Whether each particle has a neighbour of another size within the pair radius
/// r_e,ij at `pos` (never, with one size).
fn mixed_neighbourhoods_into(
    out: &mut Vec<bool>,
    pos: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
) {
    if pairs.is_uniform() {
        out.clear();
        out.resize(pos.len(), false);
        return;
    }
    collect_into(out, pos.len(), |i| {
        let ci = pairs.class_of(i);
        list.of(i).iter().any(|&j| {
            let j = j as usize;
            let re = pairs.pair(i, j).re;
            let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
            pairs.class_of(j) != ci && d[0] * d[0] + d[1] * d[1] < re * re
        })
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_density_term_takes_the_smaller_gamma_where_two_rules_apply() {
        let s = SolverParams {
            gamma: 0.005,
            gamma_mixed: 0.0025,
            gamma_near_surface: 0.0,
            ..SolverParams::default()
        };
        assert_eq!(density_term_gamma(&s, false, false), 0.005);
        assert_eq!(density_term_gamma(&s, true, false), 0.0025);
        assert_eq!(density_term_gamma(&s, false, true), 0.0);
        assert_eq!(density_term_gamma(&s, true, true), 0.0);
        // The paper's one γ near the surface, none between sizes.
        let paper_surface = SolverParams {
            gamma_mixed: 0.0,
            gamma_near_surface: 0.005,
            ..s
        };
        assert_eq!(density_term_gamma(&paper_surface, true, true), 0.0);
        assert_eq!(density_term_gamma(&paper_surface, false, true), 0.005);
    }
}
