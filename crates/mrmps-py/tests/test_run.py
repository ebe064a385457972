"""Runs from Python: the coarse A1 tank, its arrays, stepping against running,
validation, and the errors of a run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mrmps
from conftest import A1, A1_END

RHO_G = 1000.0 * 9.81


def hydrostatic_slope(positions, pressure, kind, spacing) -> float:
    """Least-squares slope of p against (h - y) over the fluid, divided by ρg;
    h is the top of the highest fluid particle (y + L/2)."""
    fluid = kind == 0
    y, p = positions[fluid, 1], pressure[fluid]
    h = np.max(y + 0.5 * spacing[fluid])
    slope, _ = np.polyfit(h - y, p, 1)
    return slope / RHO_G


def test_a1_run_outputs(a1_run: mrmps.Run):
    s = a1_run.summary
    assert a1_run.outcome == "completed" and s["status"] == "completed"
    assert s["steps"] == 300
    assert s["simulated_time"] == pytest.approx(A1_END)
    assert s["particles"] == {"fluid": 625, "wall": 87, "dummy": 388, "removed_fluid": 0}
    ts = a1_run.timeseries
    assert list(ts) == ["t", "dt", "kinetic_energy", "p_y0.1", "p_y0.5", "h_x0.5"]
    assert ts["t"].dtype == np.float64 and len(ts["t"]) == 31  # t = 0, 0.01, ..., 0.3
    assert np.all(np.diff(ts["t"]) > 0)
    frames = a1_run.frames
    assert len(frames) == 4  # t = 0, 0.1, 0.2, 0.3
    assert frames.times == pytest.approx([0.0, 0.1, 0.2, 0.3])
    assert frames[-1].index == 3 and frames[-1].time == frames.times[-1]
    with pytest.raises(IndexError):
        frames[4]


def test_a1_hydrostatic_slope_from_numpy(a1_run: mrmps.Run):
    last = a1_run.frames[-1]
    ratio = hydrostatic_slope(last.positions, last.pressure, last.kind, last.spacing)
    # Measured 1.0036 at t = 0.3 s on this coarse tank (H/d = 25); the full A1
    # (H/d = 100) is within 0.02 %. 2 % leaves room for solver changes, not for a
    # wrong pressure.
    assert abs(ratio - 1.0) < 0.02, ratio
    # The engine's own figure of the same final state (summary.json) agrees.
    assert ratio == pytest.approx(a1_run.summary["hydrostatic"]["slope_ratio"], rel=1e-9)


def test_frame_arrays_shapes_and_dtypes(a1_run: mrmps.Run):
    f = a1_run.frames[-1]
    n = 1100
    assert len(f) == n
    for name, dtype, shape in [
        ("positions", np.float64, (n, 2)),
        ("velocity", np.float64, (n, 2)),
        ("velocities", np.float64, (n, 2)),
        ("pressure", np.float64, (n,)),
        ("kind", np.uint8, (n,)),
        ("spacing", np.float64, (n,)),
        ("free_surface", np.bool_, (n,)),
        ("number_density", np.float64, (n,)),
        ("id", np.uint32, (n,)),
    ]:
        a = getattr(f, name)
        assert a.dtype == dtype and a.shape == shape, name
        assert a.flags.c_contiguous, name
    assert np.bincount(f.kind).tolist() == [625, 87, 388]
    assert np.all(f.spacing == pytest.approx(0.04))


def test_simulation_arrays_shapes_dtypes_and_copies(a1_case: mrmps.Case):
    sim = a1_case.build()
    n = len(sim)
    assert n == sim.particle_count == 1100 and sim.fluid_count == 625
    for name, dtype, shape in [
        ("positions", np.float64, (n, 2)),
        ("velocities", np.float64, (n, 2)),
        ("velocity", np.float64, (n, 2)),
        ("pressure", np.float64, (n,)),
        ("kind", np.uint8, (n,)),
        ("spacing", np.float64, (n,)),
        ("free_surface", np.bool_, (n,)),
        ("number_density", np.float64, (n,)),
        ("ids", np.uint32, (n,)),
        ("id", np.uint32, (n,)),
    ]:
        a = getattr(sim, name)
        assert a.dtype == dtype and a.shape == shape, name
    # One bulk copy per access: changing the array leaves the simulation alone.
    p = sim.positions
    p[:] = 0.0
    assert np.any(sim.positions != 0.0)
    assert sim.time == 0.0 and sim.step_count == 0 and sim.dt == pytest.approx(1e-3)
    report = sim.step()
    assert set(report) == {
        "dt",
        "ppe_iterations",
        "ppe_residual",
        "surface_count",
        "max_speed",
        "largest_move",
        "largest_isolated_move",
    }
    assert sim.step_count == 1 and sim.time == report["dt"]
    assert set(sim.probes()) == {"p_y0.1", "p_y0.5", "h_x0.5"}
    assert sim.gravity == (0.0, -9.81) and sim.density == 1000.0


def test_stepping_equals_running(a1_case: mrmps.Case, a1_run: mrmps.Run):
    last = a1_run.frames[-1]
    sim = a1_case.build()
    steps = sim.advance_to(A1_END)
    assert steps == 300 == a1_run.summary["steps"]
    assert sim.time == last.time == a1_run.summary["simulated_time"]
    # Bit for bit: the same steps whether the engine's run loop or Python drives them.
    assert np.array_equal(sim.positions, last.positions)
    assert np.array_equal(sim.velocities, last.velocity)
    assert np.array_equal(sim.pressure, last.pressure)
    assert np.array_equal(sim.kind, last.kind)
    assert np.array_equal(sim.spacing, last.spacing)
    assert np.array_equal(sim.free_surface, last.free_surface)
    assert np.array_equal(sim.number_density, last.number_density)
    assert np.array_equal(sim.ids, last.id)
    # The probes of the final state are the last row of timeseries.csv.
    ts = a1_run.timeseries
    for name, value in sim.probes().items():
        assert value == ts[name][-1], name
    assert sim.kinetic_energy == ts["kinetic_energy"][-1]
    assert sim.advance_to(A1_END) == 0  # already there


def test_validate_returns_the_metrics_json(a1_run: mrmps.Run):
    metrics = a1_run.validate()
    assert metrics["kind"] == "hydrostatic"
    (entry,) = metrics["runs"]
    assert entry["h_over_d"] == pytest.approx(25.0)
    assert entry["metrics"]["surface_height"] == pytest.approx(1.0, abs=0.01)
    written = json.loads((Path(a1_run.dir) / "validation" / "metrics.json").read_text())
    assert written == metrics
    with pytest.raises(mrmps.InputError, match="kind"):
        a1_run.validate(kind="nonsense")


def test_unwritable_output_dir_raises_input_error(a1_case: mrmps.Case, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    with pytest.raises(mrmps.InputError, match="cannot be written"):
        a1_case.run(out=blocker / "run", end_time=0.01, progress=False)
    with pytest.raises(mrmps.InputError, match="checkpoint-every"):
        a1_case.run(out=tmp_path / "r", end_time=0.01, progress=False, checkpoint_every=-1)
    with pytest.raises(mrmps.InputError, match="end-time"):
        a1_case.run(out=tmp_path / "r", end_time=0.0, progress=False)


def test_failed_run_raises_run_failed_and_keeps_the_files(tmp_path):
    # One CG iteration cannot meet the tolerance: the first pressure solve fails.
    case = mrmps.Case.load(A1, overrides={"solver.ppe_max_iterations": 1}, spacing_scale=4)
    with pytest.raises(mrmps.RunFailed) as info:
        case.run(out=tmp_path / "failed", end_time=0.05, progress=False)
    e = info.value
    assert "pressure solve did not converge" in e.reason
    assert str(e).startswith("run failed: ") and e.dir == str(tmp_path / "failed")
    assert e.run.outcome == "failed"
    assert e.run.summary["failure"]["kind"] == "ppe_not_converged"
    assert len(e.run.frames) == 2  # t = 0 and the last state


def test_simulation_error(tmp_path):
    case = mrmps.Case.load(A1, overrides={"solver.ppe_max_iterations": 1}, spacing_scale=4)
    sim = case.build()
    with pytest.raises(mrmps.SimulationError, match="did not converge"):
        sim.advance_to(0.01)


def test_run_progress_goes_to_sys_stderr(a1_case: mrmps.Case, tmp_path, capsys):
    a1_case.run(out=tmp_path / "p", end_time=0.02, progress=True)
    err = capsys.readouterr().err
    assert "mrmps: case 'hydrostatic_a1' (spacing 0.04 m) to t = 0.02 s into" in err
    assert "mrmps: completed; summary in" in err


def test_run_of_a_cli_directory(a1_run: mrmps.Run):
    again = mrmps.Run(a1_run.dir)
    assert again.summary == a1_run.summary
    assert repr(again).startswith("Run(dir=")


def test_dataframe_when_pandas_is_installed(a1_run: mrmps.Run):
    pandas = pytest.importorskip("pandas")  # optional: the suite does not install it
    df = a1_run.dataframe()
    assert isinstance(df, pandas.DataFrame)
    assert list(df.columns) == list(a1_run.timeseries)
