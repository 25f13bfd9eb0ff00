#!/usr/bin/env bash
# The replay page in a real headless browser: installs Debian's chromium if missing, a venv with
# pytest at .venv-ci, builds the release binary, and runs tests/browser/test_replay.py.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
fi
if [ ! -x .venv-ci/bin/pytest ]; then
    python3 -m venv .venv-ci
    .venv-ci/bin/pip install --quiet pytest
fi
if [ -z "${UNDERTOW_BIN:-}" ]; then
    cargo build --release --locked --bin undertow
    export UNDERTOW_BIN="$PWD/target/release/undertow"
fi
.venv-ci/bin/pytest -q -s tests/browser/test_replay.py
