#!/usr/bin/env bash
# Side-by-side benchmark of the planar reference case (shared/reference/README.md) in AMAT,
# in scipy's solve_ivp (RK45 rtol 1e-6, DOP853 rtol 1e-10) and in reentry: time per
# trajectory, ratio to reentry, heat load, peak load and peak heat rate of each, as a text
# table and as Markdown between marker lines (for docs/performance.md). A benchmark, not a
# test: scripts/test.sh does not run it. See docs/performance.md.
#
#   scripts/bench-peers.sh   # about 10 s once built and installed; the first run adds ~1 min of pip
#
# It builds target/release/reentry, creates the venv .venv-peers (scripts/peers/requirements.txt
# from PyPI; nothing else is downloaded: the atmosphere is a table made from `fluids`), and
# leaves its raw results in target/peers/ (results.jsonl, machine.json, table.md).
#
# Environment:
#   REENTRY_PEERS_VENV   venv location (default: <repo>/.venv-peers)
#   REENTRY_BASE_PYTHON  interpreter that creates it (default: python3)
#   SCIPY_REPEATS (20), AMAT_REPEATS (5), AMAT_FAST_REPEATS (20), REENTRY_REPEATS (2000):
#                        timed runs per row (medians; one untimed warm-up run before each)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
venv="${REENTRY_PEERS_VENV:-$repo/.venv-peers}"
base_python="${REENTRY_BASE_PYTHON:-python3}"
py="$venv/bin/python"
reqs="scripts/peers/requirements.txt"
out="target/peers"
scipy_repeats="${SCIPY_REPEATS:-20}"
amat_repeats="${AMAT_REPEATS:-5}"
amat_fast_repeats="${AMAT_FAST_REPEATS:-20}"
reentry_repeats="${REENTRY_REPEATS:-2000}"

start=$SECONDS
echo "== build (release)" >&2
cargo build --release --locked >&2

echo "== venv $venv" >&2
stamp="$venv/.bench-peers-requirements"
if [ ! -x "$py" ] || ! cmp -s "$reqs" "$stamp"; then
    [ -x "$py" ] || "$base_python" -m venv "$venv" >&2
    "$py" -m pip install --quiet --disable-pip-version-check -r "$reqs" >&2
    cp "$reqs" "$stamp"
fi

mkdir -p "$out"
table="$out/us1976-100m.txt"
results="$out/results.jsonl"
: > "$results"
"$py" scripts/peers/make_table.py "$table" >&2

# Benchmark commands run without OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE (set on some machines
# for old OpenBLAS builds; they slow a current numpy), and only they do.
bench() { env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE PYTHONPATH=scripts/peers "$py" "$@"; }

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
if awk -v n="$(nproc)" '{ exit !($1 >= n / 2) }' /proc/loadavg; then
    echo "bench-peers: warning: load average $load_before on $(nproc) cores: other work is running, timings will be inflated" >&2
fi
echo "== reentry (load average $load_before)" >&2
bench scripts/peers/reentry_case.py target/release/reentry 3e-7 "$reentry_repeats" baseline >> "$results"   # the default rtol
bench scripts/peers/reentry_case.py target/release/reentry 1e-10 "$reentry_repeats" >> "$results"
echo "== scipy solve_ivp" >&2
bench scripts/peers/scipy_case.py "$table" RK45 1e-6 "$scipy_repeats" >> "$results"
bench scripts/peers/scipy_case.py "$table" DOP853 1e-10 "$scipy_repeats" >> "$results"
echo "== AMAT" >&2
bench scripts/peers/amat_case.py "$table" 1e-6 0.1 340 "$amat_fast_repeats" >> "$results"
bench scripts/peers/amat_case.py "$table" 1e-10 0.001 340 "$amat_repeats" >> "$results"
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"

bench scripts/peers/machine.py "$load_before" "$load_after" "$(rustc --version)" > "$out/machine.json"
bench scripts/peers/report.py "$results" "$out/machine.json" | tee "$out/table.txt"
sed -n '/bench-peers table: begin/,/bench-peers table: end/p' "$out/table.txt" > "$out/table.md"
echo "bench-peers: $((SECONDS - start)) s; results in $out/" >&2
