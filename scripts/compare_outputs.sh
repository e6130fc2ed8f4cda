#!/usr/bin/env bash
# Runs every experiment, small, with two builds of skillbus and compares every file they write
# (CSVs, PNGs, SVGs) byte for byte: a refactoring must leave every output unchanged.
#   scripts/compare_outputs.sh OLD_BINARY NEW_BINARY [OUT_DIR]
set -u
if [ $# -lt 2 ]; then echo "usage: $0 OLD_BINARY NEW_BINARY [OUT_DIR]" >&2; exit 2; fi
A=$(realpath "$1"); B=$(realpath "$2"); OUT=${3:-$(mktemp -d)}
cd "$(dirname "$0")/.."
rm -rf $OUT; mkdir -p $OUT
run() { local name=$1; shift; for bin in A B; do local b=${!bin}; $b experiment "$@" --out $OUT/$bin/$name > $OUT/$bin-$name.log 2>&1 || echo "FAIL $bin $name"; done; }
run flat pinball-flat --runs 2 --episodes 3 --max-steps 300 --quiet
run chaining pinball-chaining --runs 2 --episodes 4 --prelearn 4 --max-steps 1500 --gestation 1 --quiet
run accuracy abstraction-accuracy --runs 2 --trajectories 2 --rhos 1.0 --orders 1,2 --max-steps 30 --quiet
run confidence abstraction-confidence --runs 3 --trajectories 2 --policies optimal --quiet
run playroom-skill playroom-skill --runs 2 --episodes 3 --max-steps 300 --samples 3 --sample-max-steps 400 --quiet
run playroom playroom --runs 2 --episodes 3 --max-steps 300 --option-max-steps 100 --quiet
run cst pinball-cst --config hard-two --demos tests/fixtures/pinball-demos
run cst-agents pinball-cst-agents --config hard-two --preset second --pairs 2 --runs 2 --episodes 2 --prelearn 2 --max-steps 400 --demos tests/fixtures/pinball-demos --quiet
(cd $OUT/A && find . -type f | sort | xargs sha256sum) > $OUT/A.sha256
(cd $OUT/B && find . -type f | sort | xargs sha256sum) > $OUT/B.sha256
echo "files: $(wc -l < $OUT/A.sha256) vs $(wc -l < $OUT/B.sha256)"
diff $OUT/A.sha256 $OUT/B.sha256 && echo "all identical (checksums: $OUT/A.sha256)"
