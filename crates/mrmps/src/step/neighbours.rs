//! Stage "neighbours": the cell-list search at r^k.

use crate::neighbors::{NeighborList, PairLists};
use crate::params::SolverParams;
use crate::particles::Kind;
use crate::resolution::Resolution;

/// The two neighbour lists of one step, both built at r^k. The simulation keeps
/// them from step to step, so that each search reuses the last one's buffers.
#[derive(Debug, Clone, Default)]
pub(super) struct NeighbourLists {
    /// `long`: pairs within r_e,lap of their size plus a skin, for the Laplacian
    /// and the PPE; `short`: pairs within r_e (and the stabilisers' ranges) plus
    /// a skin, for every other operator.
    lists: PairLists,
    /// Whether `short` was built: not when its radius is not shorter than the
    /// long one.
    has_short: bool,
}

impl NeighbourLists {
    /// The list for the Laplacian (eq. 8) and the PPE; empty for dummy
    /// particles when the short list is built.
    pub(super) fn long(&self) -> &NeighborList {
        &self.lists.long
    }

    /// The list for number density, gradient, divergence, F, collision and the
    /// pair force.
    pub(super) fn short(&self) -> &NeighborList {
        if self.has_short {
            &self.lists.short
        } else {
            &self.lists.long
        }
    }
}

/// Neighbour search at r^k into `lists`. Each size class searches its own radius
/// (r_e,lap or r_e of its spacing) with a skin of half its spacing; a pair uses
/// the mean of its two radii (eq. 14-15), so its skin is at least L_min/2, which
/// covers the motion of the step (C ≤ 0.2: no pair closes in by more than 0.4 L).
/// One scan of the cells finds both lists.
pub(super) fn find_neighbours(
    lists: &mut NeighbourLists,
    pos: &[[f64; 2]],
    kind: &[Kind],
    class: &[u8],
    resolution: &Resolution,
    solver: &SolverParams,
) {
    let long_radius: Vec<f64> = resolution
        .sizes
        .iter()
        .map(|r| r.re_lap + 0.5 * r.spacing)
        .collect();
    // The pairs within r_e (and the stabilisers' ranges) for every operator but
    // the Laplacian: about a third of the long list.
    let short_radius: Vec<f64> = resolution
        .sizes
        .iter()
        .map(|r| {
            r.re.max(solver.pair_stabilizer.cutoff * r.spacing)
                .max(solver.collision.distance * r.spacing)
                + 0.5 * r.spacing
        })
        .collect();
    lists.has_short = short_radius.iter().zip(&long_radius).all(|(s, l)| s < l);
    let short = lists.has_short.then_some(short_radius.as_slice());
    // The long list serves the Laplacian of the fluid (predict) and the PPE rows
    // of fluid and wall particles: the dummies' own rows need only the short one.
    lists
        .lists
        .rebuild(pos, class, &long_radius, short, |i| kind[i] != Kind::Dummy);
}
