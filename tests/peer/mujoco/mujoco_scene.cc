#include "tests/peer/mujoco/mujoco_scene.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "world/robot_model.h"

namespace sortie::peer {

namespace {

std::string Vec(const Eigen::Vector3d& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return buffer;
}

std::string Pose(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "%.17g %.17g %.17g %.17g", q.w(), q.x(), q.y(), q.z());
  return "pos=\"" + Vec(pose.translation()) + "\" quat=\"" + buffer + "\"";
}

// A geom of `shape` in its own frame (MuJoCo's cylinders and capsules are along z, as sortie's).
std::string Geom(const world::Shape& shape) {
  std::ostringstream geom;
  geom.precision(17);
  switch (shape.kind) {
    case world::ShapeKind::kBox:
      geom << "type=\"box\" size=\"" << Vec(shape.half_extents) << "\"";
      break;
    case world::ShapeKind::kCylinder:
      geom << "type=\"cylinder\" size=\"" << shape.radius << " " << 0.5 * shape.length << "\"";
      break;
    case world::ShapeKind::kCapsule:
      geom << "type=\"capsule\" size=\"" << shape.radius << " " << 0.5 * shape.length << "\"";
      break;
    case world::ShapeKind::kSphere:
      geom << "type=\"sphere\" size=\"" << shape.radius << "\"";
      break;
  }
  return geom.str();
}

// Robot geoms (contype 2) touch the world and packages (conaffinity 1), never each other.
constexpr const char* kRobotContact = "contype=\"2\" conaffinity=\"1\"";
constexpr const char* kWorldContact = "contype=\"1\" conaffinity=\"3\"";

}  // namespace

std::string MujocoSceneXml(const world::WorldDescription& world, double time_step) {
  const world::RobotDescription& robot = world.robot;
  std::ostringstream xml;
  xml.precision(17);
  xml << "<mujoco model=\"" << (world.name.empty() ? "sortie" : world.name) << "\">\n"
      << "  <compiler angle=\"radian\"/>\n"
      << "  <option timestep=\"" << time_step << "\" gravity=\"0 0 " << -world.gravity << "\"/>\n"
      << "  <worldbody>\n";
  for (const world::StaticObject& object : world.AllStaticObjects()) {
    xml << "    <geom name=\"" << object.name << "\" " << Geom(object.shape) << " "
        << Pose(object.pose) << " friction=\"" << object.friction << " 0.005 0.0001\" "
        << kWorldContact << "/>\n";
  }
  for (std::size_t i = 0; i < world.packages.size(); ++i) {
    const world::Package& package = world.packages[i];
    xml << "    <body name=\"package_" << i << "\" " << Pose(package.pose) << ">\n"
        << "      <freejoint/>\n"
        << "      <geom type=\"box\" size=\"" << Vec(package.HalfExtents()) << "\" mass=\""
        << package.mass << "\" friction=\"" << package.friction << " 0.005 0.0001\" "
        << kWorldContact << "/>\n"
        << "    </body>\n";
  }
  // The arm at zero angles: both links along body +x from the shoulder.
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  xml << "    <body name=\"quadrotor\" " << Pose(world.start_pose) << ">\n"
      << "      <freejoint/>\n"
      << "      <inertial pos=\"0 0 0\" mass=\"" << robot.body_mass << "\" diaginertia=\""
      << Vec(robot.body_inertia_diagonal) << "\"/>\n"
      << "      <geom type=\"box\" size=\"" << Vec(robot.body_half_extents) << "\" "
      << kRobotContact << "/>\n"
      << "      <body name=\"upper_arm\" pos=\"" << Vec(robot.shoulder_in_body) << "\">\n"
      << "        <joint name=\"shoulder\" type=\"hinge\" axis=\"0 1 0\" limited=\"true\" range=\""
      << robot.shoulder_min << " " << robot.shoulder_max << "\"/>\n"
      << "        <geom type=\"capsule\" fromto=\"0 0 0 " << Vec(robot.upper_arm_length * x)
      << "\" size=\"" << robot.link_radius << "\" mass=\"" << robot.upper_arm_mass << "\" "
      << kRobotContact << "/>\n"
      << "        <body name=\"forearm\" pos=\"" << Vec(robot.upper_arm_length * x) << "\">\n"
      << "          <joint name=\"elbow\" type=\"hinge\" axis=\"0 1 0\" limited=\"true\" range=\""
      << robot.elbow_min << " " << robot.elbow_max << "\"/>\n"
      << "          <geom type=\"capsule\" fromto=\"0 0 0 " << Vec(robot.forearm_length * x)
      << "\" size=\"" << robot.link_radius << "\" mass=\"" << robot.forearm_mass << "\" "
      << kRobotContact << "/>\n"
      << "          <geom type=\"cylinder\" fromto=\"" << Vec(robot.forearm_length * x) << " "
      << Vec((robot.forearm_length + robot.gripper_length) * x) << "\" size=\""
      << robot.gripper_radius << "\" mass=\"" << robot.gripper_mass << "\" " << kRobotContact
      << "/>\n"
      << "        </body>\n"
      << "      </body>\n"
      << "    </body>\n"
      << "  </worldbody>\n"
      << "  <actuator>\n";
  for (const char* joint : {"shoulder", "elbow"}) {
    xml << "    <velocity joint=\"" << joint << "\" kv=\"5\" forcelimited=\"true\" forcerange=\""
        << -robot.joint_max_torque << " " << robot.joint_max_torque << "\"/>\n";
  }
  xml << "  </actuator>\n</mujoco>\n";
  return xml.str();
}

Eigen::Vector3d LevellingTorque(const world::RobotDescription& robot,
                                const Eigen::Matrix3d& rotation,
                                const Eigen::Vector3d& angular_velocity) {
  const double inertia = robot.body_inertia_diagonal.x();
  const double frequency = 20.0;  // rad/s
  const Eigen::Vector3d tilt = rotation.col(2).cross(Eigen::Vector3d::UnitZ());
  return inertia * (frequency * frequency * tilt - 2.0 * frequency * angular_velocity);
}

void StepLevelled(world::Simulation& sim, const world::RobotDescription& robot, double thrust) {
  const world::BodyState state = sim.QuadrotorState();
  const Eigen::Matrix3d rotation = state.pose.linear();
  const Eigen::Vector3d torque = LevellingTorque(robot, rotation, state.angular_velocity);
  sim.SetRotorWrench(thrust, rotation.transpose() * torque);
  sim.Step();
}

MujocoScene::MujocoScene(const world::WorldDescription& world, double shoulder, double elbow,
                         double time_step)
    : robot_(world.robot), shoulder_target_(shoulder), elbow_target_(elbow) {
  const std::string xml = MujocoSceneXml(world, time_step);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const std::string name = "scene.xml";
  if (mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo: cannot make a VFS file");
  }
  const int file = mj_findFileVFS(&vfs, name.c_str());
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs.filedata[file]));
  char error[1000] = "";
  model_ = mj_loadXML(name.c_str(), &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (model_ == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error);
  data_ = mj_makeData(model_);
  quadrotor_body_ = mj_name2id(model_, mjOBJ_BODY, "quadrotor");
  const int shoulder_joint = mj_name2id(model_, mjOBJ_JOINT, "shoulder");
  const int elbow_joint = mj_name2id(model_, mjOBJ_JOINT, "elbow");
  shoulder_qpos_ = model_->jnt_qposadr[shoulder_joint];
  elbow_qpos_ = model_->jnt_qposadr[elbow_joint];
  shoulder_dof_ = model_->jnt_dofadr[shoulder_joint];
  elbow_dof_ = model_->jnt_dofadr[elbow_joint];
  for (std::size_t i = 0; i < world.packages.size(); ++i) {
    package_bodies_.push_back(
        mj_name2id(model_, mjOBJ_BODY, ("package_" + std::to_string(i)).c_str()));
  }
  data_->qpos[shoulder_qpos_] = shoulder;
  data_->qpos[elbow_qpos_] = elbow;
  mj_forward(model_, data_);
}

MujocoScene::~MujocoScene() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void MujocoScene::SetThrust(double thrust) { thrust_ = thrust; }

void MujocoScene::SetJointTargets(double shoulder, double elbow) {
  shoulder_target_ = shoulder;
  elbow_target_ = elbow;
}

void MujocoScene::Step() {
  const double limit = robot_.joint_speed_limit;
  const auto servo = [limit](double target, double angle) {
    return std::clamp(10.0 * (target - angle), -limit, limit);
  };
  data_->ctrl[0] = servo(shoulder_target_, data_->qpos[shoulder_qpos_]);
  data_->ctrl[1] = servo(elbow_target_, data_->qpos[elbow_qpos_]);
  // The wrench of the rotors, world frame, from the state of the last step.
  const mjtNum* m = data_->xmat + 9 * quadrotor_body_;  // row-major
  Eigen::Matrix3d rotation;
  rotation << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  const int dof = model_->jnt_dofadr[model_->body_jntadr[quadrotor_body_]];
  // A free joint's angular velocity is in the body frame.
  const Eigen::Vector3d omega =
      rotation * Eigen::Vector3d(data_->qvel[dof + 3], data_->qvel[dof + 4], data_->qvel[dof + 5]);
  const Eigen::Vector3d force = thrust_ * rotation.col(2);
  const Eigen::Vector3d torque = LevellingTorque(robot_, rotation, omega);
  mjtNum* wrench = data_->xfrc_applied + 6 * quadrotor_body_;
  for (int i = 0; i < 3; ++i) {
    wrench[i] = force[i];
    wrench[3 + i] = torque[i];
  }
  mj_step(model_, data_);
}

void MujocoScene::ResetQuadrotor(const Eigen::Vector3d& position) {
  const int qpos = model_->jnt_qposadr[model_->body_jntadr[quadrotor_body_]];
  const int dof = model_->jnt_dofadr[model_->body_jntadr[quadrotor_body_]];
  const double pose[7] = {position.x(), position.y(), position.z(), 1.0, 0.0, 0.0, 0.0};
  std::copy(pose, pose + 7, data_->qpos + qpos);
  std::fill(data_->qvel + dof, data_->qvel + dof + 6, 0.0);
  data_->qvel[shoulder_dof_] = 0.0;
  data_->qvel[elbow_dof_] = 0.0;
}

Eigen::Vector3d MujocoScene::QuadrotorPosition() const {
  const mjtNum* p = data_->xpos + 3 * quadrotor_body_;
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d MujocoScene::PackagePosition(int index) const {
  const mjtNum* p = data_->xpos + 3 * package_bodies_.at(static_cast<std::size_t>(index));
  return {p[0], p[1], p[2]};
}

double MujocoScene::Shoulder() const { return data_->qpos[shoulder_qpos_]; }
double MujocoScene::Elbow() const { return data_->qpos[elbow_qpos_]; }
double MujocoScene::RobotMass() const { return robot_.TotalMass(); }

}  // namespace sortie::peer
