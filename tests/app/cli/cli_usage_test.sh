#!/usr/bin/env bash
# The command line as people expect it (issue 17, item 6), on the real binary and database:
# help with value names and no positionals, "did you mean" for mistyped commands and options,
# campaign progress and failures on stderr (never in stdout's results), --trace refused on a
# campaign, `stats --list` aligned and as JSON, one CSV row per trial, interval rows, warnings,
# `check --list-behaviours --format json`, the generated man page and the bash completion.
# Usage: cli_usage_test.sh SORTIE_BINARY SOURCE_DIR [MAN_PAGE]
set -euo pipefail
sortie=$1
source_dir=$2
man_page=${3:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
mission=$source_dir/missions/pick_place.mission
cd "$dir"

# Help: `--db FILE`, `-j, --jobs N ... (default 0)`, switches without a value, no positional.
"$sortie" run --help > help.txt
grep -qE '^      --db FILE +trial database file \(default sortie.db\)$' help.txt ||
  fail "run --help: no '--db FILE': $(cat help.txt)"
grep -qE '^  -j, --jobs N ' help.txt || fail "run --help: no '-j, --jobs N'"
grep -qE '^      --no-faults +run' help.txt || fail "run --help: a switch shows a value"
grep -qE '^      --resume \[ID\] ' help.txt || fail "run --help: no '--resume [ID]'"
grep -q -- '--mission' help.txt && fail "run --help lists the positional --mission"
grep -q ' arg\b\|(=' help.txt && fail "run --help still shows Program_options' 'arg' or '(='"
awk 'length > 100 { exit 1 }' help.txt || fail "run --help has lines over 100 columns"

# Did you mean, and one usage line instead of the whole table.
status=0
"$sortie" stast > out 2> err || status=$?
[ "$status" -eq 2 ] && grep -qF "did you mean 'stats'?" err || fail "sortie stast: $(cat err)"
status=0
"$sortie" run --jbos 2 > out 2> err || status=$?
[ "$status" -eq 2 ] && grep -qF "did you mean '--jobs'?" err || fail "run --jbos: $(cat err)"
[ "$(grep -c -- '--' err)" -le 3 ] || fail "run --jbos printed the whole option table: $(cat err)"
status=0
"$sortie" run --trials 2 --trace > out 2> err || status=$?
[ "$status" -eq 2 ] && grep -qF -- "--trace prints the trace of a single trial" err ||
  fail "--trace on a campaign: exit $status: $(cat err)"

# Progress and failures on stderr; stdout holds only the results.
status=0
"$sortie" run "$mission" --trials 2 --jobs 1 --max-time 20 --no-faults --db c.db \
  > out 2> err || status=$?
[ "$status" -le 1 ] || fail "campaign exit $status: $(cat err)"
grep -q "trials/s" out && fail "progress went to stdout: $(cat out)"
grep -q "^campaign 1 (c.db): 2 trials" out || fail "campaign result missing: $(cat out)"
grep -q "^2/2 trials " err || fail "no final plain progress line on stderr: $(cat err)"
! grep -q $'\r' err || fail "progress to a pipe used carriage returns"
failures=$(sqlite3 c.db "SELECT count(*) FROM trials WHERE outcome <> 'success'")
[ "$(grep -c '^trial [0-9]* (seed [0-9]*): ' err || true)" -eq "$failures" ] ||
  fail "stderr does not report each of the $failures failed trials as it happens: $(cat err)"
"$sortie" run "$mission" --trials 1 --jobs 1 --max-time 20 --no-faults --db c.db --seed 7 \
  > /dev/null 2>&1 || true

# stats --list: aligned columns (every header starts where its cells start), and JSON.
"$sortie" stats c.db --list > list.txt
[ "$(wc -l < list.txt)" -eq 3 ] || fail "stats --list: $(cat list.txt)"
for column in created mission world controller engine faults; do
  at=$(head -1 list.txt | awk -v c="$column" '{ print index($0, c) }')
  while IFS= read -r line; do
    [ "${line:$((at - 2)):1}" = " " ] && [ "${line:$((at - 1)):1}" != " " ] ||
      fail "stats --list: column '$column' not aligned: $(cat list.txt)"
  done < <(tail -n +2 list.txt)
done
"$sortie" stats c.db --list --format json > list.json
grep -q '^{"campaigns": \[$' list.json && [ "$(grep -c '"id": ' list.json)" -eq 2 ] ||
  fail "stats --list --format json: $(cat list.json)"

# One CSV row per trial; intervals in the table; a warning on a two-trial bootstrap.
"$sortie" stats c.db --campaign 1 --format csv > trials.csv 2> err
[ "$(wc -l < trials.csv)" -eq 3 ] && head -1 trials.csv | grep -q '^campaign,trial,seed,outcome,' ||
  fail "stats --format csv is not one row per trial: $(cat trials.csv)"
[ "$(cut -d, -f1-3 trials.csv | tail -n +2 | tr '\n' ' ')" = "1,0,1 1,1,2 " ] ||
  fail "stats --format csv rows: $(cat trials.csv)"
grep -qF "warning: campaign 1: the bootstrap intervals of the tracking errors rest on 2 trials" err ||
  fail "no few-trial warning: $(cat err)"
"$sortie" stats c.db --campaign 1 > table.txt 2> /dev/null
grep -qE '^    95% Wilson +\[[0-9.]+, [0-9.]+\]%$' table.txt ||
  fail "no Wilson interval row: $(cat table.txt)"
grep -qE '^    95% Clopper-Pearson +\[' table.txt || fail "no Clopper-Pearson row"
"$sortie" stats c.db --campaign 1 --format csv-metrics | grep -q '^metric,unit,campaign_1$' ||
  fail "csv-metrics"

# check --list-behaviours --format json: a JSON document naming every behaviour of the text list.
"$sortie" check --list-behaviours > behaviours.txt
"$sortie" check --list-behaviours --format json > behaviours.json
grep -q '^{"robot": "uav_arm", "behaviours": \[$' behaviours.json ||
  fail "--list-behaviours json: $(head -3 behaviours.json)"
[ "$(grep -c '^  {"name": ' behaviours.json)" -eq "$(grep -c '^[a-z]' behaviours.txt)" ] ||
  fail "--list-behaviours json and text list different behaviours"

# The man page (generated from the help) and the completion (asking the binary).
if [ -n "$man_page" ]; then
  [ -s "$man_page" ] || fail "no man page at $man_page"
  grep -q '^\.TH SORTIE 1' "$man_page" && grep -q '^\.SS sortie stats' "$man_page" ||
    fail "man page lacks its header or a command"
  grep -q '^\.B \\-\\-db FILE' "$man_page" || fail "man page lacks run's --db FILE"
fi
# shellcheck source=/dev/null
source "$source_dir/scripts/sortie-completion.bash"
COMP_WORDS=("$sortie" st)
COMP_CWORD=1
_sortie
[ "${COMPREPLY[*]}" = "stats" ] || fail "completion of 'st': ${COMPREPLY[*]}"
COMP_WORDS=("$sortie" run --con)
COMP_CWORD=2
_sortie
[ "${COMPREPLY[*]}" = "--controller" ] || fail "completion of 'run --con': ${COMPREPLY[*]}"
echo "cli usage: all checks passed"
