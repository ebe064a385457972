//! Particle storage: one `Vec` per field (structure of arrays).

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Moves with the flow.
    Fluid = 0,
    /// Fixed wall particle whose pressure is solved in the PPE.
    Wall = 1,
    /// Fixed dummy particle behind the wall: counts in the number density, no pressure unknown.
    Dummy = 2,
}

/// The state of every particle. Scratch arrays of a step live in `step::Workspace`.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Position [m].
    pub pos: Vec<[f64; 2]>,
    /// Velocity [m/s].
    pub vel: Vec<[f64; 2]>,
    /// Pressure [Pa].
    pub pressure: Vec<f64>,
    /// Particle kind.
    pub kind: Vec<Kind>,
    /// Spacing ("diameter") L_i [m], constant in time.
    pub spacing: Vec<f64>,
    /// For a dummy particle, the wall particle whose pressure it mirrors; `u32::MAX` otherwise.
    pub wall_ref: Vec<u32>,
    /// Number density n_i of the last step (radius r_e).
    pub number_density: Vec<f64>,
    /// Free-surface flag of the last step.
    pub free_surface: Vec<bool>,
    /// The particle's stable identity: its index when the set was built. The
    /// step puts the particles in spatial order now and then
    /// (`solver.reorder_every`, step/reorder.rs), so the index of a particle
    /// changes while its id does not; outputs write it, errors name it.
    pub id: Vec<u32>,
}

impl Particles {
    /// Number of particles of every kind.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Appends one particle at rest; its id is its index (sets are built by
    /// pushing, before any reordering or removal).
    pub fn push(&mut self, pos: [f64; 2], kind: Kind, spacing: f64) {
        self.pos.push(pos);
        self.vel.push([0.0; 2]);
        self.pressure.push(0.0);
        self.kind.push(kind);
        self.spacing.push(spacing);
        self.wall_ref.push(u32::MAX);
        self.number_density.push(0.0);
        self.free_surface.push(false);
        self.id.push(self.id.len() as u32);
    }

    /// Appends every particle of `other`, its dummies' `wall_ref` shifted to
    /// their new indices and its ids past the highest id already here.
    pub fn extend(&mut self, other: &Particles) {
        let offset = self.len() as u32;
        self.pos.extend_from_slice(&other.pos);
        self.vel.extend_from_slice(&other.vel);
        self.pressure.extend_from_slice(&other.pressure);
        self.kind.extend_from_slice(&other.kind);
        self.spacing.extend_from_slice(&other.spacing);
        self.wall_ref.extend(
            other
                .wall_ref
                .iter()
                .map(|&w| if w == u32::MAX { w } else { w + offset }),
        );
        self.number_density.extend_from_slice(&other.number_density);
        self.free_surface.extend_from_slice(&other.free_surface);
        let first_id = self.id.iter().max().map_or(0, |&m| m + 1);
        self.id.extend(other.id.iter().map(|&k| k + first_id));
    }

    /// Keeps the particles with `keep[i]` and drops the others, in order;
    /// the dummies' `wall_ref` indices follow their walls. A dropped wall
    /// particle leaves its dummies without a reference (`u32::MAX`).
    pub fn retain(&mut self, keep: &[bool]) {
        assert_eq!(keep.len(), self.len(), "one flag per particle");
        let mut new_index = vec![u32::MAX; self.len()];
        let mut next = 0u32;
        for (i, &k) in keep.iter().enumerate() {
            if k {
                new_index[i] = next;
                next += 1;
            }
        }
        for column in self.columns() {
            column.keep_flagged(keep);
        }
        self.renumber_wall_refs(&new_index);
    }

    /// Puts the particles in a new order: particle `k` of the result is
    /// particle `order[k]` of `self`. `order` must be a permutation of
    /// `0..len()`; the dummies' `wall_ref` indices follow their walls.
    pub fn permute(&mut self, order: &[u32]) {
        assert_eq!(order.len(), self.len(), "one index per particle");
        let mut new_index = vec![u32::MAX; self.len()];
        for (k, &i) in order.iter().enumerate() {
            assert_eq!(
                new_index[i as usize],
                u32::MAX,
                "index {i} twice in the order"
            );
            new_index[i as usize] = k as u32;
        }
        for column in self.columns() {
            column.permute(order);
        }
        self.renumber_wall_refs(&new_index);
    }

    /// Every per-particle array, for the operations that move or drop
    /// particles (`retain`, `permute`): a new array added here follows both.
    fn columns(&mut self) -> [&mut dyn Column; 9] {
        [
            &mut self.pos,
            &mut self.vel,
            &mut self.pressure,
            &mut self.kind,
            &mut self.spacing,
            &mut self.number_density,
            &mut self.free_surface,
            &mut self.wall_ref,
            &mut self.id,
        ]
    }

    /// The dummies' wall references after the particles moved: old index
    /// `w` is now `new_index[w]` (`u32::MAX` for a dropped wall particle).
    fn renumber_wall_refs(&mut self, new_index: &[u32]) {
        for w in &mut self.wall_ref {
            if *w != u32::MAX {
                *w = new_index[*w as usize];
            }
        }
    }

    /// Number of particles of one kind.
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Mass per unit depth of particle i: ρ L_i² [kg/m].
    pub fn mass(&self, i: usize, density: f64) -> f64 {
        density * self.spacing[i] * self.spacing[i]
    }

    /// Kinetic energy of the fluid per unit depth, Σ ½ m |u|² [J/m].
    pub fn kinetic_energy(&self, density: f64) -> f64 {
        (0..self.len())
            .filter(|&i| self.kind[i] == Kind::Fluid)
            .map(|i| {
                let v = self.vel[i];
                0.5 * self.mass(i, density) * (v[0] * v[0] + v[1] * v[1])
            })
            .sum()
    }

    /// Kinetic energy of the fluid per unit depth [J/m] of each particle size
    /// in `sizes` (the size classes, `resolution::distinct_spacings`): where a
    /// multi-resolution run keeps its energy. A fluid particle whose spacing is
    /// in none of them counts nowhere.
    pub fn kinetic_energy_by_size(&self, density: f64, sizes: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; sizes.len()];
        for i in (0..self.len()).filter(|&i| self.kind[i] == Kind::Fluid) {
            let s = self.spacing[i];
            if let Some(c) = sizes
                .iter()
                .position(|&x| crate::resolution::same_size(x, s))
            {
                let v = self.vel[i];
                out[c] += 0.5 * self.mass(i, density) * (v[0] * v[0] + v[1] * v[1]);
            }
        }
        out
    }

    /// Root mean square fluid velocity [m/s].
    pub fn rms_velocity(&self) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for i in 0..self.len() {
            if self.kind[i] == Kind::Fluid {
                let v = self.vel[i];
                s += v[0] * v[0] + v[1] * v[1];
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            (s / n as f64).sqrt()
        }
    }

    /// Largest fluid speed [m/s].
    pub fn max_speed(&self) -> f64 {
        (0..self.len())
            .filter(|&i| self.kind[i] == Kind::Fluid)
            .map(|i| self.vel[i][0].hypot(self.vel[i][1]))
            .fold(0.0, f64::max)
    }
}

/// Keeps the entries `i` of a per-particle array with `keep[i]`, in order (as
/// [`Particles::retain`] does to its own arrays; for the step's per-particle
/// state kept beside them). Entries past `keep` are kept.
pub(crate) fn keep_flagged<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut flag = keep.iter();
    v.retain(|_| *flag.next().unwrap_or(&true));
}

/// One per-particle array of [`Particles`], whatever its element type.
trait Column {
    fn keep_flagged(&mut self, keep: &[bool]);
    fn permute(&mut self, order: &[u32]);
}

impl<T: Copy> Column for Vec<T> {
    fn keep_flagged(&mut self, keep: &[bool]) {
        keep_flagged(self, keep);
    }
    fn permute(&mut self, order: &[u32]) {
        permute_values(self, order);
    }
}

/// Puts a per-particle array in the order of [`Particles::permute`]: entry k
/// becomes the entry `order[k]` was.
pub(crate) fn permute_values<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
    *v = order.iter().map(|&i| v[i as usize]).collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinetic_energy_by_size_splits_the_total() {
        let mut p = Particles::default();
        p.push([0.0, 0.0], Kind::Fluid, 0.01);
        p.push([1.0, 0.0], Kind::Fluid, 0.02);
        p.push([2.0, 0.0], Kind::Fluid, 0.02 * (1.0 + 1e-12));
        p.push([3.0, 0.0], Kind::Wall, 0.01);
        p.vel = vec![[3.0, 4.0], [1.0, 0.0], [0.0, -2.0], [9.0, 9.0]];
        let by = p.kinetic_energy_by_size(1000.0, &[0.01, 0.02]);
        // ½ ρ L² |u|²: 0.5 · 1000 · 1e-4 · 25, then 0.5 · 1000 · 4e-4 · (1 + 4).
        assert!((by[0] - 1.25).abs() < 1e-12, "{by:?}");
        assert!((by[1] - 1.0).abs() < 1e-9, "{by:?}");
        let total = p.kinetic_energy(1000.0);
        assert!((by.iter().sum::<f64>() - total).abs() < 1e-9 * total);
        // A size outside the classes counts nowhere; the wall never counts.
        assert_eq!(p.kinetic_energy_by_size(1000.0, &[0.03]), vec![0.0]);
    }

    #[test]
    fn extend_shifts_the_dummy_references() {
        let mut a = Particles::default();
        a.push([0.0, 0.0], Kind::Fluid, 0.1);
        let mut b = Particles::default();
        b.push([1.0, 0.0], Kind::Wall, 0.1);
        b.push([1.1, 0.0], Kind::Dummy, 0.1);
        b.wall_ref[1] = 0;
        a.extend(&b);
        assert_eq!(a.len(), 3);
        assert_eq!(a.wall_ref, vec![u32::MAX, u32::MAX, 1]);
        assert_eq!(a.pos[2], [1.1, 0.0]);
        assert_eq!(a.kind[2], Kind::Dummy);
        assert_eq!(a.id, vec![0, 1, 2]);
    }

    #[test]
    fn retain_keeps_order_and_remaps_dummy_references() {
        let mut p = Particles::default();
        p.push([0.0, 0.0], Kind::Fluid, 1.0);
        p.push([1.0, 0.0], Kind::Fluid, 1.0);
        p.push([2.0, 0.0], Kind::Wall, 1.0);
        p.push([3.0, 0.0], Kind::Dummy, 1.0);
        p.wall_ref[3] = 2;
        p.pressure = vec![10.0, 11.0, 12.0, 13.0];
        p.retain(&[true, false, true, true]);
        assert_eq!(p.len(), 3);
        assert_eq!(p.pos, vec![[0.0, 0.0], [2.0, 0.0], [3.0, 0.0]]);
        assert_eq!(p.pressure, vec![10.0, 12.0, 13.0]);
        assert_eq!(p.kind, vec![Kind::Fluid, Kind::Wall, Kind::Dummy]);
        assert_eq!(p.wall_ref, vec![u32::MAX, u32::MAX, 1]);
        assert_eq!(p.id, vec![0, 2, 3]);
    }

    #[test]
    fn permute_moves_every_field_and_keeps_ids_and_dummy_references() {
        let mut p = Particles::default();
        p.push([0.0, 0.0], Kind::Fluid, 1.0);
        p.push([2.0, 0.0], Kind::Wall, 2.0);
        p.push([3.0, 0.0], Kind::Dummy, 3.0);
        p.push([1.0, 0.0], Kind::Fluid, 4.0);
        p.wall_ref[2] = 1;
        p.vel = vec![[0.0, 1.0], [0.0, 2.0], [0.0, 3.0], [0.0, 4.0]];
        p.pressure = vec![10.0, 11.0, 12.0, 13.0];
        p.number_density = vec![20.0, 21.0, 22.0, 23.0];
        p.free_surface = vec![true, false, false, true];
        let before = p.clone();
        let order = [2u32, 3, 1, 0];
        p.permute(&order);
        for (k, &i) in order.iter().enumerate() {
            let i = i as usize;
            assert_eq!(p.pos[k], before.pos[i]);
            assert_eq!(p.vel[k], before.vel[i]);
            assert_eq!(p.pressure[k], before.pressure[i]);
            assert_eq!(p.kind[k], before.kind[i]);
            assert_eq!(p.spacing[k], before.spacing[i]);
            assert_eq!(p.number_density[k], before.number_density[i]);
            assert_eq!(p.free_surface[k], before.free_surface[i]);
            assert_eq!(p.id[k], i as u32);
        }
        // The dummy (now first) mirrors the wall, now third.
        assert_eq!(p.wall_ref, vec![2, u32::MAX, u32::MAX, u32::MAX]);
        // Putting them back by id restores the set.
        let mut back: Vec<u32> = (0..4).collect();
        back.sort_by_key(|&k| p.id[k as usize]);
        p.permute(&back);
        assert_eq!(p.pos, before.pos);
        assert_eq!(p.wall_ref, before.wall_ref);
        assert_eq!(p.id, before.id);
    }

    #[test]
    #[should_panic(expected = "twice")]
    fn permute_refuses_an_order_that_is_not_a_permutation() {
        let mut p = Particles::default();
        p.push([0.0, 0.0], Kind::Fluid, 1.0);
        p.push([1.0, 0.0], Kind::Fluid, 1.0);
        p.permute(&[0, 0]);
    }
}
