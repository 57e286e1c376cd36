#!/usr/bin/env bash
# The Slurm path tested for real on this machine (issue 22): installs Debian's slurm-wlm and munge
# if missing, starts a one-node cluster (munged, slurmctld, slurmd with a generated slurm.conf for
# this host, state and logs in a temporary directory), submits a 4-shard x 25-trial campaign with
# its dependent merge job (submit_campaign.sh, campaign.sbatch), waits for it (bounded), and checks
# the merged database against a single-machine run of the same 100 seeds: `sortie stats` in every
# format bit for bit (the campaign's creation time masked), and every row of every table but
# trials.wall_time. Stops the daemons it started. Needs root (it installs packages and runs
# slurmd); takes about 2 x 100 trials of CPU (~7 min on 2 free cores at full length).
# A documented command, not part of CI: see docs/campaigns.md.
# Usage: scripts/slurm/test_one_node.sh [SORTIE_BINARY]   (default build/sortie)
# Environment: SORTIE_TEST_RUN_ARGS (default: the thesis fault mix, full-length trials),
#              SORTIE_TEST_TIMEOUT seconds for the cluster's jobs (default 3600).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
sortie=$(realpath "${1:-$repo/build/sortie}")
[ -x "$sortie" ] || { echo "test_one_node: no sortie binary at $sortie (build it first)" >&2; exit 2; }
run_args=${SORTIE_TEST_RUN_ARGS:-"--faults $repo/missions/faults/thesis_mix.toml"}
timeout_seconds=${SORTIE_TEST_TIMEOUT:-3600}
shards=4
per_shard=25
trials=$((shards * per_shard))
seed=1000
fail() { echo "test_one_node: FAIL: $*" >&2; exit 1; }
log() { echo "test_one_node: $(date -u +%H:%M:%S) $*"; }

missing=()
for package in slurm-wlm munge sqlite3; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  log "installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}" > /dev/null
fi

work=$(mktemp -d /tmp/sortie-slurm.XXXXXX)
chmod 755 "$work"
started=()  # pid files of the daemons this script started
cleanup() {
  local pidfile
  for pidfile in "${started[@]}"; do
    if [ -s "$pidfile" ]; then kill "$(cat "$pidfile")" 2> /dev/null || true; fi
  done
  if [ "${SORTIE_TEST_KEEP:-0}" = 1 ]; then echo "test_one_node: kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT

# munge: the key the package generated; a daemon of our own unless one is running.
if ! munge -n > /dev/null 2>&1; then
  [ -s /etc/munge/munge.key ] || fail "/etc/munge/munge.key is missing (reinstall munge)"
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge
  # munged runs as munge: its pid file goes where munge may write.
  rm -f /run/munge/sortie-test-munged.pid
  runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/sortie-test-munged.pid
  started+=(/run/munge/sortie-test-munged.pid)
  for _ in $(seq 50); do munge -n > /dev/null 2>&1 && break; sleep 0.1; done
  munge -n | unmunge > /dev/null || fail "munged does not answer"
fi

host=$(hostname -s)
cpus=$(nproc)
memory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
mkdir -p "$work/state" "$work/spool" "$work/campaign"
cat > "$work/slurm.conf" <<CONF
ClusterName=sortie-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=sortie Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
log "starting slurmctld and slurmd ($host, $cpus CPUs)"
slurmctld -f "$SLURM_CONF"
started+=("$work/slurmctld.pid")
slurmd -f "$SLURM_CONF"
started+=("$work/slurmd.pid")
state=""
for _ in $(seq 120); do
  state=$(sinfo -h -n "$host" -o %T 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "the node is '$state', not idle, after 60 s: $(tail -5 "$work/slurmd.log" "$work/slurmctld.log")"

log "submitting $shards shards x $per_shard trials and the merge"
ids=$(SORTIE_BIN=$sortie SORTIE_OUT=$work/campaign SORTIE_SHARDS=$shards SORTIE_TRIALS=$trials \
  SORTIE_SEED=$seed SORTIE_RUN_ARGS=$run_args SORTIE_JOBS=1 \
  "$repo/scripts/slurm/submit_campaign.sh" --output="$work/campaign/slurm-%x-%A_%a.out")
read -r array_job merge_job <<< "$ids"
log "array job $array_job, merge job $merge_job"

job_state() { scontrol show job "$1" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' '; }
deadline=$((SECONDS + timeout_seconds))
while :; do
  merge_state=$(job_state "$merge_job")
  case $merge_state in
    *COMPLETED*) break ;;
    *FAILED* | *CANCELLED* | *TIMEOUT* | *NODE_FAIL* | *OUT_OF_MEMORY*)
      cat "$work"/campaign/slurm-*.out >&2 || true
      fail "merge job $merge_state (shards: $(job_state "$array_job"))" ;;
  esac
  if grep -q 'DependencyNeverSatisfied' <(scontrol show job "$merge_job"); then
    cat "$work"/campaign/slurm-*.out >&2 || true
    fail "a shard failed, so the merge never runs (shards: $(job_state "$array_job"))"
  fi
  [ $SECONDS -lt $deadline ] || fail "the campaign did not finish within $timeout_seconds s"
  sleep 5
done
log "merge job completed: $(head -2 "$work/campaign/stats.txt" | tail -1)"

log "the same $trials seeds on this machine, without Slurm"
status=0
# shellcheck disable=SC2086  # run_args is a list of words
"$sortie" run --trials $trials --seed $seed $run_args --jobs "$cpus" --db "$work/single.db" \
  > "$work/single.out" 2>&1 || status=$?
[ "$status" -le 1 ] || fail "single-machine run: exit $status: $(cat "$work/single.out")"

merged=$work/campaign/merged.db
stats() { "$sortie" stats "$1" --format "$2" | sed -E 's/(created[": ]+)[0-9TZ:-]+/\1WHEN/'; }
for format in table json csv; do
  cmp -s <(stats "$work/single.db" $format) <(stats "$merged" $format) ||
    fail "stats --format $format differ: $(diff <(stats "$work/single.db" $format) <(stats "$merged" $format))"
done
rows() {
  local table
  for table in $(sqlite3 "$1" "SELECT name FROM sqlite_schema WHERE type = 'table' ORDER BY name"); do
    echo "== $table"
    case $table in
      campaigns) sqlite3 "$1" "SELECT * FROM campaigns" | cut -d'|' -f1,3- ;;
      trials) sqlite3 "$1" "SELECT * FROM trials ORDER BY 1, 2" | cut -d'|' -f1-9 ;;
      *) sqlite3 "$1" "SELECT * FROM $table" | LC_ALL=C sort ;;
    esac
  done
}
cmp -s <(rows "$work/single.db") <(rows "$merged") ||
  fail "rows differ: $(diff <(rows "$work/single.db") <(rows "$merged") | head -20)"
[ "$(sqlite3 "$merged" "SELECT count(*) FROM trials")" -eq $trials ] || fail "merged: not $trials trials"
log "PASSED: merged campaign of $shards Slurm shards equals the single-machine run of seeds $seed..$((seed + trials - 1))"
sed -n '1,12p' "$work/campaign/stats.txt"
