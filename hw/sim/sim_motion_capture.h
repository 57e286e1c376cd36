// The simulated motion-capture system: MotionCaptureModel fed with the Bullet body state every
// step. A fault hook blocks it (no samples: "motion capture lost while gripping").
#pragma once

#include <cstdint>

#include "hw/pose_source.h"
#include "hw/sim/motion_capture_model.h"

namespace sortie::world {
class Simulation;
}

namespace sortie::hw::sim {

class SimMotionCapture final : public PoseSource {
 public:
  SimMotionCapture(const world::Simulation& simulation, MotionCaptureConfig config,
                   std::uint64_t trial_seed);

  std::optional<PoseMeasurement> Latest() const override { return model_.Latest(); }
  DriverStatus Status() const override;
  double RateHz() const override { return model_.config().rate_hz; }

  void AfterStep();
  void set_blocked(bool blocked) { blocked_ = blocked; }
  void set_fault(MotionCaptureFault fault, double extra_latency_s = 0.0) {
    model_.set_fault(fault, extra_latency_s);
  }
  const MotionCaptureModel& model() const { return model_; }

 private:
  const world::Simulation& simulation_;
  MotionCaptureModel model_;
  bool blocked_ = false;
};

}  // namespace sortie::hw::sim
