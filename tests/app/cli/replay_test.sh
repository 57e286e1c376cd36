#!/usr/bin/env bash
# `sortie replay` on the real binary and database (issue 21): 20 seeded trials — both engines,
# both trackers, with and without faults — each replayed from the database alone, bit for bit
# identical; samples on or off do not change a trial; an edited fault record and an imported mission file edited in the
# database is reported as a mismatch (exit 1); a version-1 database says what it lacks (exit 2).
# Usage: replay_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$1
source_dir=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mission=$source_dir/missions/pick_place.mission
faults=$source_dir/missions/faults/thesis_mix.toml
db=$dir/replay.db

# Four campaigns of five trials: every engine and every tracker with and without faults.
run() {  # run SEED ENGINE CONTROLLER [--faults FILE]
  local seed=$1 engine=$2 controller=$3
  shift 3
  local status=0
  "$sortie" run "$mission" --trials 5 --jobs 2 --seed "$seed" --max-time 120 --db "$db" \
    --engine "$engine" --controller "$controller" "$@" > "$dir/run.out" 2>&1 || status=$?
  [ "$status" -le 1 ] || fail "run $seed $engine $controller: exit $status: $(cat "$dir/run.out")"
}
run 100 interp acceleration --faults "$faults"
run 200 interp mpc
run 300 msm acceleration
run 400 msm mpc --faults "$faults"
[ "$(sqlite3 "$db" "SELECT count(*) FROM trials")" -eq 20 ] || fail "expected 20 trials"
[ "$(sqlite3 "$db" "SELECT count(DISTINCT trial_index || '/' || campaign_id) FROM trial_samples")" \
  -eq 20 ] || fail "every trial has samples"

for campaign in 1 2 3 4; do
  status=0
  "$sortie" replay "$db" --all --campaign "$campaign" > "$dir/replay.out" 2>&1 || status=$?
  cat "$dir/replay.out"
  [ "$status" -eq 0 ] || fail "replay of campaign $campaign: exit $status"
  [ "$(grep -c ': identical (' "$dir/replay.out")" -eq 5 ] ||
    fail "campaign $campaign: not 5 identical replays"
  ! grep -q "mismatch" "$dir/replay.out" || fail "campaign $campaign: unexpected mismatch"
done

# Watched and paced (--monitor on a free loopback port, --realtime): still identical.
"$sortie" replay "$db" 0 --campaign 2 --realtime 1000 --monitor 127.0.0.1:0 > "$dir/watched.out" \
  2>&1 || fail "watched replay: $(cat "$dir/watched.out")"
grep -q "console: http://127.0.0.1:" "$dir/watched.out" || fail "no console: $(cat "$dir/watched.out")"
grep -q ": identical (" "$dir/watched.out" || fail "watched replay: $(cat "$dir/watched.out")"

# Samples off: the same trial, trace for trace.
"$sortie" run "$mission" --seed 300 --max-time 120 --engine msm --db "$dir/off.db" \
  --samples off > /dev/null 2>&1 || true
dump() { sqlite3 "$1" "SELECT sequence, sim_time, kind, from_state, event, to_state, reason,
                              guards, arguments, detail FROM transitions WHERE campaign_id = $2
                              AND trial_index = $3 ORDER BY sequence"; }
[ "$(dump "$dir/off.db" 1 0)" = "$(dump "$db" 3 0)" ] || fail "--samples off changed the trace"
[ "$(sqlite3 "$dir/off.db" "SELECT count(*) FROM trial_samples")" -eq 0 ] ||
  fail "--samples off stored samples"

# A stored fault record edited (its start moved by a second): the replay is not identical.
faulted=$(sqlite3 "$db" "SELECT min(trial_index) FROM injected_faults WHERE campaign_id = 1")
[ -n "$faulted" ] || fail "campaign 1 (thesis mix, seeds 100-104) injected no fault"
sqlite3 "$db" "UPDATE injected_faults SET start_time = start_time + 1
               WHERE campaign_id = 1 AND trial_index = $faulted"
status=0
"$sortie" replay "$db" "$faulted" --campaign 1 > "$dir/faults.out" 2>&1 || status=$?
cat "$dir/faults.out"
[ "$status" -ne 0 ] || fail "the edited fault record replayed with exit 0"
grep -q "injected faults: the rows differ" "$dir/faults.out" ||
  fail "the edited fault record was not reported"

# An imported mission file edited in the database: replay reports it and does not say identical.
sqlite3 "$db" "UPDATE campaign_files SET content = CAST(replace(CAST(content AS TEXT),
               'Hovering', 'Hoverin') AS BLOB) WHERE campaign_id = 1 AND role = 'import'"
status=0
"$sortie" replay "$db" 0 --campaign 1 > "$dir/edited.out" 2>&1 || status=$?
cat "$dir/edited.out"
[ "$status" -ne 0 ] || fail "the edited import replayed with exit 0"
grep -q "mismatch: import .*uav_basic.mission: its content in the database does not match" \
  "$dir/edited.out" || fail "the edited import was not reported"

# A campaign that did not record its inputs: refused (exit 2), saying so.
"$sortie" run "$mission" --seed 1 --max-time 5 --db "$dir/bare.db" > /dev/null 2>&1 || true
cp "$dir/bare.db" "$dir/v1.db"
sqlite3 "$dir/bare.db" "UPDATE campaigns SET content_recorded = 0"
status=0
"$sortie" replay "$dir/bare.db" 0 > "$dir/bare.out" 2>&1 || status=$?
[ "$status" -eq 2 ] || fail "a campaign without content: exit $status, expected 2"
grep -q "did not record its inputs by content" "$dir/bare.out" || fail "$(cat "$dir/bare.out")"

# The same file taken back to schema 1 (version 2's additions dropped): it still opens, says what
# it lacks, and is not written by replay, plot, export or stats.
for column in max_time controller_config parameters sample_rate sortie_source inputs_hash \
              content_recorded; do
  sqlite3 "$dir/v1.db" "ALTER TABLE campaigns DROP COLUMN $column"
done
sqlite3 "$dir/v1.db" "DROP TABLE campaign_files; DROP TABLE trial_samples;
                      UPDATE meta SET value = '1' WHERE key = 'schema_version';
                      PRAGMA user_version = 1; PRAGMA journal_mode = DELETE" > /dev/null
before=$(sha256sum "$dir/v1.db")
status=0
"$sortie" replay "$dir/v1.db" 0 > "$dir/v1.out" 2>&1 || status=$?
cat "$dir/v1.out"
[ "$status" -eq 2 ] || fail "a version-1 database: replay exit $status, expected 2"
grep -q "(schema 1) lacks campaign inputs by content" "$dir/v1.out" || fail "no 'lacks' line"
grep -q "(schema 1) lacks trial samples" "$dir/v1.out" || fail "no 'lacks samples' line"
status=0
"$sortie" plot "$dir/v1.db" 0 -o "$dir/v1plots" > "$dir/v1plot.out" 2>&1 || status=$?
[ "$status" -eq 2 ] && grep -q "schema predates them" "$dir/v1plot.out" ||
  fail "plot on a version-1 database: exit $status: $(cat "$dir/v1plot.out")"
status=0
"$sortie" export "$dir/v1.db" 0 -o "$dir/v1.mcap" > "$dir/v1export.out" 2>&1 || status=$?
[ "$status" -eq 2 ] && grep -q "database schema 1" "$dir/v1export.out" ||
  fail "export on a version-1 database: exit $status: $(cat "$dir/v1export.out")"
"$sortie" stats "$dir/v1.db" > /dev/null || fail "stats on a version-1 database"
[ "$(sha256sum "$dir/v1.db")" = "$before" ] || fail "reading the version-1 file changed it"
echo "PASS: 20 identical replays, samples neutral, edited import reported, version 1 read"
