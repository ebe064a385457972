//! The time loop: one semi-implicit MPS step (docs/METHOD.md §2, Koshizuka's two stages).
//!
//! [`Simulation::step`] runs the stages in the textbook's order, each a function
//! with the paper's equation numbers in its comment:
//!
//! | stage | what | where |
//! | --- | --- | --- |
//! | reorder | every `solver.reorder_every` steps, the particles back in spatial order | reorder.rs |
//! | neighbours | cell lists at r^k, long (r_e,lap) and short (r_e) | neighbours.rs |
//! | predict | u* = u^k + Δt (ν ∇²u^k + g) (eq. 2, 8, 9), r* | predict.rs |
//! | collide | collision of approaching pairs at r* | predict.rs |
//! | free surface | n* (eq. 12) and F (eq. 13) at r* | ppe.rs |
//! | PPE source | mixed source of eq. 11: ∇·u* (eq. 7) and n^k | ppe.rs |
//! | assemble, solve | the PPE matrix (eq. 8, 17) and its CG solve | ppe.rs |
//! | boundary pressure | P = 0 on the surface, the clamp, dummy pressures | ppe.rs |
//! | gradient | ∇P (eq. 5, 6 or P_min; eq. 16 between sizes), corrected; pair force | correct.rs |
//! | correct | u^{k+1} = u* − Δt/ρ ∇P, r^{k+1} | correct.rs |
//! | clock | t, the next Δt (Courant), the state check | clock.rs |
//!
//! Positions used by each term:
//! - viscosity and the number density n^k of the γ term (eq. 11) at r^k, as eq. 11 writes;
//! - collision, free-surface flags, ∇·u* and the PPE matrix at the predicted r*,
//!   because the pressure must correct the motion that was predicted;
//! - the pressure gradient at r*, the configuration the pressure was solved on.
//!
//! One neighbour list, built at r^k with a skin of 2C + 0.1 spacings (half a
//! spacing at C = 0.2), serves the whole step: no pair closes in by more than
//! 2C·L in one step.
//!
//! The stages read the state through [`StepInputs`] and write their results into
//! the [`StepScratch`] buffers, which the simulation keeps from step to step.

mod clock;
mod correct;
mod kept_preconditioner;
mod neighbours;
mod ppe;
mod predict;
mod reorder;
mod scratch;
mod timing;

#[cfg(test)]
pub(crate) mod tests;

use crate::error::SimError;
use crate::neighbors::{self, NeighborList};
use crate::operators::number_density;
use crate::operators::DivergenceRadius;
use crate::params::{DivergenceScope, Physics, SolverParams, TimeParams};
use crate::particles::{Kind, Particles};
use crate::pressure::{PpeSystem, SolveStats};
use crate::resolution::{Pairs, Resolution, MAX_SIZES};
use clock::largest_moves;
use correct::{correct, keep_step_fields, shift};
pub use kept_preconditioner::KeptHierarchy;
use kept_preconditioner::KeptPreconditioner;
use neighbours::{find_neighbours, NeighbourLists};
use scratch::StepScratch;
use timing::time_phase;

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
    /// Largest distance a fluid particle with a neighbour moved from r^k to r*
    /// in the step, in its own spacings (clock.rs, `largest_moves`). Above half
    /// the neighbour lists' skin ([`TimeParams::skin`]) a pair that came within
    /// range may have been missed: the step counts it in
    /// [`Simulation::skin_overruns`].
    pub largest_move: f64,
    /// The same over isolated spray (no neighbour in the short list at r^k of
    /// the step before, which sized this one by `time.courant_isolated`): it may
    /// cross up to the whole skin.
    pub largest_isolated_move: f64,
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
    /// The largest [`StepReport::largest_move`] so far, in spacings.
    pub largest_move: f64,
    /// The largest [`StepReport::largest_isolated_move`] so far, in spacings.
    pub largest_isolated_move: f64,
    /// Which fluid particles the last step found isolated (no neighbour in its
    /// short list at r^k): they size the next step by `courant_isolated`, so its
    /// check judges their moves against the whole skin (clock.rs).
    pub sized_isolated: Vec<bool>,
    /// Steps so far in which a particle with neighbours moved more than half
    /// the neighbour lists' skin ([`TimeParams::skin`]), or isolated spray more
    /// than the skin: a sign that `time.courant` (or `courant_isolated`) is too
    /// large for the flow.
    pub skin_overruns: u64,
    /// The step's working buffers: no state (each step overwrites what it reads),
    /// so checkpoints leave them out and a clone starts with empty ones.
    scratch: StepScratch,
    /// The neighbour lists, rebuilt every step into the same buffers.
    lists: NeighbourLists,
    /// The PPE system, assembled every step into the same buffers.
    system: PpeSystem,
    /// The PPE preconditioner, kept for `solver.ppe_amg_reuse` steps.
    preconditioner: KeptPreconditioner,
}

/// What the stages of one step read: the state at r^k, the parameters, the pair
/// rules of this particle set and the neighbour lists.
struct StepInputs<'a> {
    particles: &'a Particles,
    physics: &'a Physics,
    solver: &'a SolverParams,
    pairs: Pairs<'a>,
    lists: &'a NeighbourLists,
    /// The step Δt [s].
    dt: f64,
}

impl StepInputs<'_> {
    fn is_fluid(&self, i: usize) -> bool {
        self.particles.kind[i] == Kind::Fluid
    }

    /// The list within r_e (and the stabilisers' ranges) plus the skin, built
    /// at r^k: for the stages at r^k and the shift at r^{k+1}.
    fn short(&self) -> &NeighborList {
        self.lists.short()
    }

    /// The pairs of [`Self::short`] within r_e (and the stabilisers' ranges) at
    /// r*, for the stages at r*; [`Self::short`] itself before the collision
    /// has fixed r*.
    fn at_star(&self) -> &NeighborList {
        self.lists.at_star()
    }

    /// The list within r_e,lap.
    fn long(&self) -> &NeighborList {
        self.lists.long()
    }

    /// The list and the radius eq. 7 sums with in the rows of particles of
    /// `kind`, at r* (`star`) or at r^k: its own r_e,div in the rows of
    /// `solver.re_divergence_scope` where `SolverParams::divergence_radius_factor`
    /// gives one (`re_divergence_factor`, or its default), r_e elsewhere. A
    /// radius past r_e takes the long list (built at r^k within r_e,lap plus
    /// the skin, it holds every pair within r_e,div ≤ r_e,lap at r* too); the
    /// others the short one.
    fn divergence_sum(&self, kind: Kind, star: bool) -> (&NeighborList, DivergenceRadius) {
        let own = self.solver.divergence_radius_factor().is_some()
            && match self.solver.re_divergence_scope {
                DivergenceScope::Walls => kind == Kind::Wall,
                DivergenceScope::Everywhere => true,
            };
        let radius = if own {
            DivergenceRadius::Own
        } else {
            DivergenceRadius::Operators
        };
        let list = if own && self.pairs.divergence_is_wide() {
            self.long()
        } else if star {
            self.at_star()
        } else {
            self.short()
        };
        (list, radius)
    }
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
        let mut particles = particles;
        if particles.id.is_empty() {
            // A set assembled field by field: the ids are the indices.
            particles.id = (0..particles.len() as u32).collect();
        } else if particles.id.len() != particles.len() {
            return Err(SimError::Setup(format!(
                "{} particle ids for {} particles",
                particles.id.len(),
                particles.len()
            )));
        }
        let issues: Vec<String> = physics
            .issues()
            .iter()
            .chain(&solver.issues())
            .chain(&time_params.issues())
            .map(ToString::to_string)
            .collect();
        if !issues.is_empty() {
            return Err(SimError::Setup(issues.join("; ")));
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
        let mut resolution = Resolution::new_with(
            solver.kernel,
            solver.laplacian,
            &sizes,
            solver.re_factor,
            solver.re_lap_factor,
            solver.multires_weighting,
        );
        if let Some(factor) = solver.divergence_radius_factor() {
            resolution = resolution.with_divergence_radius(factor);
        }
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
            largest_move: 0.0,
            largest_isolated_move: 0.0,
            sized_isolated: Vec::new(),
            skin_overruns: 0,
            scratch: StepScratch::default(),
            lists: NeighbourLists::default(),
            system: PpeSystem::default(),
            preconditioner: KeptPreconditioner::default(),
        };
        let class = sim.resolution.classify(&sim.particles.spacing);
        let radii: Vec<f64> = sim.resolution.sizes.iter().map(|s| s.re_lap).collect();
        // The dummies get no list of their own, as in every step
        // (step/neighbours.rs), so their number density reads 0 from the start.
        let mut lists = neighbors::PairLists::default();
        let kind = &sim.particles.kind;
        lists.rebuild(&sim.particles.pos, &class, &radii, None, |i| {
            kind[i] != Kind::Dummy
        });
        sim.particles.number_density = number_density(
            &sim.particles.pos,
            &lists.long,
            &sim.resolution.bind(&class),
        );
        Ok(sim)
    }

    /// The AMG hierarchy kept for the next step (`solver.ppe_amg_reuse` > 1), as
    /// a checkpoint stores it; `None` when none is kept.
    pub fn kept_hierarchy(&self) -> Option<KeptHierarchy> {
        self.preconditioner.to_stored()
    }

    /// Rebuilds the kept AMG hierarchy from what a checkpoint stored.
    pub fn restore_kept_hierarchy(&mut self, kept: KeptHierarchy) {
        self.preconditioner.restore(kept);
    }

    /// Drops the kept AMG hierarchy (a test's control).
    #[cfg(test)]
    pub(crate) fn restore_kept_hierarchy_for_test_none(&mut self) {
        self.preconditioner = KeptPreconditioner::default();
    }

    /// Smallest particle spacing [m].
    pub fn min_spacing(&self) -> f64 {
        self.resolution.min_spacing()
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<StepReport, SimError> {
        // The step runs on a rayon worker: each of its parallel loops, called from
        // outside the pool, would otherwise pay a thread hand-over (measured: 20 %
        // of the PPE solve).
        rayon::scope(|_| {
            // The buffers and timers leave `self` for the step, so that the stages
            // can read the state while they write them.
            let mut scratch = std::mem::take(&mut self.scratch);
            let mut lists = std::mem::take(&mut self.lists);
            let mut system = std::mem::take(&mut self.system);
            let mut kept = std::mem::take(&mut self.preconditioner);
            let mut timers = self.timers;
            let report = self.run_stages(
                &mut scratch,
                &mut lists,
                &mut system,
                &mut kept,
                &mut timers,
            );
            self.preconditioner = kept;
            self.scratch = scratch;
            self.lists = lists;
            self.system = system;
            self.timers = timers;
            report
        })
    }

    /// The stages of one step, in order; `t` collects their wall-clock times.
    fn run_stages(
        &mut self,
        s: &mut StepScratch,
        lists: &mut NeighbourLists,
        system: &mut PpeSystem,
        kept: &mut KeptPreconditioner,
        t: &mut PhaseTimes,
    ) -> Result<StepReport, SimError> {
        let dt = self.dt;
        if self.reorder_due() {
            time_phase(&mut t.neighbor_search, || self.reorder(kept));
        }
        s.pos_k.clone_from(&self.particles.pos);
        let class = time_phase(&mut t.neighbor_search, || {
            let class = self.resolution.classify(&self.particles.spacing);
            find_neighbours(
                lists,
                &self.particles.pos,
                &self.particles.kind,
                &class,
                &self.resolution,
                &self.solver,
                self.time_params.skin(),
            );
            class
        });
        time_phase(&mut t.other, || {
            let step = StepInputs {
                particles: &self.particles,
                physics: &self.physics,
                solver: &self.solver,
                pairs: self.resolution.bind(&class),
                lists,
                dt,
            };
            step.predict(s);
            step.collide(s);
        });
        // The short list's pairs within range at r*, for every stage from here
        // to the pressure gradient.
        time_phase(&mut t.neighbor_search, || {
            lists.filter_at_star(&s.pos_star, &class, &self.resolution, &self.solver)
        });
        let lists: &NeighbourLists = lists;
        let step = StepInputs {
            particles: &self.particles,
            physics: &self.physics,
            solver: &self.solver,
            pairs: self.resolution.bind(&class),
            lists,
            dt,
        };
        time_phase(&mut t.ppe_assembly, || {
            step.free_surface(s);
            step.ppe_source(s);
            step.assemble(s, system);
        });
        let system: &PpeSystem = system;
        let ppe = time_phase(&mut t.ppe_solve, || step.solve_ppe(system, s, kept));
        if !ppe.converged {
            return Err(SimError::PpeNotConverged {
                step: self.step_count,
                time: self.time,
                iterations: ppe.iterations,
                residual: ppe.relative_residual,
                tolerance: self.solver.ppe_tolerance,
            });
        }
        time_phase(&mut t.other, || {
            step.boundary_pressure(system, s);
            step.pressure_gradient(s);
            step.pair_force(s);
        });
        time_phase(&mut t.other, || {
            correct(&mut self.particles, s, self.physics.density, dt);
            shift(
                &mut self.particles,
                s,
                lists.short(),
                &self.resolution.bind(&class),
                &self.solver.shifting,
                dt,
            );
            keep_step_fields(&mut self.particles, s);
            let moved = largest_moves(&s.pos_k, &s.pos_star, &self.particles, &self.sized_isolated);
            self.advance_clock(lists.short(), dt, ppe, moved)
        })
    }
}
