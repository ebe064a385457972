//! Probes: pressure averaged over a disc, and free-surface height at an x.

use crate::particles::{Kind, Particles};
use serde::{Deserialize, Serialize};

/// A measuring point of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Probe {
    /// Mean pressure [Pa] of the fluid and wall particles within `radius` of (x, y).
    Pressure {
        /// Column name in timeseries.csv.
        name: String,
        /// Centre x [m].
        x: f64,
        /// Centre y [m].
        y: f64,
        /// Averaging radius [m].
        radius: f64,
    },
    /// Free-surface height [m] at `x`: the highest fluid particle centre within
    /// half a spacing of x, plus half a spacing (0 when there is no fluid).
    Height {
        /// Column name in timeseries.csv.
        name: String,
        /// Abscissa [m].
        x: f64,
    },
}

impl Probe {
    /// The column name.
    pub fn name(&self) -> &str {
        match self {
            Probe::Pressure { name, .. } | Probe::Height { name, .. } => name,
        }
    }

    /// Measures the probe on the current state (NaN when no particle is in range).
    pub fn measure(&self, p: &Particles) -> f64 {
        match *self {
            Probe::Pressure { x, y, radius, .. } => {
                let (mut s, mut n) = (0.0, 0usize);
                for i in 0..p.len() {
                    if p.kind[i] == Kind::Dummy {
                        continue;
                    }
                    let q = p.pos[i];
                    if (q[0] - x).hypot(q[1] - y) <= radius {
                        s += p.pressure[i];
                        n += 1;
                    }
                }
                if n == 0 {
                    f64::NAN
                } else {
                    s / n as f64
                }
            }
            Probe::Height { x, .. } => {
                let mut top: Option<f64> = None;
                for i in 0..p.len() {
                    if p.kind[i] == Kind::Fluid && (p.pos[i][0] - x).abs() <= 0.5 * p.spacing[i] {
                        let h = p.pos[i][1] + 0.5 * p.spacing[i];
                        top = Some(top.map_or(h, |t: f64| t.max(h)));
                    }
                }
                top.unwrap_or(0.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{fill_block, FluidBlock};

    #[test]
    fn height_and_pressure_of_a_block() {
        let mut p = Particles::default();
        fill_block(
            &mut p,
            &FluidBlock {
                origin: [0.0, 0.0],
                size: [1.0, 0.6],
            },
            0.05,
        );
        for i in 0..p.len() {
            p.pressure[i] = 1000.0 * 9.81 * (0.6 - p.pos[i][1]);
        }
        let h = Probe::Height {
            name: "h".into(),
            x: 0.5,
        };
        assert!((h.measure(&p) - 0.6).abs() < 1e-12);
        let off = Probe::Height {
            name: "h".into(),
            x: 2.0,
        };
        assert_eq!(off.measure(&p), 0.0);
        let pr = Probe::Pressure {
            name: "p".into(),
            x: 0.5,
            y: 0.3,
            radius: 0.06,
        };
        // Symmetric disc around y = 0.3: the mean equals the centre value.
        assert!((pr.measure(&p) - 1000.0 * 9.81 * 0.3).abs() < 1e-6);
    }
}
