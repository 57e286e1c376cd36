#!/usr/bin/env bash
# The sanitizer stages, run by .ci/run after scripts/test.sh (which installs the packages, including
# clang and libclang-rt-14-dev, through scripts/setup.sh). Every sanitizer report is fatal.
#   fast (CI's stage, .ci/run, issue 17: "the ASan/UBSan suite and the libFuzzer target for a
#      bounded time on every submission, including a --controller mpc trial"):
#      1. GCC, ASan + UBSan + float-cast-overflow (build-asan/, shared with `asan`): the base,
#         dsl, controllers and hw suites, run as programs (no ctest: the shell tests of the
#         binary and the world suite are `asan`'s), and the real `sortie` binary flying one
#         `sortie run --controller mpc` trial (mpc_trial, the same step as `asan`'s).
#      2. clang libFuzzer + ASan + UBSan (build-fuzz/): mission_fuzz and mavlink_fuzz, at once,
#         SORTIE_FUZZ_SECONDS each, with -rss_limit_mb (run_fuzzers, the same step as `fuzz`'s).
#      (`fast-asan` and `fast-fuzz` are its two halves alone.)
#   asan: GCC, ASan + UBSan + float-cast-overflow (build-asan/): the dsl, controllers, world and
#      hw test suites, the shell tests of the sortie binary (tests/app/cli/*.sh, $binary_tests)
#      under ASan, and the --controller mpc trial. Left out: benchmarks, the layering test (no
#      run-time code), and app_tests (the largest suite to compile, campaigns of many trials, and
#      the generated Boost.MSM test machines); the MPC trial and the shell tests run app/ end to
#      end instead.
#   clang: clang, UBSan with float-cast-overflow (build-clang/): the dsl, controllers and world
#      suites.
#   fuzz: every libFuzzer harness of tests/fuzz (clang, ASan + UBSan), SORTIE_FUZZ_SECONDS each
#      (default 60), all at once.
# Prints each stage's wall time. SORTIE_JOBS (default: nproc) sets build and test parallelism;
# SORTIE_SANITIZE_STAGES (default "asan clang fuzz") picks stages; SORTIE_FAST_SUITES (default
# "base_tests dsl_tests controllers_tests hw_tests") the test programs of the fast stage.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

jobs=${SORTIE_JOBS:-$(nproc)}
fuzz_seconds=${SORTIE_FUZZ_SECONDS:-60}
stages=${SORTIE_SANITIZE_STAGES:-asan clang fuzz}
# The suites of the fast stage: fewer compile faster (the suites themselves run in seconds).
fast_suites_list=${SORTIE_FAST_SUITES:-base_tests dsl_tests controllers_tests hw_tests}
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

asan_configure() {
  configure build-asan -DCMAKE_CXX_COMPILER=g++ -DSORTIE_SANITIZE=address,undefined,float-cast-overflow
}
fuzz_configure() {
  # tests/fuzz is a subdirectory of tests/: SORTIE_BUILD_TESTS stays ON, only the harnesses build.
  configure build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DSORTIE_FUZZ=ON -DSORTIE_BUILD_TESTS=ON
}

# run_suites DIR SUITE...: the GoogleTest programs DIR/tests/SUITE, run directly (a ctest of DIR
# would also list the tests of programs this stage did not build).
run_suites() {
  local dir=$1 suite
  shift
  for suite in "$@"; do
    "$dir/tests/$suite" --gtest_brief=1
  done
}
# The shell tests of the sortie binary (tests/app/cli/*.sh): run it, under the sanitizers, end
# to end (signals, resume, merge, exit codes, file safety, usage and man page, replay).
binary_tests='^(RunSignals|RunResume|Merge|RunExitCodes|CliFiles|CliUsage|Replay)[.]'

# One `sortie run --controller mpc` trial of build-asan's real binary (issue 17: every MPC trial
# once aborted under ASan/UBSan, from an uninitialised Eigen::LLT in DdpSolver). What is checked
# is the code, not the mission: exit 0 (success) or 1 (the trial failed) both pass; 2 and above
# (bad input, an internal error, 97/98 from the sanitizers) and any sanitizer report fail.
# --max-time bounds it: under ASan a simulated second of the 100 Hz MPC costs about 2.4 s of wall
# (150 s took 360 s), so 60 s covers take-off, the marker search and the first approach.
mpc_trial() {
  local status=0
  build-asan/sortie run missions/pick_place.mission --seed 7 --controller mpc --max-time 60 \
    --db "$scratch/mpc.db" > "$scratch/mpc.out" 2>&1 || status=$?
  cat "$scratch/mpc.out"
  if [ "$status" -gt 1 ] || grep -q "runtime error\|AddressSanitizer\|LeakSanitizer" "$scratch/mpc.out"; then
    echo "sanitize: the --controller mpc trial failed (exit $status) under ASan/UBSan" >&2
    exit 1
  fi
}

# run_fuzzers SECONDS HARNESS...: build-fuzz's harnesses at once, SECONDS each, from their seed
# corpora (read only; the first corpus directory, receiving new inputs, is a scratch one).
declare -A fuzz_seeds=([mission_fuzz]="tests/fuzz/corpus" [world_fuzz]="missions/worlds"
                       [octomap_fuzz]="tests/fuzz/octomap_corpus"
                       [mavlink_fuzz]="tests/fuzz/mavlink_corpus" [dynamixel_packet_fuzz]="")
run_fuzzers() {
  local seconds=$1
  shift
  local harnesses=("$@") pids=() failed=0 harness i
  mkdir -p build-fuzz/artifacts
  for harness in "${harnesses[@]}"; do
    mkdir -p "$scratch/$harness"
    local extra=()
    [ "$harness" = mission_fuzz ] && extra+=(-dict="$root/tests/fuzz/mission.dict")
    [ -n "${fuzz_seeds[$harness]}" ] && extra+=("$root/${fuzz_seeds[$harness]}")
    "$root/build-fuzz/tests/fuzz/$harness" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$root/build-fuzz/artifacts/$harness-" "$scratch/$harness" "${extra[@]}" \
      > "$scratch/$harness.log" 2>&1 &
    pids+=("$!")
  done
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
}

if wants fast || wants fast-asan; then
  begin "fast: gcc asan+ubsan build (${fast_suites_list// /, }, sortie)"
  asan_configure
  read -r -a fast_suites <<< "$fast_suites_list"
  cmake --build build-asan -j "$jobs" --target "${fast_suites[@]}" sortie
  end "fast: gcc asan+ubsan build (${fast_suites_list// /, }, sortie)"
  begin "fast: gcc asan+ubsan tests (${fast_suites_list// /, })"
  run_suites build-asan "${fast_suites[@]}"
  end "fast: gcc asan+ubsan tests (${fast_suites_list// /, })"
  begin "fast: gcc asan+ubsan: one --controller mpc trial"
  mpc_trial
  end "fast: gcc asan+ubsan: one --controller mpc trial"
fi
if wants fast || wants fast-fuzz; then
  begin "fast: libFuzzer build (mission_fuzz, mavlink_fuzz)"
  fuzz_configure
  cmake --build build-fuzz -j "$jobs" --target mission_fuzz mavlink_fuzz
  end "fast: libFuzzer build (mission_fuzz, mavlink_fuzz)"
  begin "fast: mission_fuzz, mavlink_fuzz ${fuzz_seconds} s at once"
  run_fuzzers "$fuzz_seconds" mission_fuzz mavlink_fuzz
  end "fast: mission_fuzz, mavlink_fuzz ${fuzz_seconds} s at once"
fi

if wants asan; then
  begin "gcc asan+ubsan: build"
  asan_configure
  asan_suites=(dsl_tests controllers_tests world_tests hw_tests)
  cmake --build build-asan -j "$jobs" --target "${asan_suites[@]}" sortie sortie_man
  end "gcc asan+ubsan: build"

  begin "gcc asan+ubsan: tests"
  run_suites build-asan "${asan_suites[@]}"
  ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 900 -R "$binary_tests"
  end "gcc asan+ubsan: tests"

  begin "gcc asan+ubsan: one --controller mpc trial"
  mpc_trial
  end "gcc asan+ubsan: one --controller mpc trial"
fi

if wants clang; then
  begin "clang ubsan+float-cast-overflow: build"
  configure build-clang -DCMAKE_CXX_COMPILER=clang++ -DSORTIE_SANITIZE=undefined,float-cast-overflow
  clang_suites=(dsl_tests controllers_tests world_tests)
  cmake --build build-clang -j "$jobs" --target "${clang_suites[@]}"
  end "clang ubsan+float-cast-overflow: build"

  begin "clang ubsan+float-cast-overflow: tests"
  run_suites build-clang "${clang_suites[@]}"
  end "clang ubsan+float-cast-overflow: tests"
fi

if wants fuzz; then
  harnesses=(mission_fuzz world_fuzz octomap_fuzz mavlink_fuzz dynamixel_packet_fuzz)
  begin "libFuzzer: build"
  fuzz_configure
  cmake --build build-fuzz -j "$jobs" --target "${harnesses[@]}"
  end "libFuzzer: build"

  begin "libFuzzer: ${fuzz_seconds} s per harness"
  run_fuzzers "$fuzz_seconds" "${harnesses[@]}"
  end "libFuzzer: ${fuzz_seconds} s per harness"
fi

echo "sanitize: all stages passed; wall times:"
printf '  %s\n' "${timings[@]}"
