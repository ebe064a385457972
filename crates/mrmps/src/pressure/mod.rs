//! The pressure Poisson equation (eq. 11): assembly into a sparse matrix and its
//! solve by preconditioned conjugate gradients.
//!
//! Layout, each module depending only on those above it:
//! - csr.rs: the sparse matrix; vector.rs: the vector kernels (dot, norm, axpy);
//! - preconditioner.rs: the [`Preconditioner`] trait CG is written against, and Jacobi;
//! - ic0.rs, amg.rs: the IC(0) and AMG preconditioners;
//! - cg.rs: preconditioned (flexible) CG; choice.rs: the preconditioner a run names;
//! - assemble.rs: the PPE matrix and right-hand side.

pub mod amg;
pub mod assemble;
pub mod cg;
pub mod choice;
pub mod csr;
pub mod ic0;
pub mod preconditioner;
pub mod vector;

pub use assemble::{assemble_ppe, assemble_ppe_into, PpeSystem};
pub use cg::{solve_pcg, solve_pcg_with, SolveStats};
pub use choice::Preconditioning;
pub use csr::CsrMatrix;
pub use preconditioner::{Jacobi, Preconditioner};
