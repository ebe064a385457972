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

/// Offset and distance of a pair closer than `reach` (and not coincident), or
/// `None`: the same pairs as `offset` followed by `r < reach && r != 0`, with
/// the square root taken only for pairs within a hair of `reach`. The long
/// list holds about three times the pairs that the operators within r_e keep,
/// and its skipped pairs paid a square root each. The squared test is widened
/// by 1e-12, far more than the rounding of r² and √, so that the exact test on
/// r decides every pair it lets through.
#[inline]
pub(crate) fn offset_within(
    pos: &[[f64; 2]],
    i: usize,
    j: usize,
    reach: f64,
) -> Option<([f64; 2], f64)> {
    let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
    let d2 = d[0] * d[0] + d[1] * d[1];
    if d2 >= reach * reach * (1.0 + 1e-12) {
        return None;
    }
    let r = d2.sqrt();
    (r < reach && r != 0.0).then_some((d, r))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `offset_within` keeps exactly the pairs that `offset` and the test
    /// `r < reach && r != 0` keep, with the same offset and distance, also for
    /// pairs a few ulps from `reach` on either side.
    #[test]
    fn offset_within_keeps_the_same_pairs_as_the_distance_test() {
        let reach = 0.0105;
        let mut pos = vec![[0.3, 0.7]];
        for k in 0..4000 {
            let angle = k as f64 * 0.618_033_988_749_895 * std::f64::consts::TAU;
            // Distances spread over [0, 2 reach] and, for every fourth pair,
            // within a few ulps of reach.
            let r = if k % 4 == 0 {
                reach * (1.0 + ((k % 41) as f64 - 20.0) * f64::EPSILON)
            } else {
                2.0 * reach * (k as f64 / 4000.0)
            };
            pos.push([0.3 + r * angle.cos(), 0.7 + r * angle.sin()]);
        }
        pos.push(pos[0]);
        let (mut kept, mut near_kept, mut near_dropped) = (0, 0, 0);
        for j in 1..pos.len() {
            let (d, r) = offset(&pos, 0, j);
            let expected = (r < reach && r != 0.0).then_some((d, r));
            assert_eq!(
                offset_within(&pos, 0, j, reach),
                expected,
                "pair {j}: r = {r:e}"
            );
            kept += usize::from(expected.is_some());
            if (r / reach - 1.0).abs() < 1e-14 {
                near_kept += usize::from(expected.is_some());
                near_dropped += usize::from(expected.is_none());
            }
        }
        // Both sides of reach are exercised, and the coincident pair is dropped.
        assert!(kept > 1000 && kept < 3500, "{kept}");
        assert!(
            near_kept > 100 && near_dropped > 100,
            "{near_kept} {near_dropped}"
        );
    }
}
