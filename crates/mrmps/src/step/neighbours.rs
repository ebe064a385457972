//! Stage "neighbours": the cell-list search at r^k.

use crate::neighbors::{NeighborList, PairLists, SubList};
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
    /// The short list's pairs within range (no skin) at r*, once
    /// [`NeighbourLists::filter_at_star`] has run in this step.
    star: SubList,
    has_star: bool,
}

impl NeighbourLists {
    /// The list for the Laplacian (eq. 8) and the PPE; empty for dummy
    /// particles (as is [`Self::short`]).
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

    /// The short list filtered at r* ([`NeighbourLists::filter_at_star`]), or
    /// the short list itself before that has run.
    pub(super) fn at_star(&self) -> &NeighborList {
        if self.has_star {
            &self.star.list
        } else {
            self.short()
        }
    }

    /// Keeps the pairs of the short list within the operators' radii at the
    /// predicted positions `pos_star`: the operators at r* skip the others
    /// anyway (their weights vanish beyond r_e,ij), so they sum the same terms
    /// in the same order, and walk about (2.1 / 2.6)² = 65 % of the pairs.
    pub(super) fn filter_at_star(
        &mut self,
        pos_star: &[[f64; 2]],
        class: &[u8],
        resolution: &Resolution,
        solver: &SolverParams,
    ) {
        let radius = short_radii(resolution, solver, 0.0);
        let short = if self.has_short {
            &self.lists.short
        } else {
            &self.lists.long
        };
        self.star.refill(short, pos_star, class, &radius);
        self.has_star = true;
    }
}

/// The short list's radius of each size class: r_e and the stabilisers' ranges
/// (the pair force's cut-off, the collision distance), plus `skin` spacings.
fn short_radii(resolution: &Resolution, solver: &SolverParams, skin: f64) -> Vec<f64> {
    resolution
        .sizes
        .iter()
        .map(|r| {
            r.re.max(solver.pair_stabilizer.cutoff * r.spacing)
                .max(solver.collision.distance * r.spacing)
                + skin * r.spacing
        })
        .collect()
}

/// Neighbour search at r^k into `lists`. Each size class searches its own radius
/// (r_e,lap or r_e of its spacing) plus a skin of `skin` of its spacings
/// ([`crate::params::TimeParams::skin`]); a pair uses the mean of its two radii
/// (eq. 14-15), so its skin is at least `skin`·L_min, which covers the motion of
/// the step (no pair closes in by more than 2C·L). One scan of the cells finds
/// both lists.
pub(super) fn find_neighbours(
    lists: &mut NeighbourLists,
    pos: &[[f64; 2]],
    kind: &[Kind],
    class: &[u8],
    resolution: &Resolution,
    solver: &SolverParams,
    skin: f64,
) {
    let long_radius: Vec<f64> = resolution
        .sizes
        .iter()
        .map(|r| r.re_lap + skin * r.spacing)
        .collect();
    // The pairs within r_e (and the stabilisers' ranges) for every operator but
    // the Laplacian: about a third of the long list.
    let short_radius = short_radii(resolution, solver, skin);
    lists.has_star = false;
    lists.has_short = short_radius.iter().zip(&long_radius).all(|(s, l)| s < l);
    let short = lists.has_short.then_some(short_radius.as_slice());
    // The long list serves the Laplacian of the fluid (predict) and the PPE rows
    // of fluid and wall particles, the short one the other operators' rows of
    // fluid and wall particles. A dummy's own rows are read by nothing: it has
    // no PPE row, is never free surface, and takes its pressure from its wall
    // particle (ppe.rs, boundary_pressure); it enters the fluid's and the
    // walls' sums through their lists. So the dummies get no list of their own
    // (16 % of the particles of the H/d 120 dam break, 28 % of the three-size
    // one), and their number density reads 0.
    lists
        .lists
        .rebuild(pos, class, &long_radius, short, |i| kind[i] != Kind::Dummy);
}
