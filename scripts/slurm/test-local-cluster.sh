#!/usr/bin/env bash
# Runs campaigns as job arrays on a real, single-node Slurm cluster started just for this test,
# and checks the results against single-process runs of the same specs.
#
#   scripts/slurm/test-local-cluster.sh        (as root; Debian/Ubuntu with apt)
#
# 1. installs slurmctld, slurmd, slurm-client and munge if they are missing;
# 2. writes a munge key and a slurm.conf for one node bound to 127.0.0.1 in a scratch
#    directory, starts munged, slurmctld and slurmd from it and waits until the node is idle;
# 3. submits campaigns/smoke.toml as a 4-task array (scripts/slurm/submit.sh), checks every
#    task's end state and exit code, `reentry status`, and with DuckDB that the union of the
#    shards equals a single-process run of the spec row for row;
# 4. submits campaigns/slurm-test.toml as a 4-task array, cancels one task after it has
#    written some of its batches, checks that the campaign is reported incomplete (exit 4)
#    with only that shard's cases missing, resubmits that index alone, and checks that it
#    recomputed only the missing cases, left the other parts untouched, and that the union
#    now equals the single-process run row for row;
# 5. stops the daemons by their pids and removes the scratch directory (KEEP=1 keeps it).
#
# Nothing listens beyond loopback except slurmctld's port (Slurm 22.05 binds it on 0.0.0.0;
# all traffic stays on 127.0.0.1). Ends with "N passed, M failed"; exit 1 on any failure.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$repo"
t_start=$SECONDS

passed=0
failed=0
ok() {
    echo "ok    $*"
    passed=$((passed + 1))
}
not_ok() {
    echo "FAIL  $*"
    failed=$((failed + 1))
}
# check DESCRIPTION COMMAND...: runs COMMAND, counts the result.
check() {
    local what=$1
    shift
    if "$@"; then ok "$what"; else not_ok "$what"; fi
}
die() {
    echo "FAIL  $*"
    failed=$((failed + 1))
    echo "$passed passed, $failed failed"
    exit 1
}
say() { echo "== $*"; }

[ "$(id -u)" = 0 ] || {
    echo "test-local-cluster.sh: must run as root (it starts munged and the Slurm daemons)" >&2
    exit 1
}

# ---- packages, binary, Python -----------------------------------------------------------------
need_install=
for c in munged mungekey slurmctld slurmd sbatch; do
    command -v "$c" >/dev/null 2>&1 || need_install=1
done
if [ -n "$need_install" ]; then
    say "installing slurmctld slurmd slurm-client munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi
# The cargo profile to build and use (scripts/test.sh sets `ci`, the one its tests built).
profile=${REENTRY_CARGO_PROFILE:-release}
BIN=$repo/target/$profile/reentry
if command -v cargo >/dev/null 2>&1; then
    say "cargo build --profile $profile"
    cargo build --profile "$profile" --locked --quiet
fi
[ -x "$BIN" ] || die "$BIN is missing (cargo build --profile $profile)"
export REENTRY=$BIN
PY=${REENTRY_PYTHON:-$(scripts/python-env.sh)}

# ---- scratch directory, cleanup -------------------------------------------------------------
S=$(mktemp -d /tmp/reentry-slurm-test.XXXXXX)
chmod 755 "$S"
pids=()       # daemons, in start order
jobs_started= # whether to scancel on exit
cleanup() {
    local rc=$?
    set +e
    if [ -n "$jobs_started" ] && [ -n "${SLURM_CONF:-}" ]; then
        scancel --quiet --user=root 2>/dev/null
        for _ in $(seq 100); do
            [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.1
        done
    fi
    # Each job step's slurmstepd keeps a socket in the spool directory until it exits.
    for _ in $(seq 100); do
        [ -z "$(find "$S/slurm/spool" -type s 2>/dev/null)" ] && break
        sleep 0.1
    done
    # Stop the daemons in reverse order, by pid.
    local i pid
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        pid=${pids[i]}
        kill -TERM "$pid" 2>/dev/null || continue
        for _ in $(seq 100); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL "$pid" 2>/dev/null
        wait "$pid" 2>/dev/null
    done
    if [ "${KEEP:-}" = 1 ]; then
        echo "scratch directory kept: $S"
    else
        rm -rf "$S"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---- references: single-process runs -------------------------------------------------------
say "single-process reference runs"
"$BIN" run campaigns/smoke.toml --output "$S/single-smoke" --quiet >/dev/null
"$BIN" run campaigns/slurm-test.toml --output "$S/single-slurm-test" --quiet >/dev/null

# ---- munge and Slurm -------------------------------------------------------------------------
say "starting munged, slurmctld, slurmd in $S"
free_port() {
    "$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
mkdir -p "$S/munge" "$S/munge-private" "$S/slurm/state" "$S/slurm/spool" "$S/slurm/log"
chown munge:munge "$S/munge" "$S/munge-private"
chmod 755 "$S/munge"
chmod 700 "$S/munge-private"
setpriv --reuid=munge --regid=munge --init-groups \
    mungekey --create --keyfile "$S/munge-private/munge.key"
setpriv --reuid=munge --regid=munge --init-groups \
    munged --foreground --socket="$S/munge/munge.socket" \
    --key-file="$S/munge-private/munge.key" --pid-file="$S/munge/munged.pid" \
    --seed-file="$S/munge-private/munged.seed" --log-file="$S/munge-private/munged.log" \
    2>"$S/munge/munged.err" &
pids+=($!)

ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
cpus=$(nproc)
mem_mb=$(awk '/^MemTotal:/ { print int($2 / 1024) }' /proc/meminfo)
export SLURM_CONF=$S/slurm/slurm.conf
cat >"$SLURM_CONF" <<CONF
# Single-node test cluster of scripts/slurm/test-local-cluster.sh (scratch: $S)
ClusterName=reentrytest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$S/munge/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$S/slurm/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
DefMemPerCPU=1000
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$S/slurm/state
SlurmdSpoolDir=$S/slurm/spool
SlurmctldPidFile=$S/slurm/slurmctld.pid
SlurmdPidFile=$S/slurm/slurmd.pid
SlurmctldLogFile=$S/slurm/log/slurmctld.log
SlurmdLogFile=$S/slurm/log/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

for _ in $(seq 100); do
    [ -S "$S/munge/munge.socket" ] && break
    sleep 0.05
done
[ -S "$S/munge/munge.socket" ] || die "munged did not start: $(cat "$S/munge/munged.err")"
slurmctld -D -c -i >"$S/slurm/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost >"$S/slurm/log/slurmd.out" 2>&1 &
pids+=($!)
node_state=
for _ in $(seq 300); do
    node_state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
    [ "$node_state" = idle ] && break
    sleep 0.1
done
if [ "$node_state" = idle ]; then
    ok "single-node cluster up: node localhost idle, $cpus CPUs, ports $ctld_port/$slurmd_port on 127.0.0.1"
else
    tail -n 20 "$S/slurm/log/slurmctld.log" "$S/slurm/log/slurmd.log" 2>/dev/null
    die "node not idle after 30 s (state '${node_state}')"
fi
jobs_started=1

# ---- helpers ---------------------------------------------------------------------------------
# wait_jobs ID...: until none of the jobs is pending, running or completing (timeout 180 s).
wait_jobs() {
    local ids
    ids=$(IFS=,; echo "$*")
    for _ in $(seq 1800); do
        [ -z "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ] && return 0
        sleep 0.1
    done
    echo "jobs $ids still queued after 180 s:" >&2
    squeue >&2
    return 1
}
# jobcomp_line SELECTOR: the job-completion record of a job ("JobId=7 " or
# "ArrayJobId=5 ArrayTaskId=2 "); waits up to 10 s for slurmctld to write it.
jobcomp_line() {
    for _ in $(seq 100); do
        if [ -f "$S/slurm/jobcomp.txt" ] && grep -q -- "$1" "$S/slurm/jobcomp.txt"; then
            grep -- "$1" "$S/slurm/jobcomp.txt" | tail -n 1
            return 0
        fi
        sleep 0.1
    done
    return 1
}
# end_state SELECTOR: "STATE EXITCODE" of a finished job, e.g. "COMPLETED 0:0".
end_state() {
    local line
    line=$(jobcomp_line "$1") || {
        echo "NONE -"
        return 0
    }
    echo "$(sed -E 's/.* JobState=([A-Z_]+).*/\1/' <<<"$line") $(sed -E 's/.* ExitCode=([0-9:]+).*/\1/' <<<"$line")"
}
# expect_state SELECTOR EXPECTED DESCRIPTION (EXPECTED is a glob: "CANCELLED *")
expect_state() {
    local got
    got=$(end_state "$1")
    # shellcheck disable=SC2053
    if [[ $got == $2 ]]; then ok "$3: $got"; else not_ok "$3: expected $2, got $got"; fi
}
# status_exit DIR [ARGS]: reentry status's exit code.
status_exit() {
    local rc=0
    "$BIN" status "$@" >/dev/null 2>&1 || rc=$?
    echo "$rc"
}
# same_rows OUT REF: DuckDB: OUT's cases (and trajectories) union equals REF's, row for row.
same_rows() {
    "$PY" - "$1" "$2" <<'PY'
import glob, os, sys
import duckdb
out, ref = sys.argv[1], sys.argv[2]
con = duckdb.connect()
good = True
for table in ("cases", "trajectories"):
    a_files = sorted(os.path.basename(p) for p in glob.glob(f"{out}/{table}/*.parquet"))
    b_files = sorted(os.path.basename(p) for p in glob.glob(f"{ref}/{table}/*.parquet"))
    if not b_files and not a_files:
        continue
    if a_files != b_files:
        print(f"  {table}: part files differ: {len(a_files)} vs {len(b_files)} "
              f"(only in shards: {sorted(set(a_files) - set(b_files))[:5]}, "
              f"only in single run: {sorted(set(b_files) - set(a_files))[:5]})")
        good = False
        continue
    con.execute(f"CREATE OR REPLACE VIEW a AS SELECT * FROM read_parquet('{out}/{table}/*.parquet')")
    con.execute(f"CREATE OR REPLACE VIEW b AS SELECT * FROM read_parquet('{ref}/{table}/*.parquet')")
    na = con.execute("SELECT count(*) FROM a").fetchone()[0]
    nb = con.execute("SELECT count(*) FROM b").fetchone()[0]
    a_not_b = con.execute("SELECT count(*) FROM (SELECT * FROM a EXCEPT ALL SELECT * FROM b)").fetchone()[0]
    b_not_a = con.execute("SELECT count(*) FROM (SELECT * FROM b EXCEPT ALL SELECT * FROM a)").fetchone()[0]
    extra = ""
    if table == "cases":
        ids = con.execute("SELECT count(DISTINCT case_id), min(case_id), max(case_id) FROM a").fetchone()
        extra = f", {ids[0]} distinct case ids {ids[1]}..{ids[2]}"
        if ids[0] != nb or ids[1] != 0 or ids[2] != nb - 1:
            good = False
    print(f"  {table}: {na} rows from the shards, {nb} in the single-process run; "
          f"{a_not_b} only in the shards, {b_not_a} only in the single run{extra}")
    if na != nb or a_not_b or b_not_a or nb == 0:
        good = False
sys.exit(0 if good else 1)
PY
}
# rows OUT: rows of OUT's cases parts.
rows() {
    "$PY" -c "import duckdb; print(duckdb.connect().execute(\"SELECT count(*) FROM read_parquet('$1/cases/*.parquet')\").fetchone()[0])"
}

# ---- 1. the smoke campaign as a 4-task array ------------------------------------------------
say "1. campaigns/smoke.toml as a 4-task array"
out1=$S/array-smoke
read -r job1 status1 < <(scripts/slurm/submit.sh campaigns/smoke.toml "$out1" --tasks 4 -- --cpus-per-task=1 --partition=debug)
[ -n "${status1:-}" ] || die "submission failed"
t0=$SECONDS
check "array job $job1 and status job $status1 ran to the end" wait_jobs "$job1" "$status1"
echo "   (array and status job took $((SECONDS - t0)) s)"
for i in 0 1 2 3; do
    expect_state "ArrayJobId=$job1 ArrayTaskId=$i " "COMPLETED 0:0" "task ${job1}_$i"
    check "task $i wrote its log" test -s "$out1/logs/task-${job1}_$i.log"
done
expect_state "^JobId=$status1 " "COMPLETED 0:0" "status job $status1 (afterany) found the campaign complete"
echo "   reentry status $out1:"
"$BIN" status "$out1" | sed 's/^/   | /' || true
check "reentry status: exit 0 (complete, no failed case)" test "$(status_exit "$out1")" = 0
check "union of the 4 shards = single-process run, row for row (DuckDB)" same_rows "$out1" "$S/single-smoke"

# ---- 2. kill one task mid-way, resubmit only that index --------------------------------------
say "2. campaigns/slurm-test.toml as a 4-task array; task 1 killed mid-way, then resubmitted"
K=1
out2=$S/array-kill
total2=$(rows "$S/single-slurm-test")
read -r job2 status2 < <(scripts/slurm/submit.sh campaigns/slurm-test.toml "$out2" --tasks 4 -- --cpus-per-task=1)
[ -n "${status2:-}" ] || die "submission failed"
journal=$out2/manifests/shard-$(printf %04d $K)-of-0004.jsonl
# Shard K owns 6 of the 24 batches; its journal is a header plus one line per batch.
killed=
for _ in $(seq 1200); do
    if [ -f "$journal" ] && [ "$(wc -l <"$journal")" -ge 2 ]; then
        scancel "${job2}_$K"
        killed=$(($(wc -l <"$journal") - 1))
        break
    fi
    sleep 0.05
done
[ -n "$killed" ] || die "task $K wrote no batch within 60 s"
check "array job $job2 (task $K cancelled) and status job $status2 ran to the end" wait_jobs "$job2" "$status2"
expect_state "ArrayJobId=$job2 ArrayTaskId=$K " "CANCELLED *" "task ${job2}_$K cancelled after $killed batch(es)"
for i in 0 1 2 3; do
    [ $i = $K ] && continue
    expect_state "ArrayJobId=$job2 ArrayTaskId=$i " "COMPLETED 0:0" "task ${job2}_$i"
done
expect_state "^JobId=$status2 " "FAILED 4:0" "status job $status2 reported the campaign incomplete (exit 4)"
echo "   reentry status $out2:"
"$BIN" status "$out2" | sed 's/^/   | /' || true
check "reentry status: exit 4 (incomplete)" test "$(status_exit "$out2")" = 4
"$BIN" status "$out2" --json >"$S/status-killed.json" || true
check "only shard $K/4 is incomplete, and only its batches are missing" "$PY" - "$S/status-killed.json" "$K" <<'PY'
import json, sys
st, k = json.load(open(sys.argv[1])), int(sys.argv[2])
split = [s for s in st["splits"] if s["shards"] == 4][0]
bad = [s["index"] for s in split["shard"] if s["batches_done"] != s["batches_total"]]
missing = st["missing_batches"]
print(f"  incomplete shards {bad}; missing batches {missing}")
sys.exit(0 if bad == [k] and missing and all(b % 4 == k for b in missing) and st["verdict"] == "incomplete" else 1)
PY
# Cases verified (a part the kill left unjournalled is on disk but not trusted: it is redone).
before=$("$PY" -c "import json, sys; print(json.load(sys.stdin)['cases_done'])" < "$S/status-killed.json")
(cd "$out2/cases" && sha256sum -- *.parquet) >"$S/parts-before.sha256"
echo "   $before of $total2 cases verified before the resubmission ($(rows "$out2") rows on disk)"

# --wait: submit.sh returns when the status job has ended, with its exit code.
rc=0
ids=$(scripts/slurm/submit.sh campaigns/slurm-test.toml "$out2" --tasks 4 --only $K --wait -- --cpus-per-task=1) || rc=$?
read -r job3 status3 <<<"$ids"
[ -n "${status3:-}" ] || die "resubmission failed"
check "submit.sh --wait: exit code 0 of the status job (got $rc)" test "$rc" = 0
check "resubmitted task ${job3}_$K and status job $status3 ran to the end" wait_jobs "$job3" "$status3"
expect_state "ArrayJobId=$job3 ArrayTaskId=$K " "COMPLETED 0:0" "resubmitted task ${job3}_$K"
expect_state "^JobId=$status3 " "COMPLETED 0:0" "status job $status3 found the campaign complete"
line=$(grep -E "^shard +$K/4:" "$out2/logs/task-${job3}_$K.log" || true)
echo "   task log: $line"
check "the resubmitted task computed exactly the $((total2 - before)) missing cases" \
    grep -qE "^shard +$K/4: [0-9]+ cases \($((total2 - before)) computed now, [1-9][0-9]* already done\)" \
    "$out2/logs/task-${job3}_$K.log"
check "every part on disk before the resubmission is unchanged (a redone one byte for byte)" \
    bash -c "cd '$out2/cases' && sha256sum --quiet -c '$S/parts-before.sha256'"
echo "   reentry status $out2:"
"$BIN" status "$out2" | sed 's/^/   | /' || true
check "reentry status: exit 0 (complete)" test "$(status_exit "$out2")" = 0
check "union after the resubmission = single-process run, row for row (DuckDB)" same_rows "$out2" "$S/single-slurm-test"

echo "   took $((SECONDS - t_start)) s"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
