//! The pressure Poisson equation (eq. 11): assembly into a sparse matrix and its
//! solve by preconditioned conjugate gradients.

pub mod assemble;
pub mod cg;
pub mod csr;

pub use assemble::{assemble_ppe, PpeSystem};
pub use cg::{solve_pcg, SolveStats};
pub use csr::CsrMatrix;
