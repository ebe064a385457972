"""Type stubs of the native module mrmps._mrmps (import mrmps instead)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import Run

_Path = Union[str, os.PathLike[str]]
_Overrides = Union[Mapping[str, Any], Sequence[str], None]

__version__: str

class CaseIssue:
    """One mistake in a case."""

    @property
    def file(self) -> str:
        """The case file as named to the loader ('<text>' for Case.from_toml)."""
    @property
    def line(self) -> Optional[int]:
        """The 1-based line of the key in the file, or None."""
    @property
    def key(self) -> Optional[str]:
        """The dotted key ('solver.gamma', 'probes[1].kind'), or None."""
    @property
    def set(self) -> Optional[str]:
        """The override 'KEY=VALUE' the value came from, or None."""
    @property
    def message(self) -> str:
        """What is wrong: the bad value and what is allowed."""
    @property
    def text(self) -> str:
        """The whole line as the command line prints it after 'error: '."""

class CaseError(ValueError):
    """A case that cannot be run; str(err) is the command line's message."""

    file: str
    line: Optional[int]
    key: Optional[str]
    set: Optional[str]
    message: str
    issues: List[CaseIssue]

class CaseWarning(UserWarning):
    """A case that runs but may not be what was meant."""

class InputError(ValueError):
    """A bad output directory, end_time, checkpoint_every or checkpoint."""

class RunFailed(RuntimeError):
    """A run that went unstable or whose pressure solve failed (files written)."""

    reason: str
    dir: str
    run: Run

class SimulationError(RuntimeError):
    """A step of a Simulation failed."""

class Case:
    """A checked case: the case file with the overrides and spacing scale applied."""

    @staticmethod
    def load(
        path: _Path, overrides: _Overrides = None, spacing_scale: float = 1.0
    ) -> "Case":
        """Reads and checks a case file, like `mrmps run CASE --set ... --spacing-scale F`."""
    @staticmethod
    def from_toml(
        text: str, overrides: _Overrides = None, spacing_scale: float = 1.0
    ) -> "Case":
        """Checks a case given as TOML text (messages name it '<text>')."""
    def with_overrides(
        self, overrides: _Overrides = None, spacing_scale: Optional[float] = None
    ) -> "Case":
        """A new Case from the same text with more overrides (and a new scale)."""
    def run(
        self,
        out: Optional[_Path] = None,
        end_time: Optional[float] = None,
        progress: bool = True,
        checkpoint_every: Optional[float] = None,
    ) -> Run:
        """Runs the case from t = 0 with all the outputs of `mrmps run`."""
    def build(self) -> "Simulation":
        """The case's simulation at t = 0, to step from Python (no output files)."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def spacing(self) -> float:
        """The fluid spacing outside every zone [m], after the spacing scale."""
    @property
    def end_time(self) -> float:
        """time.end [s]."""
    @property
    def file(self) -> str: ...
    @property
    def overrides(self) -> List[str]:
        """The overrides applied, as 'KEY=VALUE' strings."""
    @property
    def spacing_scale(self) -> float: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def probes(self) -> List[str]:
        """The probe names (timeseries.csv columns)."""
    @property
    def toml(self) -> str:
        """The case as it runs, as TOML (DIR/case.toml)."""

class Simulation:
    """A simulation stepped from Python; arrays are copies (one bulk copy per access)."""

    def step(self) -> Dict[str, Any]:
        """One time step: {'dt', 'ppe_iterations', 'ppe_residual', 'surface_count', 'max_speed', 'largest_move', 'largest_isolated_move'}."""
    def advance_to(self, t: float) -> int:
        """Steps until the time reaches t [s]; returns the steps taken."""
    def probes(self) -> Dict[str, float]:
        """The case's probes on the current state, {name: value}."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(N, 2) [m]."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """(N, 2) [m/s]."""
    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Same as velocities."""
    @property
    def pressure(self) -> npt.NDArray[np.float64]:
        """(N,) [Pa]."""
    @property
    def kind(self) -> npt.NDArray[np.uint8]:
        """(N,): 0 fluid, 1 wall, 2 dummy."""
    @property
    def spacing(self) -> npt.NDArray[np.float64]:
        """(N,) [m]."""
    @property
    def free_surface(self) -> npt.NDArray[np.bool_]:
        """(N,)."""
    @property
    def number_density(self) -> npt.NDArray[np.float64]:
        """(N,)."""
    @property
    def ids(self) -> npt.NDArray[np.uint32]:
        """(N,): stable particle ids (the order changes every solver.reorder_every steps)."""
    @property
    def id(self) -> npt.NDArray[np.uint32]:
        """Same as ids."""
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float:
        """The next time step [s]."""
    @property
    def step_count(self) -> int: ...
    @property
    def particle_count(self) -> int: ...
    @property
    def fluid_count(self) -> int: ...
    @property
    def kinetic_energy(self) -> float:
        """[J/m]."""
    @property
    def density(self) -> float: ...
    @property
    def gravity(self) -> Tuple[float, float]: ...
    @property
    def case_name(self) -> str: ...
    def __len__(self) -> int: ...

def resume(
    dir: _Path,
    end_time: Optional[float] = None,
    checkpoint_every: Optional[float] = None,
    progress: bool = True,
    overrides: _Overrides = None,
) -> Run:
    """Continues the run in dir from dir/checkpoint.bin, like `mrmps resume DIR`."""

def read_summary(dir: _Path) -> Dict[str, Any]: ...
def read_timeseries(dir: _Path) -> Dict[str, npt.NDArray[np.float64]]: ...
def frame_list(dir: _Path) -> List[Tuple[float, str]]: ...
def read_frame(path: _Path) -> Dict[str, npt.NDArray[Any]]: ...
def validate(
    dir: _Path, compare: Sequence[_Path] = ..., kind: Optional[str] = None
) -> Tuple[Dict[str, Any], List[str], str, str]: ...
