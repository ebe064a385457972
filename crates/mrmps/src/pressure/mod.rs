//! The pressure Poisson equation (eq. 11): assembly into a sparse matrix and its
//! solve by preconditioned conjugate gradients.

pub mod amg;
pub mod assemble;
pub mod cg;
pub mod csr;
pub mod ic0;

pub use assemble::{assemble_ppe, PpeSystem};
pub use cg::{solve_pcg, solve_pcg_with, Preconditioning, SolveStats};
pub use csr::CsrMatrix;
