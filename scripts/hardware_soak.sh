#!/usr/bin/env bash
# The wall-clock hardware runs under CPU load: runs each of the two long HardwareRunTest flights
# (the arm and gripper over DYNAMIXEL; pick-and-place with the camera over MAVLink) RUNS times
# beside two busy-loop CPU burners, and prints the pass counts and, per failed run, the vehicle's
# and the run's verdict lines (Offboard lost / no COMMAND_ACK / the trial's detail).
#   usage: scripts/hardware_soak.sh [BUILD_DIR] [RUNS] [OUT_DIR]   (defaults: build 5 a temp dir)
# Long (about 8 min for 5 runs): run it when nothing else needs the cores.
set -u
build=${1:-build}
runs=${2:-5}
out=${3:-$(mktemp -d)}
binary="$build/tests/app_hardware_tests"
[[ -x $binary ]] || { echo "no $binary: build app_hardware_tests and sortie first" >&2; exit 2; }
mkdir -p "$out"
sh -c 'while :; do :; done' &
burner1=$!
sh -c 'while :; do :; done' &
burner2=$!
trap 'kill "$burner1" "$burner2" 2>/dev/null' EXIT
for test in FliesWithTheArmAndGripperOverDynamixelOnTheVehiclesServoBus \
            FliesPickAndPlaceWithTheCameraOverMavlinkAndPlacesThePackage; do
  pass=0
  for i in $(seq 1 "$runs"); do
    log="$out/$test.$i.log"
    if "$binary" --gtest_filter="HardwareRunTest.$test" > "$log" 2>&1; then
      pass=$((pass + 1))
      echo "$test run $i: pass"
    else
      echo "$test run $i: FAIL (offboard lost: $(grep -q 'Offboard lost' "$log" && echo yes || echo no)," \
           "no COMMAND_ACK: $(grep -q 'no COMMAND_ACK' "$log" && echo yes || echo no))" \
           "$(grep -m1 '  detail  ' "$log" | sed 's/^ *//')"
    fi
  done
  echo "$test: $pass/$runs passed (logs in $out)"
done
