#!/usr/bin/env bash
# The whole test suite, from a fresh clone. Installs what it needs itself:
#   - the Rust tests, in release mode (the physics tests fly thousands of trajectories);
#   - a Python venv with duckdb, pandas, pyarrow, jplephem and de421 (scripts/python-env.sh) for
#     the interop, report and ephemeris checks;
#   - a real single-node Slurm (Debian packages, needs root) for the job-array test.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== build (release)"
cargo build --release --locked

echo "== cargo test (release)"
cargo test --release --locked

echo "== Python venv (duckdb, pandas, pyarrow)"
REENTRY_PYTHON="$(scripts/python-env.sh)"
export REENTRY_PYTHON

echo "== interop: DuckDB and pandas read a campaign"
cargo test --release --locked --test suite -- --ignored --nocapture interop::

echo "== report vs DuckDB, figures decoded"
cargo test --release --locked --test suite -- --ignored --nocapture plot_report::

echo "== lunar ephemeris: the analytic Moon against JPL DE421 over 2026"
cargo test --release --locked --test suite -- --ignored --nocapture ephemeris::

echo "== Slurm: campaigns as job arrays on a real single-node cluster (root)"
scripts/slurm/test-local-cluster.sh
