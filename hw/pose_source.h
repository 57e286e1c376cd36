// An external pose source for the quadrotor body: the motion-capture system of §6.5.2 (or a
// simulated one). World frame z up, metres, seconds; the pose is the body frame (x forward, y
// left, z up) in the world frame.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "hw/driver_status.h"

namespace sortie::hw {

struct PoseMeasurement {
  double stamp_s = 0.0;                                    // when the pose was measured
  std::uint64_t sequence = 0;                              // increases by one per delivered sample
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // body in world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // W, m/s, the system's own estimate
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;

  // The latest delivered sample, nullopt before the first. A sample older than the driver's
  // timeout is still returned; Status() says it is stale (kNotResponding).
  virtual std::optional<PoseMeasurement> Latest() const = 0;
  virtual DriverStatus Status() const = 0;
  // Nominal rate of samples, Hz.
  virtual double RateHz() const = 0;
};

}  // namespace sortie::hw
