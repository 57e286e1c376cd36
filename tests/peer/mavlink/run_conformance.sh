#!/usr/bin/env bash
# ctest's mavlink_node_conformance: installs node-mavlink and mavlink-mappings from the committed
# lock file (npm ci, into WORK_DIR, again only when the lock file changed) and runs
# conformance.js against sortie's codec helper. Exit 77 (skipped) when node or npm is absent.
set -euo pipefail
helper=$1
work_dir=$2
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  echo "SKIPPED: node and npm are needed for the node-mavlink conformance test"
  exit 77
fi
mkdir -p "$work_dir"
cp "$here/package.json" "$here/package-lock.json" "$here/conformance.js" "$work_dir/"
stamp="$work_dir/node_modules/.sortie-lock-sha256"
want=$(sha256sum "$here/package-lock.json" | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  (cd "$work_dir" && npm ci --no-audit --no-fund --loglevel=error)
  echo "$want" > "$stamp"
fi
cd "$work_dir"
exec node conformance.js "$helper"
