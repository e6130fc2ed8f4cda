#!/usr/bin/env bash
# Side-by-side speed of skillbus's Pinball and the PyPI package pynball-rl, single core, on the
# same configuration and the same seeded random action sequence, in one run.
#
#   scripts/pynball_compare.sh [CONFIG]        CONFIG: simple (default), hard, medium, box, empty,
#                                              or a .cfg path
# Environment: STEPS_PY (default 20000) pynball-rl steps; REPEAT (default 250) how many times
# skillbus replays that same sequence (it is ~1000x faster, so it needs more steps to time);
# SEED (default 1); CORE (default 0) the CPU both runs are pinned to; PYNBALL_VENV (default
# target/pynball-venv) where the venv with pynball-rl lives; CARGO_TARGET_DIR as usual.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
config=${1:-simple}
steps_py=${STEPS_PY:-20000}
repeat=${REPEAT:-250}
seed=${SEED:-1}
core=${CORE:-0}
venv=${PYNBALL_VENV:-$root/target/pynball-venv}
work=$(mktemp -d "${TMPDIR:-/tmp}/pynball-compare.XXXXXX")
trap 'rm -rf "$work"' EXIT

case $config in
  simple) cfg=$root/sim/data/pinball/pinball_simple_single.cfg ;;
  hard) cfg=$root/sim/data/pinball/pinball_hard_single.cfg ;;
  medium | box | empty) cfg=$root/sim/data/pinball/pinball_$config.cfg ;;
  *) cfg=$config ;;
esac
[ -f "$cfg" ] || { echo "no such configuration: $config" >&2; exit 2; }

pin=()
if command -v taskset >/dev/null; then pin=(taskset -c "$core"); fi

if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -c 'import pynball_rl' 2>/dev/null || "$venv/bin/pip" install --quiet pynball-rl

echo "== building skillbus (release)"
(cd "$root" && cargo build --quiet --release -p skillbus-sim --example pinball_speed)
bin=${CARGO_TARGET_DIR:-$root/target}/release/examples/pinball_speed

echo "== pynball-rl: $steps_py steps on $cfg (seed $seed, core $core)"
py_out=$("${pin[@]}" "$venv/bin/python" "$root/scripts/pynball_compare.py" \
  --config "$cfg" --steps "$steps_py" --seed "$seed" --workdir "$work")
echo "$py_out"

steps_rs=$((steps_py * repeat))
echo "== skillbus: the same $steps_py actions, replayed $repeat times ($steps_rs steps)"
rs_out=$("${pin[@]}" "$bin" --config "$cfg" --steps "$steps_rs" --seed "$seed" --rules java --actions "$work/actions.txt")
echo "$rs_out"

py=$(echo "$py_out" | sed -n 's/^steps_per_second=//p')
rs=$(echo "$rs_out" | sed -n 's/^steps_per_second=//p')
echo "== result"
echo "pynball-rl: $py steps/s"
echo "skillbus:   $rs steps/s"
awk -v a="$rs" -v b="$py" 'BEGIN { printf "ratio:      %.0fx (goal: >= 300x)\n", a / b }'
