"""Shared fixtures: the repository, the `whiplash` command line the package must agree
with, and running it."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _binary() -> Path:
    # test.sh exports WHIPLASH_BIN (the release binary it built); else the default target
    if "WHIPLASH_BIN" in os.environ:
        return Path(os.environ["WHIPLASH_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "whiplash"


@pytest.fixture(scope="session")
def cli():
    """Run `whiplash ARGS...` and return its completed process (check=True)."""
    binary = _binary()
    if not binary.exists():
        pytest.fail(f"no whiplash binary at {binary}: run `cargo build --release` or set WHIPLASH_BIN")

    def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(binary), *args], check=check, capture_output=True, text=True, cwd=REPO
        )

    return run


@pytest.fixture
def cli_summary(cli, tmp_path):
    """`whiplash simulate ARGS... --out DIR`: summary.json and channels.csv's path."""

    def run(*args: str):
        out = tmp_path / f"run{len(list(tmp_path.iterdir()))}"
        cli("simulate", *args, "--out", str(out))
        return json.loads((out / "summary.json").read_text()), out / "channels.csv"

    return run


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
