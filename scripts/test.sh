#!/usr/bin/env bash
# The whole test suite, from a fresh clone: builds in release (the physics tests fly thousands
# of trajectories) and runs every test. Needs only cargo; later stages install their own tools.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== build (release)"
cargo build --release --locked

echo "== cargo test (release)"
cargo test --release --locked
