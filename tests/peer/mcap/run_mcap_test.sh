#!/usr/bin/env bash
# ctest's mcap_export_node_reader: one trial with samples, `sortie export` to MCAP, then
# @mcap/core (npm ci from the committed lock file into WORK_DIR, again only when the lock file
# changed) reads it and compares every channel and message count with the database.
# Usage: run_mcap_test.sh SORTIE_BINARY SOURCE_DIR WORK_DIR. Exit 77 (skipped) without node/npm.
set -euo pipefail
sortie=$1
source_dir=$2
work_dir=$3
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  echo "SKIPPED: node and npm are needed for the @mcap/core reader"
  exit 77
fi
mkdir -p "$work_dir"
cp "$here/package.json" "$here/package-lock.json" "$here/mcap_read_test.mjs" "$work_dir/"
stamp="$work_dir/node_modules/.sortie-lock-sha256"
want=$(sha256sum "$here/package-lock.json" | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  (cd "$work_dir" && npm ci --no-audit --no-fund --loglevel=error)
  echo "$want" > "$stamp"
fi
rm -f "$work_dir/trial.db" "$work_dir/trial.db-wal" "$work_dir/trial.db-shm" "$work_dir/trial.mcap"
"$sortie" run "$source_dir/missions/pick_place.mission" --seed 21 --max-time 60 \
  --faults "$source_dir/missions/faults/thesis_mix.toml" --db "$work_dir/trial.db" > /dev/null || true
"$sortie" export "$work_dir/trial.db" 0 -o "$work_dir/trial.mcap"
# Refuses to overwrite what exists.
if "$sortie" export "$work_dir/trial.db" 0 -o "$work_dir/trial.mcap" 2> /dev/null; then
  echo "FAIL: export overwrote an existing file without --force"
  exit 1
fi
cd "$work_dir"
exec node mcap_read_test.mjs trial.mcap trial.db 1 0
