#!/usr/bin/env bash
# Side-by-side CST segmenter vs the PyPI package ruptures (Pelt, linear cost) on the same
# 2000-point, 3-changepoint piecewise-linear signal, in one run: changepoints and speed ratio.
#
#   scripts/cst_vs_ruptures.sh [extra options of scripts/cst_vs_ruptures.py, e.g. --seed 2]
#
# Environment: RUPTURES_VENV (default target/ruptures-venv) where the venv with ruptures and
# numpy lives (created if missing); CORE (default 0) the CPU both runs are pinned to;
# CARGO_TARGET_DIR as usual.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
venv=${RUPTURES_VENV:-$root/target/ruptures-venv}
core=${CORE:-0}
work=$(mktemp -d "${TMPDIR:-/tmp}/cst-ruptures.XXXXXX")
trap 'rm -rf "$work"' EXIT

if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -c 'import ruptures, numpy' 2>/dev/null || "$venv/bin/pip" install --quiet ruptures numpy

pin=()
if command -v taskset >/dev/null; then pin=(taskset -c "$core"); fi

echo "== building the CST example (release)"
(cd "$root" && cargo build --quiet --release -p skillbus-cst --example cst_segment_signal)
bin=${CARGO_TARGET_DIR:-$root/target}/release/examples/cst_segment_signal

"${pin[@]}" "$venv/bin/python" "$root/scripts/cst_vs_ruptures.py" --cst "$bin" --data "$work/signal.csv" "$@"
