//! The time loop: one semi-implicit MPS step (METHOD.md §2, Koshizuka's two stages).
//!
//! Positions used by each term:
//! - viscosity and the number density n^k of the γ term (eq. 11) at r^k, as eq. 11 writes;
//! - collision, free-surface flags, ∇·u* and the PPE matrix at the predicted r*,
//!   because the pressure must correct the motion that was predicted;
//! - the pressure gradient at r*, the configuration the pressure was solved on.
//!
//! One neighbour list, built at r^k with a skin of half a spacing, serves the whole
//! step: with C ≤ 0.2 no pair closes in by more than 0.4 L in one step.

use crate::error::SimError;
use crate::neighbors::{self, NeighborList};
use crate::operators::correction::{self, inverse_moment_matrices};
use crate::operators::{
    divergence_corrected, laplacian_first_moment_leak, laplacian_vector, number_density,
    pressure_gradient,
};
use crate::params::{
    ClampScope, CourantSpacing, DensityTermStep, DivergenceCorrection, DummyPressure,
    GradientCorrection, LaplacianCorrection, LeavePolicy, Physics, SolverParams, StabilizerStage,
    TimeParams,
};
use crate::particles::{Kind, Particles};
use crate::pressure::assemble::PpeCoefficients;
use crate::pressure::{assemble_ppe, solve_pcg_with, Preconditioning, SolveStats};
use crate::resolution::{Pairs, Resolution, MAX_SIZES};
use crate::stabilizers::{collide, pair_stabilizer_acceleration, shift_displacements, ShiftInputs};
use crate::surface::{asymmetry, near_surface, SurfaceTest};
use rayon::prelude::*;
use std::time::Instant;

/// Wall-clock seconds spent in each phase so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Neighbour search.
    pub neighbor_search: f64,
    /// PPE assembly (with its source terms).
    pub ppe_assembly: f64,
    /// PPE solve.
    pub ppe_solve: f64,
    /// Everything else in the step.
    pub other: f64,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The time step taken [s].
    pub dt: f64,
    /// The PPE solve.
    pub ppe: SolveStats,
    /// Particles flagged as free surface.
    pub surface_count: usize,
    /// Largest fluid speed after the step [m/s].
    pub max_speed: f64,
}

/// A running simulation: the particle state, the parameters and the clock.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The particles.
    pub particles: Particles,
    /// Fluid constants.
    pub physics: Physics,
    /// Numerical choices.
    pub solver: SolverParams,
    /// Time stepping.
    pub time_params: TimeParams,
    /// The particle sizes, their reference lattice values and pair rules.
    pub resolution: Resolution,
    /// Lower-left and upper-right corners of the domain fluid may not leave [m].
    pub domain: [[f64; 2]; 2],
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub step_count: u64,
    /// The next time step [s].
    pub dt: f64,
    /// The time-step ceiling [s].
    pub dt_max: f64,
    /// Phase timers.
    pub timers: PhaseTimes,
    /// Fluid particles removed for leaving the domain (`LeavePolicy::Remove`).
    pub removed: usize,
}

impl Simulation {
    /// Sets up a simulation; checks that the particle set can be simulated.
    pub fn new(
        particles: Particles,
        physics: Physics,
        solver: SolverParams,
        time_params: TimeParams,
        domain: [[f64; 2]; 2],
    ) -> Result<Self, SimError> {
        if particles.is_empty() {
            return Err(SimError::Setup("no particles".into()));
        }
        if let Some(bad) = particles
            .spacing
            .iter()
            .find(|s| !(s.is_finite() && **s > 0.0))
        {
            return Err(SimError::Setup(format!(
                "particle spacing {bad}: must be a positive number"
            )));
        }
        let sizes = crate::resolution::distinct_spacings(&particles.spacing);
        if sizes.len() > MAX_SIZES {
            return Err(SimError::Setup(format!(
                "{} particle sizes: at most {MAX_SIZES} are supported",
                sizes.len()
            )));
        }
        let resolution = Resolution::new(
            solver.kernel,
            &sizes,
            solver.re_factor,
            solver.re_lap_factor,
            solver.multires_weighting,
        );
        let l = resolution.min_spacing();
        let g = physics.gravity[0].hypot(physics.gravity[1]);
        let fluid_y = particles
            .pos
            .iter()
            .zip(&particles.kind)
            .filter(|(_, k)| **k == Kind::Fluid)
            .map(|(p, _)| p[1]);
        let (ymin, ymax) = fluid_y.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        let height = (ymax - ymin + l).max(l);
        let dt_max = time_params
            .dt_max
            .unwrap_or_else(|| time_params.courant * l / (2.0 * g * height).sqrt().max(1e-12));
        let mut sim = Self {
            particles,
            physics,
            solver,
            time_params,
            resolution,
            domain,
            time: 0.0,
            step_count: 0,
            dt: dt_max,
            dt_max,
            timers: PhaseTimes::default(),
            removed: 0,
        };
        let class = sim.resolution.classify(&sim.particles.spacing);
        let radii: Vec<f64> = sim.resolution.sizes.iter().map(|s| s.re_lap).collect();
        let list = neighbors::build_by_size(&sim.particles.pos, &class, &radii);
        sim.particles.number_density =
            number_density(&sim.particles.pos, &list, &sim.resolution.bind(&class));
        Ok(sim)
    }

    /// Smallest particle spacing [m].
    pub fn min_spacing(&self) -> f64 {
        self.resolution.min_spacing()
    }

    fn surface_test(&self) -> SurfaceTest {
        SurfaceTest {
            method: self.solver.surface,
            alpha: self.solver.surface_alpha,
            beta_low: self.solver.surface_beta_low,
            beta_high: self.solver.surface_beta_high,
        }
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<StepReport, SimError> {
        // The step runs on a rayon worker: each of its parallel loops, called from
        // outside the pool, would otherwise pay a thread hand-over (measured: 20 %
        // of the PPE solve).
        rayon::scope(|_| self.step_on_worker())
    }

    fn step_on_worker(&mut self) -> Result<StepReport, SimError> {
        let t0 = Instant::now();
        let dt = self.dt;
        let res = &self.resolution;
        let class = res.classify(&self.particles.spacing);
        let pairs = res.bind(&class);
        let (rho, nu, g) = (
            self.physics.density,
            self.physics.viscosity,
            self.physics.gravity,
        );
        // Search radii per size class, each with a skin of half its spacing; a
        // pair uses the mean of its two (eq. 14-15), so its skin is at least
        // L_min/2.
        let long_radius: Vec<f64> = res
            .sizes
            .iter()
            .map(|r| r.re_lap + 0.5 * r.spacing)
            .collect();
        let list = neighbors::build_by_size(&self.particles.pos, &class, &long_radius);
        // The pairs within r_e (and the stabilisers' ranges) for every operator but
        // the Laplacian: about a third of the long list.
        let short_radius: Vec<f64> = res
            .sizes
            .iter()
            .map(|r| {
                r.re.max(self.solver.pair_stabilizer.cutoff * r.spacing)
                    .max(self.solver.collision.distance * r.spacing)
                    + 0.5 * r.spacing
            })
            .collect();
        let short_list;
        let short = if short_radius.iter().zip(&long_radius).all(|(s, l)| s < l) {
            short_list = list.within_by_size(&self.particles.pos, &class, &short_radius);
            &short_list
        } else {
            &list
        };
        let t1 = Instant::now();
        self.timers.neighbor_search += (t1 - t0).as_secs_f64();

        let p = &self.particles;
        let is_fluid = |i: usize| p.kind[i] == Kind::Fluid;
        // Number density at r^k for the γ term of eq. 11.
        let n_k = number_density(&p.pos, short, &pairs);
        // Stage 1: explicit viscosity (eq. 8 on u) and gravity, u* and r*.
        let lap_u = laplacian_vector(&p.pos, &p.vel, &list, &pairs, is_fluid);
        let gmag = g[0].hypot(g[1]);
        let stab_at = |pos: &[[f64; 2]]| {
            pair_stabilizer_acceleration(
                pos,
                &p.kind,
                &p.spacing,
                short,
                &self.solver.pair_stabilizer,
                gmag,
                &pairs,
            )
        };
        let stage = self.solver.pair_stabilizer.stage;
        let stab_k = (stage == StabilizerStage::Predictor).then(|| stab_at(&p.pos));
        let mut vel_star = p.vel.clone();
        let mut pos_star = p.pos.clone();
        for i in 0..p.len() {
            if is_fluid(i) {
                let a_stab = stab_k.as_ref().map_or([0.0; 2], |a| a[i]);
                for d in 0..2 {
                    vel_star[i][d] += dt * (nu * lap_u[i][d] + g[d] + a_stab[d]);
                    pos_star[i][d] += dt * vel_star[i][d];
                }
            }
        }
        if self.solver.collision.enabled {
            let dv = collide(
                &pos_star,
                &vel_star,
                &p.kind,
                &p.spacing,
                short,
                &self.solver.collision,
            );
            for i in 0..p.len() {
                for d in 0..2 {
                    vel_star[i][d] += dv[i][d];
                    pos_star[i][d] += dt * dv[i][d];
                }
            }
        }
        let t_stage2 = Instant::now();
        self.timers.other += (t_stage2 - t1).as_secs_f64();
        // Stage 2: number density and free surface at r*, then the PPE (eq. 11).
        let n_star = number_density(&pos_star, short, &pairs);
        let f_star = asymmetry(&pos_star, short, &pairs);
        let test = self.surface_test();
        let free_surface: Vec<bool> = (0..p.len())
            .map(|i| {
                p.kind[i] != Kind::Dummy && test.is_surface(n_star[i], f_star[i], pairs.own(i))
            })
            .collect();
        let dt_density = match self.solver.gamma_step {
            DensityTermStep::Ceiling => self.dt_max.max(dt),
            DensityTermStep::Current => dt,
        };
        let mixed = mixed_neighbourhoods(&p.pos, short, &pairs);
        let include = |j: usize| {
            !(p.kind[j] == Kind::Dummy && self.solver.dummy_pressure == DummyPressure::Excluded)
        };
        let div_scope = self.solver.divergence_correction;
        let div_inverse = (div_scope != DivergenceCorrection::None).then(|| {
            inverse_moment_matrices(
                &pos_star,
                short,
                &pairs,
                self.solver.correction_min_eigenvalue,
                |i| {
                    p.kind[i] != Kind::Dummy
                        && !free_surface[i]
                        && (div_scope == DivergenceCorrection::Interior
                            || mixed.as_ref().is_some_and(|m| m[i]))
                },
                include,
            )
        });
        let div = divergence_corrected(
            &pos_star,
            &vel_star,
            short,
            &pairs,
            div_inverse.as_deref(),
            |i| p.kind[i] != Kind::Dummy,
        );
        // Deferred first-moment correction of the Laplacian: the leak of the last
        // pressure at the interface rows moves to the source.
        let leak = (self.solver.laplacian_correction == LaplacianCorrection::Interface
            && !pairs.is_uniform())
        .then(|| {
            let rows = interface_rows(&pos_star, &p.kind, &free_surface, &list, &pairs);
            laplacian_first_moment_leak(
                &pos_star,
                &p.pressure,
                &list,
                &pairs,
                |i| rows[i],
                |j| p.kind[j] != Kind::Dummy,
            )
        });
        let source: Vec<f64> = (0..p.len())
            .map(|i| {
                let n0 = pairs.own(i).n0;
                let gamma = if mixed.as_ref().is_some_and(|m| m[i]) {
                    self.solver.gamma_mixed
                } else {
                    self.solver.gamma
                };
                (1.0 - gamma) * rho / dt * div[i]
                    - gamma * rho / (dt_density * dt_density) * (n_k[i] - n0) / n0
                    + leak.as_ref().map_or(0.0, |l| l[i])
            })
            .collect();
        let coefficients = PpeCoefficients {
            pairs,
            compressibility_diagonal: rho * self.solver.compressibility / (dt * dt),
        };
        let system = assemble_ppe(
            &pos_star,
            &p.kind,
            &free_surface,
            &list,
            &source,
            &coefficients,
        );
        let t2 = Instant::now();
        self.timers.ppe_assembly += (t2 - t_stage2).as_secs_f64();

        // Warm start from the last pressure.
        let mut x: Vec<f64> = system
            .particle_of
            .iter()
            .map(|&i| p.pressure[i as usize])
            .collect();
        let preconditioner = Preconditioning::new(&system.matrix, self.solver.ppe_preconditioner);
        let stats = solve_pcg_with(
            &system.matrix,
            &system.rhs,
            &mut x,
            self.solver.ppe_tolerance,
            self.solver.ppe_max_iterations,
            &preconditioner,
        );
        let t3 = Instant::now();
        self.timers.ppe_solve += (t3 - t2).as_secs_f64();
        if !stats.converged {
            return Err(SimError::PpeNotConverged {
                step: self.step_count,
                time: self.time,
                iterations: stats.iterations,
                residual: stats.relative_residual,
                tolerance: self.solver.ppe_tolerance,
            });
        }

        // Pressure: solved values, zero on the surface, clamp, dummies mirror their wall.
        // The particles the clamp acts on: all, none, or those near the surface.
        let near = (self.solver.clamp_negative_pressure
            && self.solver.clamp_scope == ClampScope::NearSurface)
            .then(|| near_surface(&pos_star, short, &pairs, &free_surface));
        let clamped =
            |i: usize| self.solver.clamp_negative_pressure && near.as_ref().is_none_or(|n| n[i]);
        let mut pressure = vec![0.0; p.len()];
        for (u, &i) in system.particle_of.iter().enumerate() {
            let i = i as usize;
            pressure[i] = if clamped(i) { x[u].max(0.0) } else { x[u] };
        }
        for i in 0..p.len() {
            let w = p.wall_ref[i];
            if p.kind[i] == Kind::Dummy && w != u32::MAX {
                let w = w as usize;
                let hydro =
                    rho * (g[0] * (p.pos[i][0] - p.pos[w][0]) + g[1] * (p.pos[i][1] - p.pos[w][1]));
                pressure[i] = pressure[w] + hydro;
                if clamped(w) {
                    pressure[i] = pressure[i].max(0.0);
                }
            }
        }
        let mut grad = pressure_gradient(
            &pos_star,
            &pressure,
            short,
            &pairs,
            self.solver.gradient,
            is_fluid,
            include,
        );
        if self.solver.gradient_correction == GradientCorrection::Interior {
            // The divergence's matrices, where they cover every fluid particle
            // off the surface, are these (same positions, weights and test).
            let inv = match div_inverse {
                Some(inv) if div_scope == DivergenceCorrection::Interior => inv,
                _ => inverse_moment_matrices(
                    &pos_star,
                    short,
                    &pairs,
                    self.solver.correction_min_eigenvalue,
                    |i| is_fluid(i) && !free_surface[i],
                    include,
                ),
            };
            for (g, m) in grad.iter_mut().zip(&inv) {
                *g = correction::apply(m, *g);
            }
        }
        let stab = (stage == StabilizerStage::Corrector).then(|| stab_at(&pos_star));
        // Correction: u^{k+1} = u* − Δt/ρ ∇P (+ stabiliser), r^{k+1} = r* + Δt (u^{k+1} − u*).
        let p = &mut self.particles;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let a_stab = stab.as_ref().map_or([0.0; 2], |a| a[i]);
            for d in 0..2 {
                let du = dt * (-grad[i][d] / rho + a_stab[d]);
                p.vel[i][d] = vel_star[i][d] + du;
                p.pos[i][d] = pos_star[i][d] + dt * du;
            }
        }
        // Particle shifting at r^{k+1}, with the flags of this step (the list's
        // skin covers the extra 0.1 L at most).
        if self.solver.shifting.enabled {
            let shift = shift_displacements(
                ShiftInputs {
                    pos: &p.pos,
                    vel: &p.vel,
                    kind: &p.kind,
                    spacing: &p.spacing,
                    free_surface: &free_surface,
                },
                short,
                &pairs,
                dt,
                &self.solver.shifting,
            );
            for (q, s) in p.pos.iter_mut().zip(&shift) {
                q[0] += s[0];
                q[1] += s[1];
            }
        }
        p.pressure = pressure;
        p.number_density = n_star;
        p.free_surface = free_surface;
        self.time += dt;
        self.step_count += 1;
        // Speeds for the next step: spray that had no neighbour within the short
        // radius at the start of this step is limited by `courant_isolated` only
        // (measured before `check_state` may remove particles and shift indices).
        let (bulk_speed, isolated_speed) = self.max_speeds(short);
        self.check_state()?;
        let max_speed = bulk_speed.max(isolated_speed);
        self.dt = self.next_dt(bulk_speed, isolated_speed)?;
        self.timers.other += t3.elapsed().as_secs_f64();
        Ok(StepReport {
            dt,
            ppe: stats,
            surface_count: self.particles.free_surface.iter().filter(|&&s| s).count(),
            max_speed,
        })
    }

    /// Largest fluid speed among the particles with a neighbour in `short` and
    /// among those without (isolated spray); with `courant_spacing = Own` each
    /// speed is scaled by L_min/L_i first.
    fn max_speeds(&self, short: &NeighborList) -> (f64, f64) {
        let p = &self.particles;
        let own = self.time_params.courant_spacing == CourantSpacing::Own
            && !self.resolution.is_uniform();
        let (mut bulk, mut isolated) = (0.0f64, 0.0f64);
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let mut u = (p.vel[i][0] * p.vel[i][0] + p.vel[i][1] * p.vel[i][1]).sqrt();
            if own {
                // The speed that moves the finest spacing in the time this one
                // moves its own.
                u *= self.min_spacing() / p.spacing[i];
            }
            if !short.of(i).is_empty() {
                bulk = bulk.max(u);
            } else {
                isolated = isolated.max(u);
            }
        }
        (bulk, isolated)
    }

    /// The adaptive step: C·L/u_max over the particles with neighbours, and
    /// C_isolated·L/u_max over isolated ones, at most `dt_max`, never below `dt_min`.
    fn next_dt(&self, bulk_speed: f64, isolated_speed: f64) -> Result<f64, SimError> {
        let l = self.min_spacing();
        let max_speed = bulk_speed.max(isolated_speed);
        let mut dt = self.dt_max;
        if bulk_speed > 0.0 {
            dt = dt.min(self.time_params.courant * l / bulk_speed);
        }
        if isolated_speed > 0.0 {
            let c = self.time_params.courant_isolated.min(0.5);
            dt = dt.min(c * l / isolated_speed);
        }
        if self.physics.viscosity > 0.0 {
            dt = dt.min(0.125 * l * l / self.physics.viscosity);
        }
        if dt < self.time_params.dt_min {
            return Err(SimError::TimeStepCollapsed {
                step: self.step_count,
                time: self.time,
                dt,
                dt_min: self.time_params.dt_min,
                max_speed,
            });
        }
        Ok(dt)
    }

    /// Stops on non-finite values; fluid outside the domain stops the run or,
    /// under `LeavePolicy::Remove`, is removed and counted in `removed`.
    fn check_state(&mut self) -> Result<(), SimError> {
        let p = &self.particles;
        let mut leaving = Vec::new();
        let [lo, hi] = self.domain;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let q = p.pos[i];
            let bad = |what| SimError::NonFinite {
                what,
                step: self.step_count,
                time: self.time,
                particle: i,
                x: q[0],
                y: q[1],
            };
            if !(q[0].is_finite() && q[1].is_finite()) {
                return Err(bad("position"));
            }
            if !(p.vel[i][0].is_finite() && p.vel[i][1].is_finite()) {
                return Err(bad("velocity"));
            }
            if !p.pressure[i].is_finite() {
                return Err(bad("pressure"));
            }
            if q[0] < lo[0] || q[0] > hi[0] || q[1] < lo[1] || q[1] > hi[1] {
                if self.solver.on_leave == LeavePolicy::Remove {
                    leaving.push(i);
                    continue;
                }
                return Err(SimError::LeftDomain {
                    step: self.step_count,
                    time: self.time,
                    particle: i,
                    x: q[0],
                    y: q[1],
                });
            }
        }
        if !leaving.is_empty() {
            let mut keep = vec![true; p.len()];
            for &i in &leaving {
                keep[i] = false;
            }
            self.particles.retain(&keep);
            self.removed += leaving.len();
        }
        Ok(())
    }
}

/// For particles of several sizes, whether each particle has a neighbour of
/// another size within the pair radius r_e,ij at `pos`; `None` with one size.
fn mixed_neighbourhoods(pos: &[[f64; 2]], list: &NeighborList, pairs: &Pairs) -> Option<Vec<bool>> {
    if pairs.is_uniform() {
        return None;
    }
    Some(
        (0..pos.len())
            .into_par_iter()
            .map(|i| {
                let ci = pairs.class_of(i);
                list.of(i).iter().any(|&j| {
                    let j = j as usize;
                    let re = pairs.pair(i, j).re;
                    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
                    pairs.class_of(j) != ci && d[0] * d[0] + d[1] * d[1] < re * re
                })
            })
            .collect(),
    )
}

/// The rows the Laplacian's first-moment correction acts on: fluid particles not
/// on the free surface with a neighbour of another size within r_e,lap,ij and
/// neither a dummy nor a free-surface particle within it (there the one-sided
/// neighbourhood is the boundary condition, not an error to correct).
fn interface_rows(
    pos: &[[f64; 2]],
    kind: &[Kind],
    free_surface: &[bool],
    list: &NeighborList,
    pairs: &Pairs,
) -> Vec<bool> {
    (0..pos.len())
        .into_par_iter()
        .map(|i| {
            if kind[i] != Kind::Fluid || free_surface[i] {
                return false;
            }
            let ci = pairs.class_of(i);
            let mut other_size = false;
            for &j in list.of(i) {
                let j = j as usize;
                let re = pairs.pair(i, j).re_lap;
                let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
                if d[0] * d[0] + d[1] * d[1] >= re * re {
                    continue;
                }
                if kind[j] == Kind::Dummy || free_surface[j] {
                    return false;
                }
                other_size |= pairs.class_of(j) != ci;
            }
            other_size
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};

    /// Spacing of the test tanks.
    const L: f64 = 0.05;

    /// A column of fluid `side` wide and high filling a tank `side` wide and
    /// `tank_height` high (4 dummy layers), the domain reaching up to `top`;
    /// `edit` changes the fluid before the walls are added.
    fn tank(
        side: f64,
        tank_height: f64,
        top: f64,
        edit: impl FnOnce(&mut Particles),
        solver: SolverParams,
        time: TimeParams,
    ) -> Simulation {
        let mut p = Particles::default();
        fill_block(
            &mut p,
            &FluidBlock {
                origin: [0.0, 0.0],
                size: [side, side],
            },
            L,
        );
        edit(&mut p);
        add_tank_walls(
            &mut p,
            &Tank {
                width: side,
                height: tank_height,
            },
            L,
            4,
        );
        let m = 5.0 * L;
        Simulation::new(
            p,
            Physics::default(),
            solver,
            time,
            [[-m, -m], [side + m, top]],
        )
        .unwrap()
    }

    /// A small still tank with one extra fluid particle far above the domain.
    fn tank_with_a_stray_particle(on_leave: LeavePolicy) -> Simulation {
        tank(
            0.3,
            0.5,
            1.0,
            |p| p.push([0.15, 5.0], Kind::Fluid, L),
            SolverParams {
                on_leave,
                ..SolverParams::default()
            },
            TimeParams {
                dt_max: Some(2e-3),
                ..TimeParams::default()
            },
        )
    }

    #[test]
    fn a_particle_outside_the_domain_stops_the_run_or_is_removed() {
        let mut stop = tank_with_a_stray_particle(LeavePolicy::Stop);
        match stop.step() {
            Err(SimError::LeftDomain { particle, .. }) => assert_eq!(particle, 36),
            other => panic!("expected LeftDomain, got {other:?}"),
        }

        let mut remove = tank_with_a_stray_particle(LeavePolicy::Remove);
        let (fluid, walls) = (
            remove.particles.count(Kind::Fluid),
            remove.particles.count(Kind::Wall),
        );
        remove.step().unwrap();
        assert_eq!(remove.removed, 1);
        assert_eq!(remove.particles.count(Kind::Fluid), fluid - 1);
        assert_eq!(remove.particles.count(Kind::Wall), walls);
        // Every dummy still mirrors a wall particle after the indices moved.
        let p = &remove.particles;
        for i in 0..p.len() {
            if p.kind[i] == Kind::Dummy && p.wall_ref[i] != u32::MAX {
                assert_eq!(p.kind[p.wall_ref[i] as usize], Kind::Wall);
            }
        }
        remove.step().unwrap();
        assert_eq!(remove.removed, 1);
    }

    /// A still tank 0.3 m wide with walls `tank_height` high and one drop of
    /// spacing `spacing` at `at`, rising at 10 m/s; after one step, the next
    /// time step and the drop's speed.
    fn drop_above_a_tank(
        tank_height: f64,
        at: [f64; 2],
        spacing: f64,
        time: TimeParams,
    ) -> (f64, f64) {
        let mut drop = 0;
        let mut sim = tank(
            0.3,
            tank_height,
            3.0,
            |p| {
                drop = p.len();
                p.push(at, Kind::Fluid, spacing);
                p.vel[drop] = [0.0, 10.0];
            },
            SolverParams::default(),
            time,
        );
        sim.step().unwrap();
        (sim.dt, sim.particles.vel[drop][1].abs())
    }

    #[test]
    fn isolated_spray_is_limited_by_its_own_courant_number() {
        // A still tank and one drop far above it, rising at 10 m/s.
        let build = |courant_isolated: f64| {
            drop_above_a_tank(
                1.5,
                [0.15, 0.8],
                L,
                TimeParams {
                    dt_max: Some(1e-2),
                    courant_isolated,
                    ..TimeParams::default()
                },
            )
        };
        let (dt, u) = build(0.5);
        assert!(
            (dt - 0.5 * L / u).abs() < 1e-12 * dt,
            "{dt} vs {}",
            0.5 * L / u
        );
        // With the classic rule (the same C for all) the drop sets C·L/u.
        let (dt, u) = build(0.2);
        assert!(
            (dt - 0.2 * L / u).abs() < 1e-12 * dt,
            "{dt} vs {}",
            0.2 * L / u
        );
    }

    #[test]
    fn courant_spacing_own_lets_a_coarse_drop_move_its_own_spacing() {
        // A fine still tank (spacing L) and one coarse drop (2L) far above it,
        // rising at 10 m/s: "finest" limits the step to 0.5·L/u, "own" to
        // 0.5·2L/u.
        // The walls end at 0.5 m: the drop has no neighbour within its
        // radius 2.1·2L + L.
        let build = |courant_spacing: CourantSpacing| {
            drop_above_a_tank(
                0.5,
                [0.15, 1.5],
                2.0 * L,
                TimeParams {
                    dt_max: Some(1e-2),
                    courant_spacing,
                    ..TimeParams::default()
                },
            )
        };
        let (dt, u) = build(CourantSpacing::Finest);
        let want = 0.5 * L / u;
        assert!((dt - want).abs() < 1e-12 * dt, "finest: {dt} vs {want}");
        let (dt, u) = build(CourantSpacing::Own);
        let want = 0.5 * 2.0 * L / u;
        assert!((dt - want).abs() < 1e-12 * dt, "own: {dt} vs {want}");
    }

    #[test]
    fn the_density_term_takes_the_current_step_or_the_ceiling() {
        // γ = 1 leaves only the density-error term of eq. 11, so the solved
        // pressure is proportional to 1/Δt_density²: with a step ten times below
        // the ceiling, "current" must give 100 times the pressure of "ceiling".
        let run = |gamma_step: DensityTermStep| {
            let mut sim = tank(
                0.4,
                0.6,
                1.0,
                // Compress the column a little so that n ≠ n⁰.
                |p| p.pos.iter_mut().for_each(|q| q[1] *= 0.98),
                SolverParams {
                    gamma: 1.0,
                    gamma_step,
                    ppe_tolerance: 1e-12,
                    ..SolverParams::default()
                },
                TimeParams {
                    dt_max: Some(1e-3),
                    ..TimeParams::default()
                },
            );
            sim.dt = 1e-4;
            sim.step().unwrap();
            // Fluid only: dummies add a hydrostatic offset that does not scale.
            let p = &sim.particles;
            (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid)
                .fold(0.0f64, |a, i| a.max(p.pressure[i]))
        };
        let (ceiling, current) = (run(DensityTermStep::Ceiling), run(DensityTermStep::Current));
        assert!(ceiling > 0.0);
        let ratio = current / ceiling;
        assert!((ratio - 100.0).abs() < 1e-6 * 100.0, "ratio {ratio}");
    }
}
