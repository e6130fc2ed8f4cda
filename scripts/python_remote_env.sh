#!/usr/bin/env bash
# Steps per second, side by side in one run: a Python Gymnasium client of the Rust Pinball over
# the bus (`skillbus.gym.RemoteEnv` against `skillbus sim pinball`, two processes on loopback),
# and the PyPI package pynball-rl stepping the same table in process.
#
#   scripts/python_remote_env.sh [STEPS]       (default 20000)
# Needs the .venv of scripts/test.sh (the skillbus package) and makes target/pynball-venv.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
steps=${1:-20000}
venv=$root/target/pynball-venv
work=$(mktemp -d "${TMPDIR:-/tmp}/python-remote-env.XXXXXX")
ns="bench-$$"
trap 'kill "${sim:-0}" 2>/dev/null || true; rm -rf "$work"' EXIT
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c 'import pynball_rl' 2>/dev/null || "$venv/bin/pip" install --quiet pynball-rl
(cd "$root" && cargo build --quiet --release --bin skillbus)
"$root/target/release/skillbus" --namespace "$ns" sim pinball --config simple --max-steps 1000 \
  >"$work/sim.log" 2>&1 &
sim=$!
echo "== skillbus.gym.RemoteEnv against skillbus sim pinball: $steps steps"
"$root/.venv/bin/python" "$root/python/bench/remote_env.py" --namespace "$ns" --steps "$steps"
echo "== pynball-rl in process: $steps steps"
"$venv/bin/python" "$root/scripts/pynball_compare.py" \
  --config "$root/sim/data/pinball/pinball_simple_single.cfg" --steps "$steps" --workdir "$work"
