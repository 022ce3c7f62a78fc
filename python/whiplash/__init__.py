"""Whiplash: simulate the neck of a car occupant in a rear-end collision.

The simulator itself is the Rust library ``whiplash``; this package is a thin binding
over it (``whiplash._whiplash``), so every number equals the command line's to the last
bit: the same models, solver defaults, filters and criteria.

Quantities are text with a unit (``"20 km/h"``, ``"8 cm"``) or plain numbers in SI
(m/s, s, m, N*m/rad ...). Simulations release the GIL; ``sweep`` runs on every core.

Example::

    import whiplash
    run = whiplash.simulate(delta_v="15 km/h", backset="4 cm")
    run.summary["criteria"]["nic_max"]          # m^2/s^2, as summary.json
    run.channels["moment_c7_t1"]                 # N*m, float64 numpy array on run.t (s)
    table = whiplash.sweep({"delta_v": "10km/h:30km/h:5km/h", "backset": ["2cm", "8cm"]})
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _whiplash
from ._whiplash import DEFAULT_MODEL, Diagnostic, ModelError, SimulationError

__version__: str = _whiplash.VERSION

__all__ = [
    "DEFAULT_MODEL",
    "Diagnostic",
    "ModelError",
    "Run",
    "SimulationError",
    "check",
    "compare",
    "fit",
    "models",
    "params",
    "sensitivity",
    "simulate",
    "sweep",
]

Quantity = Union[str, float]
"""Text with a unit (``"20 km/h"``) or a number in the quantity's SI unit."""

Assignments = Union[Mapping[str, Quantity], Sequence[str], None]
"""``set``: ``{"links.thoracic.mass": "8 kg"}`` or ``["links.thoracic.mass=8kg"]``."""

Filters = Union[Mapping[str, Union[int, str]], Sequence[str], None]
"""``cfc``: ``{"all": 60}`` or ``["head_ang_acc=1000"]``, classes 60, 180, 600, 1000."""

PathLike = Union[str, "os.PathLike[str]"]


def _floats(buffer: bytearray) -> np.ndarray:
    # The extension hands float64 samples over as native-endian bytes; numpy views them
    # without a copy, so the array owns the only copy of the data.
    return np.frombuffer(buffer, dtype=np.float64)


def _path(path: Optional[PathLike]) -> Optional[str]:
    return None if path is None else os.fspath(path)


class Run:
    """One simulated run, as ``whiplash simulate --out DIR`` writes it.

    Attributes:
        model: the model's name.
        t: the sample times (s), float64, one per sample.
        channels: each published channel (``docs/outputs.md``) by name, a float64 array on
            ``t`` in its SI unit; the columns of ``channels.csv``.
        units: each channel's unit (``N*m``, ``rad/s^2``), and ``t``'s (``s``).
        summary: the summary as ``summary.json`` holds it: scenario, peaks, criteria,
            thresholds, S-shape, ramping, solver facts.
        interpreted: whether the model ran through the interpreter (a YAML file that is
            not compiled in) rather than its generated equations.
    """

    __slots__ = ("model", "t", "channels", "units", "summary", "interpreted")

    def __init__(
        self,
        model: str,
        t: np.ndarray,
        channels: Dict[str, np.ndarray],
        units: Dict[str, str],
        summary: Dict[str, Any],
        interpreted: bool,
    ) -> None:
        self.model = model
        self.t = t
        self.channels = channels
        self.units = units
        self.summary = summary
        self.interpreted = interpreted

    def to_pandas(self) -> "Any":
        """The channels as a pandas DataFrame: column ``t`` (s) then one per channel, the
        units in ``DataFrame.attrs["units"]``. pandas is imported only here."""
        import pandas as pd

        frame = pd.DataFrame({"t": self.t, **self.channels})
        frame.attrs["units"] = dict(self.units)
        return frame

    def __repr__(self) -> str:
        return (
            f"Run(model={self.model!r}, samples={len(self.t)}, "
            f"channels={len(self.channels)}, nic_max={self.summary['criteria']['nic_max']!r})"
        )


def models() -> List[str]:
    """The names of the compiled-in models, the default (``four-segment``) first."""
    return _whiplash.models()


def params(model: str = DEFAULT_MODEL) -> List[Tuple[str, float, str]]:
    """Every parameter of ``model`` (a compiled name or a YAML file) as (path, value in SI,
    SI unit), as ``whiplash params`` lists them: the paths ``set`` and ``vary`` take."""
    return _whiplash.params(model)


def check(path: PathLike) -> str:
    """Check a model file; its one-line summary, or ``ModelError`` whose ``diagnostics``
    list every problem with file, line, column, field path and message."""
    return _whiplash.check(os.fspath(path))


def simulate(
    model: PathLike = DEFAULT_MODEL,
    *,
    delta_v: Optional[Quantity] = None,
    pulse_duration: Optional[Quantity] = None,
    backset: Optional[Quantity] = None,
    awareness: Optional[Quantity] = None,
    head_restraint: Optional[bool] = None,
    set: Assignments = None,
    solver: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    cfc: Filters = None,
    pulse: Optional[str] = None,
) -> Run:
    """Simulate one scenario, as ``whiplash simulate`` does.

    Args:
        model: a compiled model's name or a YAML file (run by the interpreter if not
            compiled in).
        delta_v: the half-sine pulse's velocity change (``"20 km/h"`` or m/s).
        pulse_duration: the half-sine pulse's duration (``"100 ms"`` or s).
        backset: the head restraint's backset (``"8 cm"`` or m).
        awareness: the factor on every pivot stiffness and damping (1.0 unaware).
        head_restraint: ``False`` removes the head restraint force (``--no-head-restraint``),
            ``True`` keeps it on.
        set: parameters by path (see ``params``), values with units or SI.
        solver: ``"bdf"`` (default), ``"diffsol-bdf"``, ``"esdirk34"`` or ``"tr-bdf2"``.
        rtol: the relative tolerance (the command line's default when None).
        atol: the absolute tolerance (the command line's default when None).
        cfc: CFC filters applied before the criteria (``{"all": 60}``); none by default.
        pulse: a measured sled acceleration, ``FILE[:CHANNEL]`` (CSV or ISO-MME).

    Raises:
        ModelError: the model cannot be loaded; ``diagnostics`` says where.
        ValueError: a scenario value is bad; the message names the field.
        SimulationError: the run failed.
    """
    t, channels, summary, interpreted = _whiplash.simulate(
        os.fspath(model),
        pulse,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
        solver,
        rtol,
        atol,
        cfc,
    )
    summary = json.loads(summary)
    units = {"t": "s"}
    units.update((name, unit) for name, unit, _ in channels)
    return Run(
        summary["model"],
        _floats(t),
        {name: _floats(data) for name, _, data in channels},
        units,
        summary,
        interpreted,
    )


Values = Union[str, Sequence[Quantity]]
"""One ``vary`` axis: text as ``--vary`` takes it (``"10km/h:30km/h:5km/h"``,
``"2cm,4cm"``, ``"on,off"``) or a list of values, each text with a unit or SI."""


def sweep(
    vary: Mapping[str, Values],
    *,
    model: PathLike = DEFAULT_MODEL,
    set: Assignments = None,
    solver: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    cfc: Filters = None,
    pulse: Optional[str] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> "Any":
    """Run a grid of scenarios in parallel, as ``whiplash sweep`` does, and return its
    table as a pandas DataFrame with the columns of ``sweep.csv`` (units in brackets).

    Args:
        vary: the axes in grid order, the last varying fastest: ``delta_v``,
            ``pulse_duration``, ``backset``, ``awareness``, ``head_restraint`` or any
            parameter path, each to its values.
        model: a compiled model's name or a YAML file.
        set: parameters set in the base model before the sweep (see ``simulate``).
        solver, rtol, atol, cfc, pulse: as for ``simulate``, for every run.
        threads: the threads to run on; every core when None.
        progress: draw a progress bar on stderr.

    A run that fails is a row with status ``error`` and its message; the sweep goes on.
    Empty cells are NaN, as ``pandas.read_csv`` reads them from ``sweep.csv``.
    """
    import pandas as pd

    names, columns = _whiplash.sweep(
        dict(vary), os.fspath(model), pulse, set, solver, rtol, atol, cfc, threads, progress
    )
    data: Dict[str, Any] = {}
    for name, column in zip(names, columns):
        if isinstance(column, bytearray):
            data[name] = _floats(column)
        elif name in ("solver_steps", "solver_rhs_evals") and None in column:
            data[name] = np.array([np.nan if v is None else v for v in column], dtype=np.float64)
        elif name == "error":
            data[name] = np.array([np.nan if v is None else v for v in column], dtype=object)
        else:
            data[name] = column
    return pd.DataFrame(data, columns=names)


def compare(
    reference: PathLike,
    channels: Iterable[str],
    *,
    model: PathLike = DEFAULT_MODEL,
    delta_v: Optional[Quantity] = None,
    pulse_duration: Optional[Quantity] = None,
    backset: Optional[Quantity] = None,
    awareness: Optional[Quantity] = None,
    head_restraint: Optional[bool] = None,
    set: Assignments = None,
    cfc: Filters = None,
    pulse: Optional[str] = None,
    run: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Rate model channels against measured curves with ISO/TS 18571, as
    ``whiplash compare`` does; the result as ``compare.json`` holds it.

    Args:
        reference: the measured curves, a CSV file (units in brackets) or an ISO-MME test.
        channels: ``NAME`` or ``NAME=COLUMN`` (a reference column or ISO code) each.
        run: rate an earlier run (a directory with ``channels.csv``) instead of simulating;
            the scenario arguments, ``pulse`` and ``cfc`` are then a ``ValueError``, since
            they could change only a new run.
        out: also write ``compare.json`` and one overlay SVG per channel there.
        The scenario arguments are those of ``simulate``.
    """
    text = _whiplash.compare(
        os.fspath(reference),
        list(channels),
        os.fspath(model),
        pulse,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
        cfc,
        _path(run),
        _path(out),
    )
    return json.loads(text)


def fit(
    reference: PathLike,
    channels: Iterable[str],
    free: Iterable[str],
    *,
    model: PathLike = DEFAULT_MODEL,
    delta_v: Optional[Quantity] = None,
    pulse_duration: Optional[Quantity] = None,
    backset: Optional[Quantity] = None,
    awareness: Optional[Quantity] = None,
    head_restraint: Optional[bool] = None,
    set: Assignments = None,
    solver: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    cfc: Filters = None,
    pulse: Optional[str] = None,
    objective: str = "least-squares",
    max_iterations: int = 50,
    out: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Fit free parameters so the channels match measured curves, as ``whiplash fit`` does
    (bounded Levenberg-Marquardt); the result as ``fit.json`` holds it, with why it stopped
    (``stop_reason``, such as ``"objective_tolerance"`` or ``"no_improving_step"``) and
    ``converged``, true only for the three convergence tests (see docs/outputs.md).

    Args:
        reference, channels: as for ``compare``.
        free: ``PATH`` or ``PATH=LO:HI`` (bounds with units) each, a property of the model
            (not ``scenario.duration`` or ``scenario.sample_rate``).
        objective: ``"least-squares"`` or ``"iso18571"``.
        max_iterations: the most accepted Levenberg-Marquardt steps.
        out: also write ``fit.json``, ``fitted.yaml`` and the overlays there.
        The scenario and solver arguments are those of ``simulate``.
    """
    text = _whiplash.fit(
        os.fspath(reference),
        list(channels),
        list(free),
        os.fspath(model),
        pulse,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
        solver,
        rtol,
        atol,
        cfc,
        objective,
        max_iterations,
        _path(out),
    )
    return json.loads(text)


def _read_csv(source: Any) -> "Any":
    """A CSV table whose numbers read back to the very floats written: pandas before 3
    needs ``float_precision="round_trip"`` for that, pandas 3 does it by default."""
    import pandas as pd

    if int(pd.__version__.split(".")[0]) < 3:
        return pd.read_csv(source, float_precision="round_trip")
    return pd.read_csv(source)


def _sobol_frame(text: str) -> "Any":
    return _read_csv(io.StringIO(text))


def _sensitivity_global(
    vary: Optional[Mapping[str, str]],
    samples: Optional[int],
    model: PathLike,
    pulse: Optional[str],
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Filters,
    shard: Optional[str],
    resamples: int,
    out: Optional[PathLike],
    from_dir: Optional[PathLike],
    progress: bool,
) -> "Any":
    specs = [f"{name}={values}" for name, values in (vary or {}).items()]

    def run(directory: Optional[str]) -> Optional[str]:
        return _whiplash.sensitivity_global(
            specs, samples, os.fspath(model), pulse, solver, rtol, atol, cfc, shard,
            resamples, directory, _path(from_dir), progress,
        )

    if out is None and from_dir is None and shard is None:
        # the design's sweep needs a directory; without one it is temporary
        with tempfile.TemporaryDirectory(prefix="whiplash-sobol-") as directory:
            text = run(directory)
    else:
        text = run(_path(out))
    return None if text is None else _sobol_frame(text)


def _sensitivity_local(
    vary: Optional[Mapping[str, str]],
    samples: Optional[int],
    model: PathLike,
    pulse: Optional[str],
    solver: Optional[str],
    rtol: Optional[float],
    atol: Optional[float],
    cfc: Filters,
    shard: Optional[str],
    resamples: int,
    out: Optional[PathLike],
    from_dir: Optional[PathLike],
    progress: bool,
    *,
    params: Optional[Sequence[str]] = None,
    delta_v: Optional[Quantity] = None,
    pulse_duration: Optional[Quantity] = None,
    backset: Optional[Quantity] = None,
    awareness: Optional[Quantity] = None,
    head_restraint: Optional[bool] = None,
    set: Optional[Mapping[str, Quantity]] = None,
) -> "Any":
    for name, given in (("vary", vary), ("samples", samples), ("shard", shard), ("from_dir", from_dir)):
        if given:
            raise ValueError(f"{name}: only the global method takes it")
    text = _whiplash.sensitivity_local(
        list(params or []), os.fspath(model), pulse, delta_v, pulse_duration, backset,
        awareness, head_restraint, set, solver, rtol, atol, cfc, _path(out),
    )
    return _read_csv(io.StringIO(text))


def _sensitivity_global_only(*args: Any, **scenario: Any) -> "Any":
    given = [name for name, value in scenario.items() if value not in (None, [], ())]
    if given:
        raise ValueError(f"{given[0]}: only the local method takes it")
    return _sensitivity_global(*args)


# One entry per mode of `whiplash sensitivity`; a new mode is one more binding and entry.
_SENSITIVITY_METHODS = {"global": _sensitivity_global_only, "local": _sensitivity_local}


def sensitivity(
    vary: Optional[Mapping[str, str]] = None,
    *,
    method: Optional[str] = None,
    params: Optional[Sequence[str]] = None,
    samples: Optional[int] = None,
    model: PathLike = DEFAULT_MODEL,
    delta_v: Optional[Quantity] = None,
    pulse_duration: Optional[Quantity] = None,
    backset: Optional[Quantity] = None,
    awareness: Optional[Quantity] = None,
    head_restraint: Optional[bool] = None,
    set: Optional[Mapping[str, Quantity]] = None,
    solver: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    cfc: Filters = None,
    pulse: Optional[str] = None,
    shard: Optional[str] = None,
    resamples: int = 1000,
    out: Optional[PathLike] = None,
    from_dir: Optional[PathLike] = None,
    progress: bool = False,
) -> "Any":
    """Sensitivity of the injury outputs to parameters, as ``whiplash sensitivity``.

    ``method="local"`` (the command's default, and this function's when ``vary`` is not
    given): the exact derivatives of every criterion and peak with respect to ``params``
    (paths of ``params()``; every differentiable parameter when None) at the scenario given
    by the scenario keywords. Returns ``sensitivity.csv`` as a pandas DataFrame (``output``,
    ``parameter``, ``value``, ``parameter_value``, ``derivative``, ``normalised``,
    ``differentiable``, ``unit``, ``parameter_unit``, ``note``); ``out`` also gets the CSV
    and the tornado charts.

    ``method="global"`` (``--global``, the default when ``vary`` is given): first-order and
    total Sobol indices with bootstrap 95 % intervals over parameters uniform on ranges,
    ``vary={"backset": "2cm:12cm"}``, from N·(d + 2) runs for N ``samples`` (a power of two)
    and d parameters. Returns ``sobol.csv`` as a pandas DataFrame, or None for a ``shard``
    (``"K/N"``), whose table is merged with ``whiplash sweep merge`` and analysed with
    ``from_dir``. The design's ``sweep.csv``, ``sweep.json``, ``sobol.csv`` and charts go to
    ``out`` (a temporary directory when None).
    """
    if method is None:
        method = "global" if vary else "local"
    try:
        mode = _SENSITIVITY_METHODS[method]
    except KeyError:
        known = ", ".join(sorted(_SENSITIVITY_METHODS))
        raise ValueError(f"method: unknown sensitivity method `{method}` (expected {known})") from None
    return mode(
        vary, samples, model, pulse, solver, rtol, atol, cfc, shard, resamples, out,
        from_dir, progress, params=params, delta_v=delta_v, pulse_duration=pulse_duration,
        backset=backset, awareness=awareness, head_restraint=head_restraint, set=set,
    )
