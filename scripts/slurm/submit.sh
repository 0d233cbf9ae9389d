#!/usr/bin/env bash
# Submits a campaign as a Slurm job array (scripts/slurm/campaign.sbatch, one task per shard)
# plus a finishing job that runs `reentry status` once every task has ended, however it ended.
#
#   scripts/slurm/submit.sh SPEC OUTPUT_DIR [--tasks N] [--only LIST] [--afterok] [--wait]
#                           [-- SBATCH_ARGS...]
#
#   --tasks N     shards, i.e. array tasks 0..N-1 (default 4)
#   --only LIST   resubmit only these shard indices of an N-task campaign (Slurm array syntax:
#                 3 or 1,5 or 2-4); each recomputes the batches of its shard not on disk
#   --afterok     run the status job only if every task succeeded (default: afterany, so
#                 that the status job reports what a failed or killed task left missing)
#   --wait        wait for the status job and exit with its code (0 complete, 3 complete with
#                 failed cases, 4 incomplete)
#   SBATCH_ARGS   more sbatch options for the array, e.g. --partition=compute --time=4:00:00
#                 --cpus-per-task=8; --partition=, --account=, --qos=, --reservation= and
#                 --clusters= (in that form) are passed to the status job too
#
# Prints "ARRAY_JOB_ID STATUS_JOB_ID" on stdout. Logs: OUTPUT_DIR/logs/task-<job>_<index>.log
# and OUTPUT_DIR/logs/status-<job>.log. The binary is $REENTRY, else `reentry` on PATH, else
# this checkout's target/release/reentry; it must be on storage every node sees.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"

die() {
    echo "submit.sh: $*" >&2
    exit 2
}

[ $# -ge 2 ] || die "usage: submit.sh SPEC OUTPUT_DIR [--tasks N] [--only LIST] [--afterok] [--wait] [-- SBATCH_ARGS...]"
spec=$1
out=$2
shift 2
tasks=4
only=
after=afterany
wait=
while [ $# -gt 0 ]; do
    case $1 in
    --tasks) tasks=${2:?--tasks needs a number}; shift 2 ;;
    --only) only=${2:?--only needs a list of indices}; shift 2 ;;
    --afterok) after=afterok; shift ;;
    --wait) wait=1; shift ;;
    --) shift; break ;;
    *) die "unknown option $1" ;;
    esac
done
[[ $tasks =~ ^[1-9][0-9]*$ ]] || die "--tasks $tasks: expected a positive integer"
[ -f "$spec" ] || die "$spec: no such spec file"

if [ -n "${REENTRY:-}" ]; then
    bin=$REENTRY
elif command -v reentry >/dev/null 2>&1; then
    bin=$(command -v reentry)
else
    bin=$repo/target/release/reentry
fi
[ -x "$bin" ] || die "$bin is not executable (build with cargo build --release, or set REENTRY)"
bin=$(realpath "$bin")
spec=$(realpath "$spec")
out=$(realpath -m "$out")
# Refuse a bad spec here rather than in every task.
"$bin" validate "$spec" >/dev/null || die "$spec does not validate"
mkdir -p "$out/logs"

export_vars="ALL,REENTRY=$bin"
if [ -n "$only" ]; then
    array=$only
    export_vars+=",REENTRY_SHARDS=$tasks"
else
    array=0-$((tasks - 1))
fi

array_job=$(sbatch --parsable --array="$array" --job-name=reentry \
    --output="$out/logs/task-%A_%a.log" --export="$export_vars" "$@" \
    "$here/campaign.sbatch" "$spec" "$out")
array_job=${array_job%%;*}

# Site options that the status job needs as well.
site_opts=()
for a in "$@"; do
    case $a in
    --partition=* | --account=* | --qos=* | --reservation=* | --clusters=*) site_opts+=("$a") ;;
    esac
done
dep_opts=(--dependency="$after:$array_job")
[ "$after" = afterok ] && dep_opts+=(--kill-on-invalid-dep=yes)
status_opts=(--parsable "${dep_opts[@]}" "${site_opts[@]}" --job-name=reentry-status --ntasks=1
    --cpus-per-task=1 --mem=500M --time=00:10:00 --output="$out/logs/status-%j.log")
[ -n "$wait" ] && status_opts+=(--wait)
# The status job's exit code is reentry status's: 0, 3 or 4.
set +e
status_job=$(sbatch "${status_opts[@]}" \
    --wrap="exec '$bin' status '$out' --shards $tasks")
rc=$?
set -e
status_job=${status_job%%;*}
echo "submit.sh: array job $array_job (tasks $array of $tasks shards), status job $status_job ($after); logs in $out/logs" >&2
echo "$array_job $status_job"
exit $rc
