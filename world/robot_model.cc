#include "world/robot_model.h"

#include <cmath>

namespace sortie::world {
namespace {

Eigen::Vector3d ArmDirection(double angle) {
  // Ry(angle) e_x.
  return {std::cos(angle), 0.0, -std::sin(angle)};
}

// A frame whose z axis points along `direction` (in the x-z plane) and whose y axis is body y.
Eigen::Matrix3d AxisAlong(const Eigen::Vector3d& direction) {
  Eigen::Matrix3d rotation;
  rotation.col(2) = direction;
  rotation.col(1) = Eigen::Vector3d::UnitY();
  rotation.col(0) = rotation.col(1).cross(rotation.col(2));
  return rotation;
}

}  // namespace

double RobotDescription::TotalMass() const {
  return body_mass + upper_arm_mass + forearm_mass + gripper_mass;
}

Eigen::Isometry3d RobotDescription::DefaultCameraInBody() {
  // Forward-looking, tilted 20 degrees down, at the front of the body.
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
  const double tilt = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d view = ArmDirection(tilt);  // forward and down
  const Eigen::Vector3d right = -Eigen::Vector3d::UnitY();
  camera.linear().col(2) = view;
  camera.linear().col(0) = right;
  camera.linear().col(1) = view.cross(right);
  camera.translation() = Eigen::Vector3d(0.15, 0.0, 0.05);
  return camera;
}

const char* RobotPartName(RobotPart part) {
  switch (part) {
    case RobotPart::kBody:
      return "body";
    case RobotPart::kUpperArm:
      return "upper_arm";
    case RobotPart::kForearm:
      return "forearm";
    case RobotPart::kGripper:
      return "gripper";
  }
  return "?";
}

std::array<Shape, kRobotPartCount> RobotPartShapes(const RobotDescription& robot) {
  return {Shape::Box(2.0 * robot.body_half_extents),
          Shape::Capsule(robot.link_radius, robot.upper_arm_length),
          Shape::Capsule(robot.link_radius, robot.forearm_length),
          Shape::Cylinder(robot.gripper_radius, robot.gripper_length)};
}

std::array<Eigen::Isometry3d, kRobotPartCount> RobotPartPoses(const RobotDescription& robot,
                                                              const RobotConfiguration& config) {
  const Eigen::Vector3d d1 = ArmDirection(config.shoulder);
  const Eigen::Vector3d d2 = ArmDirection(config.shoulder + config.elbow);
  const Eigen::Vector3d shoulder = robot.shoulder_in_body;
  const Eigen::Vector3d elbow = shoulder + robot.upper_arm_length * d1;
  const Eigen::Vector3d wrist = elbow + robot.forearm_length * d2;

  std::array<Eigen::Isometry3d, kRobotPartCount> poses;
  poses[0] = Eigen::Isometry3d::Identity();
  for (int i = 1; i < kRobotPartCount; ++i) poses[i] = Eigen::Isometry3d::Identity();
  poses[1].linear() = AxisAlong(d1);
  poses[1].translation() = shoulder + 0.5 * robot.upper_arm_length * d1;
  poses[2].linear() = AxisAlong(d2);
  poses[2].translation() = elbow + 0.5 * robot.forearm_length * d2;
  poses[3].linear() = AxisAlong(d2);
  poses[3].translation() = wrist + 0.5 * robot.gripper_length * d2;
  for (Eigen::Isometry3d& pose : poses) pose = config.body_pose * pose;
  return poses;
}

ArmPoint EndEffectorInBody(const RobotDescription& robot, double shoulder, double elbow) {
  const Eigen::Vector3d d1 = ArmDirection(shoulder);
  const Eigen::Vector3d d2 = ArmDirection(shoulder + elbow);
  return {robot.shoulder_in_body + robot.upper_arm_length * d1 +
              (robot.forearm_length + robot.gripper_length) * d2,
          d2};
}

ArmPoint EndEffectorInWorld(const RobotDescription& robot, const RobotConfiguration& config) {
  const ArmPoint in_body = EndEffectorInBody(robot, config.shoulder, config.elbow);
  return {config.body_pose * in_body.position, config.body_pose.linear() * in_body.direction};
}

}  // namespace sortie::world
