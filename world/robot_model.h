// The aerial manipulator's geometry, mass properties and arm kinematics, shared by the collision
// world and the Bullet simulation (and by hw/sim drivers). Modelled on the thesis's DJI Matrice
// with a custom 2-DOF arm and magnetic gripper (§6.5).
//
// Body frame: origin at the body's centre of mass, x forward, y left, z up (thrust along +z).
// The arm moves in the body x-z plane. Both joints rotate about the body +y axis:
//   upper arm direction  d1 = Ry(shoulder) e_x,  forearm direction  d2 = Ry(shoulder + elbow) e_x,
// so shoulder = elbow = 0 is the arm stretched horizontally forward and a positive shoulder angle
// lowers the arm (shoulder = pi/2 points straight down). With s the shoulder position in the body
// frame, the elbow is at s + l1 d1 and the end effector (the centre of the gripper's magnet face)
// at s + l1 d1 + (l2 + gripper_length) d2. The gripper's face normal is d2.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <numbers>

#include "world/geometry.h"

namespace sortie::world {

struct RobotDescription {
  // Quadrotor body (airframe, battery, computer, camera); the collision box includes the rotors
  // and the landing gear, so the body rests on the floor with its centre half_extents.z() up.
  double body_mass = 2.4;                                   // kg
  Eigen::Vector3d body_half_extents{0.30, 0.30, 0.15};      // m
  Eigen::Vector3d body_inertia_diagonal{0.06, 0.06, 0.10};  // kg m^2, body frame

  // Arm (carbon tubes between Dynamixel servos).
  Eigen::Vector3d shoulder_in_body{0.12, 0.0, -0.10};  // m
  double upper_arm_length = 0.30;                      // l1, m
  double forearm_length = 0.25;                        // l2, m (elbow to gripper base)
  double link_radius = 0.012;                          // m
  double upper_arm_mass = 0.08;                        // kg (incl. elbow servo)
  double forearm_mass = 0.05;                          // kg
  double joint_speed_limit = 0.7;                      // rad/s, both joints
  double joint_max_torque = 2.5;                       // N m
  double shoulder_min = -0.6, shoulder_max = 1.9;      // rad
  double elbow_min = -2.8, elbow_max = 2.8;            // rad

  // Magnetic gripper: a disc at the end of the forearm, axis along d2.
  double gripper_radius = 0.035;  // m
  double gripper_length = 0.04;   // m
  double gripper_mass = 0.06;     // kg
  // Attachment tolerances of the magnet pattern (§6.5.3.2): offset of the end effector from the
  // plate centre within the plate plane, and along the plate normal; and the largest angle
  // between the gripper's face normal and the inward plate normal.
  double attach_parallel_tolerance = 0.03;           // m
  double attach_perpendicular_tolerance = 0.02;      // m
  double attach_max_angle = std::numbers::pi / 4.0;  // rad

  // Onboard camera (PointGrey Flea3), optical frame: z along the view direction, x right, y down.
  Eigen::Isometry3d camera_in_body = DefaultCameraInBody();
  double camera_horizontal_fov = 1.2;  // rad
  double camera_vertical_fov = 0.9;    // rad
  double camera_range = 4.0;           // m

  double TotalMass() const;  // body + arm + gripper, kg
  static Eigen::Isometry3d DefaultCameraInBody();
};

// A robot configuration: what the collision world needs to place the robot's geometry.
struct RobotConfiguration {
  Eigen::Isometry3d body_pose = Eigen::Isometry3d::Identity();  // body frame in world frame
  double shoulder = 0.0;                                        // rad
  double elbow = 0.0;                                           // rad
};

enum class RobotPart { kBody = 0, kUpperArm = 1, kForearm = 2, kGripper = 3 };
inline constexpr int kRobotPartCount = 4;
const char* RobotPartName(RobotPart part);

// The shape of each robot part in its own frame (capsules and the gripper cylinder along z).
std::array<Shape, kRobotPartCount> RobotPartShapes(const RobotDescription& robot);

// World poses of each part's shape frame for a configuration.
std::array<Eigen::Isometry3d, kRobotPartCount> RobotPartPoses(const RobotDescription& robot,
                                                              const RobotConfiguration& config);

struct ArmPoint {
  Eigen::Vector3d position;   // m
  Eigen::Vector3d direction;  // unit, gripper face normal (d2)
};

// End effector (gripper face centre) in the body frame, and in the world frame.
ArmPoint EndEffectorInBody(const RobotDescription& robot, double shoulder, double elbow);
ArmPoint EndEffectorInWorld(const RobotDescription& robot, const RobotConfiguration& config);

}  // namespace sortie::world
