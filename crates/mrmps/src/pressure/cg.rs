//! Preconditioned conjugate gradients, warm-started, written once against the
//! [`Preconditioner`] trait (preconditioner.rs): Jacobi, IC(0) (ic0.rs) or
//! aggregation AMG (amg.rs), chosen in choice.rs.
//!
//! Dot products are summed over fixed chunks in a fixed order (vector.rs), so the
//! result is the same bit for bit whatever the number of threads.

use super::csr::CsrMatrix;
use super::preconditioner::{Jacobi, Preconditioner};
use super::vector::{axpy, dot, norm, subtract_from, xpay};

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

/// Solves A x = b for a symmetric positive definite A with Jacobi-preconditioned CG.
pub fn solve_pcg(a: &CsrMatrix, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> SolveStats {
    solve_pcg_with(a, b, x, tol, max_iter, &Jacobi::new(a))
}

/// Solves A x = b for a symmetric positive definite A, starting from the x given,
/// preconditioned by `m` (built for `a`). Stops when ‖r‖ ≤ `tol`·‖b‖ or after
/// `max_iter` iterations (then `converged` is false). A preconditioner that is
/// not a fixed linear operator ([`Preconditioner::is_nonlinear`]) gets the
/// flexible β.
pub fn solve_pcg_with<M: Preconditioner + ?Sized>(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    m: &M,
) -> SolveStats {
    let n = b.len();
    let bnorm = norm(b);
    let mut r = vec![0.0; n];
    a.mul_into(x, &mut r);
    subtract_from(b, &mut r);
    let target = if bnorm > 0.0 { tol * bnorm } else { tol };
    let scale = if bnorm > 0.0 { bnorm } else { 1.0 };
    let stats = |iterations: usize, rnorm: f64, converged: bool| SolveStats {
        iterations,
        relative_residual: rnorm / scale,
        converged,
    };
    let mut rnorm = norm(&r);
    if rnorm <= target {
        return stats(0, rnorm, true);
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
            return stats(it, rnorm, false);
        }
        let alpha = rz / pap;
        axpy(alpha, &p, x);
        axpy(-alpha, &ap, &mut r);
        rnorm = norm(&r);
        if rnorm <= target {
            return stats(it, rnorm, true);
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
        xpay(&z, beta, &mut p);
    }
    stats(max_iter, rnorm, false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pressure::amg::{AmgHierarchy, AmgSettings};
    use crate::pressure::choice::Preconditioning;
    use crate::pressure::csr::test_matrices::laplace_2d;
    use crate::pressure::ic0::Ic0;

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

    #[test]
    fn every_preconditioner_solves_the_same_system() {
        use crate::params::Preconditioner as Kind;
        let a = laplace_2d(40);
        let n = a.n();
        let exact: Vec<f64> = (0..n).map(|i| (i as f64 * 0.05).sin()).collect();
        let mut b = vec![0.0; n];
        a.mul_into(&exact, &mut b);
        let mut iterations = Vec::new();
        for kind in [Kind::Jacobi, Kind::Ic0, Kind::Amg] {
            let m = Preconditioning::new(&a, kind);
            let mut x = vec![0.0; n];
            let s = solve_pcg_with(&a, &b, &mut x, 1e-12, 2000, &m);
            assert!(s.converged, "{kind:?}");
            for i in 0..n {
                assert!((x[i] - exact[i]).abs() < 1e-8, "{kind:?} {i}");
            }
            iterations.push(s.iterations);
        }
        // The stronger preconditioners take fewer iterations.
        assert!(
            iterations[0] > iterations[1] && iterations[1] > iterations[2],
            "{iterations:?}"
        );
        // AMG's default K-cycle, on more than one coarse level, needs the flexible β.
        assert!(Preconditioning::new(&a, Kind::Amg).is_nonlinear());
        // The enum gives the same iterates as the preconditioner it holds.
        let (mut x1, mut x2) = (vec![0.0; n], vec![0.0; n]);
        solve_pcg_with(&a, &b, &mut x1, 1e-10, 2000, &Ic0::factor(&a));
        solve_pcg_with(
            &a,
            &b,
            &mut x2,
            1e-10,
            2000,
            &Preconditioning::new(&a, Kind::Ic0),
        );
        assert_eq!(x1, x2);
    }

    #[test]
    fn amg_cg_iterations_do_not_grow_with_the_grid() {
        let mut counts = Vec::new();
        for m in [32, 64, 128, 256] {
            let a = laplace_2d(m);
            let n = a.n();
            let b: Vec<f64> = (0..n)
                .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
                .collect();
            let pre = AmgHierarchy::build(&a, AmgSettings::default());
            let mut x = vec![0.0; n];
            let s = solve_pcg_with(&a, &b, &mut x, 1e-8, 500, &pre);
            assert!(s.converged);
            counts.push(s.iterations);
        }
        eprintln!("AMG-CG iterations for m = 32, 64, 128, 256: {counts:?}");
        // Jacobi-CG would need about 2× more for each doubling of m.
        assert!(counts[3] <= counts[0] + 4, "{counts:?}");
        assert!(counts[3] <= 20, "{counts:?}");
    }

    /// A hierarchy built for one matrix and carried over to the next (a few
    /// unknowns at the edge gone, as when particles join the free surface; some
    /// new to it; the diagonal changed by up to 2 %) still preconditions it: the
    /// solve converges within the cap the step gives a carried-over hierarchy
    /// (2 × its first solve's iterations + 10, kept_preconditioner.rs), though
    /// slower than a fresh one (measured: 26 iterations against 12; the
    /// diagonal change alone 22, the unknowns gone alone 13). On the dam break
    /// the mean iterations do not change (docs/PERFORMANCE.md).
    #[test]
    fn a_carried_over_amg_hierarchy_preconditions_the_next_matrix() {
        let m = 96;
        let old = laplace_2d(m);
        let mut kept = AmgHierarchy::build(&old, AmgSettings::default());
        assert!(kept.level_count() > 2);
        // The next matrix: every 5th point of the top two rows leaves
        // (Dirichlet, its row and column dropped), the diagonal grows by up to 2 %.
        let stays: Vec<bool> = (0..m * m).map(|k| k < m * (m - 2) || k % 5 != 0).collect();
        let mut new_of = vec![u32::MAX; m * m];
        let mut old_of = Vec::new();
        for k in 0..m * m {
            if stays[k] {
                new_of[k] = old_of.len() as u32;
                old_of.push(k as u32);
            }
        }
        let rows = old_of
            .iter()
            .map(|&k| {
                let k = k as usize;
                (old.row_start[k]..old.row_start[k + 1])
                    .filter(|&e| stays[old.col[e] as usize])
                    .map(|e| {
                        let j = old.col[e] as usize;
                        let v = if j == k {
                            old.val[e] * (1.0 + 0.02 * ((k % 13) as f64 / 13.0))
                        } else {
                            old.val[e]
                        };
                        (new_of[j], v)
                    })
                    .collect()
            })
            .collect();
        let a = CsrMatrix::from_rows(rows);
        let n = a.n();
        assert!(a.asymmetry() == 0.0);
        // A few unknowns are new to the hierarchy: they join no aggregate.
        let previous: Vec<u32> = old_of
            .iter()
            .enumerate()
            .map(|(u, &k)| if u % 251 == 0 { u32::MAX } else { k })
            .collect();
        let rhs = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
                .collect()
        };
        let mut x_old = vec![0.0; old.n()];
        let first = solve_pcg_with(&old, &rhs(old.n()), &mut x_old, 1e-8, 500, &kept);
        assert!(first.converged);
        kept.carry_over(&a, &previous);
        let b = rhs(n);
        let mut x = vec![0.0; n];
        let carried = solve_pcg_with(&a, &b, &mut x, 1e-8, 500, &kept);
        let mut y = vec![0.0; n];
        let fresh = AmgHierarchy::build(&a, AmgSettings::default());
        let rebuilt = solve_pcg_with(&a, &b, &mut y, 1e-8, 500, &fresh);
        assert!(carried.converged && rebuilt.converged);
        eprintln!(
            "iterations: carried over {}, fresh {}",
            carried.iterations, rebuilt.iterations
        );
        assert!(
            carried.iterations <= 2 * first.iterations + 10,
            "carried over {} against the cap {}",
            carried.iterations,
            2 * first.iterations + 10
        );
        // Both solve the same system.
        let diff = x
            .iter()
            .zip(&y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        let size = y.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(diff < 1e-6 * size, "{diff} against {size}");
    }
}
