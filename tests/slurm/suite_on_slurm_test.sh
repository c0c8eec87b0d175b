#!/usr/bin/env bash
# End-to-end: the scenario suite as a Slurm array job on a real single-node cluster on this machine
# (munged, slurmctld and slurmd on localhost, configured in a temporary folder), compared with a
# local `polygmap suite` of the same seed.
#
#   suite_on_slurm_test.sh POLYGMAP_BINARY SOURCE_DIR
#
# 1. `polygmap suite --emit` 6 kinematic cases; submit scripts/slurm/suite.sbatch as --array=0-5;
# 2. cancel one task while its climb runs; the array ends;
# 3. `--collect` names exactly that case as missing (exit 3), `--unfinished` prints its index;
# 4. resubmit that index; `--collect` then has every case, and its summary and suite.json equal
#    those of `polygmap suite --robot kinematic --n 6 --seed 7` run locally.
# The cluster is stopped whatever happens: an EXIT trap tears it down, and the whole test runs
# under `timeout` (POLYGMAP_SLURM_TEST_LIMIT s, 900 by default: less than the ctest TIMEOUT), which
# sends TERM to the script and everything it started in the foreground, the daemons included,
# so the trap runs before any test runner kills it. Teardown fails the test if any process it
# started (they carry POLYGMAP_SLURM_TEST=<its folder> in their environment) is still alive, and
# kills it: after a timeout these are the job steps (slurmstepd) of tasks that were running when
# slurmd went down with the script.
set -euo pipefail

POLYGMAP=$(realpath "${1:?usage: suite_on_slurm_test.sh POLYGMAP_BINARY SOURCE_DIR}")
SOURCE_DIR=$(realpath "${2:?usage: suite_on_slurm_test.sh POLYGMAP_BINARY SOURCE_DIR}")
if [ -z "${POLYGMAP_SLURM_TEST_TIMED:-}" ]; then
  export POLYGMAP_SLURM_TEST_TIMED=1
  exec timeout --kill-after=60 "${POLYGMAP_SLURM_TEST_LIMIT:-900}" bash "$0" "$@"
fi
N=6
SEED=7

for tool in munged mungekey munge unmunge slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  if ! command -v "$tool" > /dev/null && [ ! -x "/usr/sbin/$tool" ]; then
    echo "FAIL: $tool not found: scripts/install-deps.sh installs munge, slurmctld, slurmd and slurm-client" >&2
    exit 1
  fi
done
export PATH="$PATH:/usr/sbin"

T=$(mktemp -d "${TMPDIR:-/tmp}/polygmap_slurm.XXXXXX")
chmod 755 "$T"  # munged wants its socket's folder reachable by everyone
MARK="POLYGMAP_SLURM_TEST=$T"  # in the environment of every process the cluster runs
pids=()
log() { echo "[$(date +%T)] $*"; }

alive_marked() {  # pids of live processes carrying $MARK (zombies have no environment left)
  local e pid
  for e in $(grep -lzx -- "$MARK" /proc/[0-9]*/environ 2> /dev/null); do
    pid=${e#/proc/}
    echo "${pid%/environ}"
  done
}

cleanup() {
  local rc=$? p left
  set +e
  trap - EXIT INT TERM HUP
  if [ -f "$T/slurm.conf" ] && [ -n "${SLURM_CONF:-}" ]; then
    scancel --quiet --user="$(id -un)" 2> /dev/null
    for _ in $(seq 1 60); do
      [ -z "$(squeue -h 2> /dev/null)" ] && break
      sleep 0.5
    done
    scontrol shutdown > /dev/null 2>&1
  fi
  # The daemons stop in the reverse order of their start, each given 10 s before the next: munged
  # last, as slurmd and slurmctld authenticate their shutdown messages with it.
  for ((k = ${#pids[@]} - 1; k >= 0; k--)); do
    p=${pids[k]}
    [ "$k" -eq 0 ] || [ ! -f "$T/slurm.conf" ] || { for _ in $(seq 1 40); do kill -0 "$p" 2> /dev/null || break; sleep 0.25; done; }
    kill -TERM "$p" 2> /dev/null
  done
  for _ in $(seq 1 40); do
    left=$(alive_marked)
    [ -z "$left" ] && break
    sleep 0.25
  done
  left=$(alive_marked)
  if [ -n "$left" ]; then
    echo "FAIL: still running after teardown (killed now):" >&2
    for p in $left; do
      echo "  $p $(tr '\0' ' ' < "/proc/$p/cmdline" 2> /dev/null)" >&2
      kill -KILL "$p" 2> /dev/null
    done
    rc=1
  fi
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null; done
  if [ "$rc" -ne 0 ]; then
    echo "--- logs ($T) ---" >&2
    for f in "$T"/log/*.log "$T"/munged.log "$T"/slurm-*.out "$T"/suite/cases/*/log.txt; do
      [ -f "$f" ] && { echo "== $f" >&2; tail -n 15 "$f" >&2; }
    done
  fi
  rm -rf "$T"
  [ "$rc" -eq 0 ] && log "PASS" || log "FAIL (exit $rc)"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 129' HUP
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
wait_for() {  # wait_for SECONDS WHAT COMMAND...: until COMMAND succeeds
  local secs=$1 what=$2
  shift 2
  local end=$((SECONDS + secs))
  until "$@"; do
    [ "$SECONDS" -lt "$end" ] || fail "timed out after ${secs} s waiting for $what"
    sleep 0.25
  done
}
free_port() {  # a port on 127.0.0.1 nobody listens on, not in $*
  local p
  for p in $(shuf -i 20000-60000 -n 200); do
    [[ " $* " == *" $p "* ]] && continue
    if ! (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null; then
      echo "$p"
      return 0
    fi
  done
  return 1
}

# --- munge: a key of our own and a socket in $T --------------------------------------------------
mkdir -m 700 "$T/munge"
mkdir -m 755 "$T/run" "$T/state" "$T/spool" "$T/log"
mungekey --create --keyfile="$T/munge/munge.key" > /dev/null
SOCK="$T/run/munge.socket"
env "$MARK" munged --foreground --key-file="$T/munge/munge.key" --socket="$SOCK" --pid-file="$T/run/munged.pid" \
  --log-file="$T/munged.log" --seed-file="$T/munge/munged.seed" > "$T/munged.out" 2>&1 &
pids+=($!)
munge_works() { munge -n -S "$SOCK" 2> /dev/null | unmunge -S "$SOCK" > /dev/null 2>&1; }
wait_for 20 "munged" munge_works
log "munged up (pid ${pids[0]})"

# --- slurm.conf: this machine as the one node, its hardware as slurmd sees it ------------------
CTLD_PORT=$(free_port) || fail "no free port"
SLURMD_PORT=$(free_port "$CTLD_PORT") || fail "no free port"
hw=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]*//')
user=$(id -un)
cat > "$T/slurm.conf" << EOF
ClusterName=polygmaptest
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost $hw State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$T/slurm.conf"
env "$MARK" slurmctld -D -f "$SLURM_CONF" > "$T/log/slurmctld.out" 2>&1 &
pids+=($!)
env "$MARK" slurmd -D -N localhost -f "$SLURM_CONF" > "$T/log/slurmd.out" 2>&1 &
pids+=($!)
node_idle() { [ "$(sinfo -h -N -o '%T' 2> /dev/null)" = "idle" ]; }
wait_for 60 "the node to be idle" node_idle
log "slurm up: slurmctld :$CTLD_PORT, slurmd :$SLURMD_PORT, node $hw"

# --- emit, submit, cancel one task mid-run ------------------------------------------------------
SUITE="$T/suite"
"$POLYGMAP" suite --emit "$SUITE" --n "$N" --seed "$SEED" --robot kinematic > "$T/emit.out" || fail "emit: $(cat "$T/emit.out")"
submit() {  # submit ARRAY: the job id
  env "$MARK" POLYGMAP="$POLYGMAP" sbatch --parsable --array="$1" --output="$T/slurm-%A_%4a.out" \
    "$SOURCE_DIR/scripts/slurm/suite.sbatch" "$SUITE"
}
job_done() { [ -z "$(squeue -h -j "$1" 2> /dev/null)" ]; }
JOB=$(submit "0-$((N - 1))")
log "submitted array job $JOB (0-$((N - 1)))"

victim=""
pick_victim() {  # a task that has run its climb for >= 1 s and has no result yet
  local k id
  for k in $(squeue -h -j "$JOB" -r -t R -o '%K' 2> /dev/null); do
    printf -v id '%04d' "$k"
    if [ -f "$SUITE/cases/$id/log.txt" ] && [ ! -f "$SUITE/cases/$id/run/run.json" ] &&
      [ $(($(date +%s) - $(stat -c %Y "$SUITE/cases/$id/log.txt"))) -ge 1 ]; then
      victim=$k
      return 0
    fi
  done
  return 1
}
wait_for 120 "a running task" pick_victim
printf -v victim_id '%04d' "$victim"
scancel "${JOB}_${victim}"
log "cancelled task $victim mid-run"
wait_for 600 "array job $JOB to end" job_done "$JOB"
[ ! -e "$SUITE/cases/$victim_id/run/run.json" ] || fail "case $victim finished before it was cancelled: pick an earlier moment"

# --- collect: exactly the cancelled case is missing ---------------------------------------------
rc=0
"$POLYGMAP" suite --collect "$SUITE" > "$T/collect1.out" 2>&1 || rc=$?
cat "$T/collect1.out"
[ "$rc" -eq 3 ] || fail "collect with a missing case: exit $rc, expected 3"
grep -q "^MISSING case $victim seed " "$T/collect1.out" || fail "collect does not name case $victim as missing"
[ "$(grep -c '^MISSING\|^BROKEN' "$T/collect1.out")" -eq 1 ] || fail "collect names other cases as unfinished"
grep -q "^unfinished: 1 of $N cases have no result: $victim\$" "$T/collect1.out" || fail "no unfinished line for case $victim"
unfinished=$("$POLYGMAP" suite --collect "$SUITE" --unfinished)
[ "$unfinished" = "$victim" ] || fail "--unfinished printed '$unfinished', expected '$victim'"

# --- resubmit the missing case, collect everything ----------------------------------------------
JOB2=$(submit "$unfinished")
log "resubmitted $unfinished as job $JOB2"
wait_for 300 "job $JOB2 to end" job_done "$JOB2"
rc_cluster=0
"$POLYGMAP" suite --collect "$SUITE" > "$T/collect2.out" 2>&1 || rc_cluster=$?
cat "$T/collect2.out"
[ "$rc_cluster" -eq 0 ] || [ "$rc_cluster" -eq 1 ] || fail "collect after the resubmission: exit $rc_cluster"
[ -z "$("$POLYGMAP" suite --collect "$SUITE" --unfinished)" ] || fail "cases still unfinished after the resubmission"

# --- the same suite locally: the same summary and suite.json ------------------------------------
LOCAL="$T/local"
rc_local=0
"$POLYGMAP" suite --robot kinematic --n "$N" --seed "$SEED" --jobs 2 --out "$LOCAL" > "$T/local.out" 2> "$T/local.err" || rc_local=$?
[ "$rc_local" -eq "$rc_cluster" ] || fail "local suite exit $rc_local, the cluster's collect $rc_cluster"
sed -e "s#$SUITE#DIR#g" "$T/collect2.out" > "$T/cluster.norm"
sed -e "s#$LOCAL#DIR#g" "$T/local.out" > "$T/local.norm"
diff "$T/local.norm" "$T/cluster.norm" || fail "the cluster's summary differs from the local suite's"
sed -e "s#$SUITE#DIR#g" "$SUITE/suite.json" > "$T/cluster.json"
sed -e "s#$LOCAL#DIR#g" "$LOCAL/suite.json" > "$T/local.json"
cmp -s "$T/local.json" "$T/cluster.json" || fail "the cluster's suite.json differs from the local suite's"
grep -q '"succeeded"' "$T/local.json" || fail "suite.json has no statistics"
log "cluster and local suite agree: $(head -n 1 "$T/local.norm")"
