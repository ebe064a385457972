//! Walls as the PPE source sees them: the wall normal of every wall particle
//! and the velocity its wall and dummy particles carry into the divergence of
//! eq. 7 (`solver.wall_slip`).
//!
//! With no slip the wall and dummy particles have u = 0, so a fluid particle
//! that slides along the wall at u_t sees a velocity jump −u_t to each wall
//! neighbour: the tangential parts of (u_j − u_i)·r_ij cancel only where the
//! fluid particle sits exactly above a wall particle, and elsewhere eq. 7 reads
//! a divergence of order u_t/L that changes sign each time the particle passes
//! a wall particle. The PPE answers it with ρ/Δt times that divergence: a
//! pressure that flickers with the sliding, however smooth the flow. With free
//! slip a wall particle carries the tangential part of the fluid velocity
//! around it (Shepard average within r_e, the normal part removed), and its
//! dummies carry their wall particle's: only the normal velocity jumps at the
//! wall, which is what the PPE must remove. The fluid rows of the divergence
//! read it; the wall particles' own rows keep u = 0 (step/ppe.rs).
//!
//! The dummies' pressure (`solver.dummy_pressure`): the wall particle's plus the
//! hydrostatic step ρ g·Δr, or plus ρ (g − a)·Δr, the fluid's acceleration
//! carried into the dummy layers. Where the fluid is stopped by the wall (the
//! impact), g − a is far from g and the hydrostatic mirror gives the dummies the
//! wrong pressure gradient. ρ (g − a) is read as the fluid's pressure gradient at
//! the wall ([`fluid_pressure_gradient_into`]): the momentum balance
//! ρ a = −∇P + ρ g + μ∇²u with the viscous term left out.

use crate::neighbors::NeighborList;
use crate::operators::{collect_into, offset};
use crate::particles::{Kind, Particles};
use crate::resolution::Pairs;

/// The unit outward normal of the fluid domain at each wall particle (pointing
/// from the wall into the fluid): the mean of (r_w − r_d) over its dummies,
/// normalised; [0, 0] for other particles and for a wall particle with no dummy.
pub fn wall_normals(p: &Particles) -> Vec<[f64; 2]> {
    let mut n = Vec::new();
    wall_normals_into(&mut n, p);
    n
}

/// [`wall_normals`] written into `n`, reusing its allocation.
pub fn wall_normals_into(n: &mut Vec<[f64; 2]>, p: &Particles) {
    n.clear();
    n.resize(p.len(), [0.0; 2]);
    for d in 0..p.len() {
        let w = p.wall_ref[d];
        if p.kind[d] == Kind::Dummy && w != u32::MAX {
            let w = w as usize;
            n[w][0] += p.pos[w][0] - p.pos[d][0];
            n[w][1] += p.pos[w][1] - p.pos[d][1];
        }
    }
    for v in n.iter_mut() {
        let r = v[0].hypot(v[1]);
        if r > 0.0 {
            *v = [v[0] / r, v[1] / r];
        }
    }
}

/// Whether wall particle `i` is dry: no fluid particle within r_e,ij of it at
/// `pos` (`solver.wall_surface = "dry"` makes only these free surface).
pub fn is_dry(
    i: usize,
    kind: &[Kind],
    pos: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
) -> bool {
    !list.of(i).iter().any(|&j| {
        let j = j as usize;
        kind[j] == Kind::Fluid && offset(pos, i, j).1 < pairs.pair(i, j).re
    })
}

/// The velocity field of the divergence under free slip, written into `out`:
/// fluid particles keep `vel`; a wall particle takes the Shepard average of the
/// fluid velocity within r_e,ij at `pos`, less its component along the wall
/// normal; a dummy takes its wall particle's.
pub fn free_slip_velocity_into(
    out: &mut Vec<[f64; 2]>,
    p: &Particles,
    normals: &[[f64; 2]],
    pos: &[[f64; 2]],
    vel: &[[f64; 2]],
    list: &NeighborList,
    pairs: &Pairs,
) {
    let kernel = pairs.kernel();
    collect_into(out, p.len(), |i| match p.kind[i] {
        Kind::Fluid => vel[i],
        Kind::Dummy => [0.0; 2],
        Kind::Wall => {
            let (mut sum, mut weight) = ([0.0; 2], 0.0);
            for &j in list.of(i) {
                let j = j as usize;
                if p.kind[j] != Kind::Fluid {
                    continue;
                }
                let c = pairs.pair(i, j);
                let w = kernel.weight(offset(pos, i, j).1, c.re);
                sum[0] += w * vel[j][0];
                sum[1] += w * vel[j][1];
                weight += w;
            }
            if weight == 0.0 {
                return [0.0; 2];
            }
            let u = [sum[0] / weight, sum[1] / weight];
            let n = normals[i];
            let un = u[0] * n[0] + u[1] * n[1];
            [u[0] - un * n[0], u[1] - un * n[1]]
        }
    });
    for d in 0..p.len() {
        let w = p.wall_ref[d];
        if p.kind[d] == Kind::Dummy && w != u32::MAX {
            out[d] = out[w as usize];
        }
    }
}

/// The pressure gradient of the fluid at each wall particle, written into
/// `out`: the weighted least-squares fit P_j ≈ P_w + G·(r_j − r_w) over the fluid
/// particles j within r_e,ij at `pos` (weights W(r_wj)), G = M⁻¹ Σ W (P_j − P_w)
/// r_wj with M = Σ W r_wj r_wjᵀ. `None` where there are fewer than three fluid
/// particles or where M's smaller eigenvalue is below a tenth of its larger one
/// (the fluid on a line or a point: the fit would amplify the noise), and for
/// particles that are not wall particles.
pub fn fluid_pressure_gradient_into(
    out: &mut Vec<Option<[f64; 2]>>,
    kind: &[Kind],
    pos: &[[f64; 2]],
    pressure: &[f64],
    list: &NeighborList,
    pairs: &Pairs,
) {
    let kernel = pairs.kernel();
    collect_into(out, kind.len(), |w| {
        if kind[w] != Kind::Wall {
            return None;
        }
        let (mut m, mut b, mut count) = ([0.0; 3], [0.0; 2], 0);
        for &j in list.of(w) {
            let j = j as usize;
            if kind[j] != Kind::Fluid {
                continue;
            }
            let c = pairs.pair(w, j);
            let (d, r) = offset(pos, w, j);
            let weight = kernel.weight(r, c.re);
            if weight <= 0.0 {
                continue;
            }
            count += 1;
            m[0] += weight * d[0] * d[0];
            m[1] += weight * d[0] * d[1];
            m[2] += weight * d[1] * d[1];
            let dp = weight * (pressure[j] - pressure[w]);
            b[0] += dp * d[0];
            b[1] += dp * d[1];
        }
        if count < 3 {
            return None;
        }
        let (trace, det) = (m[0] + m[2], m[0] * m[2] - m[1] * m[1]);
        let spread = (0.25 * (m[0] - m[2]).powi(2) + m[1] * m[1]).sqrt();
        let (small, large) = (0.5 * trace - spread, 0.5 * trace + spread);
        if small <= 0.1 * large {
            return None;
        }
        Some([
            (m[2] * b[0] - m[1] * b[1]) / det,
            (m[0] * b[1] - m[1] * b[0]) / det,
        ])
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
    use crate::kernel::KernelKind;
    use crate::neighbors;
    use crate::reference::ReferenceValues;
    use crate::resolution::Resolution;

    const L: f64 = 0.05;

    fn tank() -> Particles {
        let mut p = Particles::default();
        let block = FluidBlock {
            origin: [0.0, 0.0],
            size: [0.5, 0.3],
        };
        fill_block(&mut p, &block, L);
        let tank = Tank {
            width: 0.5,
            height: 0.5,
        };
        add_tank_walls(&mut p, &tank, L, 3);
        p
    }

    /// The tank, its one-size resolution and its neighbour lists within r_e.
    fn tank_with_lists() -> (Particles, Resolution, NeighborList) {
        let p = tank();
        let k = KernelKind::Zhang2012;
        let r = ReferenceValues::from_lattice(k, L, 2.1, 4.0);
        let list = neighbors::build(&p.pos, r.re);
        (p, Resolution::uniform(k, r), list)
    }

    #[test]
    fn normals_point_from_the_wall_into_the_tank() {
        let p = tank();
        let n = wall_normals(&p);
        let mut seen = 0;
        for (i, ni) in n.iter().enumerate() {
            let [x, y] = p.pos[i];
            if p.kind[i] != Kind::Wall {
                assert_eq!(*ni, [0.0; 2]);
                continue;
            }
            let expected = if x < 0.0 && y > 0.0 {
                [1.0, 0.0]
            } else if x > 0.5 && y > 0.0 {
                [-1.0, 0.0]
            } else if y < 0.0 && x > 0.0 && x < 0.5 {
                [0.0, 1.0]
            } else {
                // A corner: the diagonal into the tank.
                assert!((ni[0].abs() - ni[1].abs()).abs() < 0.3, "{:?}", ni);
                continue;
            };
            assert!(
                (ni[0] - expected[0]).abs() < 1e-12 && (ni[1] - expected[1]).abs() < 1e-12,
                "at {:?}: {:?}",
                p.pos[i],
                ni
            );
            seen += 1;
        }
        assert!(seen > 20);
    }

    #[test]
    fn free_slip_keeps_the_tangential_flow_and_removes_the_normal_one() {
        let (p, resolution, list) = tank_with_lists();
        let pairs = resolution.bind(&[]);
        let normals = wall_normals(&p);
        // The fluid moves at (1, 2): along the floor the wall keeps (1, 0), along
        // the side walls (0, 2).
        let vel: Vec<[f64; 2]> = (0..p.len())
            .map(|i| {
                if p.kind[i] == Kind::Fluid {
                    [1.0, 2.0]
                } else {
                    [0.0; 2]
                }
            })
            .collect();
        let mut out = Vec::new();
        free_slip_velocity_into(&mut out, &p, &normals, &p.pos, &vel, &list, &pairs);
        let mut checked = 0;
        for i in 0..p.len() {
            let [x, y] = p.pos[i];
            let is_floor = y < 0.0 && x > 2.0 * L && x < 0.5 - 2.0 * L;
            let is_side = !(0.0..=0.5).contains(&x) && y > 2.0 * L && y < 0.3 - 2.0 * L;
            let carrier = match p.kind[i] {
                Kind::Wall => i,
                Kind::Dummy => p.wall_ref[i] as usize,
                Kind::Fluid => {
                    assert_eq!(out[i], vel[i]);
                    continue;
                }
            };
            if p.kind[carrier] == Kind::Wall && (is_floor || is_side) {
                let expected = if is_floor { [1.0, 0.0] } else { [0.0, 2.0] };
                assert!(
                    (out[i][0] - expected[0]).abs() < 1e-12
                        && (out[i][1] - expected[1]).abs() < 1e-12,
                    "at {:?}: {:?}",
                    p.pos[i],
                    out[i]
                );
                checked += 1;
            }
        }
        assert!(checked > 20, "{checked}");
    }

    #[test]
    fn the_fluid_gradient_at_a_wall_is_exact_for_a_linear_pressure() {
        let (p, resolution, list) = tank_with_lists();
        let pairs = resolution.bind(&[]);
        // A linear field on the fluid and the wall particles (the fit is about
        // P_w); the dummies carry values of their own, which it must not read.
        let grad = [-1234.5, 6789.0];
        let pressure: Vec<f64> = (0..p.len())
            .map(|i| {
                let linear = 100.0 + grad[0] * p.pos[i][0] + grad[1] * p.pos[i][1];
                match p.kind[i] {
                    Kind::Dummy => linear + 50.0 * i as f64,
                    _ => linear,
                }
            })
            .collect();
        let mut out = Vec::new();
        fluid_pressure_gradient_into(&mut out, &p.kind, &p.pos, &pressure, &list, &pairs);
        let (mut fitted, mut refused) = (0, 0);
        for (i, &fit) in out.iter().enumerate() {
            match (p.kind[i], fit) {
                (Kind::Wall, Some(g)) => {
                    let err = (g[0] - grad[0]).abs().max((g[1] - grad[1]).abs());
                    assert!(err < 1e-6 * grad[1].abs(), "at {:?}: {:?}", p.pos[i], g);
                    fitted += 1;
                }
                (Kind::Wall, None) => refused += 1,
                (_, g) => assert_eq!(g, None),
            }
        }
        // The floor and the wetted sides are fitted; the dry walls above
        // y = 0.3 m and the far corners have no fluid within r_e.
        assert!(fitted > 20, "{fitted}");
        assert!(refused > 0, "{refused}");
    }

    #[test]
    fn a_wall_particle_is_dry_exactly_when_no_fluid_lies_within_r_e() {
        let (p, resolution, list) = tank_with_lists();
        let pairs = resolution.bind(&[]);
        let re = 2.1 * L;
        let (mut dry, mut wet) = (0, 0);
        for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Wall) {
            // Brute force over every particle, not the neighbour list.
            let touched = (0..p.len()).any(|j| {
                p.kind[j] == Kind::Fluid
                    && (p.pos[j][0] - p.pos[i][0]).hypot(p.pos[j][1] - p.pos[i][1]) < re
            });
            assert_eq!(
                is_dry(i, &p.kind, &p.pos, &list, &pairs),
                !touched,
                "at {:?}",
                p.pos[i]
            );
            if touched {
                wet += 1;
            } else {
                dry += 1;
            }
        }
        // The floor and the sides below the water line are wet, the sides above
        // 0.3 m + r_e dry.
        assert!(wet > 20 && dry > 4, "wet {wet}, dry {dry}");
    }
}
