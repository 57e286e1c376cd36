#!/usr/bin/env bash
# `sortie run --shard K/N` and `sortie merge` on the real binary, simulator and database (issue
# 22): three shards of four trials (one of them interrupted and resumed) merged equal twelve
# trials run on one machine — `sortie stats` in every format, bit for bit once the campaign's
# creation time is masked, and every row of every table but trials.wall_time; bad --shard values, an existing output, a missing shard and a shard
# of another campaign exit 2 with a message and write nothing.
# Usage: merge_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$1
source_dir=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mission=$source_dir/missions/pick_place.mission
faults=$source_dir/missions/faults/thesis_mix.toml
run() {  # run DB ARGS...: a 12-trial campaign with the thesis's fault mix, 20 s per trial
  local db=$1
  shift
  local status=0
  "$sortie" run "$mission" --trials 12 --seed 40 --faults "$faults" --max-time 20 --jobs 2 \
    --db "$db" "$@" > "$dir/out" 2> "$dir/err" || status=$?
  [ "$status" -le 1 ] || fail "run $*: exit $status: $(cat "$dir/err")"
}
expect_exit_2() {  # expect_exit_2 MESSAGE COMMAND...
  local message=$1 status=0
  shift
  "$@" > "$dir/out" 2> "$dir/err" || status=$?
  [ "$status" -eq 2 ] || fail "$*: exit $status, expected 2: $(cat "$dir/err")"
  grep -qF -- "$message" "$dir/err" || fail "$*: no '$message' in: $(cat "$dir/err")"
}
# The creation time masked, and in the per-trial CSV the wall_time column (a trial's wall time is
# no result: the one field that differs between a merged and a single run).
stats() {
  "$sortie" stats "$1" --format "$2" | sed -E 's/(created[": ]+)[0-9TZ:-]+/\1WHEN/' |
    awk -F, -v OFS=, -v csv="$([ "$2" = csv ] && echo 1)" '
      csv && NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_time_s") w = i }
      csv && w && NR > 1 { $w = "WALL" }
      { print }'
}
rows() {  # every table's rows in key order, without the wall times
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

for bad in 0/3 4/3 3 1/0 x/2; do
  expect_exit_2 "--shard must be K/N" "$sortie" run "$mission" --trials 4 --shard "$bad" --db "$dir/bad.db"
done
[ ! -e "$dir/bad.db" ] || fail "a bad --shard created the database"
expect_exit_2 "--shard splits a campaign" "$sortie" run "$mission" --shard 1/2 --db "$dir/bad.db"

run "$dir/whole.db"
for k in 1 2 3; do
  run "$dir/shard$k.db" --shard "$k/3"
  [ "$(sqlite3 "$dir/shard$k.db" "SELECT count(*) FROM trials")" -eq 4 ] || fail "shard $k/3: not 4 trials"
done
# An interrupted shard resumes its own slice only (trial 5 of shard 2/3's 4..7 lost here).
for table in $(sqlite3 "$dir/shard2.db" "SELECT name FROM sqlite_schema WHERE type = 'table' AND
                                         sql LIKE '%trial_index%' AND name <> 'trials'"); do
  sqlite3 "$dir/shard2.db" "DELETE FROM $table WHERE trial_index = 5"
done
sqlite3 "$dir/shard2.db" "DELETE FROM trials WHERE trial_index = 5"
expect_exit_2 "was run as shard 2/3, not --shard 1/3" "$sortie" run --resume --shard 1/3 --max-time 20 --db "$dir/shard2.db"
status=0
"$sortie" run --resume --max-time 20 --jobs 2 --db "$dir/shard2.db" > "$dir/out" 2>&1 || status=$?
[ "$status" -le 1 ] || fail "resume of shard 2/3: exit $status: $(cat "$dir/out")"
grep -qF "shard 2/3, 4 trials, 1 run now" "$dir/out" || fail "resume of shard 2/3 said: $(cat "$dir/out")"
[ "$(sqlite3 "$dir/shard2.db" "SELECT group_concat(trial_index) FROM trials")" = "4,5,6,7" ] ||
  fail "resumed shard 2/3 holds trials $(sqlite3 "$dir/shard2.db" "SELECT group_concat(trial_index) FROM trials")"
expect_exit_2 "already holds a campaign" "$sortie" run "$mission" --trials 12 --shard 1/3 --db "$dir/shard1.db"

"$sortie" merge "$dir/merged.db" "$dir/shard3.db" "$dir/shard1.db" "$dir/shard2.db" > "$dir/out" ||
  fail "merge: $(cat "$dir/out")"
grep -qF "merged 3 shards" "$dir/out" || fail "merge said: $(cat "$dir/out")"
for format in table json csv; do
  stats "$dir/whole.db" $format > "$dir/whole.$format"
  stats "$dir/merged.db" $format > "$dir/merged.$format"
  cmp -s "$dir/whole.$format" "$dir/merged.$format" ||
    fail "stats --format $format differ: $(diff "$dir/whole.$format" "$dir/merged.$format")"
done
grep -q "12/12 trials" "$dir/merged.table" || fail "merged stats: $(head -3 "$dir/merged.table")"
rows "$dir/whole.db" > "$dir/whole.rows"
rows "$dir/merged.db" > "$dir/merged.rows"
cmp -s "$dir/whole.rows" "$dir/merged.rows" ||
  fail "rows differ: $(diff "$dir/whole.rows" "$dir/merged.rows" | head -20)"

# Refusals: nothing written, exit 2, a message naming the problem.
cp "$dir/merged.db" "$dir/merged.copy"
expect_exit_2 "already exists" "$sortie" merge "$dir/merged.db" "$dir/shard1.db" "$dir/shard2.db" "$dir/shard3.db"
cmp -s "$dir/merged.db" "$dir/merged.copy" || fail "merge touched an existing output"
expect_exit_2 "shards not given: 2/3" "$sortie" merge "$dir/m2.db" "$dir/shard1.db" "$dir/shard3.db"
expect_exit_2 "is in both" "$sortie" merge "$dir/m2.db" "$dir/shard1.db" "$dir/shard2.db" "$dir/shard3.db" "$dir/whole.db"
run "$dir/msm2.db" --shard 2/3 --engine msm
expect_exit_2 "campaigns.engine is 'msm', not 'interp'" "$sortie" merge "$dir/m2.db" "$dir/shard1.db" "$dir/msm2.db" "$dir/shard3.db"
expect_exit_2 "expected OUT.db and at least one IN.db" "$sortie" merge "$dir/m2.db"
[ ! -e "$dir/m2.db" ] || fail "a refused merge left its output"
if compgen -G "$dir/.*merging*" > /dev/null; then fail "a temporary file was left: $(ls -a "$dir")"; fi
echo "merge_test: passed"
