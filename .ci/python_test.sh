#!/usr/bin/env bash
# The Python package: a virtual environment of its own (.venv-ci), maturin, pytest and numpy
# from PyPI, the package built from crates/undertow-py through maturin's PEP 517 backend and
# installed, then its tests. Called by .ci/run; runs on its own as well.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
echo "== python: $($PYTHON --version)"
if [[ ! -x .venv-ci/bin/python ]]; then
    $PYTHON -m venv .venv-ci
fi
# The backend runs `maturin` by name: the environment's bin/ comes first.
export PATH="$PWD/.venv-ci/bin:$PATH"
VPY=.venv-ci/bin/python
$VPY -m pip install --quiet --upgrade pip
$VPY -m pip install --quiet "maturin>=1.9,<2" pytest numpy pandas
# Ray for examples/python/ray_sweep.py when it installs here (not every Python has a wheel).
$VPY -m pip install --quiet ray || echo "ray did not install: its test will be skipped"
# The CLI the tests compare against (the test profile is what `cargo test` already built).
cargo build --profile test --locked --bin undertow
# A release build of the extension; the build shares target/ with the workspace.
CARGO_TARGET_DIR="$PWD/target" $VPY -m pip install --quiet --no-build-isolation ./crates/undertow-py
$VPY -m pytest -q crates/undertow-py/tests
