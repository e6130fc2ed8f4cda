#!/usr/bin/env bash
# The whole test suite, from a fresh clone (with ../shared beside it): unit, property, golden,
# tidy and cross-process system tests.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --locked "$@"
