// The physics peer of world/Simulation (issue 22): the same scene, built from the same world file,
// in MuJoCo (Debian's libmujoco-dev 2.2.2), so that Bullet's and MuJoCo's cost per step are
// measured side by side in one run (world_mujoco_bench) and their resting states compared
// (mujoco_scene_test). Test and benchmark code only: never linked into sortie.
//
// The model (MJCF text, MujocoSceneXml): every static object of the world (floor, walls, ceiling,
// table, shelf boards, obstacles) as a box / cylinder / sphere / capsule geom of the world body;
// each package a free body (box of its size, mass and friction); the quadrotor a free body (the
// robot description's mass, diagonal inertia and collision box) carrying the 2-DOF arm as two
// hinge joints about body +y (angles as in world/robot_model.h: the link direction is
// Ry(angle) e_x) with capsule links and the gripper disc, each joint driven by a velocity servo
// limited to joint_max_torque. Robot parts do not collide with one another (as in Bullet), only
// with the world and the packages. MuJoCo's own solver defaults (Newton, up to 100 iterations
// with early exit, pyramidal friction cones); the step is Simulation's (1 ms).
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::peer {

// The MJCF of `world`, the arm starting at (shoulder, elbow) rad.
std::string MujocoSceneXml(const world::WorldDescription& world, double time_step = 1e-3);

// The attitude hold that keeps a hovering quadrotor level in both engines (the arm's weight,
// off the body's centre, would tip it over within half a second): a PD torque, world frame, N m,
// from the body's rotation and world-frame angular velocity (natural frequency 20 rad/s, damping
// ratio 1, for the description's roll/pitch inertia). Yaw is only damped.
Eigen::Vector3d LevellingTorque(const world::RobotDescription& robot,
                                const Eigen::Matrix3d& rotation,
                                const Eigen::Vector3d& angular_velocity);

// One Bullet step of `sim` under `thrust` N and the LevellingTorque, as MujocoScene::Step.
void StepLevelled(world::Simulation& sim, const world::RobotDescription& robot, double thrust);

// A compiled model and its data; throws std::runtime_error with MuJoCo's message if the model
// does not compile.
class MujocoScene {
 public:
  MujocoScene(const world::WorldDescription& world, double shoulder, double elbow,
              double time_step = 1e-3);
  ~MujocoScene();
  MujocoScene(const MujocoScene&) = delete;
  MujocoScene& operator=(const MujocoScene&) = delete;

  // As Simulation::SetRotorWrench: `thrust` N along body +z on the quadrotor's centre, held, and
  // each Step the LevellingTorque.
  void SetThrust(double thrust);
  // As Simulation::SetJointTargets: each joint moves towards its target at most at the robot's
  // joint speed limit (a proportional servo on the velocity actuators, updated every Step).
  void SetJointTargets(double shoulder, double elbow);
  void Step();
  // Teleports the quadrotor to `position` (level, at rest); the arm keeps its angles.
  void ResetQuadrotor(const Eigen::Vector3d& position);

  Eigen::Vector3d QuadrotorPosition() const;
  Eigen::Vector3d PackagePosition(int index) const;
  double Shoulder() const;
  double Elbow() const;
  double RobotMass() const;  // quadrotor + arm, kg
  const mjModel& model() const { return *model_; }

 private:
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  world::RobotDescription robot_;
  int quadrotor_body_ = -1;
  int shoulder_qpos_ = -1, elbow_qpos_ = -1, shoulder_dof_ = -1, elbow_dof_ = -1;
  std::vector<int> package_bodies_;
  double shoulder_target_ = 0.0, elbow_target_ = 0.0;
  double thrust_ = 0.0;
};

}  // namespace sortie::peer
