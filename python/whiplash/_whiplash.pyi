"""Type stubs of the extension module ``whiplash._whiplash`` (the Rust binding); the
documented API is ``whiplash`` itself, which wraps these functions."""

from typing import Any, List, Optional, Tuple

DEFAULT_MODEL: str
VERSION: str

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
    model: str,
    pulse: Optional[str],
    delta_v: Any,
    pulse_duration: Any,
    backset: Any,
    awareness: Any,
    head_restraint: Optional[bool],
    set: Any,
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Any,
) -> Tuple[bytearray, List[Tuple[str, str, bytearray]], str, bool]: ...
def sweep(
    vary: Any,
    model: str,
    pulse: Optional[str],
    set: Any,
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Any,
    threads: Optional[int],
    progress: bool,
) -> Tuple[List[str], List[Any]]: ...
def compare(
    reference: str,
    channels: List[str],
    model: str,
    pulse: Optional[str],
    delta_v: Any,
    pulse_duration: Any,
    backset: Any,
    awareness: Any,
    head_restraint: Optional[bool],
    set: Any,
    cfc: Any,
    run: Optional[str],
    out: Optional[str],
) -> str: ...
def fit(
    reference: str,
    channels: List[str],
    free: List[str],
    model: str,
    pulse: Optional[str],
    delta_v: Any,
    pulse_duration: Any,
    backset: Any,
    awareness: Any,
    head_restraint: Optional[bool],
    set: Any,
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Any,
    objective: str,
    max_iterations: int,
    out: Optional[str],
) -> str: ...
def sensitivity_global(
    vary: List[str],
    samples: Optional[int],
    model: str,
    pulse: Optional[str],
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Any,
    shard: Optional[str],
    resamples: int,
    out: Optional[str],
    from_dir: Optional[str],
    progress: bool,
) -> Optional[str]: ...
def sensitivity_local(
    params: List[str],
    model: str,
    pulse: Optional[str],
    delta_v: Any,
    pulse_duration: Any,
    backset: Any,
    awareness: Any,
    head_restraint: Optional[bool],
    set: Any,
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Any,
    out: Optional[str],
) -> str: ...
