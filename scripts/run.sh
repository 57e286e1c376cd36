#!/usr/bin/env bash
# The README's main command: installs, builds and runs `sortie run` with the given arguments
# (none: the default pick-and-place campaign on the shipped warehouse world, into ./sortie.db).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >&2
exec "./${SORTIE_BUILD_DIR:-build}/sortie" run "$@"
