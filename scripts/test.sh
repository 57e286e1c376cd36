#!/usr/bin/env bash
# The README's test command: installs, builds and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir=${SORTIE_BUILD_DIR:-build}
ctest --test-dir "$build_dir" --output-on-failure -j "${SORTIE_JOBS:-$(nproc)}" --timeout 600
