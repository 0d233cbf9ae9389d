#!/usr/bin/env bash
# Creates (or updates) the Python virtual environment used by the interop checks in
# tests/python/, with duckdb, pandas and pyarrow from PyPI (and jplephem + de421 for the
# lunar ephemeris check, tests/python/de421_moon.py), and prints the path of its
# python interpreter on stdout (everything else goes to stderr), so that callers can do
#
#     PY="$(scripts/python-env.sh)" && "$PY" tests/python/check_cases.py DIR EXPECTED_JSON
#
# Environment:
#   REENTRY_VENV         where the venv lives (default: <repo>/.venv)
#   REENTRY_BASE_PYTHON  interpreter used to create it (default: python3)
#
# Idempotent: when the venv already imports all the packages, nothing is installed.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${REENTRY_VENV:-$repo/.venv}"
base_python="${REENTRY_BASE_PYTHON:-python3}"
py="$venv/bin/python"

have_packages() {
    [ -x "$py" ] && "$py" -c 'import duckdb, pandas, pyarrow, jplephem, de421' >/dev/null 2>&1
}

if ! have_packages; then
    if [ ! -x "$py" ]; then
        echo "python-env: creating venv at $venv" >&2
        "$base_python" -m venv "$venv" >&2
    fi
    echo "python-env: installing duckdb, pandas, pyarrow, jplephem, de421 into $venv" >&2
    "$py" -m pip install --quiet --disable-pip-version-check --upgrade \
        'duckdb>=1.1' 'pandas>=2.2' 'pyarrow>=16' 'jplephem>=2.21' 'de421>=2008.1' >&2
    if ! have_packages; then
        echo "python-env: duckdb/pandas/pyarrow/jplephem/de421 still do not import from $py" >&2
        exit 1
    fi
fi

echo "$py"
