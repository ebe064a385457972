//! Solver parameters: one documented struct, each default stated once here.
//!
//! These types deserialize straight from the `[solver]`, `[physics]` and `[time]`
//! tables of a case file (see docs/CASES.md); unknown keys are rejected.

use crate::kernel::{KernelKind, LaplacianWeight};
use serde::{Deserialize, Serialize};

/// Physical constants of the fluid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Physics {
    /// Density ρ [kg/m³].
    pub density: f64,
    /// Kinematic viscosity ν [m²/s].
    pub viscosity: f64,
    /// Gravitational acceleration [m/s²].
    pub gravity: [f64; 2],
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            density: 1000.0,
            viscosity: 1.0e-6,
            gravity: [0.0, -9.81],
        }
    }
}

/// How the pressure gradient is discretised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GradientForm {
    /// Eq. 6, (P_j + P_i): conserves momentum; the paper's choice.
    Conservative,
    /// Eq. 5, (P_j − P_i): consistent, no repulsion of its own.
    Difference,
    /// (P_j − P̂_i) with P̂_i the smallest pressure around i (Koshizuka & Oka 1996).
    #[default]
    PMin,
}

/// First-order correction of the pressure gradient (operators/correction.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GradientCorrection {
    /// The gradient as its form writes it.
    None,
    /// M_i⁻¹ applied at fluid particles not flagged as free surface whose
    /// neighbourhood is full enough (smallest eigenvalue of M_i at least
    /// `correction_min_eigenvalue`). The default: without it the
    /// still tank grows shear waves at H/d ≥ 50 (docs/STABILITY.md §4).
    #[default]
    Interior,
}

/// How particles of different sizes weight each other (resolution.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PairWeighting {
    /// Eq. 16 and 17 as the paper writes them; divergence, F and number density
    /// unweighted.
    Paper,
    /// Each neighbour weighted by the area it stands for, on every operator
    /// (docs/METHOD.md §4 candidates; derivation in resolution.rs).
    #[default]
    Consistent,
}

/// Free-surface test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceDetection {
    /// |F_i| > α |F|⁰ alone (eq. 13).
    Vector,
    /// n_i < β_low n⁰: surface; n_i > β_high n⁰: interior; in between, eq. 13.
    #[default]
    VectorAndDensity,
}

/// The velocity wall and dummy particles carry into the divergence of the PPE
/// source (walls.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallSlip {
    /// u = 0 at wall and dummy particles.
    NoSlip,
    /// In the fluid rows, wall particles carry the tangential part of the
    /// fluid velocity around them and dummies their wall particle's: only the
    /// normal velocity jumps at the wall. The wall rows keep u = 0. The
    /// default since 2026-12-23: with u = 0 at the wall particles, eq. 7 reads
    /// the fluid sliding past them as a divergence that changes sign at each
    /// one, and the pressure beside the wall cycles at u/L (the run-up at the
    /// first impact: 1.2 ms at H/d 120, sampled every 2 ms). Free slip takes
    /// the raw P1 scatter of the H/d 120 dam break from 0.10 to 0.075 ρgH, its
    /// negative samples from 1-1.7 % to 0.3-0.5 % and its plateau from
    /// 0.52-0.54 to 0.55 (experiment 0.544; docs/VALIDATION.md).
    #[default]
    FreeSlip,
}

/// Which wall particles the free-surface test may set to P = 0 (step/ppe.rs,
/// walls.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallSurface {
    /// The fluid's test (eq. 12-13, `solver.surface`) at wall particles too:
    /// a wall particle beside a jet a few particles thick reads a short
    /// number density and a large F, and is free surface.
    Test,
    /// A wall particle is free surface only when it is dry: no fluid particle
    /// within r_e,ij of it. A wet one is always a PPE unknown, so the wall
    /// under an arriving jet carries the pressure that stops it. The default:
    /// with the wide divergence it raises the H/d 60 dam break's first P1
    /// peak from 0.45 to 0.59 ρgH (docs/VALIDATION.md, 2026-12-23).
    #[default]
    Dry,
}

/// How a dummy particle's pressure follows its wall particle's (step/ppe.rs,
/// walls.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DummyPressure {
    /// P_d = P_w + ρ g·(r_d − r_w): the hydrostatic step.
    #[default]
    Hydrostatic,
    /// P_d = P_w + ρ (g − a)·(r_d − r_w) with ρ (g − a) the pressure gradient of
    /// the fluid at the wall (its momentum balance less viscosity): a weighted
    /// least-squares fit of this step's fluid pressures within r_e of the wall
    /// particle, hydrostatic where fewer than three fluid particles or a
    /// degenerate spread make the fit meaningless.
    Accelerating,
}

/// The divergence of u* in the PPE source (operators/divergence.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SourceDivergence {
    /// Eq. 7, as the paper writes it.
    #[default]
    Eq7,
    /// −(Dn/Dt)/n⁰ with the exact rate of the number density, Σ W'(r)(r·u)/r
    /// (Khayyer & Gotoh's higher-order source, HS), normalised on the lattice.
    DensityRate,
    /// tr(G M⁻¹): eq. 7's velocity gradient corrected with the moment matrix of
    /// the gradient correction, exact for linear fields (fluid particles not on
    /// the surface whose M_i passes `correction_min_eigenvalue`).
    Corrected,
}

/// r_e,div / L of the source's divergence where `solver.re_divergence_factor`
/// is unset (with eq. 7; [`SolverParams::divergence_radius_factor`]).
pub const DEFAULT_RE_DIVERGENCE_FACTOR: f64 = 2.6;

/// Which PPE rows sum the source's divergence within `solver.re_divergence_factor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DivergenceScope {
    /// The wall particles' rows only; the fluid's sum within r_e. A wall
    /// particle's divergence reads the fluid on one side of it only (its
    /// dummies stand still), so it sums fewer moving neighbours than a fluid
    /// particle; the wider radius averages more of them.
    Walls,
    /// The fluid's and the wall particles' rows. The default: the fluid rows
    /// make most of the cut in the dam break's P1 noise (docs/VALIDATION.md).
    #[default]
    Everywhere,
}

/// Dynamic particle collision (Koshizuka-style impulse between approaching pairs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Collision {
    /// On or off. On by default: it never acts in a still tank (no pair comes
    /// within 0.8 L; A1 identical with and without), and without it the coarse
    /// dam break loses a particle through the floor at 1.38 s (docs/VALIDATION.md).
    pub enabled: bool,
    /// Pairs closer than `distance`·(L_i + L_j)/2 collide. 0.8: with 0.5 the
    /// pairs that close a cavity under the plunging wave come within a third
    /// of a spacing, where the kernel weight of ∇·u* is 3-10 times its lattice
    /// value; the PPE answers with 0.3-1.5 MPa and the surface particles next to
    /// it are thrown at 10-20 m/s (examples/diagnose_steps.rs). From the same
    /// checkpoint (multi-resolution dam break, t = 1.3 s) 0.5 runs away at
    /// 1.90 s and 0.8 does not (docs/VALIDATION.md).
    pub distance: f64,
    /// Coefficient of restitution of the normal relative velocity.
    pub restitution: f64,
}

impl Default for Collision {
    fn default() -> Self {
        Self {
            enabled: true,
            distance: 0.8,
            restitution: 0.2,
        }
    }
}

/// What happens to a fluid particle that leaves the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LeavePolicy {
    /// Stop the run with an error naming the particle.
    #[default]
    Stop,
    /// Remove the particle and count it (spray flying over a wall).
    Remove,
}

/// Preconditioner of the PPE conjugate gradients (pressure/).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Preconditioner {
    /// Diagonal scaling: cheapest per iteration, iterations grow like √N.
    Jacobi,
    /// Incomplete Cholesky without fill, IC(0): fewer iterations, serial triangular solves.
    Ic0,
    /// Aggregation algebraic multigrid, one K-cycle per iteration (pressure/amg.rs):
    /// iterations flat in N. The default (docs/PERFORMANCE.md has the comparison).
    #[default]
    Amg,
}

/// Particle shifting (stabilizers/shifting.rs), after the correction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Shifting {
    /// On or off.
    pub enabled: bool,
    /// A of δr = −A L |u| Δt G (Lind et al. 2012 use 1-6).
    pub coefficient: f64,
    /// Largest shift per step in spacings.
    pub max_shift: f64,
}

impl Default for Shifting {
    fn default() -> Self {
        Self {
            enabled: true,
            coefficient: 2.0,
            max_shift: 0.1,
        }
    }
}

/// Lattice-restoring pair force (docs/STABILITY.md): repulsive closer than one
/// spacing, attractive between one spacing and `cutoff` spacings, scaled by ρ|g|L.
/// It gives the particle lattice the shear stiffness the MPS gradient lacks. It
/// acts after the PPE at r*, with the pressure gradient (projected by the next
/// step's PPE), between particles of every size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PairStabilizer {
    /// Dimensionless strength c_s; 0 turns it off. 8 is the smallest value of the
    /// scan 2, 4, 6, 8, 12 that keeps the A1 tank still (docs/STABILITY.md).
    pub strength: f64,
    /// Range in spacings q_c (> √2 so that diagonal neighbours take part).
    pub cutoff: f64,
}

impl Default for PairStabilizer {
    fn default() -> Self {
        Self {
            strength: 8.0,
            cutoff: 1.8,
        }
    }
}

/// Every numerical choice of the scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverParams {
    /// Weight function (eq. 4 or eq. 3).
    pub kernel: KernelKind,
    /// r_e / L for number density, gradient, divergence and F.
    pub re_factor: f64,
    /// r_e,lap / L for the Laplacian.
    pub re_lap_factor: f64,
    /// r_e,div / L, the radius of the source's divergence (eq. 7) in the rows
    /// of `re_divergence_scope`. At most `re_lap_factor` (its sums run over the
    /// Laplacian's neighbour list), and only with `source_divergence = "eq7"`.
    /// Unset, [`SolverParams::divergence_radius_factor`] gives the default:
    /// the larger of `re_factor` and [`DEFAULT_RE_DIVERGENCE_FACTOR`] (2.6),
    /// within `re_lap_factor`, for eq. 7, and `re_factor` for the other
    /// divergences. On the dam break 2.6 everywhere (with dry walls, below)
    /// cuts the raw P1 scatter from 0.135 to 0.073 ρgH at H/d 60 and from 0.224
    /// to 0.10 at H/d 120, and raises the H/d 120 plateau from 0.496 to 0.53;
    /// alone it softens the first impact (0.55 → 0.45 at H/d 60), which the dry
    /// walls give back (0.59). Set it to `re_factor` (2.1) for the paper's
    /// source (docs/VALIDATION.md, issue 14, 2026-12-23).
    pub re_divergence_factor: Option<f64>,
    /// The rows `re_divergence_factor` applies to.
    pub re_divergence_scope: DivergenceScope,
    /// The weight the Laplacian sums: W (eq. 8) or Khayyer & Gotoh's HL weight.
    pub laplacian: LaplacianWeight,
    /// γ of the mixed PPE source (eq. 11). Its density term γρ/Δt²·(n − n⁰)/n⁰
    /// takes the current adaptive step (with the step ceiling instead, the
    /// H/d = 60 dam break runs away at 2.03 s; docs/VALIDATION.md). Default
    /// 0.005, half the paper's 0.01: on the dam break the density term pulls
    /// the wall pressure's level down and makes its negative samples, and a
    /// term that grows as 1/Δt² weighs more as the particles get finer; at
    /// 0.005 the H/d 60 P1 plateau rises from 0.472 to 0.506 (experiment
    /// 0.544), its negative samples fall from 2.4 % to 0.9 % and its first
    /// peak rises from 0.49 to 0.59 (four members each; eight members with
    /// γ = 0.005 read 0.510, 1.2 % and 0.556), the H/d 120 raw scatter falls
    /// from 0.23 to 0.20, and both still tanks keep their figures
    /// (docs/VALIDATION.md, issue 14, 2026-12-18, late and night).
    pub gamma: f64,
    /// γ of eq. 11 for particles with a neighbour of another size within r_e,ij.
    /// Their number density is off by up to ±10 % on a perfect two-size lattice
    /// (operators/interface_tests.rs), and the density term turns that static
    /// error into pressure. Default 0: those particles keep the divergence
    /// source only. 0.0025 lowers A2's kinetic energy over 4-5 s from 1.66e-5
    /// to 1.09e-5 J/m at the shipped spacings (a uniform tank at the coarse
    /// one holds 7.7e-6), but raises it 1.1-1.6 times at coarser ones, raises
    /// the three-size dam break's field noise and negative P1 samples, and
    /// 0.01 grows without bound on A2 (docs/VALIDATION.md, issue 14,
    /// 2026-12-24).
    pub gamma_mixed: f64,
    /// γ of eq. 11 for particles with a free-surface particle within r_e,ij.
    /// Their number density is cut short by the surface, not by expansion: on
    /// the dam break's still column the row under the surface reads n 0.9 %
    /// below n⁰ at r_e = 2.1 L and 9.2 % at 3.1 L, and in the flow at the right
    /// wall the fluid off the surface reads 5-12 % below n⁰
    /// (docs/VALIDATION.md); the density term turns that deficit into suction.
    /// The smaller of the two γ applies where both rules do. Default 0: those particles
    /// keep the divergence source only (with shifting on, the dam break's raw P1
    /// scatter falls by 44 % at H/d 30 and at H/d 60, its plateau rises by
    /// 0.04, the still tanks stay still; docs/VALIDATION.md). Set it to `gamma`
    /// for the paper's source, one γ everywhere.
    pub gamma_near_surface: f64,
    /// The divergence operator of the source.
    pub source_divergence: SourceDivergence,
    /// The wall velocity in the divergence of the source.
    pub wall_slip: WallSlip,
    /// The pressure of the dummy particles (walls.rs).
    pub dummy_pressure: DummyPressure,
    /// Which wall particles can be free surface: by the fluid's test, or only
    /// the dry ones (walls.rs).
    pub wall_surface: WallSurface,
    /// Adds Khayyer & Gotoh's error-compensating source (ECS) to eq. 11 at
    /// fluid particles (step/ppe.rs).
    pub error_compensation: bool,
    /// Pressure gradient form.
    pub gradient: GradientForm,
    /// Weights between particles of different sizes (no effect with one size).
    pub multires_weighting: PairWeighting,
    /// Correction of the gradient.
    pub gradient_correction: GradientCorrection,
    /// The correction is applied only where the smallest eigenvalue of M_i is at
    /// least this (1 on a perfect lattice); elsewhere M_i⁻¹ would amplify noise.
    /// 0.8: A1 is the same as with 0.5, and the coarse dam break's fastest
    /// particle falls from 12.9 to 5.2 m/s (docs/VALIDATION.md).
    pub correction_min_eigenvalue: f64,
    /// Free-surface test.
    pub surface: SurfaceDetection,
    /// α of eq. 13 in units of |F|⁰.
    pub surface_alpha: f64,
    /// Below `surface_beta_low`·n⁰ a particle is surface whatever F says.
    pub surface_beta_low: f64,
    /// Above `surface_beta_high`·n⁰ a particle is interior whatever F says.
    pub surface_beta_high: f64,
    /// Clamp negative pressures to zero before the gradient, at the particles
    /// with a free-surface particle within r_e,ij (and the dummies of their wall
    /// particles), where a negative pressure would pull the surface apart. In the
    /// bulk a negative answer of the PPE is a correction: clamping it there sets
    /// up a period-two oscillation, one step zero and the next about twice the
    /// hydrostatic pressure, over whole regions of a dam break
    /// (docs/VALIDATION.md, "the negative-pressure clamp").
    pub clamp_negative_pressure: bool,
    /// Hysteresis of the free-surface test of the particles coarser than the
    /// finest size (surface.rs, `SurfaceTest::is_surface_after`): their
    /// thresholds move by this factor in favour of their last flag (0: none;
    /// a one-size run is not affected). A coarser particle's flag flickering
    /// at a fine wall moves the wall pressure (docs/VALIDATION.md).
    pub surface_hysteresis: f64,
    /// Half-width δ of the free-surface band of the particles coarser than the
    /// finest size (surface.rs, [`crate::surface::band_penalty`]; 0: none, a
    /// one-size run is not affected). Such a particle is free surface (P = 0)
    /// below n = (β_low − δ) n⁰ instead of β_low n⁰, and between
    /// (β_low − δ) n⁰ and (β_low + δ) n⁰ its PPE row's diagonal grows
    /// continuously, so that its pressure goes to zero as its number density
    /// falls instead of jumping there. In shallow water a coarse particle's
    /// number density sits at β_low n⁰ (its r_e reaches the surface), and its
    /// flag flipping every other step moved the fine wall sensor's pressure
    /// (docs/VALIDATION.md, 2026-12-18). Applies with
    /// `surface = "vector_and_density"`; the band is narrowed to
    /// min(δ, β_low, β_high − β_low) so that it stays between 0 and β_high.
    pub surface_band: f64,
    /// Quasi-compressibility κ [1/Pa] (0: off): κ ∂P/∂t = −∇·u in backward
    /// Euler, ρκ/Δt² on the PPE diagonal and ρκ/Δt² P^k in the source. A sound
    /// speed c gives κ = 1/(ρc²).
    pub compressibility: f64,
    /// Relative residual tolerance ‖b − A x‖/‖b‖ of the PPE solve. 1e-6 since
    /// issue 15 (1e-8 before): a quarter fewer CG iterations, and the still
    /// tanks and the dam-break figures within their round-off spread
    /// (docs/VALIDATION.md, "The PPE tolerance").
    pub ppe_tolerance: f64,
    /// Iteration cap of the PPE solve; reaching it is an error.
    pub ppe_max_iterations: usize,
    /// Preconditioner of the PPE solve.
    pub ppe_preconditioner: Preconditioner,
    /// Steps one AMG hierarchy serves (1: built afresh every step). A kept
    /// hierarchy is carried over to the next step's matrix (pressure/amg.rs,
    /// `carry_over`) and rebuilt early when its solve takes more than 1.5 times
    /// the iterations of its first one, plus one.
    pub ppe_amg_reuse: usize,
    /// Every this many steps the particles are put back in spatial order
    /// (step/reorder.rs: rows one finest spacing tall, x inside; 0: never), so
    /// that the neighbour loops and the PPE's mat-vecs read memory in order as
    /// the flow mixes them. Changes the round-off only.
    pub reorder_every: usize,
    /// Collision model.
    pub collision: Collision,
    /// Lattice-restoring pair force.
    pub pair_stabilizer: PairStabilizer,
    /// Particle shifting.
    pub shifting: Shifting,
    /// A fluid particle outside the domain stops the run or is removed.
    pub on_leave: LeavePolicy,
}

impl Default for SolverParams {
    fn default() -> Self {
        Self {
            kernel: KernelKind::Zhang2012,
            re_factor: 2.1,
            re_lap_factor: 4.0,
            re_divergence_factor: None,
            re_divergence_scope: DivergenceScope::Everywhere,
            laplacian: LaplacianWeight::Kernel,
            gamma: 0.005,
            gamma_mixed: 0.0,
            gamma_near_surface: 0.0,
            source_divergence: SourceDivergence::Eq7,
            wall_slip: WallSlip::FreeSlip,
            dummy_pressure: DummyPressure::Hydrostatic,
            wall_surface: WallSurface::Dry,
            error_compensation: false,
            gradient: GradientForm::PMin,
            multires_weighting: PairWeighting::Consistent,
            gradient_correction: GradientCorrection::Interior,
            correction_min_eigenvalue: 0.8,
            surface: SurfaceDetection::VectorAndDensity,
            surface_alpha: 0.9,
            surface_beta_low: 0.8,
            surface_beta_high: 0.97,
            clamp_negative_pressure: true,
            surface_hysteresis: 0.0,
            surface_band: 0.03,
            compressibility: 0.0,
            ppe_tolerance: 1e-6,
            ppe_max_iterations: 20_000,
            ppe_preconditioner: Preconditioner::Amg,
            ppe_amg_reuse: 6,
            reorder_every: 100,
            collision: Collision::default(),
            pair_stabilizer: PairStabilizer::default(),
            shifting: Shifting::default(),
            on_leave: LeavePolicy::Stop,
        }
    }
}

/// The length in the Courant condition of a run with several particle sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CourantSpacing {
    /// Δt = C L_min / max |u|: no particle moves more than C finest spacings.
    #[default]
    Finest,
    /// Δt = C min (L_i / |u_i|): each particle moves at most C of its own
    /// spacings (a coarse particle may then cross C·L_i/L_min fine spacings).
    Own,
}

/// Time stepping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeParams {
    /// End of the simulation [s].
    pub end: f64,
    /// Courant number C = u_max Δt / L_min, u_max over the particles that have a
    /// neighbour within r_e.
    pub courant: f64,
    /// Courant number of isolated particles (spray with no neighbour within r_e
    /// plus the list's skin, [`TimeParams::skin`]): they fly ballistically, and
    /// need only not cross the skin in one step, so it may not exceed 0.5. Set
    /// it equal to `courant` for the classic rule over all particles.
    pub courant_isolated: f64,
    /// Which spacing the Courant numbers use with particles of several sizes.
    pub courant_spacing: CourantSpacing,
    /// Largest time step [s]; when absent, C·L_min/√(2 g H) with H the highest fluid particle.
    pub dt_max: Option<f64>,
    /// A step shorter than this stops the run as unstable [s].
    pub dt_min: f64,
    /// Interval between time-series rows [s].
    pub output_interval: f64,
    /// Interval between VTU frames [s].
    pub frame_interval: f64,
}

impl Default for TimeParams {
    fn default() -> Self {
        Self {
            end: 1.0,
            courant: 0.2,
            courant_isolated: 0.5,
            courant_spacing: CourantSpacing::Finest,
            dt_max: None,
            dt_min: 1e-7,
            output_interval: 0.01,
            frame_interval: 0.1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn retired_switches_are_refused_as_unknown_keys() {
        // Measured and not kept (docs/VALIDATION.md, docs/STABILITY.md); a case
        // that still names one must fail loudly, not run the default silently.
        for retired in [
            "gamma_step = \"ceiling\"",
            "laplacian_correction = \"interface\"",
            "divergence_correction = \"interior\"",
            "clamp_scope = \"everywhere\"",
            "[pair_stabilizer]\nstage = \"predictor\"",
            "[pair_stabilizer]\nacross_sizes = false",
        ] {
            let e = toml::from_str::<SolverParams>(retired).expect_err(retired);
            assert!(e.to_string().contains("unknown field"), "{retired}: {e}");
        }
        // `dummy_pressure` is back with other values: "excluded" is refused by name.
        let e = toml::from_str::<SolverParams>("dummy_pressure = \"excluded\"").unwrap_err();
        assert!(e.to_string().contains("unknown variant `excluded`"), "{e}");
        // The keys that stay still parse.
        let s: SolverParams =
            toml::from_str("clamp_negative_pressure = false\n[pair_stabilizer]\ncutoff = 1.6")
                .unwrap();
        assert!(!s.clamp_negative_pressure);
        assert_eq!(s.pair_stabilizer.cutoff, 1.6);
        assert_eq!(s.pair_stabilizer.strength, 8.0);
    }
}

// ---------------------------------------------------------------------------
// Checks: values that deserialize but cannot be simulated. They run in
// `Simulation::new`, and the case loader reports them with the file and line.
// ---------------------------------------------------------------------------

/// One parameter that cannot be simulated: its dotted key in a case file
/// (`solver.gamma`) and what is wrong (the value, then what is allowed).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamIssue {
    /// The dotted key, e.g. `solver.collision.distance`.
    pub key: String,
    /// `<value>: must be …`.
    pub message: String,
}

impl std::fmt::Display for ParamIssue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

fn finite_positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

struct Issues(Vec<ParamIssue>);

impl Issues {
    fn push(&mut self, key: &str, message: String) {
        self.0.push(ParamIssue {
            key: key.to_string(),
            message,
        });
    }
    fn positive(&mut self, key: &str, v: f64, unit: &str) {
        if !finite_positive(v) {
            self.push(key, format!("{v}: must be a positive number{unit}"));
        }
    }
    fn in_range(&mut self, key: &str, v: f64, lo: f64, hi: f64) {
        if !(lo..=hi).contains(&v) {
            self.push(key, format!("{v}: must lie in [{lo}, {hi}]"));
        }
    }
    fn non_negative(&mut self, key: &str, v: f64) {
        if !(v >= 0.0 && v.is_finite()) {
            self.push(key, format!("{v}: must be a number >= 0"));
        }
    }
}

impl Physics {
    /// The values that cannot be simulated (empty when all are fine).
    pub fn issues(&self) -> Vec<ParamIssue> {
        let mut is = Issues(Vec::new());
        is.positive("physics.density", self.density, " (kg/m³)");
        is.non_negative("physics.viscosity", self.viscosity);
        if !(self.gravity[0].is_finite() && self.gravity[1].is_finite()) {
            is.push(
                "physics.gravity",
                format!("{:?}: must be two finite numbers (m/s²)", self.gravity),
            );
        }
        is.0
    }
}

impl SolverParams {
    /// r_e,div / L as the step uses it: `re_divergence_factor` where set;
    /// unset, the larger of `re_factor` and [`DEFAULT_RE_DIVERGENCE_FACTOR`]
    /// within `re_lap_factor` with eq. 7. `None`: the divergence sums within
    /// r_e (unset with another `source_divergence`, or where the default
    /// would not widen it).
    pub fn divergence_radius_factor(&self) -> Option<f64> {
        match self.re_divergence_factor {
            Some(f) => Some(f),
            None if self.source_divergence == SourceDivergence::Eq7 => {
                let f = DEFAULT_RE_DIVERGENCE_FACTOR
                    .max(self.re_factor)
                    .min(self.re_lap_factor);
                (f > self.re_factor).then_some(f)
            }
            None => None,
        }
    }

    /// The values that cannot be simulated (empty when all are fine).
    pub fn issues(&self) -> Vec<ParamIssue> {
        let mut is = Issues(Vec::new());
        is.positive("solver.re_factor", self.re_factor, " (spacings)");
        is.positive("solver.re_lap_factor", self.re_lap_factor, " (spacings)");
        if let Some(f) = self.re_divergence_factor {
            let key = "solver.re_divergence_factor";
            is.positive(key, f, " (spacings)");
            if f > self.re_lap_factor {
                is.push(
                    key,
                    format!(
                        "{f}: must not exceed solver.re_lap_factor = {} (the divergence sums over the Laplacian's neighbour list)",
                        self.re_lap_factor
                    ),
                );
            }
            let other = match self.source_divergence {
                SourceDivergence::Eq7 => None,
                SourceDivergence::DensityRate => Some("density_rate"),
                SourceDivergence::Corrected => Some("corrected"),
            };
            if let Some(other) = other {
                is.push(
                    key,
                    format!(
                        "{f}: applies to solver.source_divergence = \"eq7\" only, not \"{other}\""
                    ),
                );
            }
        }
        is.in_range("solver.gamma", self.gamma, 0.0, 1.0);
        is.in_range("solver.gamma_mixed", self.gamma_mixed, 0.0, 1.0);
        is.in_range(
            "solver.gamma_near_surface",
            self.gamma_near_surface,
            0.0,
            1.0,
        );
        is.non_negative("solver.surface_alpha", self.surface_alpha);
        is.non_negative("solver.surface_beta_low", self.surface_beta_low);
        is.non_negative("solver.surface_beta_high", self.surface_beta_high);
        if self.surface_beta_low > self.surface_beta_high {
            is.push(
                "solver.surface_beta_low",
                format!(
                    "{}: must not exceed solver.surface_beta_high = {}",
                    self.surface_beta_low, self.surface_beta_high
                ),
            );
        }
        is.in_range(
            "solver.surface_hysteresis",
            self.surface_hysteresis,
            0.0,
            0.5,
        );
        is.in_range("solver.surface_band", self.surface_band, 0.0, 0.5);
        is.non_negative("solver.compressibility", self.compressibility);
        is.positive("solver.ppe_tolerance", self.ppe_tolerance, "");
        if self.ppe_amg_reuse == 0 {
            is.push("solver.ppe_amg_reuse", "0: must be at least 1".into());
        }
        if self.ppe_max_iterations == 0 {
            is.push("solver.ppe_max_iterations", "0: must be at least 1".into());
        }
        is.positive(
            "solver.collision.distance",
            self.collision.distance,
            " (spacings)",
        );
        is.in_range(
            "solver.collision.restitution",
            self.collision.restitution,
            0.0,
            1.0,
        );
        let ps = &self.pair_stabilizer;
        is.non_negative("solver.pair_stabilizer.strength", ps.strength);
        let q = ps.cutoff;
        if ps.strength != 0.0 && !(q > std::f64::consts::SQRT_2 && q < 2.0) {
            is.push(
                "solver.pair_stabilizer.cutoff",
                format!("{q}: must lie between √2 and 2 spacings (exclusive)"),
            );
        }
        is.0
    }
}

impl TimeParams {
    /// The neighbour lists' skin, in spacings: one list built at r^k serves the
    /// whole step (step/mod.rs), and two particles that each move C spacings
    /// close in by 2C, so the skin is 2C plus a margin of 0.1 for the pressure's
    /// acceleration within the step and the shift, and no less than the
    /// isolated particles' Courant number. 0.5 at the defaults (C = 0.2).
    pub fn skin(&self) -> f64 {
        (2.0 * self.courant + 0.1).max(self.courant_isolated)
    }

    /// The values that cannot be simulated (empty when all are fine).
    pub fn issues(&self) -> Vec<ParamIssue> {
        let mut is = Issues(Vec::new());
        is.positive("time.end", self.end, " of seconds");
        is.positive("time.courant", self.courant, "");
        if self.courant > 0.5 {
            is.push(
                "time.courant",
                format!(
                    "{}: must be at most 0.5 (a particle may not cross half a spacing in one step)",
                    self.courant
                ),
            );
        }
        if !(self.courant_isolated > 0.0 && self.courant_isolated <= 0.5) {
            is.push(
                "time.courant_isolated",
                format!(
                    "{}: must be in (0, 0.5]: an isolated particle may not move more than the neighbour list's skin (L/2) in one step",
                    self.courant_isolated
                ),
            );
        }
        if let Some(dt) = self.dt_max {
            is.positive("time.dt_max", dt, " of seconds");
            if finite_positive(dt) && self.dt_min >= dt {
                is.push(
                    "time.dt_min",
                    format!(
                        "{}: must be below time.dt_max = {dt} (a step below dt_min stops the run)",
                        self.dt_min
                    ),
                );
            }
        }
        is.non_negative("time.dt_min", self.dt_min);
        is.positive("time.output_interval", self.output_interval, " of seconds");
        is.positive("time.frame_interval", self.frame_interval, " of seconds");
        is.0
    }
}
