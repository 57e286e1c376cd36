// Shared fixtures for the world tests: small worlds built in code, the shipped worlds, and a
// position-holding flight controller (a stand-in for the autopilot of hw/sim) to fly the
// simulated robot where a test needs it.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <optional>
#include <random>
#include <string>

#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::world::testing {

inline std::filesystem::path WorldsDir() {
  return std::filesystem::path(SORTIE_SOURCE_DIR) / "missions" / "worlds";
}

// The shipped warehouse with the ideal plant (no [plant] effects): the rigid-body specification.
inline WorldDescription IdealWarehouse() {
  WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  world.plant = PlantDescription{};
  return world;
}

// Every package of `sim` lifted by `lift` (m) off where it rests and turned by random angles of
// up to 0.6 rad about x, y and z (seeded by `rng`): boxes in every orientation, free to tilt.
inline void TiltPackages(Simulation& sim, std::mt19937_64& rng, double lift) {
  std::uniform_real_distribution<double> angle(-0.6, 0.6);
  for (int i = 0; i < sim.package_count(); ++i) {
    Eigen::Isometry3d pose = sim.PackageState(i).pose;
    pose.linear() = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix();
    pose.translation().z() += lift;
    sim.SetPackagePose(i, pose);
  }
}

// A 6 x 6 x 3 m room with no objects; the robot starts landed at the origin.
inline WorldDescription EmptyWorld() {
  WorldDescription world;
  world.name = "empty";
  world.start_pose = MakePose({0.0, 0.0, world.robot.body_half_extents.z()});
  return world;
}

// Holds a position and zero yaw: PID on position giving a desired acceleration (6.1), thrust
// and tilt from it (6.3), and a PD on the attitude error turning it into body torques.
class HoldController {
 public:
  void Reset() { integral_.setZero(); }

  void Apply(Simulation& sim, const Eigen::Vector3d& target,
             const Eigen::Vector3d& target_velocity = Eigen::Vector3d::Zero()) {
    const BodyState state = sim.QuadrotorState();
    const double dt = sim.time_step();
    const Eigen::Vector3d error = target - state.pose.translation();
    integral_ += error * dt;
    const Eigen::Vector3d g(0, 0, sim.world().gravity);
    const Eigen::Vector3d a_d = kp_ * error + kd_ * (target_velocity - state.linear_velocity) +
                                ki_ * integral_ + g;  // (6.1) plus g
    const Eigen::Matrix3d rotation = state.pose.linear();
    const double thrust = sim.RobotMass() * a_d.dot(rotation.col(2));
    const Eigen::Vector3d b3 = a_d.normalized();
    const Eigen::Vector3d b2 = b3.cross(Eigen::Vector3d::UnitX()).normalized();
    Eigen::Matrix3d desired;
    desired.col(0) = b2.cross(b3);
    desired.col(1) = b2;
    desired.col(2) = b3;
    const Eigen::Matrix3d e = desired.transpose() * rotation - rotation.transpose() * desired;
    const Eigen::Vector3d e_r = 0.5 * Eigen::Vector3d(e(2, 1), e(0, 2), e(1, 0));
    const Eigen::Vector3d omega_body = rotation.transpose() * state.angular_velocity;
    sim.SetRotorWrench(thrust, -k_r_ * e_r - k_w_ * omega_body);
  }

  // Flies to `target` in a straight line at `speed` and holds it for `settle` seconds.
  void FlyTo(Simulation& sim, const Eigen::Vector3d& target, double speed, double settle) {
    const Eigen::Vector3d start = setpoint_.value_or(sim.QuadrotorState().pose.translation());
    const double duration = (target - start).norm() / speed;
    const int steps = std::max(1, static_cast<int>(duration / sim.time_step()));
    const Eigen::Vector3d velocity = (target - start) / (steps * sim.time_step());
    for (int i = 1; i <= steps; ++i) {
      const Eigen::Vector3d point = start + (target - start) * (double(i) / steps);
      Apply(sim, point, velocity);
      sim.Step();
    }
    setpoint_ = target;
    Hold(sim, target, settle);
  }

  void Hold(Simulation& sim, const Eigen::Vector3d& target, double seconds) {
    setpoint_ = target;
    const int steps = static_cast<int>(seconds / sim.time_step());
    for (int i = 0; i < steps; ++i) {
      Apply(sim, target);
      sim.Step();
    }
  }

 private:
  double kp_ = 12.0, kd_ = 7.0, ki_ = 4.0;
  double k_r_ = 60.0, k_w_ = 4.0;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> setpoint_;
};

}  // namespace sortie::world::testing
