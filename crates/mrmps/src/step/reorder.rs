//! Particles put back in spatial order (`solver.reorder_every`).
//!
//! A case is built row by row, so particles that are neighbours in space are
//! neighbours in memory: a neighbour list's indices come in a few runs of
//! consecutive numbers, and the neighbour loops and the PPE's mat-vecs read
//! positions, pressures and the unknowns in order. The flow mixes that order:
//! in the H/d = 120 dam break the median index distance between neighbours
//! grows from 239 at the start to 2,865 at 3 s, and a random order makes a
//! 37k-particle step 2.3 times dearer (docs/PERFORMANCE.md). Sorting the
//! particles again into the order of a freshly built case (by kind, then rows
//! one finest spacing tall, x inside a row) gives the memory order back; the
//! physics does not change, only the order of the sums (the round-off).
//!
//! Each particle keeps its id (`Particles::id`) for the outputs; the state the
//! step keeps per particle follows the permutation: the isolated-spray flags
//! that sized the step, and the particle-to-unknown map of the kept AMG
//! hierarchy, which then carries over to the new numbering as it does to any
//! new matrix (pressure/amg.rs, `carry_over`).

use super::kept_preconditioner::KeptPreconditioner;
use super::Simulation;
use crate::particles::{permute_values, Particles};

/// The order of a freshly built case: kinds apart (fluid, wall, dummy), then
/// rows `row` tall from the bottom, then x. `order[k]` is the particle that goes
/// to index k. The sort is stable, so ties keep their order.
pub(super) fn spatial_order(p: &Particles, row: f64) -> Vec<u32> {
    let row = row.max(f64::MIN_POSITIVE);
    let key = |i: usize| {
        let q = p.pos[i];
        (p.kind[i] as u8, (q[1] / row).floor() as i64, q[0])
    };
    let mut order: Vec<u32> = (0..p.len() as u32).collect();
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a as usize), key(b as usize));
        ka.0.cmp(&kb.0)
            .then(ka.1.cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
    });
    order
}

impl Simulation {
    /// Whether the step about to be taken starts by reordering.
    pub(super) fn reorder_due(&self) -> bool {
        let every = self.solver.reorder_every as u64;
        every > 0 && self.step_count > 0 && self.step_count.is_multiple_of(every)
    }

    /// Puts the particles in [`spatial_order`] (rows one finest spacing tall),
    /// with the per-particle state the next step reads.
    pub(super) fn reorder(&mut self, kept: &mut KeptPreconditioner) {
        let order = spatial_order(&self.particles, self.resolution.min_spacing());
        if order.iter().enumerate().all(|(k, &i)| k == i as usize) {
            return;
        }
        self.particles.permute(&order);
        if self.sized_isolated.len() == order.len() {
            permute_values(&mut self.sized_isolated, &order);
        }
        kept.permute_particles(&order);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Kind;

    #[test]
    fn the_order_is_kinds_then_rows_then_x() {
        let mut p = Particles::default();
        // Fluid out of order, a wall between them.
        p.push([0.30, 0.11], Kind::Fluid, 0.1);
        p.push([0.10, 0.02], Kind::Wall, 0.1);
        p.push([0.20, 0.19], Kind::Fluid, 0.1);
        p.push([0.05, 0.01], Kind::Fluid, 0.1);
        p.push([0.00, 0.25], Kind::Fluid, 0.1);
        p.push([0.40, 0.03], Kind::Dummy, 0.1);
        // Rows 0.1 tall: y 0.01 in row 0; 0.11 and 0.19 in row 1 (x 0.2 first); 0.25 in row 2.
        assert_eq!(spatial_order(&p, 0.1), vec![3, 2, 0, 4, 1, 5]);
    }
}
