#!/usr/bin/env bash
# `sortie run --resume` on the real binary and database (issue 17, item 1, the part that is done):
# the campaign's world, fault scenario and engine come from its record; an option that differs
# from the record, or a fault file edited since, is refused with exit 2 naming it, and nothing
# is added to the campaign. (Not yet recorded, so not checked: imported files, the world's and
# OctoMap's content, --max-time, the controller configuration.)
# Usage: run_resume_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$1
source_dir=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
committed() { sqlite3 "$1" "SELECT count(*) FROM trials"; }
cp "$source_dir/missions/faults/camera_stops.toml" "$dir/faults.toml"
mission=$source_dir/missions/pick_place.mission

expect_refusal() {  # expect_refusal DB MESSAGE ARGS...
  local db=$1 message=$2
  shift 2
  local before status=0
  before=$(committed "$db")
  "$sortie" run --resume 1 --max-time 20 --db "$db" "$@" > "$dir/out" 2> "$dir/err" || status=$?
  [ "$status" -eq 2 ] || fail "--resume $*: exit $status, expected 2: $(cat "$dir/err")"
  grep -qF -- "$message" "$dir/err" || fail "--resume $*: no '$message' in: $(cat "$dir/err")"
  [ "$(committed "$db")" -eq "$before" ] || fail "--resume $*: trials were added"
}

# Leaves only trial 0 of campaign 1, as an interrupted campaign (every table keyed by trial).
keep_first_trial() {
  local table
  for table in $(sqlite3 "$1" "SELECT name FROM sqlite_schema WHERE type = 'table' AND
                               sql LIKE '%trial_index%' AND name <> 'trials'"); do
    sqlite3 "$1" "DELETE FROM $table WHERE trial_index > 0"
  done
  sqlite3 "$1" "DELETE FROM trials WHERE trial_index > 0"
}

# A campaign without faults, stopped after one of three trials.
"$sortie" run "$mission" --trials 3 --jobs 1 --max-time 20 --db "$dir/plain.db" \
  --seed 3 > /dev/null 2>&1 || true
keep_first_trial "$dir/plain.db"
[ "$(committed "$dir/plain.db")" -eq 1 ] || fail "setup: expected one committed trial"
expect_refusal "$dir/plain.db" "was run with fault scenario '', not '$dir/faults.toml'" \
  --faults "$dir/faults.toml"
expect_refusal "$dir/plain.db" "was run with world" --world "$source_dir/missions/worlds/cluttered.toml"
expect_refusal "$dir/plain.db" "was run with engine 'interp', not 'msm'" --engine msm
# Without options, the resume takes the record's (no faults), not the default campaign's mix.
"$sortie" run --resume 1 --max-time 20 --db "$dir/plain.db" > "$dir/out" 2>&1 || [ $? -eq 1 ] ||
  fail "plain resume: $(cat "$dir/out")"
[ "$(committed "$dir/plain.db")" -eq 3 ] || fail "plain resume did not complete the campaign"
[ "$(sqlite3 "$dir/plain.db" "SELECT count(*) FROM trials WHERE failure_mode LIKE '%camera%'")" -eq 0 ] ||
  fail "plain resume injected faults"

# A campaign with a fault file that is edited before the resume.
"$sortie" run "$mission" --trials 2 --jobs 1 --max-time 20 --faults "$dir/faults.toml" \
  --db "$dir/faults.db" > /dev/null 2>&1 || true
keep_first_trial "$dir/faults.db"
echo "# edited" >> "$dir/faults.toml"
expect_refusal "$dir/faults.db" "the fault scenario $dir/faults.toml changed since the campaign was created"
echo "run_resume_test: passed"
