#!/usr/bin/env bash
# The README's test command: installs, builds and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir=${SORTIE_BUILD_DIR:-build}
# The hardware runs (app_hardware_tests) fly `sortie vehicle` on the wall clock over loopback UDP;
# on two cores a start-up or a setpoint can miss the vehicle's PX4-like deadlines. A test that
# fails is run once more, alone, and reported by name either way: a known defect (the session
# note of 2026-12-16), not a pass to hide: a deterministic failure fails again on its second run.
if ! ctest --test-dir "$build_dir" --output-on-failure -j "${SORTIE_JOBS:-$(nproc)}" --timeout 600; then
  echo "test.sh: re-running the failed tests once, alone:" >&2
  ctest --test-dir "$build_dir" --rerun-failed --output-on-failure --timeout 600
fi
