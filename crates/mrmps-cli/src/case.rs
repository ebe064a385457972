//! Case files: TOML under `cases/`, every key documented in docs/CASES.md.
//! Reading, command-line overrides (`--set`), validation and the particle set-up.

use mrmps::geometry::{add_tank_walls, fill_block, FluidBlock, Tank};
use mrmps::params::{Physics, SolverParams, TimeParams};
use mrmps::probes::Probe;
use mrmps::Particles;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A user mistake in a case: names the file, the key and what is wrong.
#[derive(Debug)]
pub struct CaseError(pub String);

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// `[geometry]`: an open-top tank and blocks of fluid.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Inner tank width [m].
    pub tank_width: f64,
    /// Inner tank (side wall) height [m].
    pub tank_height: f64,
    /// Particle spacing L [m].
    pub spacing: f64,
    /// Dummy layers behind the wall layer; default: enough for the Laplacian radius.
    pub dummy_layers: Option<usize>,
    /// Rectangles of fluid.
    pub fluid: Vec<Block>,
}

/// One `[[geometry.fluid]]` rectangle.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Lower-left corner [m].
    pub origin: [f64; 2],
    /// Width and height [m].
    pub size: [f64; 2],
}

/// `[output]`.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// Add the hydrostatic figures (slope, binned error, …) to summary.json.
    pub hydrostatic_report: bool,
}

/// A whole case file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Case name (default output directory `runs/<name>`).
    pub name: String,
    /// Free text: what the case reproduces.
    #[serde(default)]
    pub description: String,
    /// Tank and fluid.
    pub geometry: Geometry,
    /// Fluid constants.
    #[serde(default)]
    pub physics: Physics,
    /// Numerical options.
    #[serde(default)]
    pub solver: SolverParams,
    /// Time stepping.
    #[serde(default)]
    pub time: TimeParams,
    /// Probes written to timeseries.csv.
    #[serde(default)]
    pub probes: Vec<Probe>,
    /// Output options.
    #[serde(default)]
    pub output: Output,
}

/// Reads a case, applies `--set KEY=VALUE` overrides, then validates.
pub fn load(path: &Path, overrides: &[String]) -> Result<Case, CaseError> {
    let file = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CaseError(format!("{file}: cannot read: {e}")))?;
    let mut value: toml::Table =
        toml::from_str(&text).map_err(|e| CaseError(format!("{file}: not valid TOML: {e}")))?;
    for o in overrides {
        apply_override(&mut value, o).map_err(|e| CaseError(format!("{file}: --set {o}: {e}")))?;
    }
    let case: Case = toml::Value::Table(value)
        .try_into()
        .map_err(|e: toml::de::Error| CaseError(format!("{file}: {}", e.message())))?;
    validate(&case).map_err(|e| CaseError(format!("{file}: {e}")))?;
    Ok(case)
}

/// Sets a dotted key (`time.end`, `solver.collision.enabled`) to a TOML value
/// (a bare word that is not valid TOML is taken as a string).
fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), String> {
    let (key, raw) = assignment
        .split_once('=')
        .ok_or_else(|| "expected KEY=VALUE".to_string())?;
    let parsed: toml::Value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let parts: Vec<&str> = key.trim().split('.').collect();
    let mut t = table;
    for part in &parts[..parts.len() - 1] {
        t = t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("'{part}' is not a table"))?;
    }
    t.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(())
}

fn positive(key: &str, v: f64) -> Result<(), String> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(format!("{key} = {v}: must be a positive number"))
    }
}

/// Checks values that deserialize but cannot be simulated.
pub fn validate(c: &Case) -> Result<(), String> {
    let g = &c.geometry;
    positive("geometry.spacing", g.spacing)?;
    positive("geometry.tank_width", g.tank_width)?;
    positive("geometry.tank_height", g.tank_height)?;
    positive("physics.density", c.physics.density)?;
    positive("time.end", c.time.end)?;
    positive("time.courant", c.time.courant)?;
    positive("time.output_interval", c.time.output_interval)?;
    positive("time.frame_interval", c.time.frame_interval)?;
    if let Some(dt) = c.time.dt_max {
        positive("time.dt_max", dt)?;
    }
    if c.physics.viscosity < 0.0 {
        return Err(format!(
            "physics.viscosity = {}: must be >= 0",
            c.physics.viscosity
        ));
    }
    if !(0.0..=1.0).contains(&c.solver.gamma) {
        return Err(format!(
            "solver.gamma = {}: must lie in [0, 1]",
            c.solver.gamma
        ));
    }
    positive("solver.ppe_tolerance", c.solver.ppe_tolerance)?;
    if g.fluid.is_empty() {
        return Err("geometry.fluid: at least one [[geometry.fluid]] block is required".into());
    }
    for (k, b) in g.fluid.iter().enumerate() {
        let inside = b.origin[0] >= -1e-12
            && b.origin[1] >= -1e-12
            && b.origin[0] + b.size[0] <= g.tank_width + 1e-9
            && b.origin[1] + b.size[1] <= g.tank_height + 1e-9;
        if !inside || b.size[0] <= 0.0 || b.size[1] <= 0.0 {
            return Err(format!(
                "geometry.fluid[{k}]: block at {:?} of size {:?} must have positive size and lie inside the tank [0, {}] × [0, {}]",
                b.origin, b.size, g.tank_width, g.tank_height
            ));
        }
    }
    let needed = c.solver.re_lap_factor.ceil() as usize;
    if let Some(layers) = g.dummy_layers {
        if layers + 1 < needed {
            return Err(format!(
                "geometry.dummy_layers = {layers}: the Laplacian radius {} L needs at least {} dummy layers",
                c.solver.re_lap_factor,
                needed - 1
            ));
        }
    }
    let mut names = std::collections::HashSet::new();
    for p in &c.probes {
        if !names.insert(p.name().to_string()) || ["t", "dt", "kinetic_energy"].contains(&p.name())
        {
            return Err(format!(
                "probes: name '{}' is used twice or reserved",
                p.name()
            ));
        }
    }
    Ok(())
}

impl Case {
    /// Multiplies the particle spacing by `f` (`--spacing-scale`).
    pub fn scale_spacing(&mut self, f: f64) {
        self.geometry.spacing *= f;
    }

    /// Dummy layers in use.
    pub fn dummy_layers(&self) -> usize {
        self.geometry
            .dummy_layers
            .unwrap_or(self.solver.re_lap_factor.ceil() as usize)
    }

    /// Builds the particles: fluid blocks, then the walls.
    pub fn particles(&self) -> Particles {
        let g = &self.geometry;
        let mut p = Particles::default();
        for b in &g.fluid {
            fill_block(
                &mut p,
                &FluidBlock {
                    origin: b.origin,
                    size: b.size,
                },
                g.spacing,
            );
        }
        let tank = Tank {
            width: g.tank_width,
            height: g.tank_height,
        };
        add_tank_walls(&mut p, &tank, g.spacing, self.dummy_layers());
        p
    }

    /// The box fluid particles may not leave: the tank and its walls, and as
    /// high again above the walls.
    pub fn domain(&self) -> [[f64; 2]; 2] {
        let g = &self.geometry;
        let m = (self.dummy_layers() + 1) as f64 * g.spacing;
        [[-m, -m], [g.tank_width + m, 2.0 * g.tank_height]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_replace_and_add_keys() {
        let mut t: toml::Table = toml::from_str("[time]\nend = 1.0\n").unwrap();
        apply_override(&mut t, "time.end=2.5").unwrap();
        apply_override(&mut t, "solver.gradient=conservative").unwrap();
        apply_override(&mut t, "solver.collision.enabled=true").unwrap();
        assert_eq!(t["time"]["end"].as_float(), Some(2.5));
        assert_eq!(t["solver"]["gradient"].as_str(), Some("conservative"));
        assert_eq!(t["solver"]["collision"]["enabled"].as_bool(), Some(true));
        assert!(apply_override(&mut t, "no_equals_sign").is_err());
    }
}
