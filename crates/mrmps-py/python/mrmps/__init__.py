"""mrmps: a multi-resolution MPS solver for 2D free-surface flows, from Python.

A thin layer over the solver's engine (the same case checks, run loop, outputs,
checkpoints and validation as the ``mrmps`` command line)::

    import mrmps

    case = mrmps.Case.load("cases/hydrostatic_a1.toml", spacing_scale=4)
    run = case.run(out="runs/a1", end_time=0.3)    # Ctrl-C: checkpoint + KeyboardInterrupt
    run.summary["steps"], run.timeseries["kinetic_energy"]
    last = run.frames[-1]                           # read lazily from frames/*.vtu
    last.positions, last.pressure                   # numpy arrays

    sim = case.build()                              # step from Python, no files
    sim.advance_to(0.1)
    sim.positions, sim.pressure, sim.probes()

    mrmps.resume("runs/a1", end_time=0.5)           # from runs/a1/checkpoint.bin

Classes and functions: Case, Simulation, Run, Frames, Frame, resume, validate,
and the exceptions CaseError (with CaseIssue), InputError, RunFailed,
SimulationError and the warning CaseWarning. docs/PYTHON.md has the whole API.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union, overload

from . import _mrmps
from ._mrmps import (
    Case,
    CaseError,
    CaseIssue,
    CaseWarning,
    InputError,
    RunFailed,
    Simulation,
    SimulationError,
    resume,
)

if TYPE_CHECKING:  # pragma: no cover
    import numpy
    import pandas

__version__: str = _mrmps.__version__

__all__ = [
    "Case",
    "CaseError",
    "CaseIssue",
    "CaseWarning",
    "Frame",
    "Frames",
    "InputError",
    "Run",
    "RunFailed",
    "Simulation",
    "SimulationError",
    "resume",
    "validate",
]

PathLike = Union[str, "os.PathLike[str]"]


def validate(
    dir: PathLike,
    compare: Sequence[PathLike] = (),
    kind: Optional[str] = None,
    print_table: bool = False,
) -> Dict[str, Any]:
    """The metrics of ``mrmps validate DIR`` as a dict (the content of metrics.json).

    Args:
        dir: a run directory (written by Case.run or ``mrmps run``).
        compare: more run directories, whose metrics follow in ``metrics["runs"]``
            (a resolution series); the first entry is ``dir``'s.
        kind: 'dam-break', 'ko' or 'hydrostatic'; None detects it from dir/case.toml.
        print_table: also print the command line's metrics table to stdout.

    Returns:
        {'kind': ..., 'definitions': ..., 'runs': [{'dir', 'case', 'label', 'spacing',
        'h_over_d', 'metrics': {...}}, ...]}; metrics.json is written into
        dir/validation/ as by the command line (the PNG figures are not drawn:
        plot from Run.timeseries and Run.frames).

    Notes (plots or metrics skipped, and why) are issued as UserWarning.

    Raises:
        InputError: a missing or malformed file or column, or a case kind that
            cannot be told.
    """
    import warnings

    metrics, notes, table, _path = _mrmps.validate(
        os.fspath(dir), [os.fspath(d) for d in compare], kind
    )
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=2)
    if print_table:
        print(table, end="")
    return metrics


class Frame:
    """One output frame (frames/frame_NNNNN.vtu), read on first use of an array.

    Attributes:
        index: the frame's number in the run (0 is t = 0).
        time: simulated time [s].
        path: the .vtu file.

    Arrays (numpy, read from the file once and kept by this object):
        positions (N, 2) float64 [m]; velocity (N, 2) float64 [m/s] (also
        ``velocities``); pressure (N,) float64 [Pa]; kind (N,) uint8 (0 fluid,
        1 wall, 2 dummy); spacing (N,) float64 [m]; free_surface (N,) bool;
        number_density (N,) float64; id (N,) uint32 (the particle's stable id:
        the order of the particles changes between frames, their ids do not).
    """

    __slots__ = ("index", "time", "path", "_data")

    def __init__(self, index: int, time: float, path: str) -> None:
        self.index = index
        self.time = time
        self.path = path
        self._data: Optional[Dict[str, "numpy.ndarray"]] = None

    def arrays(self) -> Dict[str, "numpy.ndarray"]:
        """Every array of the frame by name ('positions' and the VTU point arrays)."""
        if self._data is None:
            self._data = _mrmps.read_frame(self.path)
        return self._data

    def _get(self, name: str) -> "numpy.ndarray":
        try:
            return self.arrays()[name]
        except KeyError:
            raise KeyError(f"{self.path}: no point array {name!r}") from None

    @property
    def positions(self) -> "numpy.ndarray":
        """Positions [m], float64 (N, 2)."""
        return self._get("positions")

    @property
    def velocity(self) -> "numpy.ndarray":
        """Velocity [m/s], float64 (N, 2)."""
        return self._get("velocity")

    @property
    def velocities(self) -> "numpy.ndarray":
        """Same as velocity (the name of Simulation's array)."""
        return self._get("velocity")

    @property
    def pressure(self) -> "numpy.ndarray":
        """Pressure [Pa], float64 (N,)."""
        return self._get("pressure")

    @property
    def kind(self) -> "numpy.ndarray":
        """Particle kind, uint8 (N,): 0 fluid, 1 wall, 2 dummy."""
        return self._get("kind")

    @property
    def spacing(self) -> "numpy.ndarray":
        """Particle spacing [m], float64 (N,)."""
        return self._get("spacing")

    @property
    def free_surface(self) -> "numpy.ndarray":
        """Free-surface flags, bool (N,)."""
        return self._get("free_surface")

    @property
    def number_density(self) -> "numpy.ndarray":
        """Number density, float64 (N,)."""
        return self._get("number_density")

    @property
    def id(self) -> "numpy.ndarray":
        """Particle ids, uint32 (N,): sort by them to follow particles across frames."""
        return self._get("id")

    def __len__(self) -> int:
        return int(self.positions.shape[0])

    def __repr__(self) -> str:
        return f"Frame(index={self.index}, time={self.time}, path={self.path!r})"


class Frames(Sequence[Frame]):
    """The frames of a run (frames.pvd), a lazy sequence: indexing makes a Frame,
    which reads its .vtu file only when an array is asked for; nothing is cached
    here, so iterating over a long run keeps one frame in memory at a time.

    ``frames[-1]`` is the last frame, ``frames.times`` the frame times [s].
    """

    def __init__(self, dir: PathLike) -> None:
        self._list: List[Tuple[float, str]] = _mrmps.frame_list(os.fspath(dir))

    def __len__(self) -> int:
        return len(self._list)

    @overload
    def __getitem__(self, i: int) -> Frame: ...

    @overload
    def __getitem__(self, i: slice) -> List[Frame]: ...

    def __getitem__(self, i: Union[int, slice]) -> Union[Frame, List[Frame]]:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        n = len(self._list)
        k = i + n if i < 0 else i
        if not 0 <= k < n:
            raise IndexError(f"frame {i}: the run has {n} frames")
        t, path = self._list[k]
        return Frame(k, t, path)

    def __iter__(self) -> Iterator[Frame]:
        for k in range(len(self)):
            yield self[k]

    @property
    def times(self) -> "numpy.ndarray":
        """The frame times [s], float64."""
        import numpy

        return numpy.array([t for t, _ in self._list], dtype=numpy.float64)

    def at(self, t: float) -> Frame:
        """The frame nearest to time t [s]."""
        if not self._list:
            raise IndexError("the run has no frame")
        k = min(range(len(self._list)), key=lambda j: abs(self._list[j][0] - t))
        return self[k]

    def __repr__(self) -> str:
        return f"Frames({len(self)} frames)"


class Run:
    """A run directory (written by Case.run, mrmps.resume or ``mrmps run``).

    Everything is read from the files when asked for, so a Run of a directory
    that is resumed later shows the new state.

    Attributes:
        dir: the run directory (str).
    """

    def __init__(self, dir: PathLike) -> None:
        self.dir: str = os.fspath(dir)

    @property
    def summary(self) -> Dict[str, Any]:
        """summary.json as a dict (status, steps, simulated_time, wall_seconds,
        particles, ppe, phase_seconds, reason/failure, hydrostatic, ...)."""
        return _mrmps.read_summary(self.dir)

    @property
    def outcome(self) -> str:
        """summary.json's status: 'completed', 'failed', 'interrupted' or 'running'."""
        return str(self.summary["status"])

    @property
    def timeseries(self) -> Dict[str, "numpy.ndarray"]:
        """timeseries.csv as {column: float64 array}, columns in file order: t, dt,
        kinetic_energy (then kinetic_energy_L<spacing> per fluid size), then one
        per probe as named in the case."""
        return _mrmps.read_timeseries(self.dir)

    def dataframe(self) -> "pandas.DataFrame":
        """timeseries.csv as a pandas DataFrame (needs pandas: pip install pandas)."""
        try:
            import pandas
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "Run.dataframe() needs pandas (pip install pandas); "
                "Run.timeseries gives the same columns as numpy arrays"
            ) from e
        return pandas.DataFrame(self.timeseries)

    @property
    def frames(self) -> Frames:
        """The frames (frames.pvd) as a lazy sequence of Frame."""
        return Frames(self.dir)

    def validate(
        self,
        compare: Sequence[Union["Run", PathLike]] = (),
        kind: Optional[str] = None,
        print_table: bool = False,
    ) -> Dict[str, Any]:
        """The metrics of ``mrmps validate`` for this run, as a dict (see mrmps.validate).

        Args:
            compare: other runs (Run or directories) to compute alongside.
            kind: 'dam-break', 'ko' or 'hydrostatic'; None: detected from case.toml.
            print_table: also print the command line's metrics table.
        """
        dirs = [c.dir if isinstance(c, Run) else os.fspath(c) for c in compare]
        return validate(self.dir, dirs, kind, print_table)

    def resume(
        self,
        end_time: Optional[float] = None,
        checkpoint_every: Optional[float] = None,
        progress: bool = True,
        overrides: Any = None,
    ) -> "Run":
        """mrmps.resume(self.dir, ...): continue from the run's checkpoint."""
        return resume(self.dir, end_time, checkpoint_every, progress, overrides)

    def __repr__(self) -> str:
        try:
            status = self.outcome
        except Exception:  # noqa: BLE001 - a repr must not fail
            status = "?"
        return f"Run(dir={self.dir!r}, outcome={status!r})"

    def __fspath__(self) -> str:
        return self.dir
