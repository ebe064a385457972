//! Preconditioned conjugate gradients, warm-started, with a choice of
//! preconditioner: Jacobi, IC(0) (ic0.rs) or aggregation AMG (amg.rs).
//!
//! Dot products are summed over fixed chunks in a fixed order, so the result is
//! the same bit for bit whatever the number of threads.

use super::amg::{AmgHierarchy, AmgSettings};
use super::csr::CsrMatrix;
use super::ic0::Ic0;
use crate::params::Preconditioner;
use rayon::prelude::*;

/// A preconditioner built for one matrix: z = M⁻¹ r.
#[derive(Debug)]
pub enum Preconditioning {
    /// 1 / a_ii.
    Jacobi(Vec<f64>),
    /// Incomplete Cholesky factor.
    Ic0(Ic0),
    /// Multigrid hierarchy.
    Amg(AmgHierarchy),
}

impl Preconditioning {
    /// Builds the preconditioner of kind `kind` for `a`.
    pub fn new(a: &CsrMatrix, kind: Preconditioner) -> Self {
        match kind {
            Preconditioner::Jacobi => Self::Jacobi(
                a.diagonal()
                    .iter()
                    .map(|&d| if d != 0.0 { 1.0 / d } else { 1.0 })
                    .collect(),
            ),
            Preconditioner::Ic0 => Self::Ic0(Ic0::factor(a)),
            Preconditioner::Amg => Self::Amg(AmgHierarchy::build(a, AmgSettings::default())),
        }
    }

    /// Whether M⁻¹ varies with r (the AMG K-cycle), which needs flexible CG.
    pub fn is_nonlinear(&self) -> bool {
        matches!(self, Self::Amg(h) if h.is_nonlinear())
    }

    /// z = M⁻¹ r for the matrix `a` it was built for.
    pub fn apply(&self, a: &CsrMatrix, r: &[f64], z: &mut [f64]) {
        match self {
            Self::Jacobi(inv) => z
                .par_iter_mut()
                .zip(r)
                .zip(inv)
                .for_each(|((zi, ri), di)| *zi = ri * di),
            Self::Ic0(f) => f.apply(r, z),
            Self::Amg(h) => h.apply(a, r, z),
        }
    }
}

/// How a solve went.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveStats {
    /// Iterations taken.
    pub iterations: usize,
    /// Final residual ‖b − A x‖ / ‖b‖ (or the absolute residual when b = 0).
    pub relative_residual: f64,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

const CHUNK: usize = 2048;

/// Σ a_i b_i with a thread-count-independent summation order.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

/// Solves A x = b for a symmetric positive definite A with Jacobi-preconditioned CG.
pub fn solve_pcg(a: &CsrMatrix, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> SolveStats {
    let m = Preconditioning::new(a, Preconditioner::Jacobi);
    solve_pcg_with(a, b, x, tol, max_iter, &m)
}

/// Solves A x = b for a symmetric positive definite A, starting from the x given,
/// preconditioned by `m`. Stops when ‖r‖ ≤ `tol`·‖b‖ or after `max_iter`
/// iterations (then `converged` is false).
pub fn solve_pcg_with(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    m: &Preconditioning,
) -> SolveStats {
    let n = b.len();
    let bnorm = dot(b, b).sqrt();
    let mut r = vec![0.0; n];
    a.mul_into(x, &mut r);
    r.par_iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
    let target = if bnorm > 0.0 { tol * bnorm } else { tol };
    let scale = if bnorm > 0.0 { bnorm } else { 1.0 };
    let mut rnorm = dot(&r, &r).sqrt();
    if rnorm <= target {
        return SolveStats {
            iterations: 0,
            relative_residual: rnorm / scale,
            converged: true,
        };
    }
    let mut z = vec![0.0; n];
    m.apply(a, &r, &mut z);
    let mut p = z.clone();
    let mut ap = vec![0.0; n];
    let mut rz = dot(&r, &z);
    // A K-cycle is not a fixed linear operator: then β takes the flexible
    // (Polak-Ribière) form z_{k+1}·(r_{k+1} − r_k) / z_k·r_k, which needs r_k.
    let flexible = m.is_nonlinear();
    let mut r_old = if flexible { r.clone() } else { Vec::new() };
    for it in 1..=max_iter {
        a.mul_into(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap <= 0.0 || !pap.is_finite() {
            return SolveStats {
                iterations: it,
                relative_residual: rnorm / scale,
                converged: false,
            };
        }
        let alpha = rz / pap;
        x.par_iter_mut()
            .zip(&p)
            .for_each(|(xi, pi)| *xi += alpha * pi);
        r.par_iter_mut()
            .zip(&ap)
            .for_each(|(ri, api)| *ri -= alpha * api);
        rnorm = dot(&r, &r).sqrt();
        if rnorm <= target {
            return SolveStats {
                iterations: it,
                relative_residual: rnorm / scale,
                converged: true,
            };
        }
        m.apply(a, &r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = if flexible {
            let b = (rz_new - dot(&r_old, &z)) / rz;
            r_old.copy_from_slice(&r);
            b
        } else {
            rz_new / rz
        };
        rz = rz_new;
        p.par_iter_mut()
            .zip(&z)
            .for_each(|(pi, zi)| *pi = zi + beta * *pi);
    }
    SolveStats {
        iterations: max_iter,
        relative_residual: rnorm / scale,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1D Dirichlet Laplacian (tridiagonal 2, −1).
    fn laplace_1d(n: usize) -> CsrMatrix {
        let rows = (0..n)
            .map(|i| {
                let mut r = vec![(i as u32, 2.0)];
                if i > 0 {
                    r.insert(0, ((i - 1) as u32, -1.0));
                }
                if i + 1 < n {
                    r.push(((i + 1) as u32, -1.0));
                }
                r
            })
            .collect();
        CsrMatrix::from_rows(rows)
    }

    #[test]
    fn solves_a_tridiagonal_system() {
        let n = 200;
        let a = laplace_1d(n);
        let exact: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin()).collect();
        let mut b = vec![0.0; n];
        a.mul_into(&exact, &mut b);
        let mut x = vec![0.0; n];
        let s = solve_pcg(&a, &b, &mut x, 1e-12, 1000);
        assert!(s.converged);
        for i in 0..n {
            assert!((x[i] - exact[i]).abs() < 1e-8);
        }
        // A warm start at the solution takes no iteration.
        let s2 = solve_pcg(&a, &b, &mut x, 1e-10, 1000);
        assert_eq!(s2.iterations, 0);
    }

    #[test]
    fn reports_non_convergence() {
        let a = laplace_1d(500);
        let b = vec![1.0; 500];
        let mut x = vec![0.0; 500];
        let s = solve_pcg(&a, &b, &mut x, 1e-14, 5);
        assert!(!s.converged);
        assert_eq!(s.iterations, 5);
    }
}
