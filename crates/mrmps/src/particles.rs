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

    /// Appends one particle at rest.
    pub fn push(&mut self, pos: [f64; 2], kind: Kind, spacing: f64) {
        self.pos.push(pos);
        self.vel.push([0.0; 2]);
        self.pressure.push(0.0);
        self.kind.push(kind);
        self.spacing.push(spacing);
        self.wall_ref.push(u32::MAX);
        self.number_density.push(0.0);
        self.free_surface.push(false);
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
