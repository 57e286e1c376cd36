#!/usr/bin/env bash
# Where one trial's CPU time goes (issue 22): perf samples one `sortie run` trial (pick_place,
# seed 1, no faults, samples at 50 Hz, its database written) with DWARF call graphs, and the
# shares of the trial's parts are read from the inclusive ("children") profile:
#   physics        Bullet's btDiscreteDynamicsWorld::stepSimulation, and the analytic
#                  free-flight step (world/free_flight.h) in the steps that fly it
#   world plant    world::Simulation's own step (aerodynamics, magnet, plate switch, crash
#                  check, the free-flight test) without either physics step
#   plant drivers  hw/sim's actuation before the step (autopilot attitude loop and motors, servos,
#                  magnets), turbulence and the fault injector's per-step work
#   sensors        hw/sim after the step: IMU and battery (autopilot), motion capture, camera
#                  (ray casts and PnP), arm and gripper read-backs
#   controllers    the robot system's update at the control rate (estimator, trackers, MPC)
#   behaviours     the engine's tick (interpreter or MSM, behaviours, guards)
#   trace+db       the sample recorder, the trace buffer and the database write
# Shares are of the whole process (loading the mission and world included). Needs perf
# (Debian linux-perf) and a RelWithDebInfo build.
#   usage: tests/bench/trial_profile.sh [SORTIE] [EXTRA RUN ARGS...]
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
sortie="${1:-$here/build/sortie}"
shift || true
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
perf record -q -F 1999 --call-graph dwarf,16384 -o "$work/perf.data" \
  "$sortie" run "$here/missions/pick_place.mission" --seed 1 --db "$work/trial.db" "$@" \
  >/dev/null 2>"$work/run.err" || [ $? -eq 1 ] || { cat "$work/run.err"; exit 1; }  # 1: the mission failed
perf report -i "$work/perf.data" --children --sort symbol -g none --stdio 2>/dev/null \
  | awk '/%/ { share = $1; sub(/%/, "", share); $1 = ""; $2 = ""; $3 = ""; print share "\t" $0 }' \
  >"$work/children.txt"
# share SYMBOL: the inclusive share of the first symbol matching the pattern exactly.
share() {
  awk -F'\t' -v pattern="$1" '{ name = $2; sub(/( +-)* *$/, "", name); sub(/^ +/, "", name) }
    name ~ ("^" pattern "$") { print $1; found = 1; exit } END { if (!found) print 0 }' \
    "$work/children.txt"
}
sum() { awk -v list="$*" 'BEGIN { n = split(list, v, " "); s = 0; for (i = 1; i <= n; ++i) s += v[i]; printf "%.1f", s }'; }
behaviours_symbol='sortie::dsl::Engine::Tick'
physics=$(share 'btDiscreteDynamicsWorld::stepSimulation')
free_flight=$(share 'sortie::world::Simulation::Impl::FreeFlightStep')
world_step=$(share 'sortie::world::Simulation::Impl::Step')
hardware=$(share 'sortie::hw::sim::SimHardware::Step')
after=$(sum "$(share 'sortie::hw::sim::SimAutopilot::AfterStep')" \
  "$(share 'sortie::hw::sim::SimMotionCapture::AfterStep')" \
  "$(share 'sortie::hw::sim::SimTracker::AfterStep')" \
  "$(share 'sortie::hw::sim::SimArm::AfterStep')" \
  "$(share 'sortie::hw::sim::SimGripper::AfterStep')")
controllers=$(share 'sortie::app::RobotSystem::Update')
behaviours=$(share "$behaviours_symbol")
trace_db=$(sum "$(share 'sortie::app::SampleRecorder::Record')" \
  "$(share 'sortie::app::TrialDatabase::WriteTrial')" \
  "$(share 'sortie::app::TrialTraceBuffer::Record')")
printf 'physics (Bullet step)      %5.1f %%\n' "$physics"
printf 'physics (free-flight step) %5.1f %%\n' "$free_flight"
printf 'world plant (Simulation)   %5.1f %%\n' "$(sum "$world_step" "-$physics" "-$free_flight")"
printf 'plant drivers (hw/sim)     %5.1f %%\n' "$(sum "$hardware" "-$world_step" "-$after")"
printf 'sensors (hw/sim)           %5.1f %%\n' "$after"
printf '  of which camera          %5.1f %%\n' "$(share 'sortie::hw::sim::SimTracker::AfterStep')"
printf '    of which planar PnP    %5.1f %%\n' "$(share 'sortie::hw::sim::SolvePlanarPnpCandidates')"
printf '    of which line of sight %5.1f %%\n' "$(share 'sortie::world::Simulation::LineOfSight')"
printf 'controllers                %5.1f %%\n' "$controllers"
printf 'behaviours + engine        %5.1f %%\n' "$behaviours"
printf 'trace + samples + database %5.1f %%\n' "$trace_db"
printf 'whole trial (RunTrial)     %5.1f %%\n' "$(share 'sortie::app::RunTrial')"
