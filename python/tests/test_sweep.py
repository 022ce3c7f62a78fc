"""`whiplash.sweep` against `whiplash sweep`'s sweep.csv, and the GIL released meanwhile."""

from __future__ import annotations

import threading
import time

import numpy as np
import pandas as pd

import whiplash


def read_sweep_csv(path):
    return whiplash._read_csv(path)


def assert_same_table(frame, expected):
    assert list(frame.columns) == list(expected.columns)
    assert len(frame) == len(expected)
    for name in expected.columns:
        ours, theirs = frame[name], expected[name]
        if name in ("status", "error"):
            text = lambda column: ["" if pd.isna(v) else v for v in column]  # noqa: E731
            assert text(ours) == text(theirs), name
        elif theirs.dtype.kind == "f" or ours.dtype.kind == "f":
            a = ours.to_numpy(dtype=np.float64)
            b = theirs.to_numpy(dtype=np.float64)
            same = (a.view(np.int64) == b.view(np.int64)) | (np.isnan(a) & np.isnan(b))
            assert same.all(), name
        else:
            assert list(ours) == list(theirs), name


def test_sweep_equals_the_command_lines_csv(cli, tmp_path):
    vary = {"delta_v": "10km/h:30km/h:10km/h", "backset": ["2cm", 0.08], "head_restraint": "on,off"}
    frame = whiplash.sweep(vary)
    out = tmp_path / "study"
    cli(
        "sweep", "--vary", "delta_v=10km/h:30km/h:10km/h", "--vary", "backset=2cm,8cm",
        "--vary", "head_restraint=on,off", "--out", str(out),
    )
    assert_same_table(frame, read_sweep_csv(out / "sweep.csv"))
    assert frame["run"].tolist() == list(range(12))
    assert (frame["status"] == "ok").all()
    assert frame["nic_max [m^2/s^2]"].dtype == np.float64


def test_failed_runs_are_error_rows_as_in_the_csv(cli, tmp_path):
    # a negative backset fails its run; the sweep goes on
    frame = whiplash.sweep({"backset": ["-2cm", "4cm"]}, solver="tr-bdf2", cfc=["all=180"])
    out = tmp_path / "study"
    cli("sweep", "--vary", "backset=-2cm,4cm", "--solver", "tr-bdf2", "--cfc", "all=180", "--out", str(out))
    assert_same_table(frame, read_sweep_csv(out / "sweep.csv"))
    assert frame["status"].tolist() == ["error", "ok"]
    assert "head would start inside" in frame["error"][0]


def test_threads_do_not_change_the_numbers():
    vary = {"awareness": [1.0, 1.1, 1.2]}
    assert_same_table(whiplash.sweep(vary, threads=1), whiplash.sweep(vary))


def test_set_changes_the_base_model(cli, tmp_path):
    frame = whiplash.sweep({"awareness": "1.0,1.2"}, set={"links.thoracic.mass": "8 kg"})
    one = whiplash.simulate(awareness=1.2, set={"links.thoracic.mass": "8 kg"})
    assert frame["nic_max [m^2/s^2]"][1] == one.summary["criteria"]["nic_max"]


def test_the_gil_is_released_during_a_sweep():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    time.sleep(0.01)
    before = len(ticks)
    started = time.perf_counter()
    whiplash.sweep({"delta_v": "10km/h:30km/h:0.5km/h", "backset": "2cm,4cm,8cm"})
    finished = time.perf_counter()
    done.set()
    thread.join()
    during = [t for t in ticks[before:] if started < t < finished]
    # a thread that could not run while the sweep held the GIL would tick once at most
    assert finished - started > 0.05, "the sweep was too short to tell"
    assert len(during) >= 10, (len(during), finished - started)
