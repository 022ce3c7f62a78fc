"""`whiplash.simulate` against `whiplash simulate`: the same numbers to the last bit."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import whiplash

# (keyword arguments of simulate, the same scenario as command-line flags)
CASES = [
    ({}, []),
    ({"delta_v": "15 km/h"}, ["--delta-v", "15km/h"]),
    ({"delta_v": 25 / 3.6, "pulse_duration": "80 ms"}, ["--delta-v", f"{25 / 3.6!r}m/s", "--pulse-duration", "80ms"]),
    ({"backset": "4 cm", "awareness": 1.2}, ["--backset", "4cm", "--awareness", "1.2"]),
    ({"head_restraint": False}, ["--no-head-restraint"]),
    (
        {"set": {"pivots.oc.spring.flexion": "52 N*m/rad"}, "solver": "esdirk34"},
        ["--set", "pivots.oc.spring.flexion=52 N*m/rad", "--solver", "esdirk34"],
    ),
    ({"set": ["links.thoracic.mass=8kg"], "rtol": 1e-7}, ["--set", "links.thoracic.mass=8kg", "--rtol", "1e-7"]),
    ({"cfc": {"all": 60}}, ["--cfc", "all=60"]),
    ({"model": "five-segment"}, ["--model", "five-segment"]),
]


def same_bits(a, b, where="summary"):
    """Equal JSON values, floats to the last bit (0.0 and -0.0 differ)."""
    if isinstance(a, float) or isinstance(b, float):
        assert isinstance(a, (int, float)) and isinstance(b, (int, float)), where
        assert float(a).hex() == float(b).hex() or (math.isnan(a) and math.isnan(b)), (where, a, b)
    elif isinstance(a, dict):
        assert sorted(a) == sorted(b), where
        for key in a:
            same_bits(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same_bits(x, y, f"{where}[{i}]")
    else:
        assert a == b, (where, a, b)


def without_wall_time(summary):
    summary = dict(summary)
    summary["solver"] = {k: v for k, v in summary["solver"].items() if k != "wall_ms"}
    return summary


@pytest.mark.parametrize("kwargs,flags", CASES, ids=[" ".join(f) or "default" for _, f in CASES])
def test_summary_equals_the_command_lines(kwargs, flags, cli_summary):
    kwargs = dict(kwargs)
    model = kwargs.pop("model", whiplash.DEFAULT_MODEL)
    run = whiplash.simulate(model, **kwargs)
    expected, channels_csv = cli_summary(*flags)
    same_bits(without_wall_time(run.summary), without_wall_time(expected))
    # every peak, named, to the last bit (covered above, stated here as the issue asks)
    for name, peak in expected["channels"].items():
        for key in ("max", "t_max", "min", "t_min"):
            assert float(run.summary["channels"][name][key]).hex() == float(peak[key]).hex()
    # and every sample of channels.csv
    table = whiplash._read_csv(channels_csv)
    assert np.array_equal(run.t.view(np.int64), table["t [s]"].to_numpy(dtype=np.float64).view(np.int64))
    for name, values in run.channels.items():
        column = table[f"{name} [{run.units[name]}]"].to_numpy(dtype=np.float64)
        assert np.array_equal(values.view(np.int64), column.view(np.int64)), name


def test_arrays_are_float64_on_one_grid():
    run = whiplash.simulate()
    assert run.t.dtype == np.float64 and run.t.ndim == 1
    assert run.t[0] == 0.0 and np.all(np.diff(run.t) > 0)
    assert len(run.channels) == len(run.summary["channels"])
    for name, values in run.channels.items():
        assert values.dtype == np.float64, name
        assert values.shape == run.t.shape, name
    assert run.units["t"] == "s"
    assert run.units["moment_c7_t1"] == "N*m"
    assert {k: v for k, v in run.units.items() if k != "t"} == run.summary["units"]
    assert not run.interpreted


def test_to_pandas_has_t_and_every_channel():
    run = whiplash.simulate()
    frame = run.to_pandas()
    assert list(frame.columns) == ["t", *run.channels]
    assert len(frame) == len(run.t)
    assert np.array_equal(frame["moment_oc"].to_numpy(), run.channels["moment_oc"])
    assert frame.attrs["units"]["moment_oc"] == "N*m"


def test_a_yaml_file_runs_through_the_interpreter_with_the_command_lines_numbers(repo, tmp_path, cli_summary):
    model = tmp_path / "my-neck.yaml"
    model.write_text((repo / "model-spec/models/four-segment.yaml").read_text())
    run = whiplash.simulate(model, delta_v="10 km/h")
    assert run.interpreted
    expected, _ = cli_summary("--model", str(model), "--delta-v", "10km/h")
    same_bits(without_wall_time(run.summary), without_wall_time(expected))


def test_a_measured_pulse_drives_the_run(tmp_path, cli_summary):
    pulse = tmp_path / "pulse.csv"
    t = np.arange(0, 0.1001, 1e-4)
    acc = 20 / 3.6 * np.pi / (2 * 0.1) * np.sin(np.pi * t / 0.1)
    pulse.write_text("time [s],sled [m/s**2]\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, acc)))
    run = whiplash.simulate(pulse=f"{pulse}:sled")
    expected, _ = cli_summary("--pulse", f"{pulse}:sled")
    same_bits(without_wall_time(run.summary), without_wall_time(expected))


def test_models_and_params_are_the_command_lines(cli):
    assert whiplash.models()[0] == "four-segment"
    listed_models = [line.split(":")[0] for line in cli("models").stdout.splitlines()]
    assert sorted(whiplash.models()) == sorted(listed_models)
    assert "four-segment-nbdl" in listed_models
    listed = cli("params").stdout.splitlines()
    params = whiplash.params()
    assert [p for p, _, _ in params] == [line.split()[0] for line in listed]
    for (path, value, unit), line in zip(params, listed):
        assert float(line.split()[1]) == value, path
        assert line.split()[-1] == unit, path


def test_check_gives_the_summary(repo, cli):
    path = repo / "model-spec/models/four-segment.yaml"
    assert cli("check", str(path)).stdout.strip() == f"ok: {whiplash.check(path)}"


def test_a_model_without_a_head_gives_its_channels_and_peaks(repo, cli_summary):
    # two links on the seat, no bodies, no head restraint: a test rig, not a neck
    model = repo / "tests/models/two-link-chain.yaml"
    run = whiplash.simulate(model)
    assert run.interpreted
    assert run.summary["criteria"] == {} and run.summary["thresholds"] == []
    assert run.summary["criteria_omitted"] == (
        "model `two-link-chain` has no head (no head restraint and no body named `head`): "
        "no neck criteria or head kinematic measures"
    )
    assert "nic_max=None" in repr(run)
    # every channel's peak is its largest sample, as the command line's summary.json says
    for name, peak in run.summary["channels"].items():
        assert run.channels[name].max() == peak["max"], name
    expected, _ = cli_summary("--model", str(model))
    same_bits(without_wall_time(run.summary), without_wall_time(expected))
