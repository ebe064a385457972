//! mrmps: a multi-resolution MPS (Moving Particle Semi-implicit) solver for 2D
//! free-surface flows, after Tang, Zhang & Wan, "Multi-resolution MPS method for
//! 2D free surface flows". Equation numbers in comments refer to that paper.
//!
//! Where to find each part of the method:
//! - [`kernel`]: the weight function (eq. 3, 4); [`reference`]: n⁰, λ⁰, |F|⁰ of the lattice;
//! - [`resolution`]: particle sizes and their pair rules (eq. 14-17);
//! - [`neighbors`]: the cell-list neighbour search;
//! - [`operators`]: number density, gradient (eq. 5, 6), divergence (eq. 7), Laplacian (eq. 8, 9);
//! - [`surface`]: free-surface detection (eq. 12, 13);
//! - [`geometry`]: tank walls, dummy layers and fluid blocks;
//! - [`pressure`]: the PPE (eq. 11), its assembly and its CG solve;
//! - [`stabilizers`]: collision and the lattice-restoring pair force;
//! - [`step`]: the time loop; [`params`]: every option and its default;
//! - [`probes`], [`analysis`], [`io`]: measurements and file formats;
//!   [`parallel`]: the parallel join of the lists each task fills.
#![warn(missing_docs)]

pub mod analysis;
pub mod error;
pub mod geometry;
pub mod io;
pub mod kernel;
pub mod neighbors;
pub mod operators;
pub mod parallel;
pub mod params;
pub mod particles;
pub mod pressure;
pub mod probes;
pub mod reference;
pub mod resolution;
pub mod stabilizers;
pub mod step;
pub mod surface;
pub mod walls;

pub use error::SimError;
pub use particles::{Kind, Particles};
pub use step::Simulation;
