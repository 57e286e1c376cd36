#include "app/trials/sample_recorder.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace sortie::app {

namespace {

using Type = SampleChannel::Type;

double Flag(bool value) { return value ? 1.0 : 0.0; }

double YawOf(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d r = pose.rotation();
  return std::atan2(r(1, 0), r(0, 0));
}

std::vector<std::string> PackageFields(const world::WorldDescription& world) {
  std::vector<std::string> fields;
  for (const world::Package& package : world.packages) {
    for (const char* axis : {".x:m", ".y:m", ".z:m", ".yaw:rad"})
      fields.push_back(package.name + axis);
  }
  return fields;
}

}  // namespace

struct SampleRecorder::Builders {
  SampleChannelBuilder time{"time", Type::kFloat64, {"t:s"}};
  SampleChannelBuilder pose{
      "pose",
      Type::kFloat32,
      {"x:m", "y:m", "z:m", "roll:rad", "pitch:rad", "yaw:rad", "vx:m/s", "vy:m/s", "vz:m/s"}};
  SampleChannelBuilder reference{
      "reference", Type::kFloat32, {"x:m", "y:m", "z:m", "yaw:rad", "vx:m/s", "vy:m/s", "vz:m/s"}};
  SampleChannelBuilder command{
      "command", Type::kFloat32, {"roll:rad", "pitch:rad", "yaw_rate:rad/s", "thrust:"}};
  SampleChannelBuilder arm{
      "arm",
      Type::kFloat32,
      {"shoulder_target:rad", "elbow_target:rad", "shoulder:rad", "elbow:rad"}};
  SampleChannelBuilder estimates{
      "estimates", Type::kFloat32, {"thrust_gain:", "roll_bias:rad", "pitch_bias:rad"}};
  SampleChannelBuilder health{
      "health",
      Type::kFloat32,
      {"battery:ratio", "controller:", "flight_mode:", "mocap_valid:", "autopilot_ok:", "arm_ok:",
       "gripper_ok:", "mocap_ok:", "tracker_ok:", "marker_in_view:"}};
  SampleChannelBuilder gripper{"gripper", Type::kFloat32, {"engaged:", "contact:"}};
  SampleChannelBuilder packages;
  int package_count;

  explicit Builders(const world::WorldDescription& world)
      : packages("packages", Type::kFloat32, PackageFields(world)),
        package_count(static_cast<int>(world.packages.size())) {}
};

SampleRecorder::SampleRecorder(double rate_hz, double physics_step,
                               const world::WorldDescription& world)
    : rate_hz_(rate_hz),
      every_(std::max<std::int64_t>(1, std::llround(1.0 / (rate_hz * physics_step)))),
      builders_(std::make_unique<Builders>(world)) {}

SampleRecorder::~SampleRecorder() = default;

void SampleRecorder::Record(double now, const RobotSystem& robot, hw::sim::SimHardware& hardware) {
  Builders& b = *builders_;
  b.time.Add({now});
  const controllers::QuadrotorState& v = robot.vehicle();
  b.pose.Add({v.position.x(), v.position.y(), v.position.z(), v.roll(), v.pitch(), v.yaw(),
              v.velocity.x(), v.velocity.y(), v.velocity.z()});
  const controllers::ReferencePoint& r = robot.reference();
  b.reference.Add({r.position.x(), r.position.y(), r.position.z(), r.yaw, r.velocity.x(),
                   r.velocity.y(), r.velocity.z()});
  const controllers::RpytCommand& c = robot.last_command();
  b.command.Add({c.roll, c.pitch, c.yaw_rate, c.thrust});
  const hw::JointVector measured = hardware.arm().State().angles;
  b.arm.Add({robot.arm_target().x(), robot.arm_target().y(), measured.x(), measured.y()});
  const Eigen::Vector2d bias = robot.attitude_bias();
  b.estimates.Add({robot.thrust_gain(), bias.x(), bias.y()});
  const hw::AutopilotState autopilot = hardware.autopilot().State();
  b.health.Add(
      {robot.battery_fraction(), static_cast<double>(robot.uav_status()),
       static_cast<double>(autopilot.mode), Flag(robot.vehicle_valid()),
       Flag(hardware.autopilot().Status().ok()), Flag(hardware.arm().Status().ok()),
       Flag(hardware.gripper().Status().ok()), Flag(hardware.motion_capture().Status().ok()),
       Flag(hardware.tracker().Status().ok()), Flag(!robot.tracker_output().markers.empty())});
  const hw::GripperReading gripper = hardware.gripper().State();
  b.gripper.Add({Flag(gripper.engaged), Flag(gripper.contact)});
  std::vector<double> packages;
  const world::Simulation& simulation = hardware.simulation();
  for (int i = 0; i < b.package_count; ++i) {
    if (i < simulation.package_count()) {
      const Eigen::Isometry3d pose = simulation.PackageState(i).pose;
      packages.insert(packages.end(), {pose.translation().x(), pose.translation().y(),
                                       pose.translation().z(), YawOf(pose)});
    } else {
      packages.insert(packages.end(), 4, std::nan(""));
    }
  }
  b.packages.Add(packages);
}

TrialSamples SampleRecorder::Finish() const {
  const Builders& b = *builders_;
  TrialSamples samples;
  samples.rate_hz = rate_hz_;
  for (const SampleChannelBuilder* builder : {&b.time, &b.pose, &b.reference, &b.command, &b.arm,
                                              &b.estimates, &b.health, &b.gripper, &b.packages}) {
    samples.channels.push_back(builder->Build());
  }
  return samples;
}

}  // namespace sortie::app
