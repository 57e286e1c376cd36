#!/usr/bin/env bash
# `sortie run --resume` on the real binary and database (issue 17, item 1): a campaign finishes
# with what it was created with. Its mission and every file it read (imports, world, OctoMap, fault
# scenario), its engine, tracker, max time and sample rate come from its record; a resume
# without changes equals the uninterrupted campaign, trial for trial and transition for
# transition. An option that differs from the record, a recorded file changed or gone since, a
# run parameter, controller configuration, version or source that is not the recorded one, is
# refused with exit 2 naming it (the file's path and both hashes' prefixes, or the setting's old
# and new value), and nothing is added to the campaign. Errors name the database once.
# Usage: run_resume_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: one step runs elsewhere
source_dir=$2
dir=$(cd "$(mktemp -d)" && pwd -P)  # canonical, as campaigns record paths
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
committed() { sqlite3 "$1" "SELECT count(*) FROM trials"; }
rows() {  # the deterministic content of a database's trials and transitions
  sqlite3 "$1" "SELECT trial_index, seed, outcome, failure_mode, failure_detail, packages_placed,
                       packages_total, sim_time FROM trials ORDER BY trial_index;
                SELECT * FROM transitions ORDER BY trial_index, sequence;"
}
short_hash() { sha256sum "$1" | cut -c1-12; }

# The mission, its import and its world as files of our own, to edit.
mkdir -p "$dir/m/worlds"
cp "$source_dir/missions/pick_place.mission" "$source_dir/missions/uav_basic.mission" "$dir/m/"
cp "$source_dir/missions/worlds/warehouse.toml" "$dir/m/worlds/"
cp "$source_dir/missions/faults/camera_stops.toml" "$dir/faults.toml"
mission=$dir/m/pick_place.mission
world=$dir/m/worlds/warehouse.toml
import=$dir/m/uav_basic.mission

expect_refusal() {  # expect_refusal DB MESSAGE ARGS...: exit 2, MESSAGE on stderr, no trial added
  local db=$1 message=$2
  shift 2
  local before status=0
  before=$(committed "$db")
  "$sortie" run --resume 1 --db "$db" "$@" > "$dir/out" 2> "$dir/err" || status=$?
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

# A campaign without faults, run through, and the same campaign stopped after one of three.
"$sortie" run "$mission" --trials 3 --jobs 1 --max-time 20 --seed 3 --db "$dir/full.db" \
  > /dev/null 2>&1 || [ $? -eq 1 ] || fail "setup: the uninterrupted campaign failed"
[ "$(committed "$dir/full.db")" -eq 3 ] || fail "setup: the uninterrupted campaign is not complete"
cp "$dir/full.db" "$dir/plain.db"
keep_first_trial "$dir/plain.db"
[ "$(committed "$dir/plain.db")" -eq 1 ] || fail "setup: expected one committed trial"

# Options that differ from the record.
expect_refusal "$dir/plain.db" "was run with fault scenario '', not '$dir/faults.toml'" \
  --faults "$dir/faults.toml"
expect_refusal "$dir/plain.db" "was run with world '$world', not" \
  --world "$source_dir/missions/worlds/cluttered.toml"
expect_refusal "$dir/plain.db" "was run with engine 'interp', not 'msm'" --engine msm
expect_refusal "$dir/plain.db" "was run with controller 'acceleration', not 'mpc'" --controller mpc
expect_refusal "$dir/plain.db" "was run with --max-time '20.0', not '30.0'" --max-time 30
expect_refusal "$dir/plain.db" "was run with --seed '3', not '4'" --seed 4
expect_refusal "$dir/plain.db" "was run with --trials '3', not '5'" --trials 5
expect_refusal "$dir/plain.db" "was run with --samples '50.0', not 'off'" --samples off
expect_refusal "$dir/plain.db" "was run with mission '$mission', not" \
  "$source_dir/missions/pick_place.mission"
printf 'at 1 s Takeoff\n' > "$dir/events.txt"
expect_refusal "$dir/plain.db" "was run with event script '', not '$dir/events.txt'" \
  --events "$dir/events.txt"
# Every difference is named, not only the first.
expect_refusal "$dir/plain.db" "was run with engine 'interp', not 'msm'" --engine msm --max-time 30
grep -qF "was run with --max-time '20.0', not '30.0'" "$dir/err" ||
  fail "two differences, one named: $(cat "$dir/err")"

# Files changed since the campaign was created, each named with both hashes' prefixes.
refuse_edited() {  # refuse_edited FILE MESSAGE: edit FILE, expect the refusal, restore FILE
  local file=$1 message=$2 before
  before=$(short_hash "$file")
  cp "$file" "$dir/saved"
  echo "# edited" >> "$file"
  expect_refusal "$dir/plain.db" \
    "$message $file changed since the campaign was created (SHA-256 $before... then, $(short_hash "$file")... now)"
  grep -qF "campaign 1 not resumed" "$dir/err" || fail "no conclusion: $(cat "$dir/err")"
  cp "$dir/saved" "$file"
}
refuse_edited "$mission" "the mission"
refuse_edited "$import" "the imported mission file"
refuse_edited "$world" "the world"
mv "$import" "$dir/saved"
expect_refusal "$dir/plain.db" "the imported mission file $import cannot be read now"
mv "$dir/saved" "$import"

# Settings the record holds that this sortie would not reproduce: the controller configuration
# and run parameters of another build, another version, another source (edited in the record,
# as a campaign of another sortie would have them).
edit_record() {  # edit_record SQL MESSAGE: apply SQL to a copy of plain.db, expect the refusal
  cp "$dir/plain.db" "$dir/edited.db"
  sqlite3 "$dir/edited.db" "$1"
  expect_refusal "$dir/edited.db" "$2"
}
edit_record "UPDATE campaigns SET controller_config =
             replace(controller_config, '\"position_gain_xy\":6.0', '\"position_gain_xy\":7.0')" \
  "its controller configuration differs: /acceleration/position_gain_xy: 7.0 then, 6.0 now"
edit_record "UPDATE campaigns SET controller_config =
             replace(controller_config, '\"horizon\":100', '\"horizon\":50')" \
  "its controller configuration differs: /mpc/horizon: 50 then, 100 now"
edit_record "UPDATE campaigns SET parameters =
             replace(parameters, '\"safe_wait_limit\":20.0', '\"safe_wait_limit\":10.0')" \
  "its run parameters differ: /safe_wait_limit: 10.0 then, 20.0 now"
edit_record "UPDATE campaigns SET sortie_version = '0.0.1'" "it was run by sortie 0.0.1, this is sortie"
edit_record "UPDATE campaigns SET sortie_source = '0123456789abcdef'" \
  "it was run by a build of source 0123456789ab..., this sortie was built from source"

# Errors name the database once.
status=0
"$sortie" run --resume --db "$dir/none.db" > /dev/null 2> "$dir/err" || status=$?
[ "$status" -eq 2 ] || fail "resume of a missing database: exit $status"
grep -qF "sortie run: $dir/none.db: no such trial database" "$dir/err" || fail "$(cat "$dir/err")"
[ "$(grep -o "$dir/none.db" "$dir/err" | wc -l)" -eq 1 ] || fail "database named twice: $(cat "$dir/err")"
printf 'not a database, just text\n' > "$dir/text.db"
status=0
"$sortie" run "$mission" --max-time 5 --db "$dir/text.db" > /dev/null 2> "$dir/err" || status=$?
[ "$status" -eq 2 ] || fail "run into a text file: exit $status"
grep -qF "sortie run: $dir/text.db: not a sortie trial database" "$dir/err" || fail "$(cat "$dir/err")"
[ "$(grep -o "$dir/text.db" "$dir/err" | wc -l)" -eq 1 ] || fail "database named twice: $(cat "$dir/err")"
status=0
"$sortie" run --resume 7 --db "$dir/plain.db" > /dev/null 2> "$dir/err" || status=$?
[ "$status" -eq 2 ] || fail "resume of a missing campaign: exit $status"
grep -qF "sortie run: $dir/plain.db: no campaign 7 (campaigns: 1)" "$dir/err" || fail "$(cat "$dir/err")"
[ "$(grep -o "$dir/plain.db" "$dir/err" | wc -l)" -eq 1 ] || fail "database named twice: $(cat "$dir/err")"

# Without options, from another folder, the resume takes the record's (no faults, max time 20,
# the recorded files by their absolute paths) and equals the uninterrupted campaign.
(cd / && "$sortie" run --resume 1 --db "$dir/plain.db") > "$dir/out" 2>&1 || [ $? -eq 1 ] ||
  fail "plain resume: $(cat "$dir/out")"
[ "$(committed "$dir/plain.db")" -eq 3 ] || fail "plain resume did not complete the campaign"
[ "$(rows "$dir/plain.db")" = "$(rows "$dir/full.db")" ] ||
  fail "the resumed campaign differs from the uninterrupted one"
[ "$(sqlite3 "$dir/plain.db" "SELECT max(sim_time) <= 20 FROM trials")" = 1 ] ||
  fail "the resume did not keep --max-time 20"

# An msm campaign with the MPC resumed without options keeps its engine and tracker: it equals
# the uninterrupted one.
msm=(run "$source_dir/missions/pick_place.mission" --engine msm --controller mpc --trials 2 --jobs 1
     --max-time 15 --seed 5)
"$sortie" "${msm[@]}" --db "$dir/msm_full.db" > /dev/null 2>&1 || [ $? -eq 1 ] || fail "setup: msm"
"$sortie" "${msm[@]}" --db "$dir/msm.db" > /dev/null 2>&1 || [ $? -eq 1 ] || fail "setup: msm"
keep_first_trial "$dir/msm.db"
"$sortie" run --resume --db "$dir/msm.db" > "$dir/out" 2>&1 || [ $? -eq 1 ] ||
  fail "msm resume: $(cat "$dir/out")"
[ "$(rows "$dir/msm.db")" = "$(rows "$dir/msm_full.db")" ] ||
  fail "the resumed msm/mpc campaign differs from the uninterrupted one"
[ "$(sqlite3 "$dir/msm.db" "SELECT engine || ' ' || controller FROM campaigns")" = "msm mpc" ] ||
  fail "the msm/mpc campaign's record changed"

# A cluttered-world campaign whose OctoMap file is replaced before the resume.
cp "$source_dir/missions/worlds/cluttered.toml" "$source_dir/missions/worlds/cluttered.bt" \
  "$dir/m/worlds/"
"$sortie" run "$mission" --world "$dir/m/worlds/cluttered.toml" --trials 2 --jobs 1 --max-time 20 \
  --db "$dir/cluttered.db" > /dev/null 2>&1 || [ $? -eq 1 ] || fail "setup: the cluttered campaign"
keep_first_trial "$dir/cluttered.db"
before=$(short_hash "$dir/m/worlds/cluttered.bt")
printf '\0' >> "$dir/m/worlds/cluttered.bt"
expect_refusal "$dir/cluttered.db" \
  "the OctoMap file $dir/m/worlds/cluttered.bt changed since the campaign was created (SHA-256 $before... then, $(short_hash "$dir/m/worlds/cluttered.bt")... now)"

# A campaign with a fault file that is edited before the resume.
"$sortie" run "$mission" --trials 2 --jobs 1 --max-time 20 --faults "$dir/faults.toml" \
  --db "$dir/faults.db" > /dev/null 2>&1 || true
keep_first_trial "$dir/faults.db"
before=$(short_hash "$dir/faults.toml")
echo "# edited" >> "$dir/faults.toml"
expect_refusal "$dir/faults.db" \
  "the fault scenario $dir/faults.toml changed since the campaign was created (SHA-256 $before... then, $(short_hash "$dir/faults.toml")... now)"
echo "run_resume_test: passed"
