"""Type stubs of the extension module ``whiplash._whiplash`` (the Rust binding); the
documented API is ``whiplash`` itself, which wraps these functions. Each command takes its
request as JSON text, an object whose keys are the keywords of the ``whiplash`` function."""

from typing import Any, List, Literal, Mapping, Optional, Sequence, Tuple, TypedDict, Union

DEFAULT_MODEL: str
VERSION: str
SCENARIO_KEYS: List[Tuple[str, str, str]]
"""The scenario's keys as the library defines them: (keyword, kind, documentation)."""

class Scenario(TypedDict, total=False):
    """The scenario's keywords (``SCENARIO_KEYS`` but ``model``), which ``simulate``,
    ``sweep``, ``compare``, ``fit``, ``sensitivity`` and ``report`` take; a test checks
    these against the library's definition."""

    pulse: str
    t1_motion: str
    delta_v: Union[str, float]
    pulse_duration: Union[str, float]
    backset: Union[str, float]
    awareness: Union[str, float]
    head_restraint: bool
    muscles: Literal["active", "passive"]
    set: Union[Mapping[str, Union[str, float]], Sequence[str]]

class ModelError(ValueError):
    """A model file or name cannot be used; ``diagnostics`` lists every problem."""

    diagnostics: List[Diagnostic]

class SimulationError(RuntimeError):
    """A run, sweep, comparison, sensitivity study or fit failed."""

class Diagnostic:
    """One problem in a model file, with where it is."""

    @property
    def file(self) -> str: ...
    @property
    def line(self) -> int: ...
    @property
    def column(self) -> int: ...
    @property
    def path(self) -> str: ...
    @property
    def message(self) -> str: ...

def models() -> List[str]: ...
def params(model: str = ...) -> List[Tuple[str, float, str]]: ...
def check(path: str) -> str: ...
def simulate(
    request: str,
) -> Tuple[bytearray, List[Tuple[str, str, bytearray]], str, bool, List[str]]: ...
def sweep(request: str) -> str: ...
def sweep_rows(request: str) -> Tuple[List[str], List[Any]]: ...
def merge(request: str) -> Tuple[int, int, int, str, str]: ...
def compare(request: str) -> str: ...
def fit(request: str) -> str: ...
def sensitivity(request: str) -> Optional[str]: ...
def report(request: str) -> str: ...
def figures(request: str) -> List[str]: ...
def corridor(request: str) -> str: ...
def biofidelity(request: str) -> str: ...
