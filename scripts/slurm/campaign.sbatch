#!/usr/bin/env bash
# One reentry campaign as a Slurm job array: task I of an N-task array runs shard I/N of the
# campaign into a shared output directory. Every task writes its own batches and journal, so
# the tasks need no coordination; their union is the single-machine run, file for file.
#
#     sbatch --array=0-15 scripts/slurm/campaign.sbatch campaigns/smoke.toml /shared/out/smoke
#
# or, with a log directory and a finishing `reentry status` job, scripts/slurm/submit.sh.
#
# Arguments: SPEC (the campaign TOML) and OUTPUT_DIR (on storage every node sees: NFS,
# Lustre, GPFS, CephFS…, not node-local /tmp). Both are resolved against the directory
# sbatch was run from.
#
# Environment (pass with sbatch --export=ALL,NAME=value):
#   REENTRY         the reentry binary (default: `reentry` on PATH, else
#                   $SLURM_SUBMIT_DIR/target/release/reentry)
#   REENTRY_SHARDS  the campaign's shard count N. Leave it unset for a whole array
#                   (--array=0-15): the shard comes from SLURM_ARRAY_TASK_ID/_COUNT/_MIN/_STEP
#                   (`--shard auto`), so 1-based and stepped arrays work too. Set it to
#                   resubmit some tasks only: `--array=3,7 --export=ALL,REENTRY_SHARDS=16`
#                   reruns shards 3/16 and 7/16 (the array index is then the shard index).
#                   A rerun recomputes only the batches of its shard that are not on disk.
#   REENTRY_ARGS    extra flags for `reentry run` (e.g. --quiet)
#
# Exit code: reentry's (0 done; 1 run-time failure; 2 bad input, e.g. OUTPUT_DIR holds another
# campaign; 3 the shard finished but some of its cases ended `failed`). A task killed by
# scancel, a time limit or a node failure leaves its finished batches on disk; resubmit it.
#
# ---- Defaults to adapt to your cluster -----------------------------------------------------
# Task count: one per shard. A shard is a set of whole batches (batch_size cases each, in
# the spec); more tasks than batches leaves tasks idle. Override on the command line.
#SBATCH --array=0-3
#SBATCH --job-name=reentry
# Threads per task = CPUs per task (passed as --threads below). One node, one task each.
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
# Memory: a batch's rows live only until its file is written; a few hundred MB suffice for
# batches of a few thousand cases. Raise it for very large batch_size.
#SBATCH --mem-per-cpu=1G
# Wall-time limit per task: the campaign's cases/s per core (printed by a local run) times
# the shard's cases, with a margin. A task that runs out of time is killed; resubmit it and
# it continues from its last finished batch.
#SBATCH --time=02:00:00
# One log per task (%A: array job id, %a: task index), relative to the submission
# directory; the directory must exist (submit.sh passes OUTPUT_DIR/logs instead).
#SBATCH --output=reentry-%A_%a.log
# Real clusters: uncomment and set what your site requires.
##SBATCH --partition=compute
##SBATCH --account=my-project
##SBATCH --qos=normal
# Let Slurm requeue a task whose node fails (the rerun resumes from the finished batches).
##SBATCH --requeue
# ---------------------------------------------------------------------------------------------
set -euo pipefail

if [ $# -ne 2 ]; then
    echo "usage: sbatch [--array=0-(N-1)] campaign.sbatch SPEC OUTPUT_DIR" >&2
    exit 2
fi
spec=$1
out=$2

if [ -n "${REENTRY:-}" ]; then
    bin=$REENTRY
elif command -v reentry >/dev/null 2>&1; then
    bin=reentry
else
    bin=${SLURM_SUBMIT_DIR:-.}/target/release/reentry
fi

if [ -n "${REENTRY_SHARDS:-}" ]; then
    shard="${SLURM_ARRAY_TASK_ID:?not an array task}/${REENTRY_SHARDS}"
else
    shard=auto
fi

echo "reentry task: job ${SLURM_JOB_ID:-?} (array ${SLURM_ARRAY_JOB_ID:-?} task ${SLURM_ARRAY_TASK_ID:-?}) on $(hostname), shard ${shard}, ${SLURM_CPUS_PER_TASK:-1} CPUs" >&2

# exec: the task's main process is reentry itself, so scancel and time limits signal it
# directly and the task's exit code is reentry's.
# shellcheck disable=SC2086
exec "$bin" run "$spec" --output "$out" --shard "$shard" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" ${REENTRY_ARGS:-}
