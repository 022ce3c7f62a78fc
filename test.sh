#!/usr/bin/env bash
# Every test, Rust and Python, on a fresh machine with a Rust toolchain and Python 3.9+:
# `cargo test --workspace --release`, then the Python package built into a virtual environment (maturin,
# numpy, pandas and pytest from PyPI) and its pytest suite against the release binary.
#
# Usage: ./test.sh [--rust-only | --python-only]. .ci/run calls it, wrapping the cargo part
# in its insta environment (the environment reaches `cargo test` unchanged).
#
# The tests build on the release profile, the one `cargo run --release` (the README's first
# command) and the Python package build too, with one feature set (runtime/Cargo.toml's
# feature pins): each build reuses the dependencies the one before compiled, and the
# optimised simulations make the tests themselves fast.
set -euo pipefail
cd "$(dirname "$0")"
part="${1:-all}"
target="${CARGO_TARGET_DIR:-$PWD/target}"

if [ "$part" != "--python-only" ]; then
  cargo test --workspace --release
fi
[ "$part" = "--rust-only" ] && exit 0

python="${PYTHON:-python3}"
venv="$target/python-venv"
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet maturin numpy pandas pytest
# The package as a user installs it (maturin is its PEP 517 backend), and the binary whose
# output its tests compare with, from the same release build.
CARGO_TARGET_DIR="$target" "$venv/bin/python" -m pip install --quiet --force-reinstall --no-deps ./python
cargo build --release -p whiplash --bin whiplash
# From the repository root, so `import whiplash` is the installed package, not python/whiplash.
WHIPLASH_BIN="$target/release/whiplash" "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests
