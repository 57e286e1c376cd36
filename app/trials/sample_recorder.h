// SampleRecorder: takes a trial's samples (app/trials/trial_samples.h) from the robot system and
// the simulated hardware, at a fixed rate of simulated time. The trial runner calls Record() after
// the robot system's update on every physics step that is a multiple of the sample period; it
// only reads, so a trial flies the same with samples on or off.
//
// Channels and fields (units after the colon; flags are 0/1):
//   time       t:s (float64)
//   pose       the estimate: x y z:m, roll pitch yaw:rad, vx vy vz:m/s
//   reference  what the tracker follows: x y z:m, yaw:rad, vx vy vz:m/s
//   command    the RPYT command last accepted: roll pitch:rad, yaw_rate:rad/s, thrust: (0-100)
//   arm        shoulder_target elbow_target shoulder elbow:rad
//   estimates  thrust_gain: (6.7)-(6.9), roll_bias pitch_bias:rad (6.10)-(6.11)
//   health     battery:ratio, controller: (0 inactive, 1 tracking, 2 converged, 3 critical),
//              flight_mode: (hw::FlightMode), mocap_valid autopilot_ok arm_ok gripper_ok mocap_ok
//              tracker_ok marker_in_view:
//   gripper    engaged contact:
//   packages   per package NAME of the world: NAME.x NAME.y NAME.z:m, NAME.yaw:rad (true pose)
#pragma once

#include <cstdint>
#include <memory>

#include "app/robot/robot_system.h"
#include "app/trials/trial_samples.h"
#include "hw/sim/sim_hardware.h"
#include "world/world_file.h"

namespace sortie::app {

class SampleRecorder {
 public:
  // `rate_hz` > 0; `physics_step` s is the simulation's step: samples are taken every
  // round(1 / (rate_hz * physics_step)) steps (at least every step).
  SampleRecorder(double rate_hz, double physics_step, const world::WorldDescription& world);
  ~SampleRecorder();
  SampleRecorder(const SampleRecorder&) = delete;
  SampleRecorder& operator=(const SampleRecorder&) = delete;

  // True when step `n` (1, 2, ...) is a sampling step.
  bool Due(std::int64_t n) const { return n % every_ == 0; }
  void Record(double now, const RobotSystem& robot, hw::sim::SimHardware& hardware);
  TrialSamples Finish() const;

 private:
  struct Builders;
  double rate_hz_;
  std::int64_t every_;
  std::unique_ptr<Builders> builders_;
};

}  // namespace sortie::app
