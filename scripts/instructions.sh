#!/usr/bin/env bash
# Instructions per case, the load-independent cost measure (docs/performance.md): for each
# case, callgrind counts `reentry case … --repeat 4` and `--repeat 2`, and half the difference
# is one case: the process's start-up, and the one-time work of a run that repeats (its
# warm-up flight), cancel.
#
#   scripts/instructions.sh [BINARY...]   (default target/release/reentry; needs valgrind)
#
# With several binaries (e.g. builds of two commits) it prints one column per binary, all
# measured in the same run; "–" where a binary does not take the case's flags.
#
# The cases start from 20° N on a 37° heading, a general geometry: a due-east entry from the
# equator takes libm's tiny-argument paths and hides a third of the trigonometry. The last
# row is that due-east paper case, for comparison with older figures.
set -euo pipefail
bins=("$@")
[ ${#bins[@]} -gt 0 ] || bins=(target/release/reentry)
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind is not installed" >&2; exit 1; }
for b in "${bins[@]}"; do
  [ -x "$b" ] || { echo "instructions.sh: no binary $b (cargo build --release)" >&2; exit 1; }
done
general="--latitude-deg 20 --longitude-deg 0 --heading-deg 37"
capsule="--vehicle truncated-sphere --gamma-deg -6.13"
declare -a names=(
  "unguided, alpha -3.52"
  "predictor-corrector, 3000 km"
  "predictor-corrector, 8000 km (skip)"
  "apollo, 3000 km"
  "terminal-point, 3000 km (reference built)"
  "unguided, alpha -3.52, due east from 0,0"
)
declare -a args=(
  "$capsule --alpha-deg -3.52 $general"
  "$capsule --alpha-deg -20 --guidance predictor-corrector --target-downrange-km 3000 $general"
  "$capsule --alpha-deg -20 --guidance predictor-corrector --target-downrange-km 8000 $general"
  "$capsule --alpha-deg -20 --guidance apollo --target-downrange-km 3000 $general"
  "$capsule --alpha-deg -20 --guidance terminal-point --target-downrange-km 3000 $general"
  "$capsule --alpha-deg -3.52"
)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() { # binary, repeat, args... -> instructions, or nothing when the binary refuses them
  local bin=$1 repeat=$2
  shift 2
  if valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$bin" case "$@" \
    --repeat "$repeat" >/dev/null 2>"$tmp/err"; then
    sed -n 's/^summary: //p' "$tmp/out"
  fi
}
printf '%-44s' "case"
for b in "${bins[@]}"; do printf ' %16s' "$(basename "$(dirname "$(dirname "$b")")")"; done
printf '\n'
for i in "${!names[@]}"; do
  printf '%-44s' "${names[$i]}"
  for b in "${bins[@]}"; do
    # shellcheck disable=SC2086
    two=$(count "$b" 2 ${args[$i]})
    # shellcheck disable=SC2086
    four=$(count "$b" 4 ${args[$i]})
    if [ -n "$two" ] && [ -n "$four" ]; then
      printf ' %16s' "$(( (four - two) / 2 ))"
    else
      printf ' %16s' "–"
    fi
  done
  printf '\n'
done
