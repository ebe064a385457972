//! Preconditioned conjugate gradients (Jacobi preconditioner), warm-started.
//!
//! Dot products are summed over fixed chunks in a fixed order, so the result is
//! the same bit for bit whatever the number of threads.

use super::csr::CsrMatrix;
use rayon::prelude::*;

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

/// Solves A x = b for a symmetric positive definite A, starting from the x given.
/// Stops when ‖r‖ ≤ `tol`·‖b‖ or after `max_iter` iterations (then `converged` is false).
pub fn solve_pcg(a: &CsrMatrix, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> SolveStats {
    let n = b.len();
    let inv_diag: Vec<f64> = a
        .diagonal()
        .iter()
        .map(|&d| if d != 0.0 { 1.0 / d } else { 1.0 })
        .collect();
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
    let mut z: Vec<f64> = r.iter().zip(&inv_diag).map(|(ri, di)| ri * di).collect();
    let mut p = z.clone();
    let mut ap = vec![0.0; n];
    let mut rz = dot(&r, &z);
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
        z.par_iter_mut()
            .zip(&r)
            .zip(&inv_diag)
            .for_each(|((zi, ri), di)| *zi = ri * di);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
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
