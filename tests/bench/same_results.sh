#!/usr/bin/env bash
# Bit-identity of two builds' results (issue 22, the third session's speed-ups): both run the same
# pick_place campaign (seeds 1..TRIALS, the default plant, samples on) into their own database,
# and the two sqlite dumps must be equal, byte for byte, after blanking the columns that hold wall
# times, process data or the source hash: campaigns.created and sortie_source, trials.wall_time
# and the whole campaign_runs row (pid, host, process start). Every other column, the samples'
# zlib blobs included, is compared as written.
#   usage: tests/bench/same_results.sh BEFORE_SORTIE AFTER_SORTIE [TRIALS]
# Exit 0 when equal, 1 when not (the first differing lines are printed).
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
before="$1"
after="$2"
trials="${3:-6}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
dump() {
  "$1" run "$here/missions/pick_place.mission" --trials "$trials" --db "$work/$2.db" \
    >"$work/$2.out" 2>&1 || [ $? -eq 1 ] || { cat "$work/$2.out"; exit 2; }
  sqlite3 "$work/$2.db" "UPDATE campaigns SET created = '', sortie_source = '';
    UPDATE trials SET wall_time = 0; DELETE FROM campaign_runs;"
  sqlite3 "$work/$2.db" .dump >"$work/$2.sql"
}
dump "$before" before
dump "$after" after
rows=$(grep -c '^INSERT' "$work/after.sql" || true)
if cmp -s "$work/before.sql" "$work/after.sql"; then
  echo "same: $trials trials, $rows rows, $(wc -c <"$work/after.sql") bytes of dump"
  exit 0
fi
echo "DIFFERENT:"
diff "$work/before.sql" "$work/after.sql" | head -20
exit 1
