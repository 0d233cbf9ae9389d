#!/usr/bin/env bash
# The whole test suite, from a fresh clone. Installs what it needs itself:
#   - the Rust tests, optimised (the physics tests fly thousands of trajectories), in the `ci`
#     profile: the release optimisations without the single codegen unit and the debug
#     symbols, which buy run time and profiling only (Cargo.toml);
#   - a Python venv with duckdb, pandas, pyarrow, jplephem and de421 (scripts/python-env.sh) for
#     the interop, report and ephemeris checks;
#   - the Python package (python/), built by maturin and tested by pytest
#     (scripts/python-test.sh, maturin and pytest from PyPI);
#   - a real single-node Slurm (Debian packages, needs root) for the job-array test.
set -euo pipefail
cd "$(dirname "$0")/.."

# One build serves every stage below, the Slurm test included.
export REENTRY_CARGO_PROFILE=ci

echo "== cargo test (profile ci)"
cargo test --profile ci --locked

echo "== Python venv (duckdb, pandas, pyarrow)"
REENTRY_PYTHON="$(scripts/python-env.sh)"
export REENTRY_PYTHON

echo "== interop: DuckDB and pandas read a campaign"
cargo test --profile ci --locked --test suite -- --ignored --nocapture interop::

echo "== report vs DuckDB, figures decoded"
cargo test --profile ci --locked --test suite -- --ignored --nocapture plot_report::

echo "== lunar ephemeris: the analytic Moon against JPL DE421 over 2026"
cargo test --profile ci --locked --test suite -- --ignored --nocapture ephemeris::

echo "== Python package: maturin wheel, pytest against the command line"
scripts/python-test.sh

echo "== Slurm: campaigns as job arrays on a real single-node cluster (root)"
scripts/slurm/test-local-cluster.sh
