//! `mrmps.Simulation`: a case's `mrmps::Simulation` stepped from Python, its
//! particle arrays as numpy arrays (one bulk copy per access).

use crate::errors::SimulationError;
use mrmps::probes::Probe;
use mrmps::Kind;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::{Duration, Instant};

/// How often a long call takes the GIL back to look for Ctrl-C.
pub const SIGNAL_CHECK: Duration = Duration::from_millis(150);

/// A simulation stepped from Python (Case.build()): no output files are written.
///
/// The particle arrays (positions, velocities, pressure, kind, spacing,
/// free_surface, number_density) are numpy arrays holding a copy of the
/// state at the time of the access: one bulk copy per access (no per-particle
/// call), which later steps do not change. Index i is the same particle in
/// every array and every step (fluid removed with solver.on_leave = 'remove'
/// shifts the later indices).
#[pyclass(module = "mrmps")]
pub struct Simulation {
    sim: mrmps::Simulation,
    probes: Vec<Probe>,
    case_name: String,
}

impl Simulation {
    pub fn new(sim: mrmps::Simulation, probes: Vec<Probe>, case_name: String) -> Self {
        Simulation {
            sim,
            probes,
            case_name,
        }
    }
}

fn step_report<'py>(py: Python<'py>, r: &mrmps::step::StepReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("dt", r.dt)?;
    d.set_item("ppe_iterations", r.ppe.iterations)?;
    d.set_item("ppe_residual", r.ppe.relative_residual)?;
    d.set_item("surface_count", r.surface_count)?;
    d.set_item("max_speed", r.max_speed)?;
    d.set_item("largest_move", r.largest_move)?;
    d.set_item("largest_isolated_move", r.largest_isolated_move)?;
    Ok(d)
}

fn vec2<'py>(py: Python<'py>, v: &[[f64; 2]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_slice(py, v.as_flattened()).reshape([v.len(), 2])
}

#[pymethods]
impl Simulation {
    /// Advances one time step (the GIL is released during it).
    ///
    /// Returns:
    ///     what the step did: {'dt': time step taken [s], 'ppe_iterations': int,
    ///     'ppe_residual': relative residual, 'surface_count': free-surface
    ///     particles, 'max_speed': largest fluid speed [m/s], 'largest_move':
    ///     largest distance a fluid particle with neighbours moved, in its
    ///     spacings, 'largest_isolated_move': the same for isolated spray}.
    ///
    /// Raises:
    ///     SimulationError: the step failed (non-finite values, a particle left the
    ///         domain, the pressure solve did not converge, the time step collapsed).
    fn step<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = &mut self.sim;
        let report = py
            .detach(|| sim.step())
            .map_err(|e| SimulationError::new_err(e.to_string()))?;
        step_report(py, &report)
    }

    /// Steps until the simulated time reaches t [s] (the step that reaches it is
    /// the last; the run loop's rule, so the same steps as Case.run). The GIL is
    /// released while stepping; Ctrl-C stops at the end of the current step and
    /// raises KeyboardInterrupt (the state is that of a whole step).
    ///
    /// Args:
    ///     t: the time to reach [s]; at or before the current time nothing happens.
    ///
    /// Returns:
    ///     the number of steps taken.
    ///
    /// Raises:
    ///     SimulationError: a step failed.
    ///     KeyboardInterrupt: Ctrl-C.
    fn advance_to(&mut self, py: Python<'_>, t: f64) -> PyResult<u64> {
        let first = self.sim.step_count;
        loop {
            let sim = &mut self.sim;
            let done = py.detach(|| -> Result<bool, mrmps::SimError> {
                let since = Instant::now();
                while sim.time < t - 1e-12 {
                    sim.step()?;
                    if since.elapsed() >= SIGNAL_CHECK {
                        return Ok(false);
                    }
                }
                Ok(true)
            });
            match done {
                Ok(true) => return Ok(self.sim.step_count - first),
                Ok(false) => py.check_signals()?,
                Err(e) => return Err(SimulationError::new_err(e.to_string())),
            }
        }
    }

    /// The case's probes measured on the current state, {name: value} (NaN where
    /// no particle is in range); the values a run writes to timeseries.csv.
    fn probes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.probes {
            d.set_item(p.name(), p.measure(&self.sim.particles))?;
        }
        Ok(d)
    }

    /// Positions [m], float64 array of shape (N, 2) (a copy).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        vec2(py, &self.sim.particles.pos)
    }

    /// Velocities [m/s], float64 array of shape (N, 2) (a copy).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        vec2(py, &self.sim.particles.vel)
    }

    /// Same as velocities (the name of the frames' array).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.velocities(py)
    }

    /// Pressure [Pa], float64 array of shape (N,) (a copy).
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.sim.particles.pressure)
    }

    /// Particle kind, uint8 array of shape (N,): 0 fluid, 1 wall, 2 dummy (a copy).
    #[getter]
    fn kind<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        PyArray1::from_vec(
            py,
            self.sim.particles.kind.iter().map(|&k| k as u8).collect(),
        )
    }

    /// Particle spacing (size) [m], float64 array of shape (N,) (a copy).
    #[getter]
    fn spacing<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.sim.particles.spacing)
    }

    /// Free-surface flags of the last step, bool array of shape (N,) (a copy).
    #[getter]
    fn free_surface<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.sim.particles.free_surface)
    }

    /// Number density of the last step, float64 array of shape (N,) (a copy).
    #[getter]
    fn number_density<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.sim.particles.number_density)
    }

    /// Particle ids, uint32 array of shape (N,) (a copy): the particles are put
    /// back in spatial order every `solver.reorder_every` steps, so the same
    /// index can hold another particle after a step; the id stays with it
    /// (sort by it to follow particles across steps, as with the frames' `id`).
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, &self.sim.particles.id)
    }

    /// Same as ids (the name of the frames' array).
    #[getter]
    fn id<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.ids(py)
    }

    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time
    }

    /// The next time step [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> u64 {
        self.sim.step_count
    }

    /// Number of particles of every kind.
    #[getter]
    fn particle_count(&self) -> usize {
        self.sim.particles.len()
    }

    /// Fluid particles.
    #[getter]
    fn fluid_count(&self) -> usize {
        self.sim.particles.count(Kind::Fluid)
    }

    /// Kinetic energy of the fluid per metre of depth [J/m] (timeseries.csv's kinetic_energy).
    #[getter]
    fn kinetic_energy(&self) -> f64 {
        self.sim.particles.kinetic_energy(self.sim.physics.density)
    }

    /// Fluid density ρ [kg/m³].
    #[getter]
    fn density(&self) -> f64 {
        self.sim.physics.density
    }

    /// Gravity [m/s²], (gx, gy).
    #[getter]
    fn gravity(&self) -> (f64, f64) {
        let [gx, gy] = self.sim.physics.gravity;
        (gx, gy)
    }

    /// The case name.
    #[getter]
    fn case_name(&self) -> &str {
        &self.case_name
    }

    fn __len__(&self) -> usize {
        self.sim.particles.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(case={:?}, particles={}, time={}, step_count={})",
            self.case_name,
            self.sim.particles.len(),
            self.sim.time,
            self.sim.step_count
        )
    }
}
