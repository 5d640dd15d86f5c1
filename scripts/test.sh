#!/usr/bin/env bash
# All the tests: the Rust core's own (closed forms, invariants) and the Python suite.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test -p wiperrs-core --release
python -m pytest
