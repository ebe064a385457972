//! Neighbour search: a uniform cell list and a compressed (CSR) neighbour list.
//!
//! Cells are at least as large as the search radius, so the 3×3 block of cells
//! around a particle holds all its neighbours. Lists are sorted by index, so the
//! result does not depend on the number of threads.

use rayon::prelude::*;

/// All pairs (i, j), j ≠ i, closer than the search radius, stored per particle.
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    /// `start[i]..start[i + 1]` indexes `index` for particle i.
    pub start: Vec<usize>,
    /// Neighbour indices, ascending for each particle.
    pub index: Vec<u32>,
    /// The radius the list was built with [m].
    pub radius: f64,
}

impl NeighborList {
    /// Neighbours of particle i.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.start[i]..self.start[i + 1]]
    }

    /// The sub-list of the pairs closer than `radius` (≤ the list's radius) at `pos`,
    /// for the operators with the shorter radius r_e: they then skip the pairs
    /// that only the Laplacian needs.
    pub fn within(&self, pos: &[[f64; 2]], radius: f64) -> NeighborList {
        debug_assert!(radius <= self.radius);
        let r2 = radius * radius;
        let n = self.start.len().saturating_sub(1);
        let close = |i: usize, j: u32| {
            let (p, q) = (pos[i], pos[j as usize]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            dx * dx + dy * dy < r2
        };
        let counts: Vec<usize> = (0..n)
            .into_par_iter()
            .map(|i| self.of(i).iter().filter(|&&j| close(i, j)).count())
            .collect();
        fill_compressed(&counts, radius, |i, out| {
            for (o, j) in out
                .iter_mut()
                .zip(self.of(i).iter().copied().filter(|&j| close(i, j)))
            {
                *o = j;
            }
        })
    }

    /// Total number of stored pairs (each unordered pair counted twice).
    pub fn pair_count(&self) -> usize {
        self.index.len()
    }
}

/// Builds the neighbour list of `pos` for `radius` with a cell list.
pub fn build(pos: &[[f64; 2]], radius: f64) -> NeighborList {
    let n = pos.len();
    if n == 0 {
        return NeighborList {
            start: vec![0],
            index: Vec::new(),
            radius,
        };
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pos {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let cell = radius.max(1e-12);
    let dims = [
        ((hi[0] - lo[0]) / cell).floor() as usize + 1,
        ((hi[1] - lo[1]) / cell).floor() as usize + 1,
    ];
    let cell_of = |p: &[f64; 2]| -> (usize, usize) {
        let cx = (((p[0] - lo[0]) / cell) as usize).min(dims[0] - 1);
        let cy = (((p[1] - lo[1]) / cell) as usize).min(dims[1] - 1);
        (cx, cy)
    };
    // Counting sort of particles by cell (ascending index inside each cell).
    let mut cell_start = vec![0usize; dims[0] * dims[1] + 1];
    let cells: Vec<usize> = pos
        .iter()
        .map(|p| {
            let (cx, cy) = cell_of(p);
            cy * dims[0] + cx
        })
        .collect();
    for &c in &cells {
        cell_start[c + 1] += 1;
    }
    for c in 0..dims[0] * dims[1] {
        cell_start[c + 1] += cell_start[c];
    }
    let mut fill = cell_start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        sorted[fill[c]] = i as u32;
        fill[c] += 1;
    }
    let r2 = radius * radius;
    // Two passes straight into the compressed form: count, then fill and sort each
    // particle's slice in place (no list per particle).
    let visit = |i: usize, f: &mut dyn FnMut(u32)| {
        let p = pos[i];
        let (cx, cy) = cell_of(&p);
        for y in cy.saturating_sub(1)..=(cy + 1).min(dims[1] - 1) {
            let row = y * dims[0];
            let (c0, c1) = (row + cx.saturating_sub(1), row + (cx + 1).min(dims[0] - 1));
            // The cells of one row are contiguous in `sorted`.
            for &j in &sorted[cell_start[c0]..cell_start[c1 + 1]] {
                let q = pos[j as usize];
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                if dx * dx + dy * dy < r2 && j as usize != i {
                    f(j);
                }
            }
        }
    };
    let counts: Vec<usize> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut c = 0;
            visit(i, &mut |_| c += 1);
            c
        })
        .collect();
    fill_compressed(&counts, radius, |i, out| {
        let mut k = 0;
        visit(i, &mut |j| {
            out[k] = j;
            k += 1;
        });
        out.sort_unstable();
    })
}

/// The compressed list with `counts[i]` neighbours for particle i, each slice
/// written by `fill(i, slice)` in parallel.
fn fill_compressed(
    counts: &[usize],
    radius: f64,
    fill: impl Fn(usize, &mut [u32]) + Sync,
) -> NeighborList {
    let n = counts.len();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0);
    for c in counts {
        start.push(start.last().copied().unwrap_or(0) + c);
    }
    let mut index = vec![0u32; start[n]];
    let mut slices: Vec<&mut [u32]> = Vec::with_capacity(n);
    let mut rest = index.as_mut_slice();
    for c in counts {
        let (head, tail) = rest.split_at_mut(*c);
        slices.push(head);
        rest = tail;
    }
    slices
        .into_par_iter()
        .enumerate()
        .for_each(|(i, out)| fill(i, out));
    NeighborList {
        start,
        index,
        radius,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute(pos: &[[f64; 2]], radius: f64) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                (0..pos.len())
                    .filter(|&j| {
                        j != i
                            && (pos[i][0] - pos[j][0]).powi(2) + (pos[i][1] - pos[j][1]).powi(2)
                                < radius * radius
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn equals_brute_force_on_random_particles() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for &(n, radius) in &[(1usize, 0.1), (50, 0.3), (800, 0.07), (500, 2.0)] {
            let pos: Vec<[f64; 2]> = (0..n)
                .map(|_| [rng.random_range(-1.0..1.5), rng.random_range(0.0..0.7)])
                .collect();
            let list = build(&pos, radius);
            let reference = brute(&pos, radius);
            for (i, expected) in reference.iter().enumerate() {
                assert_eq!(list.of(i), expected.as_slice(), "particle {i}");
            }
        }
    }

    #[test]
    fn a_sub_list_equals_a_list_built_at_the_smaller_radius() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let pos: Vec<[f64; 2]> = (0..600)
            .map(|_| [rng.random_range(0.0..1.0), rng.random_range(0.0..0.5)])
            .collect();
        let long = build(&pos, 0.12);
        let short = long.within(&pos, 0.05);
        let direct = build(&pos, 0.05);
        assert_eq!(short.start, direct.start);
        assert_eq!(short.index, direct.index);
    }

    #[test]
    fn clustered_and_duplicate_points() {
        let pos = vec![[0.0, 0.0], [0.0, 0.0], [1e-9, 0.0], [5.0, 5.0]];
        let list = build(&pos, 0.5);
        assert_eq!(list.of(0), &[1, 2]);
        assert_eq!(list.of(3), &[] as &[u32]);
    }
}
