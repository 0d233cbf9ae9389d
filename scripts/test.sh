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
#
# Usage: scripts/test.sh [--no-slurm]
#   --no-slurm (or REENTRY_SKIP_SLURM=1): every stage but the Slurm one, for a machine without
#   root or apt. The skip is printed, and the run ends with exit 0 only if everything else
#   passed; CI runs the whole suite, Slurm included.
#
# Each stage prints its wall time; the last lines sum them up.
set -euo pipefail
cd "$(dirname "$0")/.."

skip_slurm="${REENTRY_SKIP_SLURM:-0}"
for arg in "$@"; do
    case "$arg" in
        --no-slurm) skip_slurm=1 ;;
        -h | --help)
            sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'
            exit 0
            ;;
        *)
            echo "scripts/test.sh: unknown argument '$arg' (the one option is --no-slurm)" >&2
            exit 2
            ;;
    esac
done

# One build serves every stage below, the Slurm test included.
export REENTRY_CARGO_PROFILE=ci

timings=()
suite_start=$SECONDS
# stage NAME COMMAND...: runs COMMAND under a heading and records its wall time.
stage() {
    local name=$1
    shift
    echo "== $name"
    local t0=$SECONDS
    "$@"
    local dt=$((SECONDS - t0))
    echo "-- $name: ${dt} s"
    timings+=("$(printf '%6d s  %s' "$dt" "$name")")
}

stage "cargo test (profile ci)" cargo test --profile ci --locked

venv() {
    REENTRY_PYTHON="$(scripts/python-env.sh)"
    export REENTRY_PYTHON
}
stage "Python venv (duckdb, pandas, pyarrow)" venv

stage "interop: DuckDB and pandas read a campaign" \
    cargo test --profile ci --locked --test suite -- --ignored --nocapture interop::

stage "report vs DuckDB, figures decoded" \
    cargo test --profile ci --locked --test suite -- --ignored --nocapture plot_report::

stage "lunar ephemeris: the analytic Moon against JPL DE421 over 2026" \
    cargo test --profile ci --locked --test suite -- --ignored --nocapture ephemeris::

stage "docs: every pasted output is the binary's" \
    "$REENTRY_PYTHON" scripts/readme-outputs.py --check --binary "target/ci/reentry"

stage "Python package: maturin wheel, pytest against the command line" scripts/python-test.sh

if [ "$skip_slurm" = 1 ]; then
    echo "== SKIPPED: Slurm job arrays on a real single-node cluster (--no-slurm or"
    echo "   REENTRY_SKIP_SLURM=1). This stage needs root and apt; CI runs it."
    timings+=("$(printf '%8s  %s' "skipped" "Slurm: campaigns as job arrays")")
elif [ "$(id -u)" != 0 ]; then
    echo "== Slurm: campaigns as job arrays on a real single-node cluster" >&2
    echo "scripts/test.sh: the Slurm stage needs root (it installs and starts slurmctld," >&2
    echo "slurmd and munged); every other stage passed. Run it as root, or skip this stage" >&2
    echo "with scripts/test.sh --no-slurm." >&2
    exit 1
else
    stage "Slurm: campaigns as job arrays on a real single-node cluster (root)" \
        scripts/slurm/test-local-cluster.sh
fi

echo "== wall time per stage"
printf '%s\n' "${timings[@]}"
printf '%6d s  total\n' "$((SECONDS - suite_start))"
