#!/usr/bin/env bash
# The Python package's CI step (called by .ci/run after `cargo test --workspace`): a fresh
# virtual environment from the registries, the wheel built by maturin and installed into it
# (not an editable install: the tests import what a user would), and the pytest suite, with
# every comparison required (RIDEHEIGHT_PY_STRICT=1: the CLI binary that `cargo test
# --workspace` built, slycot for python-control's SLICOT path); then mypy's stubtest and mypy.
#
# The wheel is built with cargo's dev profile at opt-level 1 without debug information (set
# here through the environment, so no other cargo command of the run sees it): the quickest
# build whose tests still run in seconds. `maturin build --profile test` is no way to reuse
# what `cargo test --workspace` compiled (maturin builds through `cargo rustc`, where the test
# profile means a test harness, not a library); the dev profile at the test profile's
# opt-level 2 does share most third-party artifacts with it, but measured on 2026-12-15 it
# saved about 10 % of the CPU time: the workspace's own crates and PyO3 dominate. This step
# took 335 s of a 1291 s `.ci/run` in a fresh clone on the project's 2-core machine under a
# load average of 5-7 (venv 30 s with a cold pip cache, pytest 11 s, stubtest and mypy 20 s,
# the rest the build).
set -euo pipefail
cd "$(dirname "$0")/../../.."
python=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q maturin numpy scipy pytest hypothesis control slycot mypy
CARGO_PROFILE_DEV_OPT_LEVEL=1 CARGO_PROFILE_DEV_DEBUG=0 CARGO_INCREMENTAL=0 \
  "$tmp/venv/bin/maturin" build -q --profile dev --manifest-path crates/python/Cargo.toml \
  --interpreter "$py" --out "$tmp/wheels"
"$py" -m pip install -q --no-deps "$tmp"/wheels/rideheight-*.whl
cli=${CARGO_TARGET_DIR:-target}/debug/rideheight
RIDEHEIGHT_PY_STRICT=1 RIDEHEIGHT_CLI="$PWD/$cli" "$py" -m pytest -q -p no:cacheprovider crates/python/tests
# The stubs against the native module as built (signatures, classes, defaults), then the
# package, the tests and the example against the stubs (mypy --strict, pyproject.toml).
(cd crates/python && "$py" -m mypy.stubtest rideheight._core --allowlist stubtest-allowlist.txt && "$py" -m mypy)
