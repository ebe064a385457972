//! Errors the library returns; it never prints or exits.

use thiserror::Error;

/// What can stop a simulation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The set-up cannot be simulated.
    #[error("invalid set-up: {0}")]
    Setup(String),
    /// The pressure solve did not reach its tolerance.
    #[error("pressure solve did not converge at step {step} (t = {time:.6} s): {iterations} iterations, relative residual {residual:.3e} (tolerance {tolerance:.1e})")]
    PpeNotConverged {
        /// Step number.
        step: u64,
        /// Simulated time [s].
        time: f64,
        /// Iterations taken.
        iterations: usize,
        /// Residual reached.
        residual: f64,
        /// Tolerance asked for.
        tolerance: f64,
    },
    /// A NaN or infinite value appeared.
    #[error("non-finite {what} at step {step} (t = {time:.6} s), particle {particle} at ({x:.4}, {y:.4}) m")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Step number.
        step: u64,
        /// Simulated time [s].
        time: f64,
        /// The particle's id (`Particles::id`: the `id` array of the frames).
        particle: usize,
        /// Last finite position x [m].
        x: f64,
        /// Last finite position y [m].
        y: f64,
    },
    /// A fluid particle left the computational domain.
    #[error("fluid particle {particle} left the domain at step {step} (t = {time:.6} s): position ({x:.4}, {y:.4}) m")]
    LeftDomain {
        /// Step number.
        step: u64,
        /// Simulated time [s].
        time: f64,
        /// The particle's id (`Particles::id`: the `id` array of the frames).
        particle: usize,
        /// Position x [m].
        x: f64,
        /// Position y [m].
        y: f64,
    },
    /// The adaptive time step fell below its floor.
    #[error("time step collapsed to {dt:.3e} s (floor {dt_min:.1e} s) at step {step} (t = {time:.6} s): maximum speed {max_speed:.3} m/s")]
    TimeStepCollapsed {
        /// Step number.
        step: u64,
        /// Simulated time [s].
        time: f64,
        /// The step computed.
        dt: f64,
        /// The floor.
        dt_min: f64,
        /// Largest fluid speed [m/s].
        max_speed: f64,
    },
}
