#!/usr/bin/env bash
# The Python package's CI step (called by .ci/run after `cargo test --workspace`): a fresh
# virtual environment from the registries, the wheel built by maturin and installed into it
# (not an editable install: the tests import what a user would), and the pytest suite, with
# every comparison required (RIDEHEIGHT_PY_STRICT=1: the CLI binary that `cargo test
# --workspace` built, slycot for python-control's SLICOT path).
#
# The wheel is built with cargo's `test` profile (opt-level 2), so that the library crates
# compiled by `cargo test --workspace` are reused and only PyO3 and this crate are compiled.
set -euo pipefail
cd "$(dirname "$0")/../../.."
python=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q maturin numpy scipy pytest hypothesis control slycot
"$tmp/venv/bin/maturin" build -q --profile test --manifest-path crates/python/Cargo.toml \
  --interpreter "$py" --out "$tmp/wheels"
"$py" -m pip install -q --no-deps "$tmp"/wheels/rideheight-*.whl
cli=${CARGO_TARGET_DIR:-target}/debug/rideheight
RIDEHEIGHT_PY_STRICT=1 RIDEHEIGHT_CLI="$PWD/$cli" "$py" -m pytest -q -p no:cacheprovider crates/python/tests
