//! Readers of a run directory for `mrmps.Run` (summary.json, timeseries.csv,
//! frames.pvd and the VTU frames) and the validation, all through the engine's
//! and the solver's own readers.

use crate::convert::json_to_py;
use crate::errors::{io_error, validation_error, InputError};
use mrmps::io::vtu::OwnedArray;
use mrmps::io::{read_csv, read_vtu, PvdSeries};
use mrmps_engine::output::{self, Summary};
use mrmps_engine::validation::{self, Kind, Options};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// read_summary(dir) -> dict: dir/summary.json, checked against the engine's schema.
#[pyfunction]
pub fn read_summary(py: Python<'_>, dir: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let summary = Summary::read(&dir).map_err(|e| io_error(&dir.join(output::SUMMARY), e))?;
    let value = serde_json::to_value(&summary)
        .map_err(|e| InputError::new_err(format!("{}: {e}", dir.display())))?;
    json_to_py(py, &value)
}

/// read_timeseries(dir) -> dict[str, numpy.ndarray]: the columns of
/// dir/timeseries.csv in file order, float64 arrays.
#[pyfunction]
pub fn read_timeseries(py: Python<'_>, dir: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let path = dir.join(output::TIMESERIES);
    let (header, rows) = py
        .detach(|| read_csv(&path))
        .map_err(|e| io_error(&path, e))?;
    let d = PyDict::new(py);
    for (c, name) in header.iter().enumerate() {
        let column: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        d.set_item(name, PyArray1::from_vec(py, column))?;
    }
    Ok(d)
}

/// frame_list(dir) -> list[tuple[float, str]]: (time, path of the .vtu) of
/// every frame in dir/frames.pvd, in order.
#[pyfunction]
pub fn frame_list(dir: PathBuf) -> PyResult<Vec<(f64, String)>> {
    let path = dir.join(output::PVD);
    let pvd = PvdSeries::from_existing(&path).map_err(|e| io_error(&path, e))?;
    Ok(pvd
        .frames()
        .iter()
        .map(|(t, f)| (*t, dir.join(f).display().to_string()))
        .collect())
}

/// read_frame(path) -> dict[str, numpy.ndarray]: one VTU frame: 'positions'
/// (N, 2), then its point arrays (velocity (N, 2); pressure, spacing,
/// number_density float64; kind uint8; free_surface bool). The arrays own the
/// decoded data (no copy after decoding).
#[pyfunction]
pub fn read_frame(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let data = py
        .detach(|| read_vtu(&path))
        .map_err(|e| io_error(&path, e))?;
    let d = PyDict::new(py);
    let n = data.positions.len();
    d.set_item(
        "positions",
        PyArray1::from_vec(py, data.positions.into_flattened()).reshape([n, 2])?,
    )?;
    for (name, array) in data.arrays {
        match array {
            OwnedArray::F64(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            OwnedArray::Vec2(v) => {
                let m = v.len();
                d.set_item(
                    name,
                    PyArray1::from_vec(py, v.into_flattened()).reshape([m, 2])?,
                )?
            }
            OwnedArray::U8(v) if name == "free_surface" => d.set_item(
                name,
                PyArray1::from_vec(py, v.into_iter().map(|b| b != 0).collect::<Vec<bool>>()),
            )?,
            OwnedArray::U8(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            OwnedArray::U32(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
        }
    }
    Ok(d)
}

/// validate(dir, compare=(), kind=None) -> (metrics, notes, table, metrics_path):
/// the engine's validation of a run directory, as `mrmps validate` computes it
/// (metrics.json is written into dir/validation/; no PNG is drawn).
#[pyfunction]
#[pyo3(signature = (dir, compare = Vec::new(), kind = None))]
pub fn validate<'py>(
    py: Python<'py>,
    dir: PathBuf,
    compare: Vec<PathBuf>,
    kind: Option<String>,
) -> PyResult<(Bound<'py, PyAny>, Vec<String>, String, String)> {
    let kind = match kind.as_deref() {
        None => None,
        Some("dam-break") | Some("dam_break") => Some(Kind::DamBreak),
        Some("ko") => Some(Kind::Ko),
        Some("hydrostatic") => Some(Kind::Hydrostatic),
        Some(other) => {
            return Err(InputError::new_err(format!(
                "kind {other:?}: expected 'dam-break', 'ko' or 'hydrostatic' (or None: detected from DIR/case.toml)"
            )))
        }
    };
    let options = Options { dir, compare, kind };
    let report = py
        .detach(|| validation::validate(&options))
        .map_err(validation_error)?;
    let metrics = json_to_py(py, &report.metrics_value())?;
    Ok((
        metrics,
        report.notes.clone(),
        report.table.clone(),
        report.metrics_path.display().to_string(),
    ))
}
