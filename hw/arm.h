// The 2-DOF manipulator (§6.5.3.1): two servos (Dynamixel on the robot) about the body y axis,
// commanded by joint velocities (what the Cartesian end-effector controller sends) or joint
// positions, with named fold poses.
//
// Joint angles follow world/robot_model.h: (shoulder, elbow) in rad, both about body +y;
// (0, 0) is the arm stretched forward, a positive shoulder angle lowers it. Rates in rad/s.
// Times are on the caller's clock.
#pragma once

#include <Eigen/Core>

#include "hw/driver_status.h"

namespace sortie::hw {

inline constexpr int kArmJointCount = 2;
using JointVector = Eigen::Vector2d;  // (shoulder, elbow)

// Named joint configurations; each driver's config gives the angles.
enum class ArmFoldPose {
  kFolded,       // stowed under the body: take-off, landing, transit
  kFoldedRight,  // folded with the elbow bent the other way, clear of the camera's view
  kExtended,     // reaching forward, ready to pick
};

std::string_view ToString(ArmFoldPose pose);

struct ArmJointState {
  double time_s = 0.0;
  JointVector angles = JointVector::Zero();  // rad
  JointVector rates = JointVector::Zero();   // rad/s
  bool powered = false;
  // In position mode (positions or a fold pose): every joint within the driver's tolerance of
  // its target. Always false in velocity mode.
  bool at_target = false;
};

class Arm {
 public:
  virtual ~Arm() = default;

  virtual ArmJointState State() const = 0;
  virtual DriverStatus Status() const = 0;

  // Power: an unpowered arm rejects motion commands (kRejectedNotPowered).
  virtual CommandResult SetPower(bool on) = 0;
  // Joint rates, clamped to the servos' speed limit; held until the next command.
  virtual CommandResult CommandJointVelocities(const JointVector& rates) = 0;
  // Joint targets, clamped to the joint limits; reached at most at the speed limit.
  virtual CommandResult CommandJointPositions(const JointVector& angles) = 0;
  virtual CommandResult Fold(ArmFoldPose pose) = 0;
  // The joint angles of a fold pose on this arm.
  virtual JointVector FoldPoseAngles(ArmFoldPose pose) const = 0;
};

}  // namespace sortie::hw
