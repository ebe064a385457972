"""Loading cases: Case.load / from_toml / overrides, and CaseError against the command line."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import mrmps
from conftest import A1, CASES, cli_binary


def test_load_applies_overrides_and_scale():
    case = mrmps.Case.load(A1, overrides={"solver.gamma": 0.02, "time.end": 0.5}, spacing_scale=4)
    assert case.name == "hydrostatic_a1"
    assert case.file == str(A1)
    assert case.spacing == pytest.approx(0.04)
    assert case.end_time == 0.5
    assert case.spacing_scale == 4
    assert case.overrides == ["solver.gamma=0.02", "time.end=0.5"]
    assert case.probes == ["p_y0.1", "p_y0.5", "h_x0.5"]
    assert "gamma = 0.02" in case.toml


def test_overrides_as_strings_equal_overrides_as_dict():
    a = mrmps.Case.load(A1, overrides={"geometry.fluid[0].size": [1.0, 0.5], "solver.collision.enabled": False})
    b = mrmps.Case.load(A1, overrides=["geometry.fluid[0].size=[1.0, 0.5]", "solver.collision.enabled=false"])
    assert a.toml == b.toml
    assert "size = [1.0, 0.5]" in a.toml


def test_from_toml_equals_load():
    text = A1.read_text()
    a = mrmps.Case.from_toml(text, overrides={"time.end": 0.2}, spacing_scale=4)
    b = mrmps.Case.load(A1, overrides={"time.end": 0.2}, spacing_scale=4)
    assert a.file == "<text>"
    assert a.toml == b.toml


def test_every_shipped_case_loads():
    for path in sorted(CASES.glob("*.toml")):
        case = mrmps.Case.load(path)
        assert case.name == path.stem


def test_warnings_are_issued_as_case_warnings():
    path = CASES / "dam_break_multi.toml"
    with pytest.warns(mrmps.CaseWarning, match="not a whole number of spacings") as record:
        case = mrmps.Case.load(path, spacing_scale=4)
    assert [str(w.message) for w in record] == case.warnings


def test_a_case_builds_twice_the_same():
    case = mrmps.Case.load(A1, spacing_scale=4)
    a, b = case.build(), case.build()
    assert np.array_equal(a.positions, b.positions)
    a.step()
    # b is its own simulation: stepping a left it at t = 0.
    assert b.time == 0.0 and b.step_count == 0 and a.step_count == 1


def _bad_file(tmp_path: Path) -> tuple[Path, int]:
    """A1 with a misspelt key; returns the file and the key's line."""
    lines = A1.read_text().splitlines(keepends=True)
    k = next(i for i, l in enumerate(lines) if l.startswith("dt_max ="))
    lines[k] = lines[k].replace("dt_max =", "dt_maxx =")
    bad = tmp_path / "bad.toml"
    bad.write_text("".join(lines))
    return bad, k + 1


def _cli_error(args: list[str], cwd: Path) -> str:
    """What `mrmps run ...` prints on stderr after 'error: ' (exit code 2)."""
    exe = cli_binary()
    if exe is None:
        pytest.skip("target/release/mrmps not built (cargo build --release -p mrmps-cli)")
    p = subprocess.run([str(exe), "run", *args, "--quiet", "--out", str(cwd / "out")],
                       cwd=cwd, capture_output=True, text=True, timeout=60)
    assert p.returncode == 2, p.stderr
    assert p.stderr.startswith("error: ")
    return p.stderr[len("error: "):].rstrip("\n")


def test_bad_key_raises_case_error_with_key_line_and_the_cli_text(tmp_path):
    bad, line = _bad_file(tmp_path)
    with pytest.raises(mrmps.CaseError) as info:
        mrmps.Case.load(bad)
    e = info.value
    assert isinstance(e, ValueError)
    assert e.file == str(bad)
    assert e.line == line
    assert e.key == "time.dt_maxx"
    assert "dt_max" in str(e)  # the nearest valid key is suggested
    assert len(e.issues) == 1 and e.issues[0].line == line and e.issues[0].text == str(e)
    assert str(e) == _cli_error([str(bad)], tmp_path)


def test_several_issues_and_overrides_match_the_cli(tmp_path):
    overrides = {"time.end": -1.0, "solver.gamma": -0.5}
    with pytest.raises(mrmps.CaseError) as info:
        mrmps.Case.load(A1, overrides=overrides)
    e = info.value
    assert len(e.issues) >= 2
    assert {i.key for i in e.issues} >= {"time.end", "solver.gamma"}
    assert e.set in ("time.end=-1.0", "solver.gamma=-0.5")
    args = [str(A1)]
    for k, v in overrides.items():
        args += ["--set", f"{k}={v}"]
    assert str(e) == _cli_error(args, tmp_path)


def test_unreadable_and_non_toml_files(tmp_path):
    with pytest.raises(mrmps.CaseError) as info:
        mrmps.Case.load(tmp_path / "missing.toml")
    assert "cannot read" in str(info.value) and info.value.key is None
    with pytest.raises(mrmps.CaseError) as info:
        mrmps.Case.from_toml("name = \n")
    assert info.value.file == "<text>" and info.value.line == 1


def test_bad_override_values_are_type_errors():
    with pytest.raises(TypeError):
        mrmps.Case.load(A1, overrides={"solver.gamma": object()})
    with pytest.raises(TypeError):
        mrmps.Case.load(A1, overrides="solver.gamma=0.1")


def test_docstrings_name_every_argument():
    doc = mrmps.Case.run.__doc__
    for arg in ("out:", "end_time:", "progress:", "checkpoint_every:"):
        assert arg in doc
    assert "KeyboardInterrupt" in doc and "RunFailed" in doc
    for f in (mrmps.Case.load, mrmps.Case.from_toml, mrmps.Case.build, mrmps.resume,
              mrmps.Simulation.advance_to, mrmps.Simulation.step, mrmps.validate, mrmps.Run):
        assert f.__doc__ and len(f.__doc__) > 40, f
