// `sortie vehicle`: sortie's simulation of a world served as a PX4-like MAVLink vehicle. The
// SimHardware's autopilot is behind a hw::mavlink::VehicleEndpoint; the server advances the
// simulation to the clock's time and polls the endpoint.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "hw/dynamixel/sim_bus_bridge.h"
#include "hw/dynamixel/sim_servo_bus.h"
#include "hw/mavlink/clock.h"
#include "hw/mavlink/vehicle_endpoint.h"
#include "hw/sim/sim_hardware.h"
#include "world/world_file.h"

namespace sortie::app {

// What the simulated vehicle is told to do besides flying (tests of the failsafes over a real
// link, and trying a configuration's failsafes before the field). Times are seconds after the
// vehicle first entered OFFBOARD (the computer's control); negative: never.
struct VehicleBehaviour {
  double pilot_override_after_s = -1.0;  // the pilot flips the mode switch
  double drop_link_after_s = -1.0;       // the radio link is cut for good
  bool refuse_arming = false;
  bool refuse_mode = false;
};

class VehicleServer {
 public:
  // Throws std::runtime_error with the endpoint's reason when it cannot be opened, and
  // hw::sim::FaultScenarioError for faults the world cannot produce. The faults act on the
  // simulated plant and drivers (hw/sim/fault_scenario.h); the vehicle reports what its
  // telemetry shows (battery, attitude, position) and, as a STATUSTEXT, every change of its
  // autopilot's health, as an autopilot's own monitors do.
  VehicleServer(world::WorldDescription world, std::uint64_t seed, const std::string& endpoint,
                const hw::mavlink::Clock& clock, hw::mavlink::VehicleEndpointConfig config = {},
                hw::sim::SimHardwareConfig hardware_config = {},
                const hw::sim::FaultScenario& faults = {}, VehicleBehaviour behaviour = {});

  // Start-up: the endpoint reports MAV_STATE_BOOT (commands temporarily rejected) until the first
  // Step has brought the simulation to the clock's time; then it serves (STANDBY).
  //
  // Advances the simulation to the clock's time (whole world steps) and polls the endpoint, also
  // between world steps whenever kPollPeriodS of wall time has passed, so a long catch-up never
  // leaves commands unanswered. A simulation more than kMaxLagS behind the clock (a loaded
  // machine) skips the excess: it runs slower than the wall clock rather than report ever older
  // states (lag_skipped_s() counts the time skipped). Each
  // frame of the simulated camera (hw/sim/sim_tracker.h: the camera model's projected, noisy
  // markers, occlusion and camera faults included) goes out as it is taken, as LANDING_TARGET
  // messages (hw/mavlink/marker_targets.h): the vehicle's vision companion.
  void Step();
  // Issue 19: serves the simulated arm and gripper as DYNAMIXEL Protocol 2.0 servos on a
  // pseudo-terminal (hw/dynamixel/sim_bus_bridge.h), with the IDs, zero pulses and directions of
  // `config` (the robot.toml the run flies with). Returns the pty's slave path, which a
  // DynamixelArm opens as its serial port. Throws std::runtime_error when no pty can be made.
  std::string ServeServoBus(const hw::dynamixel::ArmGripperConfig& config);
  // The servo bus's instruction counts, "" when none is served: "PING 2, READ 4, ...".
  std::string ServoBusSummary() const;

  // Steps until `stop` is set, waiting on the socket between steps (≤ 2 ms): on a wall clock this
  // runs the simulation in real time.
  void Serve(const std::atomic<bool>& stop);

  hw::mavlink::VehicleEndpoint& endpoint() { return *endpoint_; }
  hw::sim::SimHardware& hardware() { return hardware_; }
  static constexpr double kPollPeriodS = 0.005;
  static constexpr double kMaxLagS = 0.1;
  double lag_skipped_s() const { return lag_skipped_s_; }
  // Camera frames sent as LANDING_TARGET, and the marker sightings in them.
  std::uint64_t camera_frames_sent() const { return camera_frames_sent_; }
  std::uint64_t marker_sightings_sent() const { return marker_sightings_sent_; }

 private:
  const hw::mavlink::Clock& clock_;
  hw::sim::SimHardware hardware_;
  double time_offset_s_;  // simulation time at clock zero
  std::unique_ptr<hw::mavlink::VehicleEndpoint> endpoint_;
  VehicleBehaviour behaviour_;
  std::unique_ptr<hw::dynamixel::SimServoBus> servo_bus_;
  std::unique_ptr<hw::dynamixel::SimBusBridge> bridge_;
  std::optional<double> offboard_since_s_;  // clock time of the first OFFBOARD
  bool overridden_ = false;
  hw::DriverHealth reported_health_ = hw::DriverHealth::kOk;
  void SendCameraFrame();
  std::map<int, double> marker_sizes_;  // id -> side, m
  double last_camera_frame_s_ = -1.0;   // simulation time of the last frame sent
  std::uint64_t camera_frames_sent_ = 0;
  std::uint64_t marker_sightings_sent_ = 0;
  double lag_skipped_s_ = 0.0;
};

}  // namespace sortie::app
