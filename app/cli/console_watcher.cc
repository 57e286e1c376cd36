#include "app/cli/console_watcher.h"

#include <arpa/inet.h>

#include <cmath>
#include <ostream>
#include <stdexcept>

#include "app/console/machine_graph.h"
#include "dsl/dot_export.h"

namespace sortie::app {

namespace {

console::Pose PoseOf(const Eigen::Vector3d& position, double yaw) {
  return console::Pose{position.x(), position.y(), position.z(), yaw};
}

double YawOf(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d r = pose.rotation();
  return std::atan2(r(1, 0), r(0, 0));
}

console::ComponentHealth DriverHealthOf(const char* name, const hw::DriverStatus& status) {
  return console::ComponentHealth{name, status.ok(),
                                  status.ok() ? std::string("ok") : std::string(status.reason)};
}

}  // namespace

std::optional<MonitorAddress> ParseMonitorAddress(const std::string& text, std::string* error) {
  MonitorAddress result;
  std::string port = text;
  if (const std::size_t colon = text.rfind(':'); colon != std::string::npos) {
    result.address = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  char* end = nullptr;
  const long value = std::strtol(port.c_str(), &end, 10);
  unsigned char binary[16];
  const bool ip = inet_pton(AF_INET, result.address.c_str(), binary) == 1 ||
                  inet_pton(AF_INET6, result.address.c_str(), binary) == 1;
  if (port.empty() || *end != '\0' || value < 0 || value > 65535 || !ip) {
    *error =
        "--monitor expects [ADDR:]PORT with ADDR an IP address and PORT in 0..65535 (0: any "
        "free port), got '" +
        text + "'";
    return std::nullopt;
  }
  result.port = static_cast<std::uint16_t>(value);
  return result;
}

ConsoleWatcher::ConsoleWatcher(MonitorAddress address, const dsl::MissionModel& model,
                               const dsl::Vocabulary& vocabulary, std::ostream& out,
                               std::ostream& err)
    : address_(std::move(address)), out_(out), err_(err) {
  std::string error;
  machine_svg_ = console::RenderDotToSvg(dsl::MissionToDot(model, vocabulary), &error);
  if (machine_svg_.empty())
    err_ << "sortie run: the console has no machine drawing: " << error << "\n";
}

void ConsoleWatcher::Attach(dsl::Engine& engine) {
  console::ConsoleOptions options;
  options.server.address = address_.address;
  options.server.port = address_.port;
  options.machine_svg = machine_svg_;
  monitor_ = std::make_unique<console::ConsoleMonitor>(engine, options);
  engine.AddSink(*monitor_);
  error_ = monitor_->Start();
  if (!error_.empty()) throw std::invalid_argument("--monitor: " + error_);
  out_ << "console: " << monitor_->Url() << "\ntoken: " << monitor_->token() << std::endl;
}

void ConsoleWatcher::OnTick(const TrialTick& tick) {
  if (!monitor_ || !error_.empty()) return;
  console::LiveFeed feed;
  feed.time = tick.time;
  const RobotSystem& robot = tick.robot;
  const controllers::QuadrotorState& vehicle = robot.vehicle();
  feed.pose = PoseOf(vehicle.position, vehicle.yaw());
  feed.reference = PoseOf(robot.reference().position, robot.reference().yaw);
  feed.command = {{"position_error", robot.position_error(), "m"},
                  {"yaw_error", robot.yaw_error(), "rad"},
                  {"thrust_gain", robot.thrust_gain(), ""}};
  console::HealthReport& health = feed.health;
  health.battery_ratio = robot.battery_fraction();
  const controllers::ControllerStatus status = robot.uav_status();
  health.controller_ok = status != controllers::ControllerStatus::kCritical;
  switch (status) {
    case controllers::ControllerStatus::kInactive:
      health.controller = "inactive";
      break;
    case controllers::ControllerStatus::kActive:
      health.controller = "tracking";
      break;
    case controllers::ControllerStatus::kConverged:
      health.controller = "converged";
      break;
    case controllers::ControllerStatus::kCritical:
      health.controller = "critical";
      break;
  }
  const hw::GripperReading gripper = tick.hardware.gripper().State();
  health.gripper = gripper.contact ? "holding" : "open";
  health.gripper_ok = tick.hardware.gripper().Status().ok();
  health.motion_capture_ok = robot.vehicle_valid() && tick.hardware.motion_capture().Status().ok();
  health.tracker_ok = tick.hardware.tracker().Status().ok();
  health.tracker = robot.tracker_output().markers.empty() ? "no marker in view" : "tracking";
  health.drivers = {
      DriverHealthOf("driver:autopilot", tick.hardware.autopilot().Status()),
      DriverHealthOf("driver:arm", tick.hardware.arm().Status()),
      DriverHealthOf("driver:gripper", tick.hardware.gripper().Status()),
      DriverHealthOf("driver:motion_capture", tick.hardware.motion_capture().Status()),
      DriverHealthOf("driver:tracker", tick.hardware.tracker().Status())};
  feed.scene.push_back({console::SceneObject::Kind::kRobot, "robot", feed.pose, 0.6, 0.6, 0.15,
                        tick.engine.state_name()});
  const world::Simulation& simulation = tick.hardware.simulation();
  for (int i = 0;
       i < simulation.package_count() && i < static_cast<int>(tick.world.packages.size()); ++i) {
    const Eigen::Isometry3d pose = simulation.PackageState(i).pose;
    const world::Package& package = tick.world.packages[i];
    feed.scene.push_back({console::SceneObject::Kind::kPackage, package.name,
                          PoseOf(pose.translation(), YawOf(pose)), package.size.x(),
                          package.size.y(), package.size.z(), ""});
  }
  for (const world::Slot& slot : tick.world.slots) {
    feed.scene.push_back({console::SceneObject::Kind::kSlot, slot.name,
                          PoseOf(slot.pose.translation(), YawOf(slot.pose)), slot.footprint.x(),
                          slot.footprint.y(), 0.02, ""});
  }
  monitor_->PublishFeed(feed);
}

}  // namespace sortie::app
