//! Assembly of the PPE, eq. 11, for the particles whose pressure is unknown
//! (fluid and wall particles not on the free surface).
//!
//! Eq. 8 applied to P gives, for unknown i,
//! Σ_j a_ij (P_j − P_i) − (ρκ/Δt²) P_i = b_i,  a_ij = 2d W(r_ij)/(n⁰λ⁰),
//! where surface particles carry P_j = 0 (Dirichlet) and dummy particles are
//! left out (zero normal gradient behind the wall layer). Multiplied by −1 the
//! matrix is symmetric positive definite, so CG applies.
//!
//! Between particle sizes a_ij (eq. 17) is not symmetric; row i is multiplied by
//! the row scale s_i of its size (resolution.rs), which makes it symmetric to the
//! last bit (docs/METHOD.md §4). The solution is that of the unscaled system. With one
//! size s = 1.

use crate::kernel::value_or_zero;
use crate::neighbors::NeighborList;
use crate::particles::Kind;
use crate::resolution::Pairs;
use rayon::prelude::*;

use super::csr::CsrMatrix;

/// The assembled system A x = rhs and the map between unknowns and particles.
#[derive(Debug, Clone, Default)]
pub struct PpeSystem {
    /// The symmetric positive definite matrix (−Laplacian plus compressibility).
    pub matrix: CsrMatrix,
    /// Right-hand side, −b_i.
    pub rhs: Vec<f64>,
    /// For each particle, its unknown, or `u32::MAX` when its pressure is not solved.
    pub unknown_of: Vec<u32>,
    /// For each unknown, its particle.
    pub particle_of: Vec<u32>,
    /// The rows of each parallel task before they are joined, kept so that the
    /// next assembly reuses their buffers.
    blocks: Vec<RowBlock>,
}

/// The rows of one block of unknowns: the end of each row in `col` and `val`.
#[derive(Debug, Clone, Default)]
struct RowBlock {
    ends: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
}

/// Inputs of the assembly that describe the discretisation.
#[derive(Debug, Clone, Copy)]
pub struct PpeCoefficients<'a> {
    /// The pair rules: Laplacian of eq. 8 and 17, radii, row scales.
    pub pairs: Pairs<'a>,
    /// ρκ/Δt² of quasi-compressibility [1/m²·…], 0 when off.
    pub compressibility_diagonal: f64,
    /// Per particle, the factor P_i of the free-surface band
    /// (`surface::band_penalty`): the Laplacian's part of the row's diagonal is
    /// multiplied by 1 + P_i (empty: none).
    pub surface_penalty: &'a [f64],
}

/// Rows assembled by one parallel task.
const ROWS_PER_CHUNK: usize = 256;

/// Assembles the PPE; `source[i]` is b_i of eq. 11 for every particle.
pub fn assemble_ppe(
    pos: &[[f64; 2]],
    kind: &[Kind],
    free_surface: &[bool],
    list: &NeighborList,
    source: &[f64],
    c: &PpeCoefficients,
) -> PpeSystem {
    let mut system = PpeSystem::default();
    assemble_ppe_into(&mut system, pos, kind, free_surface, list, source, c);
    system
}

/// [`assemble_ppe`] into `system`, reusing its buffers.
pub fn assemble_ppe_into(
    system: &mut PpeSystem,
    pos: &[[f64; 2]],
    kind: &[Kind],
    free_surface: &[bool],
    list: &NeighborList,
    source: &[f64],
    c: &PpeCoefficients,
) {
    let n = pos.len();
    let PpeSystem {
        matrix,
        rhs,
        unknown_of,
        particle_of,
        blocks,
    } = system;
    unknown_of.clear();
    unknown_of.resize(n, u32::MAX);
    particle_of.clear();
    for i in 0..n {
        if kind[i] != Kind::Dummy && !free_surface[i] {
            unknown_of[i] = particle_of.len() as u32;
            particle_of.push(i as u32);
        }
    }
    let (unknown_of, particle_of): (&[u32], &[u32]) = (unknown_of, particle_of);
    // Each block of rows is filled in parallel into its own buffers in one pass
    // over the neighbour list, then the blocks are joined in order. Each row
    // holds its diagonal first, then its neighbours in list order.
    let pairs = &c.pairs;
    // The coefficient a_ij of a pair (0 beyond r_e,lap,ij, where the kernel
    // vanishes) and whether it couples: within r_e,lap,ij and not a dummy.
    let coupling = |i: usize, j: usize| {
        let d = [pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]];
        let d2 = d[0] * d[0] + d[1] * d[1];
        let pair = pairs.pair(i, j);
        let couples = (kind[j] != Kind::Dummy) & (d2 < pair.re_lap * pair.re_lap);
        (pairs.ppe_coefficient_of(pair, d2.sqrt()), couples)
    };
    blocks.resize_with(
        particle_of.len().div_ceil(ROWS_PER_CHUNK),
        RowBlock::default,
    );
    blocks.par_iter_mut().enumerate().for_each(|(b, block)| {
        block.ends.clear();
        block.col.clear();
        block.val.clear();
        let rows = b * ROWS_PER_CHUNK..((b + 1) * ROWS_PER_CHUNK).min(particle_of.len());
        for &pi in &particle_of[rows] {
            let i = pi as usize;
            let diag_at = block.val.len();
            block.col.push(unknown_of[i]);
            block.val.push(0.0);
            let mut diag = pairs.row_scale(i) * c.compressibility_diagonal;
            // Without a branch on the pair: about a fifth of the list's pairs
            // (its skin) and the neighbours on the free surface drop out, in
            // no order a branch predictor could learn (1.6 million
            // mispredicted branches in 17 late steps of the H/d 60 dam break,
            // callgrind). Every pair is written at `at`, which moves on past
            // the stored ones only.
            let neighbours = list.of(i);
            let mut at = block.col.len();
            block.col.resize(at + neighbours.len(), 0);
            block.val.resize(at + neighbours.len(), 0.0);
            for &j in neighbours {
                let j = j as usize;
                let (a, couples) = coupling(i, j);
                diag += value_or_zero(couples, a);
                let u = unknown_of[j];
                block.col[at] = u;
                block.val[at] = -a;
                at += usize::from(couples & (u != u32::MAX));
            }
            block.col.truncate(at);
            block.val.truncate(at);
            if let Some(&pen) = c.surface_penalty.get(i) {
                diag += pen * (diag - pairs.row_scale(i) * c.compressibility_diagonal);
            }
            block.val[diag_at] = diag;
            block.ends.push(block.val.len());
        }
    });
    matrix.row_start.clear();
    matrix.row_start.push(0);
    let mut base = 0;
    for block in blocks.iter() {
        matrix.row_start.extend(block.ends.iter().map(|e| base + e));
        base += block.col.len();
    }
    let cols: Vec<&[u32]> = blocks.iter().map(|b| b.col.as_slice()).collect();
    let vals: Vec<&[f64]> = blocks.iter().map(|b| b.val.as_slice()).collect();
    crate::parallel::concat_into(&mut matrix.col, &cols);
    crate::parallel::concat_into(&mut matrix.val, &vals);
    rhs.clear();
    rhs.extend(
        particle_of
            .iter()
            .map(|&i| -pairs.row_scale(i as usize) * source[i as usize]),
    );
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
    use crate::kernel::KernelKind;
    use crate::neighbors;
    use crate::particles::Particles;
    use crate::pressure::cg::solve_pcg;
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    fn small_tank() -> (Particles, NeighborList, ReferenceValues) {
        let l = 0.1;
        let mut p = Particles::default();
        fill_block(
            &mut p,
            &FluidBlock {
                origin: [0.0, 0.0],
                size: [0.6, 0.5],
            },
            l,
        );
        add_tank_walls(
            &mut p,
            &Tank {
                width: 0.6,
                height: 0.7,
            },
            l,
            4,
        );
        let r = ReferenceValues::from_lattice(KernelKind::Zhang2012, l, 2.1, 4.0);
        let list = neighbors::build(&p.pos, r.re_lap);
        (p, list, r)
    }

    fn coefficients(res: &Resolution) -> PpeCoefficients<'_> {
        PpeCoefficients {
            pairs: res.bind(&[]),
            compressibility_diagonal: 0.0,
            surface_penalty: &[],
        }
    }

    /// The free-surface band's factors multiply the Laplacian's part of their
    /// rows' diagonals and nothing else: the off-diagonal entries, the source
    /// and the other rows stay, and the matrix stays symmetric.
    #[test]
    fn the_surface_band_scales_its_rows_diagonal_only() {
        let (p, list, r) = small_tank();
        let res = Resolution::uniform(KernelKind::Zhang2012, r);
        let surface: Vec<bool> = p.pos.iter().map(|q| q[1] > 0.45).collect();
        let source: Vec<f64> = (0..p.len()).map(|i| 1.0 + i as f64).collect();
        let plain = assemble_ppe(
            &p.pos,
            &p.kind,
            &surface,
            &list,
            &source,
            &coefficients(&res),
        );
        let penalty: Vec<f64> = (0..p.len())
            .map(|i| if i % 3 == 0 { 0.5 + i as f64 } else { 0.0 })
            .collect();
        let c = PpeCoefficients {
            surface_penalty: &penalty,
            ..coefficients(&res)
        };
        let banded = assemble_ppe(&p.pos, &p.kind, &surface, &list, &source, &c);
        assert_eq!(banded.matrix.col, plain.matrix.col);
        assert_eq!(banded.rhs, plain.rhs);
        assert_eq!(banded.matrix.asymmetry(), 0.0);
        let mut scaled = 0;
        for (u, &i) in plain.particle_of.iter().enumerate() {
            let (start, end) = (plain.matrix.row_start[u], plain.matrix.row_start[u + 1]);
            let want = (1.0 + penalty[i as usize]) * plain.matrix.val[start];
            assert!(
                (banded.matrix.val[start] - want).abs() <= 1e-12 * want,
                "row {u}"
            );
            assert_eq!(
                banded.matrix.val[start + 1..end],
                plain.matrix.val[start + 1..end]
            );
            scaled += usize::from(penalty[i as usize] > 0.0);
        }
        assert!(scaled > 5, "the test must scale some rows");
    }

    /// Dense Gaussian elimination with partial pivoting, for the reference solve.
    fn dense_solve(a: &CsrMatrix, b: &[f64]) -> Vec<f64> {
        let n = b.len();
        let mut m = vec![vec![0.0; n + 1]; n];
        for i in 0..n {
            for k in a.row_start[i]..a.row_start[i + 1] {
                m[i][a.col[k] as usize] = a.val[k];
            }
            m[i][n] = b[i];
        }
        for c in 0..n {
            let piv = (c..n)
                .max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs()))
                .unwrap();
            m.swap(c, piv);
            for r in c + 1..n {
                let f = m[r][c] / m[c][c];
                for k in c..=n {
                    m[r][k] -= f * m[c][k];
                }
            }
        }
        let mut x = vec![0.0; n];
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|k| m[r][k] * x[k]).sum();
            x[r] = (m[r][n] - s) / m[r][r];
        }
        x
    }

    #[test]
    fn matrix_is_symmetric_and_cg_matches_a_direct_solve() {
        let (p, list, r) = small_tank();
        // Top fluid row and the wall particles above it are Dirichlet.
        let surface: Vec<bool> = p.pos.iter().map(|q| q[1] > 0.4).collect();
        let source: Vec<f64> = (0..p.len())
            .map(|i| ((i * 37 % 17) as f64 - 8.0) * 1e3)
            .collect();
        let sys = assemble_ppe(
            &p.pos,
            &p.kind,
            &surface,
            &list,
            &source,
            &coefficients(&Resolution::uniform(KernelKind::Zhang2012, r)),
        );
        assert!(sys.matrix.n() > 30);
        // Every row holds its diagonal first and no column twice.
        for i in 0..sys.matrix.n() {
            let mut cols =
                sys.matrix.col[sys.matrix.row_start[i]..sys.matrix.row_start[i + 1]].to_vec();
            assert_eq!(
                cols[0], i as u32,
                "row {i} does not start with its diagonal"
            );
            cols.sort_unstable();
            assert!(cols.windows(2).all(|w| w[0] < w[1]), "row {i}: {cols:?}");
        }
        assert!(
            sys.matrix.asymmetry() < 1e-14,
            "asymmetry {}",
            sys.matrix.asymmetry()
        );
        let direct = dense_solve(&sys.matrix, &sys.rhs);
        let mut x = vec![0.0; sys.rhs.len()];
        let stats = solve_pcg(&sys.matrix, &sys.rhs, &mut x, 1e-12, 10_000);
        assert!(stats.converged);
        let scale = direct.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..x.len() {
            assert!(
                (x[k] - direct[k]).abs() < 1e-8 * scale,
                "{} vs {}",
                x[k],
                direct[k]
            );
        }
    }

    #[test]
    fn dummies_and_surface_particles_have_no_unknown() {
        let (p, list, r) = small_tank();
        let surface: Vec<bool> = p.pos.iter().map(|q| q[1] > 0.4).collect();
        let source = vec![0.0; p.len()];
        let sys = assemble_ppe(
            &p.pos,
            &p.kind,
            &surface,
            &list,
            &source,
            &coefficients(&Resolution::uniform(KernelKind::Zhang2012, r)),
        );
        for i in 0..p.len() {
            let has = sys.unknown_of[i] != u32::MAX;
            assert_eq!(has, p.kind[i] != Kind::Dummy && !surface[i]);
        }
    }

    #[test]
    fn two_size_matrix_is_symmetric_only_after_row_scaling() {
        use crate::geometry::{fill_block_zoned, Zone};
        use crate::params::PairWeighting;
        let mut p = Particles::default();
        fill_block_zoned(
            &mut p,
            &FluidBlock {
                origin: [0.0, 0.0],
                size: [0.8, 0.8],
            },
            0.1,
            &[Zone {
                origin: [0.0, 0.0],
                size: [0.8, 0.4],
                spacing: 0.05,
            }],
        );
        add_tank_walls(
            &mut p,
            &Tank {
                width: 0.8,
                height: 1.0,
            },
            0.05,
            9,
        );
        for w in [PairWeighting::Paper, PairWeighting::Consistent] {
            let res = Resolution::new(KernelKind::Zhang2012, &p.spacing, 2.1, 4.0, w);
            let class = res.classify(&p.spacing);
            let radii: Vec<f64> = res.sizes.iter().map(|s| s.re_lap).collect();
            let list = neighbors::build_by_size(&p.pos, &class, &radii);
            let surface: Vec<bool> = p.pos.iter().map(|q| q[1] > 0.7).collect();
            let source = vec![1.0; p.len()];
            let c = PpeCoefficients {
                pairs: res.bind(&class),
                compressibility_diagonal: 0.0,
                surface_penalty: &[],
            };
            let sys = assemble_ppe(&p.pos, &p.kind, &surface, &list, &source, &c);
            // Exactly symmetric: the shared entry of each pair of sizes.
            assert_eq!(sys.matrix.asymmetry(), 0.0, "{w:?}");
            // Undo the row scaling: the Laplacian of eq. 17 itself is not symmetric.
            let mut unscaled = sys.matrix.clone();
            for (u, &i) in sys.particle_of.iter().enumerate() {
                let s = c.pairs.row_scale(i as usize);
                for k in unscaled.row_start[u]..unscaled.row_start[u + 1] {
                    unscaled.val[k] /= s;
                }
            }
            // (Relative to the largest entry, a diagonal: 0.05 for both weightings.)
            assert!(
                unscaled.asymmetry() > 0.01,
                "{w:?}: {}",
                unscaled.asymmetry()
            );
            // And CG solves it.
            let mut x = vec![0.0; sys.rhs.len()];
            let stats = solve_pcg(&sys.matrix, &sys.rhs, &mut x, 1e-10, 10_000);
            assert!(stats.converged, "{w:?}");
        }
    }
}
