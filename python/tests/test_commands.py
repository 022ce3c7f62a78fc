"""`compare`, `sensitivity` and `fit` against their commands."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

import whiplash


def test_compare_equals_the_command_lines_json(cli, tmp_path):
    twin = tmp_path / "twin"
    cli("simulate", "--iso-mme", "--out", str(twin))
    ours = whiplash.compare(
        twin, ["head_ang_acc=S1HEAD0000VHAAY0"], delta_v="15 km/h", out=tmp_path / "ours"
    )
    cli(
        "compare", "--reference", str(twin), "--channel", "head_ang_acc=S1HEAD0000VHAAY0",
        "--delta-v", "15km/h", "--out", str(tmp_path / "theirs"),
    )
    theirs = json.loads((tmp_path / "theirs" / "compare.json").read_text())
    assert ours == theirs
    assert (tmp_path / "ours" / "compare.json").read_text() == (tmp_path / "theirs" / "compare.json").read_text()
    assert 0 <= ours["channels"]["head_ang_acc"]["overall"] <= 1


def test_sensitivity_equals_the_command_lines_sobol_csv(cli, tmp_path):
    ours = whiplash.sensitivity(
        {"backset": "2cm:12cm", "awareness": "1.0:1.2"}, samples=8, resamples=50, out=tmp_path / "ours"
    )
    cli(
        "sensitivity", "--global", "--vary", "backset=2cm:12cm", "--vary", "awareness=1.0:1.2",
        "--samples", "8", "--resamples", "50", "--out", str(tmp_path / "theirs"),
    )
    theirs = whiplash._read_csv(tmp_path / "theirs" / "sobol.csv")
    pd.testing.assert_frame_equal(ours, theirs)
    assert (tmp_path / "ours" / "sobol.csv").read_bytes() == (tmp_path / "theirs" / "sobol.csv").read_bytes()
    # without out, into a temporary directory; the same indices
    pd.testing.assert_frame_equal(
        whiplash.sensitivity({"backset": "2cm:12cm", "awareness": "1.0:1.2"}, samples=8, resamples=50), ours
    )


def test_local_sensitivity_equals_the_command_lines_csv(cli, tmp_path):
    params = ["head_restraint.backset", "pulse.half_sine.delta_v"]
    ours = whiplash.sensitivity(params=params, delta_v="20 km/h", out=tmp_path / "ours")
    cli(
        "sensitivity", "--param", params[0], "--param", params[1], "--delta-v", "20km/h",
        "--out", str(tmp_path / "theirs"),
    )
    theirs_csv = tmp_path / "theirs" / "sensitivity.csv"
    assert (tmp_path / "ours" / "sensitivity.csv").read_bytes() == theirs_csv.read_bytes()
    pd.testing.assert_frame_equal(ours, whiplash._read_csv(theirs_csv))
    assert set(ours["parameter"]) == set(params)
    nic = ours[(ours["output"] == "nic_max") & (ours["parameter"] == params[1])]
    assert len(nic) == 1 and nic["derivative"].iloc[0] > 0
    assert sorted(p.name for p in (tmp_path / "ours").glob("tornado_*.svg")) == sorted(
        p.name for p in (tmp_path / "theirs").glob("tornado_*.svg")
    )


def test_fit_equals_the_command_lines_json(cli, tmp_path):
    twin = tmp_path / "twin"
    cli("simulate", "--set", "pivots.oc.spring.flexion=52 N*m/rad", "--out", str(twin))
    free = ["pivots.oc.spring.flexion=20:100 N*m/rad"]
    ours = whiplash.fit(twin / "channels.csv", ["phi_oc"], free, max_iterations=10)
    cli(
        "fit", "--reference", str(twin / "channels.csv"), "--channel", "phi_oc",
        "--free", free[0], "--max-iterations", "10", "--out", str(tmp_path / "theirs"),
    )
    theirs = json.loads((tmp_path / "theirs" / "fit.json").read_text())
    assert ours == theirs
    assert abs(ours["parameters"]["pivots.oc.spring.flexion"] - 52) < 1e-3
    assert ours["converged"] is True
    assert ours["stop_reason"] in ("gradient_tolerance", "step_tolerance", "objective_tolerance")


def test_the_sweep_of_a_sensitivity_study_is_a_sweep(tmp_path):
    whiplash.sensitivity({"backset": "2cm:12cm"}, samples=4, resamples=10, out=tmp_path)
    table = pd.read_csv(tmp_path / "sweep.csv")
    assert len(table) == 4 * (1 + 2)
    assert np.isfinite(table["nic_max [m^2/s^2]"]).all()
