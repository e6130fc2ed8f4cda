#!/usr/bin/env bash
# The whole test suite, from a fresh clone of the repository alone: unit, property, golden,
# tidy, cross-process system tests, the dashboard in a real browser, and the Python package.
set -euo pipefail
cd "$(dirname "$0")/.."
# The Python examples' tests run the venv's interpreter (set up once, then reused).
if ! .venv/bin/python -c 'import zenoh, cbor2, mcap, gymnasium, pytest, skillbus' 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/pip install --quiet --disable-pip-version-check -r examples/python/requirements.txt
fi
export SKILLBUS_PYTHON="$PWD/.venv/bin/python"
# The dashboard's browser test drives Debian's Chromium with playwright-core (npm registry);
# the several-hosts tests build network namespaces with iproute2 (as root); the security tests
# make certificates with openssl.
missing=""
[ -x /usr/bin/chromium ] || missing="chromium"
command -v ip >/dev/null || missing="$missing iproute2"
command -v openssl >/dev/null || missing="$missing openssl"
if [ -n "$missing" ]; then
    echo "installing $missing for the browser, several-hosts and security tests"
    sudo_=""; [ "$(id -u)" -eq 0 ] || sudo_="sudo"
    DEBIAN_FRONTEND=noninteractive $sudo_ apt-get update -qq
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq $missing >/dev/null
fi
if [ ! -d tests/browser/node_modules/playwright-core ]; then
    npm ci --prefix tests/browser --no-audit --no-fund --silent
fi
cargo test --workspace --locked "$@"
# The Python package's tests, against the binary just built.
SKILLBUS_BIN="${CARGO_TARGET_DIR:-$PWD/target}/debug/skillbus" .venv/bin/python -m pytest -q python/tests
