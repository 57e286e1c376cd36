#!/usr/bin/env bash
# Real signals on the real binary and the real database (issue 17, item 2), run by ctest:
#   1. SIGINT mid-campaign: no new trial starts, the one in flight is committed, sortie says
#      "N of M trials committed; finish with `sortie run --resume ID --db X`" and exits 130;
#      `--resume` then completes it, and every trial row and transition equals the uninterrupted
#      campaign's (wall times aside).
#   2. SIGTERM twice: the second exits at once (143), and the database keeps what was committed.
# Waits are bounded polls on a condition (a committed row), never fixed sleeps as the assertion.
# Usage: run_signals_test.sh SORTIE_BINARY SOURCE_DIR
set -euo pipefail
sortie=$1
source_dir=$2
dir=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

mission=$source_dir/missions/pick_place.mission
campaign=(run "$mission" --trials 4 --jobs 1 --seed 11 --max-time 20)
rows() {  # the deterministic content of a database's trials and transitions
  sqlite3 "$1" "SELECT trial_index, seed, outcome, failure_mode, failure_detail, packages_placed,
                       packages_total, sim_time FROM trials ORDER BY trial_index;
                SELECT * FROM transitions ORDER BY trial_index, sequence;"
}
committed() { sqlite3 "$1" "SELECT count(*) FROM trials" 2>/dev/null || echo 0; }
wait_for_commit() {  # wait_for_commit DB PID: until one trial is committed (at most 300 s)
  for _ in $(seq 1 3000); do
    [ "$(committed "$1")" -ge 1 ] && return 0
    kill -0 "$2" 2>/dev/null || fail "sortie exited before committing a trial"
    sleep 0.1
  done
  fail "no trial committed within 300 s"
}

# The uninterrupted campaign.
"$sortie" "${campaign[@]}" --db "$dir/full.db" > "$dir/full.out" 2>&1 || [ $? -eq 1 ] ||
  fail "uninterrupted campaign: $(cat "$dir/full.out")"
[ "$(committed "$dir/full.db")" -eq 4 ] || fail "uninterrupted campaign has $(committed "$dir/full.db") trials"

# 1. SIGINT once, after the first commit.
"$sortie" "${campaign[@]}" --db "$dir/int.db" > "$dir/int.out" 2> "$dir/int.err" &
pid=$!
wait_for_commit "$dir/int.db" "$pid"
kill -INT "$pid"
status=0
wait "$pid" || status=$?
pid=
[ "$status" -eq 130 ] || fail "exit $status after SIGINT, expected 130: $(cat "$dir/int.err")"
n=$(committed "$dir/int.db")
[ "$n" -ge 1 ] && [ "$n" -lt 4 ] || fail "$n trials committed after SIGINT, expected 1 to 3"
grep -q "$n of 4 trials committed; finish with \`sortie run --resume 1 --db $dir/int.db\`" \
  "$dir/int.err" || fail "no resume hint: $(cat "$dir/int.err")"
# Nothing but the database: the resume takes --max-time 20 and the rest from the record.
"$sortie" run --resume 1 --db "$dir/int.db" > "$dir/resume.out" 2>&1 || [ $? -eq 1 ] ||
  fail "resume: $(cat "$dir/resume.out")"
[ "$(committed "$dir/int.db")" -eq 4 ] || fail "resumed campaign has $(committed "$dir/int.db") trials"
[ "$(rows "$dir/full.db")" = "$(rows "$dir/int.db")" ] ||
  fail "interrupted and resumed campaign differs from the uninterrupted one"

# 2. SIGTERM twice: the second exits at once.
"$sortie" "${campaign[@]}" --db "$dir/term.db" > "$dir/term.out" 2> "$dir/term.err" &
pid=$!
wait_for_commit "$dir/term.db" "$pid"
kill -TERM "$pid"
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=
[ "$status" -eq 143 ] || fail "exit $status after two SIGTERMs, expected 143: $(cat "$dir/term.err")"
[ "$(sqlite3 "$dir/term.db" "PRAGMA integrity_check")" = ok ] || fail "damaged database"
[ "$(committed "$dir/term.db")" -ge 1 ] || fail "committed trials lost"
echo "run_signals_test: passed ($n of 4 committed at SIGINT)"
