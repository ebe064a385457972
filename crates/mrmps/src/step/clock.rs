//! Stage "clock": the simulated time, the next time step (Courant) and the
//! check of the new state.

use super::{Simulation, StepReport};
use crate::error::SimError;
use crate::neighbors::NeighborList;
use crate::params::{CourantSpacing, LeavePolicy};
use crate::particles::{Kind, Particles};
use crate::pressure::SolveStats;

impl Simulation {
    /// Advances the clock by the step `dt` just taken, checks the new state
    /// (non-finite values, fluid outside the domain) and sets the next step from
    /// the speeds: C·L_min/u_max (docs/METHOD.md §2, time step), with `short` telling
    /// isolated spray from the bulk.
    pub(super) fn advance_clock(
        &mut self,
        short: &NeighborList,
        dt: f64,
        ppe: SolveStats,
        moved: Moves,
    ) -> Result<StepReport, SimError> {
        self.time += dt;
        self.step_count += 1;
        self.largest_move = self.largest_move.max(moved.bulk);
        self.largest_isolated_move = self.largest_isolated_move.max(moved.isolated);
        let skin = self.time_params.skin();
        if moved.bulk > 0.5 * skin || moved.isolated > skin {
            self.skin_overruns += 1;
        }
        // Speeds for the next step: spray that had no neighbour within the short
        // radius at the start of this step is limited by `courant_isolated` only
        // (measured before `check_state` may remove particles and shift indices).
        // The sorting is kept for the next step's check of its moves.
        self.sized_isolated.clear();
        let kind = &self.particles.kind;
        self.sized_isolated.extend(
            (0..self.particles.len()).map(|i| kind[i] == Kind::Fluid && short.of(i).is_empty()),
        );
        let (bulk_speed, isolated_speed) = self.max_speeds();
        self.check_state()?;
        let max_speed = bulk_speed.max(isolated_speed);
        self.dt = self.next_dt(bulk_speed, isolated_speed)?;
        Ok(StepReport {
            dt,
            ppe,
            surface_count: self.particles.free_surface.iter().filter(|&&s| s).count(),
            max_speed,
            largest_move: moved.bulk,
            largest_isolated_move: moved.isolated,
        })
    }

    /// Largest fluid speed among the particles with a neighbour in the step's
    /// short list and among those without (`sized_isolated`: spray); with `courant_spacing = Own` each
    /// speed is scaled by L_min/L_i first.
    fn max_speeds(&self) -> (f64, f64) {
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
            if self.sized_isolated[i] {
                isolated = isolated.max(u);
            } else {
                bulk = bulk.max(u);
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
                particle: p.id[i] as usize,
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
                    particle: p.id[i] as usize,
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
            crate::particles::keep_flagged(&mut self.sized_isolated, &keep);
            self.removed += leaving.len();
        }
        Ok(())
    }
}

/// The largest distance a fluid particle moved in the step, in its own spacings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Moves {
    /// Over the particles with a neighbour in the short list at r^k.
    pub bulk: f64,
    /// Over the isolated ones (spray, `time.courant_isolated`).
    pub isolated: f64,
}

/// The largest distances fluid particles moved from `start` (r^k) to
/// `predicted` (r*), in their own spacings, for the bulk and for the isolated
/// particles as the step was sized (`sized_isolated`, from the last step's
/// list: [`Simulation::sized_isolated`]; all bulk when it does not match). Every stage from the collision to the
/// pressure gradient reads the step's one neighbour list at r*, and it misses
/// no pair there while the bulk moves stay within half its skin (no two
/// particles then closed in by more than the skin) and isolated spray within
/// the skin (the rule of `time.courant_isolated`, which assumes the particle
/// it meets has not moved). The shift, at r^{k+1}, reads the list too; a
/// particle that the pressure accelerates in the step goes further by then
/// (docs/PERFORMANCE.md, "Speed, round two, second session").
pub(super) fn largest_moves(
    start: &[[f64; 2]],
    predicted: &[[f64; 2]],
    p: &Particles,
    sized_isolated: &[bool],
) -> Moves {
    let mut moved = Moves {
        bulk: 0.0,
        isolated: 0.0,
    };
    let flags_match = sized_isolated.len() == p.len();
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let d = [predicted[i][0] - start[i][0], predicted[i][1] - start[i][1]];
        let m = (d[0] * d[0] + d[1] * d[1]).sqrt() / p.spacing[i];
        let isolated = flags_match && sized_isolated[i];
        let largest = if isolated {
            &mut moved.isolated
        } else {
            &mut moved.bulk
        };
        *largest = largest.max(m);
    }
    moved
}
