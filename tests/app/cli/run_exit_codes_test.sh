#!/usr/bin/env bash
# Exit codes of the real binary for bad input (issue 17, item 5), run by ctest: a mission that
# does not check, a negative or NaN --max-time and a negative --seed are bad input: exit 2 with a
# message, and no database is written.
# Usage: run_exit_codes_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$1
source_dir=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mission=$source_dir/missions/pick_place.mission
printf 'mission bad\nrobot uav\ninitial Nowhere\nstate A\n' > "$dir/bad.mission"

expect_two() {  # expect_two MESSAGE ARGS...: exit 2, MESSAGE on stderr, no database
  local message=$1
  shift
  local status=0
  "$sortie" run "$@" --db "$dir/x.db" > "$dir/out" 2> "$dir/err" || status=$?
  [ "$status" -eq 2 ] || fail "sortie run $*: exit $status, expected 2: $(cat "$dir/err")"
  grep -qF -- "$message" "$dir/err" || fail "sortie run $*: no '$message' in: $(cat "$dir/err")"
  [ ! -e "$dir/x.db" ] || fail "sortie run $*: wrote a database"
}
expect_two "bad.mission:3:" "$dir/bad.mission"
expect_two "--max-time must be a positive number of simulated seconds, got -5" "$mission" --max-time -5
expect_two "--max-time must be a positive number of simulated seconds, got nan" "$mission" --max-time nan
expect_two "--max-time must be a positive number" "$mission" --max-time 0
expect_two "--seed must be an integer from 0 to 18446744073709551615, got '-1'" "$mission" --seed -1
expect_two "--seed must be an integer" "$mission" --seed 18446744073709551616
echo "run_exit_codes_test: passed"
