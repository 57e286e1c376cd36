// A small world for the simulated-hardware tests: a table with one package whose marker and
// mating plate face the robot, a static marker, and the robot on the floor in front.
#pragma once

#include <functional>

#include "hw/sim/sim_hardware.h"
#include "world/geometry.h"
#include "world/robot_model.h"

namespace sortie::hw::sim::testing {

inline constexpr int kPackageMarker = 11;
inline constexpr int kStaticMarker = 31;
inline const JointVector kReachJoints{0.5, -0.5};  // forearm horizontal, forward

inline world::WorldDescription TestWorld() {
  world::WorldDescription w;
  w.name = "hw_test";
  w.statics.push_back({"table", world::Shape::Box(Eigen::Vector3d(0.6, 0.8, 0.7)),
                       world::MakePose(Eigen::Vector3d(1.5, 0.0, 0.35)), 0.8});
  world::Package package;
  package.name = "box_1";
  package.size = Eigen::Vector3d(0.15, 0.15, 0.10);
  package.mass = 0.15;
  package.marker_id = kPackageMarker;
  package.marker_size = 0.06;
  package.marker_in_package = world::FaceFrame(package.HalfExtents(), world::BoxFace::kMinusX);
  package.plate_face = world::BoxFace::kMinusX;
  package.plate_in_package = world::FaceFrame(package.HalfExtents(), world::BoxFace::kMinusX);
  package.pose = world::MakePose(Eigen::Vector3d(1.3, 0.0, 0.7 + 0.05 + 0.001));
  w.packages.push_back(package);
  world::Marker marker;
  marker.id = kStaticMarker;
  marker.size = 0.1;
  marker.pose = world::FaceFrame(Eigen::Vector3d(0.3, 0.4, 0.35), world::BoxFace::kMinusX);
  marker.pose = world::MakePose(Eigen::Vector3d(1.5, 0.0, 0.35)) * marker.pose;
  w.markers.push_back(marker);
  w.start_pose = world::MakePose(Eigen::Vector3d(0.0, 0.0, 0.155));
  return w;
}

// Steps while teleporting the body to `pose` (at rest) before every step: a test harness that
// stands in for a perfect position controller.
inline void HoldAt(SimHardware& hardware, const Eigen::Isometry3d& pose, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / hardware.simulation().time_step()));
  for (int i = 0; i < steps; ++i) {
    world::BodyState state;
    state.pose = pose;
    hardware.simulation().SetQuadrotorState(state);
    hardware.Step();
  }
}

// The body pose (level) that puts the end effector 5 mm in front of the package's plate with
// the arm at kReachJoints.
inline Eigen::Isometry3d GraspPose(const world::WorldDescription& world) {
  const world::Package& package = world.packages[0];
  const Eigen::Isometry3d plate = package.pose * package.plate_in_package;
  const world::ArmPoint effector =
      world::EndEffectorInBody(world.robot, kReachJoints.x(), kReachJoints.y());
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translation() = plate.translation() + 0.005 * plate.linear().col(2) - effector.position;
  return body;
}

// A pose 1.3 m in front of the package at 1 m height, the package marker in view.
inline Eigen::Isometry3d ViewingPose() { return world::MakePose(Eigen::Vector3d(0.0, 0.0, 1.0)); }

}  // namespace sortie::hw::sim::testing
