#!/usr/bin/env bash
# The Python package's CI step (called by .ci/run after `cargo test --workspace`): a fresh
# virtual environment from the registries, the wheel built by maturin and installed into it
# (not an editable install: the tests import what a user would), and the pytest suite, with
# every comparison required (RIDEHEIGHT_PY_STRICT=1: the CLI binary that `cargo test
# --workspace` built, slycot for python-control's SLICOT path); then mypy's stubtest and mypy.
#
# The wheel is built with cargo's dev profile (opt-level 0) without debug information or
# incremental state (set here through the environment, so no other cargo command of the run
# sees it): measured on 2026-12-15 on the project's 2-core machine, it compiles in 59 s of CPU
# where opt-level 1 took 169 s, and the tests then take 17 s instead of 11 s. Nothing that
# `cargo test --workspace` compiled can be reused: `maturin build --profile test` makes a test
# harness, not a library (maturin builds through `cargo rustc`), and the dev profile at the
# test profile's opt-level 2, which shares most third-party artifacts with it, saved only
# about 10 % of opt-level 2's CPU time: the workspace's own crates and PyO3 dominate. The
# whole step: 192 s of wall time, 134 s of CPU, from a cold target directory (load 3-5).
set -euo pipefail
cd "$(dirname "$0")/../../.."
python=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q maturin numpy scipy pytest hypothesis control slycot mypy
CARGO_PROFILE_DEV_OPT_LEVEL=0 CARGO_PROFILE_DEV_DEBUG=0 CARGO_INCREMENTAL=0 \
  "$tmp/venv/bin/maturin" build -q --profile dev --manifest-path crates/python/Cargo.toml \
  --interpreter "$py" --out "$tmp/wheels"
"$py" -m pip install -q --no-deps "$tmp"/wheels/rideheight-*.whl
cli=${RIDEHEIGHT_CLI:-$PWD/${CARGO_TARGET_DIR:-target}/debug/rideheight}
RIDEHEIGHT_PY_STRICT=1 RIDEHEIGHT_CLI="$cli" "$py" -m pytest -q -p no:cacheprovider crates/python/tests
# The stubs against the native module as built (signatures, classes, defaults), then the
# package, the tests and the example against the stubs (mypy --strict, pyproject.toml).
(cd crates/python && "$py" -m mypy.stubtest rideheight._core --allowlist stubtest-allowlist.txt && "$py" -m mypy)
