#!/usr/bin/env bash
# The whole test suite, from a fresh clone of the repository alone: unit, property, golden,
# tidy and cross-process system tests.
set -euo pipefail
cd "$(dirname "$0")/.."
# The Python examples' tests run the venv's interpreter (set up once, then reused).
if ! .venv/bin/python -c 'import zenoh, cbor2, mcap' 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/pip install --quiet --disable-pip-version-check -r examples/python/requirements.txt
fi
export SKILLBUS_PYTHON="$PWD/.venv/bin/python"
cargo test --workspace --locked "$@"
