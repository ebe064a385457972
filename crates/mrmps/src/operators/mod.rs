//! MPS particle-interaction models: number density, gradient (eq. 5, 6, P_min,
//! with an optional first-order correction),
//! divergence (eq. 7) and Laplacian (eq. 8). Each is a pure function of
//! positions, a field and a neighbour list; the driver sums pair terms.

pub mod correction;
pub mod divergence;
pub mod gradient;
pub mod laplacian;
pub mod number_density;

pub use divergence::{divergence, divergence_into, DivergenceRadius};
pub use gradient::{pressure_gradient, pressure_gradient_into};
pub use laplacian::{laplacian_scalar, laplacian_vector, laplacian_vector_into};
pub use number_density::{number_density, number_density_into};

/// Offset r_j − r_i and distance |r_j − r_i|.
///
/// √(dx² + dy²) rather than `hypot`: libm's hypot guards against overflow that
/// particle distances never reach, and took a third of the step in a profile.
#[inline]
pub(crate) fn offset(pos: &[[f64; 2]], i: usize, j: usize) -> ([f64; 2], f64) {
    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
    (d, (d[0] * d[0] + d[1] * d[1]).sqrt())
}

/// `out` = [f(0), …, f(n − 1)], evaluated in parallel and written into `out`'s
/// own allocation, which the step's scratch buffers keep from step to step. Each
/// element is f(i) alone, as a `collect` of the same map would give.
pub fn collect_into<T: Send>(out: &mut Vec<T>, n: usize, f: impl Fn(usize) -> T + Sync + Send) {
    use rayon::prelude::*;
    out.clear();
    out.par_extend((0..n).into_par_iter().map(f));
}

/// Space dimension d of the operators.
pub const DIM: f64 = 2.0;

#[cfg(test)]
pub(crate) mod lattice {
    //! A perfect square lattice for operator tests.
    use crate::neighbors::{self, NeighborList};

    /// n×n lattice of spacing `l`, the list at `radius`.
    pub fn square(n: usize, l: f64, radius: f64) -> (Vec<[f64; 2]>, NeighborList) {
        let mut pos = Vec::new();
        for j in 0..n {
            for i in 0..n {
                pos.push([i as f64 * l, j as f64 * l]);
            }
        }
        let list = neighbors::build(&pos, radius);
        (pos, list)
    }

    /// Indices at least `margin` from every edge of the n×n lattice.
    pub fn interior(n: usize, l: f64, margin: f64) -> Vec<usize> {
        let hi = (n - 1) as f64 * l;
        (0..n * n)
            .filter(|&k| {
                let (x, y) = ((k % n) as f64 * l, (k / n) as f64 * l);
                x >= margin && y >= margin && hi - x >= margin && hi - y >= margin
            })
            .collect()
    }
}

#[cfg(test)]
mod interface_tests;
