"""`whiplash.sweep` against `whiplash sweep`'s sweep.csv, and the GIL released meanwhile."""

from __future__ import annotations

import sys
import threading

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
    # Another Python thread finishes a fixed amount of pure-Python work while a sweep is in
    # flight, told by the order of events, not by how long anything takes.
    #
    # With a switch interval far longer than the test could take, the main thread never hands
    # the GIL over unasked: between `go.set()` and each look at `finished` it gives the GIL up
    # only if something releases it, and the only thing in that stretch that can is the
    # extension's call (no I/O, no lock waited on; not `whiplash.sweep`, whose frame numpy
    # builds with the GIL released for its copies). The worker needs the GIL for every line it
    # runs, so if the sweep held it throughout, the worker would not have run a single line by
    # the look, however many sweeps are tried, and the test fails. (With the default 5 ms
    # interval it would pass: the waiting worker asks for the GIL and gets it between two calls,
    # as it does around a C call that holds the GIL.) If the sweep releases it, the worker takes
    # it and, nobody asking for it back, keeps it until its work is done and `finished` set: the
    # main thread, coming back from the sweep, waits for it, so the look sees the work finished.
    # The one way the worker can miss a sweep, not being scheduled while the GIL is free, is up
    # to the operating system; each further sweep is another chance, up to `attempts` of them,
    # none ordinarily needed. Nothing is timed: the interval is no limit on anything measured.
    # What this tells is that the call lets other threads run, not for how much of it: a binding
    # that released the GIL only to set the sweep up (microseconds) and kept it for the runs
    # would most likely fail too, the worker not waking in time, but not surely.
    go, finished = threading.Event(), threading.Event()

    def work():
        go.wait()
        sum(k * k for k in range(100_000))
        finished.set()

    # whiplash.sweep's call of the extension: its request as one JSON object
    request = whiplash._request(vary={"delta_v": "10km/h:30km/h:5km/h"}, model=whiplash.DEFAULT_MODEL)
    attempts, tried, seen = 20, 0, False
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e4)
    try:
        worker = threading.Thread(target=work)
        worker.start()
        go.set()
        while not seen and tried < attempts:
            names, columns = whiplash._whiplash.sweep_rows(request)
            tried += 1
            seen = finished.is_set()
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert seen, f"no other thread ran during {tried} sweeps"
    assert columns[names.index("status")] == ["ok"] * 5
