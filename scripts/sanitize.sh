#!/usr/bin/env bash
# CI's sanitizer stage, run by .ci/run after scripts/test.sh (which installs the packages, including
# clang and libclang-rt-14-dev, through scripts/setup.sh). Every sanitizer report is fatal.
#   1. GCC, ASan + UBSan + float-cast-overflow (build-asan/): the dsl, controllers, world and hw
#      test suites, and one `sortie run --controller mpc` trial of the real binary. Left out to
#      keep CI under its time budget: benchmarks, the layering test (no run-time code), and
#      app_tests (the largest suite to compile, campaigns of many trials, and the generated
#      Boost.MSM test machines); the MPC trial runs app/ end to end instead.
#   2. clang, UBSan with float-cast-overflow (build-clang/): the dsl, controllers and world suites.
#   3. The libFuzzer harnesses of tests/fuzz (clang, ASan + UBSan), SORTIE_FUZZ_SECONDS each
#      (default 60), all three at once.
#   fast (CI's stage, .ci/run): GCC, ASan + UBSan + float-cast-overflow (build-asan-fast/): the
#      base and dsl suites only (the checker, lexer, parser, interpreter and their robustness
#      corpus), then mission_fuzz under libFuzzer for SORTIE_FUZZ_SECONDS (clang). The full stages
#      above did not fit CI's 45 min on two cores (see .ci/run).
# Prints each stage's wall time. SORTIE_JOBS (default: nproc) sets build and test parallelism;
# SORTIE_SANITIZE_STAGES (default "asan clang fuzz") picks stages.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

jobs=${SORTIE_JOBS:-$(nproc)}
fuzz_seconds=${SORTIE_FUZZ_SECONDS:-60}
stages=${SORTIE_SANITIZE_STAGES:-asan clang fuzz}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# Sanitizer failures get their own exit codes, so that they cannot pass for a failed trial (1).
export ASAN_OPTIONS=${ASAN_OPTIONS:-exitcode=97:detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:exitcode=98}

timings=()
stage_start=0
begin() { stage_start=$SECONDS; echo "sanitize: --- $1"; }
end() {
  local took=$((SECONDS - stage_start))
  timings+=("$(printf '%-44s %4d s' "$1" "$took")")
  echo "sanitize: $1: ${took} s"
}
wants() { [[ " $stages " == *" $1 "* ]]; }

# -O2 as in the normal build (at -O1, GCC's UBSan did not see the invalid enum load of the
# DdpSolver bug that -O2 shows), -g1 for stack traces with line numbers at less compile time.
configure() {  # configure DIR ARGS...
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DSORTIE_BUILD_BENCHMARKS=OFF \
    "$@" > "$scratch/configure.log" || { cat "$scratch/configure.log"; return 1; }
}

if wants fast; then
  begin "fast: gcc asan+ubsan build (base, dsl)"
  configure build-asan-fast -DCMAKE_CXX_COMPILER=g++ \
    -DSORTIE_SANITIZE=address,undefined,float-cast-overflow
  cmake --build build-asan-fast -j "$jobs" --target base_tests dsl_tests
  end "fast: gcc asan+ubsan build (base, dsl)"
  begin "fast: gcc asan+ubsan tests (base, dsl)"
  build-asan-fast/tests/base_tests --gtest_brief=1
  build-asan-fast/tests/dsl_tests --gtest_brief=1
  end "fast: gcc asan+ubsan tests (base, dsl)"
  begin "fast: libFuzzer build (mission_fuzz)"
  configure build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSORTIE_FUZZ=ON -DSORTIE_BUILD_TESTS=ON
  cmake --build build-fuzz -j "$jobs" --target mission_fuzz
  end "fast: libFuzzer build (mission_fuzz)"
  begin "fast: mission_fuzz ${fuzz_seconds} s"
  mkdir -p "$scratch/mission_fuzz" build-fuzz/artifacts
  if ! build-fuzz/tests/fuzz/mission_fuzz -dict="$root/tests/fuzz/mission.dict" \
      -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$root/build-fuzz/artifacts/mission_fuzz-" \
      "$scratch/mission_fuzz" "$root/tests/fuzz/corpus" > "$scratch/mission_fuzz.log" 2>&1; then
    echo "sanitize: mission_fuzz found a failure (input in build-fuzz/artifacts/):" >&2
    tail -60 "$scratch/mission_fuzz.log" >&2
    exit 1
  fi
  echo "sanitize: mission_fuzz: $(grep -m1 'stat::number_of_executed_units' "$scratch/mission_fuzz.log" || true)"
  end "fast: mission_fuzz ${fuzz_seconds} s"
fi

if wants asan; then
  begin "gcc asan+ubsan: build"
  configure build-asan -DCMAKE_CXX_COMPILER=g++ -DSORTIE_SANITIZE=address,undefined,float-cast-overflow
  cmake --build build-asan -j "$jobs" --target dsl_tests controllers_tests world_tests hw_tests \
    sortie
  end "gcc asan+ubsan: build"

  begin "gcc asan+ubsan: tests"
  # Only the test programs built above are registered (gtest_discover_tests runs after a build),
  # plus the shell tests of the sortie binary (tests/app/cli/*.sh), which run it under ASan.
  ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 900
  end "gcc asan+ubsan: tests"

  begin "gcc asan+ubsan: one --controller mpc trial"
  status=0
  build-asan/sortie run missions/pick_place.mission --seed 7 --controller mpc \
    --db "$scratch/mpc.db" > "$scratch/mpc.out" 2>&1 || status=$?
  cat "$scratch/mpc.out"
  if [ "$status" -ne 0 ] || grep -q "runtime error\|AddressSanitizer\|LeakSanitizer" "$scratch/mpc.out"; then
    echo "sanitize: the --controller mpc trial failed (exit $status) under ASan/UBSan" >&2
    exit 1
  fi
  end "gcc asan+ubsan: one --controller mpc trial"
fi

if wants clang; then
  begin "clang ubsan+float-cast-overflow: build"
  configure build-clang -DCMAKE_CXX_COMPILER=clang++ -DSORTIE_SANITIZE=undefined,float-cast-overflow
  cmake --build build-clang -j "$jobs" --target dsl_tests controllers_tests world_tests
  end "clang ubsan+float-cast-overflow: build"

  begin "clang ubsan+float-cast-overflow: tests"
  # The shell tests of the sortie binary need `sortie`, which this stage does not build.
  ctest --test-dir build-clang --output-on-failure -j "$jobs" --timeout 900 \
    -E '^(RunSignals|RunExitCodes|RunResume|CliFiles|CliUsage)[.]'
  end "clang ubsan+float-cast-overflow: tests"
fi

if wants fuzz; then
  begin "libFuzzer: build"
  configure build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSORTIE_FUZZ=ON -DSORTIE_BUILD_TESTS=ON
  cmake --build build-fuzz -j "$jobs" --target mission_fuzz world_fuzz octomap_fuzz
  end "libFuzzer: build"

  begin "libFuzzer: ${fuzz_seconds} s per harness"
  # tests/fuzz is a subdirectory of tests/: SORTIE_BUILD_TESTS stays ON, only the harnesses build.
  # The first corpus directory receives new inputs: a scratch one; the seeds are read only.
  declare -A seeds=([mission_fuzz]="tests/fuzz/corpus" [world_fuzz]="missions/worlds"
                    [octomap_fuzz]="tests/fuzz/octomap_corpus")
  harnesses=(mission_fuzz world_fuzz octomap_fuzz)
  mkdir -p build-fuzz/artifacts
  pids=()
  for harness in "${harnesses[@]}"; do
    mkdir -p "$scratch/$harness"
    dict=()
    [ "$harness" = mission_fuzz ] && dict=(-dict="$root/tests/fuzz/mission.dict")
    "$root/build-fuzz/tests/fuzz/$harness" "${dict[@]}" -max_total_time="$fuzz_seconds" \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$root/build-fuzz/artifacts/$harness-" \
      "$scratch/$harness" "$root/${seeds[$harness]}" > "$scratch/$harness.log" 2>&1 &
    pids+=("$!")
  done
  failed=0
  for i in "${!harnesses[@]}"; do
    harness=${harnesses[$i]}
    if wait "${pids[$i]}"; then
      echo "sanitize: $harness: $(grep -m1 'stat::number_of_executed_units' "$scratch/$harness.log" || true)"
    else
      failed=1
      echo "sanitize: $harness found a failure (input in build-fuzz/artifacts/):" >&2
      tail -60 "$scratch/$harness.log" >&2
    fi
  done
  [ "$failed" -eq 0 ] || exit 1
  end "libFuzzer: ${fuzz_seconds} s per harness"
fi

echo "sanitize: all stages passed; wall times:"
printf '  %s\n' "${timings[@]}"
