#include "hw/sim/sim_motion_capture.h"

#include "world/simulation.h"

namespace sortie::hw::sim {

SimMotionCapture::SimMotionCapture(const world::Simulation& simulation, MotionCaptureConfig config,
                                   std::uint64_t trial_seed)
    : simulation_(simulation), model_(config, trial_seed) {}

DriverStatus SimMotionCapture::Status() const { return model_.Status(simulation_.time()); }

void SimMotionCapture::AfterStep() {
  const world::BodyState body = simulation_.QuadrotorState();
  model_.Update(simulation_.time(), body.pose, body.linear_velocity, blocked_);
}

}  // namespace sortie::hw::sim
