#!/usr/bin/env bash
# `--engine msm` for a mission that is not in missions/ (issue 15, item 6), on the real binary with
# the real compiler, into a fresh XDG_CACHE_HOME. The suite's one real compile of a machine:
#  1. a broken compiler ($CXX=false, a nonexistent path) is exit 2 with a clear message before any
#     trial, for `run` and for `test` (a refusal, not a FAIL), and caches nothing;
#  2. a two-worker campaign and a concurrent `sortie test` on the empty cache: one compile between
#     them (the flock), one library; the campaign's transitions equal those of --engine interp;
#  3. later runs load the cached library: no compile message, the file's inode and mtime
#     unchanged; the single trial's --trace equals interp's; `sortie replay` of the msm campaign
#     is identical.
# Usage: msm_on_demand_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$1
source_dir=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mission=$source_dir/tests/app/cli/on_demand/hop.mission
scenario=$source_dir/tests/app/cli/on_demand/hop.scenario
export XDG_CACHE_HOME=$dir/cache
unset SORTIE_CXX CXX
compiling="compiling the Boost.MSM machine of mission 'hop_on_demand'"
libraries() { find "$XDG_CACHE_HOME" -name 'libmachine.so*' 2> /dev/null | sort; }

# 1. Broken compilers.
for broken in false /nonexistent/bin/c++; do
  status=0
  CXX=$broken "$sortie" run --engine msm "$mission" --max-time 30 --db "$dir/broken.db" \
    > "$dir/out" 2> "$dir/err" || status=$?
  [ "$status" -eq 2 ] || fail "run with CXX=$broken: exit $status, expected 2: $(cat "$dir/err")"
  grep -qF "sortie run: --engine msm: the C++ compiler" "$dir/err" ||
    fail "run with CXX=$broken: unclear message: $(cat "$dir/err")"
  grep -qF "$broken" "$dir/err" || fail "run with CXX=$broken: the compiler is not named"
  [ ! -e "$dir/broken.db" ] || fail "run with CXX=$broken: a database was written before the refusal"
  status=0
  CXX=$broken "$sortie" test --engine msm "$scenario" > "$dir/out" 2> "$dir/err" || status=$?
  [ "$status" -eq 2 ] || fail "test with CXX=$broken: exit $status, expected 2: $(cat "$dir/err")"
  grep -qF -- "--engine msm: the C++ compiler" "$dir/err" ||
    fail "test with CXX=$broken: unclear message: $(cat "$dir/err")"
  ! grep -q "FAIL" "$dir/out" || fail "test with CXX=$broken reported FAIL instead of refusing"
done
[ -z "$(libraries)" ] || fail "a broken compiler left a library: $(libraries)"

# 2. The compile: a campaign of two workers and a scenario test at the same time, one compile.
"$sortie" run --engine msm "$mission" --trials 2 --jobs 2 --seed 5 --max-time 60 \
  --db "$dir/msm.db" > "$dir/campaign.out" 2> "$dir/campaign.err" &
campaign=$!
status=0
"$sortie" test --engine msm "$scenario" > "$dir/test.out" 2> "$dir/test.err" || status=$?
campaign_status=0
wait "$campaign" || campaign_status=$?
[ "$status" -eq 0 ] || fail "test --engine msm: exit $status: $(cat "$dir/test.out" "$dir/test.err")"
grep -q "PASS \[msm\]" "$dir/test.out" || fail "test --engine msm ran no msm expectation"
[ "$campaign_status" -le 1 ] || fail "msm campaign: exit $campaign_status: $(cat "$dir/campaign.err")"
compiles=$(cat "$dir/campaign.err" "$dir/test.err" | grep -cF "$compiling" || true)
[ "$compiles" -eq 1 ] || fail "$compiles compiles for two concurrent processes, expected 1"
[ "$(libraries | wc -l)" -eq 1 ] || fail "expected one library, found: $(libraries)"
library=$(libraries)
case "$library" in
  "$XDG_CACHE_HOME"/sortie/msm/*/*/libmachine.so) ;;
  *) fail "library not at \$XDG_CACHE_HOME/sortie/msm/FINGERPRINT/KEY/libmachine.so: $library" ;;
esac
"$sortie" run --engine interp "$mission" --trials 2 --jobs 2 --seed 5 --max-time 60 \
  --db "$dir/interp.db" > /dev/null 2>&1 || [ $? -eq 1 ] || fail "interp campaign failed"
transitions() {
  sqlite3 "$1" "SELECT * FROM transitions ORDER BY 1, 2, 3" | sed 's/^[0-9]*|//'
}
[ "$(sqlite3 "$dir/msm.db" "SELECT count(*) FROM transitions")" -gt 6 ] ||
  fail "the msm campaign recorded too few transitions"
diff <(transitions "$dir/interp.db") <(transitions "$dir/msm.db") > "$dir/diff" ||
  fail "msm and interp campaigns differ: $(head -20 "$dir/diff")"

# 3. Cached: no second compile, the same file.
before=$(stat -c '%i %Y' "$library")
"$sortie" run --engine msm "$mission" --trace --max-time 60 --db "$dir/one_msm.db" \
  > "$dir/msm.trace" 2> "$dir/msm.err" || [ $? -eq 1 ] || fail "msm run: $(cat "$dir/msm.err")"
"$sortie" run --engine interp "$mission" --trace --max-time 60 --db "$dir/one_interp.db" \
  > "$dir/interp.trace" 2> /dev/null || [ $? -eq 1 ] || fail "interp run failed"
! grep -qF "$compiling" "$dir/msm.err" || fail "the cached library was compiled again"
[ "$(stat -c '%i %Y' "$library")" = "$before" ] || fail "the cached library was rewritten"
grep -q "Landed --Takeoff--> TakingOff" "$dir/msm.trace" || fail "no trace: $(head "$dir/msm.trace")"
# The trace and the summary, less the wall time and the database's name.
same_run() { grep -v -e ' s wall$' -e '^  logged ' "$1"; }
diff <(same_run "$dir/interp.trace") <(same_run "$dir/msm.trace") > "$dir/diff" ||
  fail "msm and interp traces differ: $(head -20 "$dir/diff")"
"$sortie" replay --db "$dir/msm.db" --trial 0 > "$dir/replay.out" 2> "$dir/replay.err" ||
  fail "replay of the msm campaign: $(cat "$dir/replay.out" "$dir/replay.err")"
grep -q "identical" "$dir/replay.out" || fail "replay not identical: $(cat "$dir/replay.out")"
! grep -qF "$compiling" "$dir/replay.err" || fail "replay compiled the machine again"
[ "$(libraries | wc -l)" -eq 1 ] || fail "a second library appeared: $(libraries)"
echo "msm_on_demand_test: passed (library $library)"
