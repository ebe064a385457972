//! Geometry builders: an open-top rectangular tank with wall and dummy layers,
//! and rectangular blocks of fluid. Plain functions a front end (CLI, Python) can call.

use crate::particles::{Kind, Particles};

/// An open-top rectangular tank whose inner floor is y = 0 and inner left wall x = 0.
#[derive(Debug, Clone, Copy)]
pub struct Tank {
    /// Inner width [m].
    pub width: f64,
    /// Inner height of the side walls [m].
    pub height: f64,
}

/// A rectangle of fluid, lower-left corner `origin`, filled on a square lattice.
#[derive(Debug, Clone, Copy)]
pub struct FluidBlock {
    /// Lower-left corner [m].
    pub origin: [f64; 2],
    /// Width and height [m].
    pub size: [f64; 2],
}

/// Fills a block with particles of spacing `l` whose centres sit half a spacing
/// inside the block edges, so that the block's area is exactly covered.
pub fn fill_block(p: &mut Particles, block: &FluidBlock, l: f64) {
    let nx = (block.size[0] / l + 1e-9).floor() as usize;
    let ny = (block.size[1] / l + 1e-9).floor() as usize;
    for j in 0..ny {
        for i in 0..nx {
            let x = block.origin[0] + (i as f64 + 0.5) * l;
            let y = block.origin[1] + (j as f64 + 0.5) * l;
            p.push([x, y], Kind::Fluid, l);
        }
    }
}

/// A rectangle of the domain whose fluid gets its own particle spacing
/// (multi-resolution). Where zones overlap, the later one wins.
#[derive(Debug, Clone, Copy)]
pub struct Zone {
    /// Lower-left corner [m].
    pub origin: [f64; 2],
    /// Width and height [m].
    pub size: [f64; 2],
    /// Particle spacing inside the zone [m].
    pub spacing: f64,
}

impl Zone {
    fn contains(&self, p: [f64; 2]) -> bool {
        (0..2).all(|d| p[d] > self.origin[d] && p[d] < self.origin[d] + self.size[d])
    }
}

/// Fills a block with particles of spacing `base` outside the zones and of each
/// zone's spacing inside it. Each lattice is anchored at the lower-left corner
/// of its part of the block, and a lattice cell belongs to the zone (or to the
/// base) that holds its centre, the last zone winning: with zone edges on the
/// coarser lattices' lines the parts tile the block without gap or overlap, and
/// particles on the two sides of a zone edge sit (L_a + L_b)/2 apart.
/// Without zones this is `fill_block`.
pub fn fill_block_zoned(p: &mut Particles, block: &FluidBlock, base: f64, zones: &[Zone]) {
    let owner = |q: [f64; 2]| zones.iter().rposition(|z| z.contains(q));
    let mut fill = |origin: [f64; 2], size: [f64; 2], l: f64, me: Option<usize>| {
        let nx = (size[0] / l + 1e-9).floor() as usize;
        let ny = (size[1] / l + 1e-9).floor() as usize;
        for j in 0..ny {
            for i in 0..nx {
                let q = [
                    origin[0] + (i as f64 + 0.5) * l,
                    origin[1] + (j as f64 + 0.5) * l,
                ];
                if owner(q) == me {
                    p.push(q, Kind::Fluid, l);
                }
            }
        }
    };
    fill(block.origin, block.size, base, None);
    for (k, z) in zones.iter().enumerate() {
        let lo = [
            block.origin[0].max(z.origin[0]),
            block.origin[1].max(z.origin[1]),
        ];
        let hi = [
            (block.origin[0] + block.size[0]).min(z.origin[0] + z.size[0]),
            (block.origin[1] + block.size[1]).min(z.origin[1] + z.size[1]),
        ];
        if hi[0] > lo[0] && hi[1] > lo[1] {
            fill(lo, [hi[0] - lo[0], hi[1] - lo[1]], z.spacing, Some(k));
        }
    }
}

/// Adds the tank walls: one layer of wall particles at half a spacing outside the
/// fluid region, then `dummy_layers` layers of dummy particles behind it. Every
/// dummy points to the wall particle nearest to it (`wall_ref`), whose pressure it
/// mirrors.
///
/// The wall layers sit on the tank lines whatever the spacing: the left wall at
/// x = −L/2, the right one at x = width + L/2, the floor at y = −L/2. When the
/// width is not a whole number n of spacings, the floor rows (and the dummy rows
/// below them) are spread evenly over it with a spacing width/n, within
/// L/(2n) of L, so that no wall stands off its line (where a wall sensor would
/// miss it) and no gap opens at a corner.
pub fn add_tank_walls(p: &mut Particles, tank: &Tank, l: f64, dummy_layers: usize) {
    let cells = tank.width / l;
    let nx = ((cells + 1e-9).round() as i64).max(1);
    let whole = (cells - nx as f64).abs() < 1e-9;
    let floor_dx = tank.width / nx as f64;
    let ny = (tank.height / l + 1e-9).round() as i64;
    let layers = dummy_layers as i64 + 1;
    let x_of = |i: i64| {
        if whole || i < 0 {
            (i as f64 + 0.5) * l
        } else if i < nx {
            (i as f64 + 0.5) * floor_dx
        } else {
            tank.width + ((i - nx) as f64 + 0.5) * l
        }
    };
    // Lattice indices: fluid cells are i in 0..nx, j in 0..; walls are outside.
    let mut index_of = std::collections::HashMap::new();
    let mut dummies = Vec::new();
    for j in -layers..ny {
        for i in -layers..nx + layers {
            let inside_x = (0..nx).contains(&i);
            if inside_x && j >= 0 {
                continue;
            }
            // Distance (in layers) to the fluid region.
            let dx = if i < 0 {
                -i
            } else if i >= nx {
                i - nx + 1
            } else {
                0
            };
            let dy = if j < 0 { -j } else { 0 };
            let kind = if dx.max(dy) == 1 {
                Kind::Wall
            } else {
                dummies.push((p.len(), i, j));
                Kind::Dummy
            };
            index_of.insert((i, j), p.len());
            p.push([x_of(i), (j as f64 + 0.5) * l], kind, l);
        }
    }
    // Each dummy mirrors the wall particle reached by stepping toward the fluid:
    // its lattice indices clamped into the columns -1..=nx and the rows >= -1.
    for (k, i, j) in dummies {
        if let Some(&w) = index_of.get(&(i.clamp(-1, nx), j.max(-1))) {
            if p.kind[w] == Kind::Wall {
                p.wall_ref[k] = w as u32;
            }
        }
    }
}

/// One of the three wall lines of a tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallLine {
    /// The floor, y = 0, running in x.
    Floor,
    /// The left wall, x = 0, running in y.
    Left,
    /// The right wall, x = width, running in y.
    Right,
}

impl WallLine {
    /// The three lines, in the order `wall_stretches` lists them.
    pub const ALL: [WallLine; 3] = [WallLine::Floor, WallLine::Left, WallLine::Right];

    /// Whether `zone` gives some stretch of this line its spacing: the line runs
    /// strictly inside the zone across it and overlaps it along it.
    pub fn crossed_by(self, tank: &Tank, zone: &Zone) -> bool {
        let (start, along, _, len) = self.frame(tank);
        let axis = usize::from(along[1] != 0.0);
        let across = 1 - axis;
        let (lo, hi) = (zone.origin, [0, 1].map(|d| zone.origin[d] + zone.size[d]));
        lo[across] < start[across]
            && start[across] < hi[across]
            && lo[axis] < start[axis] + len
            && hi[axis] > start[axis]
    }

    /// (start, direction along, outward normal, length) of the line.
    fn frame(self, tank: &Tank) -> ([f64; 2], [f64; 2], [f64; 2], f64) {
        match self {
            WallLine::Floor => ([0.0, 0.0], [1.0, 0.0], [0.0, -1.0], tank.width),
            WallLine::Left => ([0.0, 0.0], [0.0, 1.0], [-1.0, 0.0], tank.height),
            WallLine::Right => ([tank.width, 0.0], [0.0, 1.0], [1.0, 0.0], tank.height),
        }
    }
}

/// A stretch of one wall line with one spacing: along the line from `from` to
/// `to` [m] (from its start: x for the floor, y for the side walls).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallStretch {
    /// The line.
    pub line: WallLine,
    /// Start along the line [m].
    pub from: f64,
    /// End along the line [m].
    pub to: f64,
    /// Wall spacing of the stretch [m].
    pub spacing: f64,
}

/// The stretches of `add_graded_tank_walls`, floor first, then left and right,
/// each in order along its line: a point takes the spacing of the last of
/// `zones` that holds it strictly, else `base`; stretch ends are the zone edges.
pub fn wall_stretches(tank: &Tank, base: f64, zones: &[Zone]) -> Vec<WallStretch> {
    let mut out = Vec::new();
    for line in WallLine::ALL {
        let (start, along, _, len) = line.frame(tank);
        let at = |s: f64| [start[0] + along[0] * s, start[1] + along[1] * s];
        let spacing_at = |s: f64| {
            zones
                .iter()
                .rev()
                .find(|z| z.contains(at(s)))
                .map_or(base, |z| z.spacing)
        };
        let axis = usize::from(along[1] != 0.0);
        let mut cuts = vec![0.0, len];
        for z in zones {
            for e in [z.origin[axis], z.origin[axis] + z.size[axis]] {
                let e = e - start[axis];
                if e > 0.0 && e < len {
                    cuts.push(e);
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|b, a| (*b - *a).abs() < 1e-12);
        let mut stretches: Vec<WallStretch> = Vec::new();
        for c in cuts.windows(2) {
            let spacing = spacing_at(0.5 * (c[0] + c[1]));
            match stretches.last_mut() {
                Some(last) if last.spacing == spacing => last.to = c[1],
                _ => stretches.push(WallStretch {
                    line,
                    from: c[0],
                    to: c[1],
                    spacing,
                }),
            }
        }
        out.extend(stretches);
    }
    out
}

/// Adds tank walls whose spacing varies along them (multi-resolution walls).
/// The tank boundary is three segments, the floor (inner line y = 0) and the
/// two side walls (x = 0, x = width); a point of a segment takes the spacing of
/// the last of `zones` that holds it strictly (a zone applies to the stretch of
/// wall line it crosses), else `base`. Each stretch of one spacing L is laid
/// like `add_tank_walls` lays a whole wall: a wall row half its spacing outside
/// the line, spread evenly over the stretch, and `layers_of(L)` dummy rows of
/// spacing L behind it, each dummy mirroring the wall particle of its row (or
/// column). Along a wall, two stretches meet (L_a + L_b)/2 apart, like fluid
/// zones. Each bottom corner is a square of the finer spacing of the two
/// stretches that meet there, as deep as the deeper of them, its dummies
/// mirroring its corner wall particle. Without zones the particles are those of
/// `add_tank_walls(p, tank, base, layers_of(base))` (a test checks it).
pub fn add_graded_tank_walls(
    p: &mut Particles,
    tank: &Tank,
    base: f64,
    zones: &[Zone],
    layers_of: impl Fn(f64) -> usize,
) {
    let w = tank.width;
    let stretches = wall_stretches(tank, base, zones);
    // First and last stretch spacing of the floor, left and right lines.
    let mut ends = [[base; 2]; 3];
    for (k, line) in WallLine::ALL.into_iter().enumerate() {
        let (start, along, out, _) = line.frame(tank);
        let at = |s: f64| [start[0] + along[0] * s, start[1] + along[1] * s];
        let mine: Vec<&WallStretch> = stretches.iter().filter(|s| s.line == line).collect();
        ends[k] = [mine[0].spacing, mine[mine.len() - 1].spacing];
        for s in &mine {
            let (a, b, l) = (s.from, s.to, s.spacing);
            let n = (((b - a) / l + 1e-9).round() as usize).max(1);
            let ds = (b - a) / n as f64;
            for i in 0..n {
                let q = at(a + (i as f64 + 0.5) * ds);
                let wall = p.len();
                for layer in 0..=layers_of(l) {
                    let off = (layer as f64 + 0.5) * l;
                    let kind = if layer == 0 { Kind::Wall } else { Kind::Dummy };
                    p.push([q[0] + out[0] * off, q[1] + out[1] * off], kind, l);
                    if layer > 0 {
                        *p.wall_ref.last_mut().expect("just pushed") = wall as u32;
                    }
                }
            }
        }
    }
    // Bottom corners: (corner point, x direction outward, floor end, side end).
    for (corner, sx, floor_l, side_l) in [
        ([0.0, 0.0], -1.0, ends[0][0], ends[1][0]),
        ([w, 0.0], 1.0, ends[0][1], ends[2][0]),
    ] {
        let l = floor_l.min(side_l);
        let depth = ((layers_of(floor_l) + 1) as f64 * floor_l)
            .max((layers_of(side_l) + 1) as f64 * side_l);
        let n = ((depth / l - 1e-9).ceil() as usize).max(1);
        let wall = p.len();
        for b in 0..n {
            for a in 0..n {
                let q = [
                    corner[0] + sx * (a as f64 + 0.5) * l,
                    corner[1] - (b as f64 + 0.5) * l,
                ];
                if a == 0 && b == 0 {
                    p.push(q, Kind::Wall, l);
                } else {
                    p.push(q, Kind::Dummy, l);
                    *p.wall_ref.last_mut().expect("just pushed") = wall as u32;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (x, y, kind, spacing, position of the mirrored wall) of every particle,
    /// sorted, positions rounded to 1e-9 m.
    fn wall_set(p: &Particles) -> Vec<(i64, i64, u8, i64, i64, i64)> {
        let r = |v: f64| (v * 1e9).round() as i64;
        let mut v: Vec<_> = (0..p.len())
            .map(|i| {
                let w = p.wall_ref[i];
                let (wx, wy) = if w == u32::MAX {
                    (i64::MIN, i64::MIN)
                } else {
                    (r(p.pos[w as usize][0]), r(p.pos[w as usize][1]))
                };
                (
                    r(p.pos[i][0]),
                    r(p.pos[i][1]),
                    p.kind[i] as u8,
                    r(p.spacing[i]),
                    wx,
                    wy,
                )
            })
            .collect();
        v.sort_unstable();
        v
    }

    #[test]
    fn a_line_is_crossed_by_a_zone_exactly_where_it_gets_a_stretch_of_its_spacing() {
        let tank = Tank {
            width: 1.0,
            height: 1.2,
        };
        for (origin, size) in [
            ([-1.0, 0.4], [3.0, 2.0]),  // both side walls
            ([-0.1, -0.1], [0.3, 0.2]), // the floor and the left wall
            ([0.9, 0.5], [0.2, 0.1]),   // the right wall only
            ([0.2, 0.2], [0.5, 0.5]),   // inside the tank: none
            ([5.0, 5.0], [1.0, 1.0]),   // far away: none
            ([-1.0, 1.2], [3.0, 1.0]),  // above the side walls' top: none
        ] {
            let zone = Zone {
                origin,
                size,
                spacing: 0.02,
            };
            let stretches = wall_stretches(&tank, 0.01, &[zone]);
            for line in WallLine::ALL {
                let graded = stretches
                    .iter()
                    .any(|s| s.line == line && s.spacing == 0.02);
                assert_eq!(
                    line.crossed_by(&tank, &zone),
                    graded,
                    "{line:?}, zone at {origin:?} size {size:?}"
                );
            }
        }
    }

    #[test]
    fn graded_walls_without_zones_are_the_uniform_walls() {
        for (width, height, l) in [(1.0, 0.6, 0.05), (1.03, 0.6, 0.05), (3.22, 2.0, 0.04)] {
            let tank = Tank { width, height };
            let (mut a, mut b) = (Particles::default(), Particles::default());
            add_tank_walls(&mut a, &tank, l, 4);
            add_graded_tank_walls(&mut b, &tank, l, &[], |_| 4);
            assert_eq!(a.len(), b.len(), "{width} x {height}");
            assert_eq!(wall_set(&a), wall_set(&b), "{width} x {height}");
        }
    }

    #[test]
    fn graded_walls_change_spacing_along_the_side_walls() {
        // Fine (0.02) floor and side walls below y = 0.4, coarse (0.04) above.
        let tank = Tank {
            width: 1.0,
            height: 1.2,
        };
        let coarse = Zone {
            origin: [-1.0, 0.4],
            size: [3.0, 2.0],
            spacing: 0.04,
        };
        let mut p = Particles::default();
        add_graded_tank_walls(&mut p, &tank, 0.02, &[coarse], |_| 4);
        // Every dummy mirrors a wall particle of its own spacing in its row or
        // column.
        for i in 0..p.len() {
            if p.kind[i] == Kind::Dummy {
                let w = p.wall_ref[i] as usize;
                assert_eq!(p.kind[w], Kind::Wall, "dummy {i}");
                assert_eq!(p.spacing[w], p.spacing[i], "dummy {i}");
                let (d, q) = (p.pos[i], p.pos[w]);
                let corner = d[1] < 0.0 && (d[0] < 0.0 || d[0] > 1.0);
                assert!(
                    corner || (d[0] - q[0]).abs() < 1e-12 || (d[1] - q[1]).abs() < 1e-12,
                    "dummy at {d:?} mirrors {q:?}"
                );
            }
        }
        // The left wall row: x = −L/2, fine up to 0.39, coarse from 0.42.
        let mut left: Vec<([f64; 2], f64)> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Wall && p.pos[i][0] < 0.0 && p.pos[i][1] > 0.0)
            .map(|i| (p.pos[i], p.spacing[i]))
            .collect();
        left.sort_by(|a, b| a.0[1].total_cmp(&b.0[1]));
        assert_eq!(left.len(), 20 + 20);
        for (q, l) in &left {
            assert_eq!(*l, if q[1] < 0.4 { 0.02 } else { 0.04 });
            assert!((q[0] + 0.5 * l).abs() < 1e-12, "{q:?}");
        }
        let gap = left[20].0[1] - left[19].0[1];
        assert!((gap - 0.03).abs() < 1e-12, "gap {gap}");
        // The boundary covers the tank's outline to its depth: each stretch
        // stands for (layers + 1)·L × its length, the corners for their squares.
        let area: f64 = p.spacing.iter().map(|l| l * l).sum();
        let (fine_depth, coarse_depth) = (5.0 * 0.02, 5.0 * 0.04);
        let expected = 1.0 * fine_depth
            + 2.0 * (0.4 * fine_depth + 0.8 * coarse_depth)
            + 2.0 * fine_depth * fine_depth;
        assert!((area - expected).abs() < 1e-9, "{area} against {expected}");
    }

    #[test]
    fn zones_tile_a_block_with_two_sizes() {
        let block = FluidBlock {
            origin: [0.0, 0.0],
            size: [1.0, 1.0],
        };
        let zone = Zone {
            origin: [-1.0, -1.0],
            size: [3.0, 1.4],
            spacing: 0.05,
        };
        let mut p = Particles::default();
        fill_block_zoned(&mut p, &block, 0.1, &[zone]);
        let fine = p.spacing.iter().filter(|&&s| s == 0.05).count();
        let coarse = p.spacing.iter().filter(|&&s| s == 0.1).count();
        assert_eq!(fine, 20 * 8);
        assert_eq!(coarse, 10 * 6);
        // The covered area is the block's.
        let area: f64 = p.spacing.iter().map(|s| s * s).sum();
        assert!((area - 1.0).abs() < 1e-12);
        // Across the interface y = 0.4: fine top row at 0.375, coarse bottom at 0.45.
        let top_fine = p
            .pos
            .iter()
            .zip(&p.spacing)
            .filter(|(_, &s)| s == 0.05)
            .map(|(q, _)| q[1])
            .fold(0.0, f64::max);
        let low_coarse = p
            .pos
            .iter()
            .zip(&p.spacing)
            .filter(|(_, &s)| s == 0.1)
            .map(|(q, _)| q[1])
            .fold(1.0, f64::min);
        assert!((top_fine - 0.375).abs() < 1e-12 && (low_coarse - 0.45).abs() < 1e-12);
        // No zones: the plain fill.
        let (mut a, mut b) = (Particles::default(), Particles::default());
        fill_block_zoned(&mut a, &block, 0.1, &[]);
        fill_block(&mut b, &block, 0.1);
        assert_eq!(a.pos, b.pos);
    }

    #[test]
    fn block_counts_and_extent() {
        let mut p = Particles::default();
        fill_block(
            &mut p,
            &FluidBlock {
                origin: [0.0, 0.0],
                size: [1.0, 0.5],
            },
            0.1,
        );
        assert_eq!(p.len(), 50);
        let xmax = p.pos.iter().map(|q| q[0]).fold(0.0, f64::max);
        assert!((xmax - 0.95).abs() < 1e-12);
    }

    #[test]
    fn walls_have_one_wall_layer_and_every_dummy_a_wall() {
        let mut p = Particles::default();
        let l = 0.1;
        add_tank_walls(
            &mut p,
            &Tank {
                width: 1.0,
                height: 1.0,
            },
            l,
            4,
        );
        let walls = p.count(Kind::Wall);
        // Floor row (10 + 2 corners) and two side columns of 10.
        assert_eq!(walls, 12 + 20);
        for k in 0..p.len() {
            if p.kind[k] == Kind::Dummy {
                let w = p.wall_ref[k];
                assert!(w != u32::MAX, "dummy at {:?} has no wall", p.pos[k]);
                let w = w as usize;
                let d = (p.pos[k][0] - p.pos[w][0]).hypot(p.pos[k][1] - p.pos[w][1]);
                assert!(d <= 4.0 * l * 2f64.sqrt() + 1e-9);
            }
        }
        // No particle inside the fluid region.
        assert!(p
            .pos
            .iter()
            .all(|q| !(q[0] > 0.0 && q[0] < 1.0 && q[1] > 0.0)));
    }

    #[test]
    fn walls_stay_on_the_tank_lines_when_the_width_is_not_whole() {
        let mut p = Particles::default();
        let (l, width) = (0.1, 1.04);
        add_tank_walls(&mut p, &Tank { width, height: 0.5 }, l, 4);
        let walls: Vec<[f64; 2]> = (0..p.len())
            .filter(|&k| p.kind[k] == Kind::Wall)
            .map(|k| p.pos[k])
            .collect();
        let right: Vec<&[f64; 2]> = walls.iter().filter(|q| q[0] > width).collect();
        assert!(!right.is_empty());
        for q in &right {
            assert!((q[0] - (width + 0.5 * l)).abs() < 1e-12, "{q:?}");
        }
        // The floor row spans the width evenly: 10 particles 0.104 apart.
        let mut floor: Vec<f64> = walls
            .iter()
            .filter(|q| (q[1] + 0.5 * l).abs() < 1e-12 && q[0] > 0.0 && q[0] < width)
            .map(|q| q[0])
            .collect();
        floor.sort_by(f64::total_cmp);
        assert_eq!(floor.len(), 10);
        for w in floor.windows(2) {
            assert!((w[1] - w[0] - 0.104).abs() < 1e-12);
        }
        for k in 0..p.len() {
            if p.kind[k] == Kind::Dummy {
                let w = p.wall_ref[k];
                assert!(w != u32::MAX, "dummy at {:?} has no wall", p.pos[k]);
                let d =
                    (p.pos[k][0] - p.pos[w as usize][0]).hypot(p.pos[k][1] - p.pos[w as usize][1]);
                assert!(d <= 4.0 * l * 2f64.sqrt() * 1.05 + 1e-9);
            }
        }
    }
}
