#!/usr/bin/env bash
# The project's test command (README.md, "Test"): the Rust core's unit, integration and property
# tests, then the Python suite against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test
python3 -m pytest -q tests
