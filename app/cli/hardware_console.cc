#include "app/cli/hardware_console.h"

#include <cmath>

#include "app/console/live_feed.h"

namespace sortie::app {

namespace {
console::ComponentHealth HealthOf(const char* name, const hw::DriverStatus& status) {
  return console::ComponentHealth{name, status.ok(),
                                  status.ok() ? std::string("ok") : std::string(status.reason)};
}
}  // namespace

HardwareConsoleWatcher::HardwareConsoleWatcher(MonitorAddress address,
                                               const dsl::MissionModel& model,
                                               const dsl::Vocabulary& vocabulary,
                                               const world::WorldDescription& world,
                                               std::ostream& out, std::ostream& err)
    : console_(std::move(address), model, vocabulary, out, err), world_(world) {}

void HardwareConsoleWatcher::OnTick(const HardwareTick& tick) {
  console::LiveFeed feed;
  FillRobotFeed(tick.time, tick.robot, &feed);
  const HardwareDrivers& drivers = tick.drivers;
  console::HealthReport& health = feed.health;
  // The pose source is the autopilot's estimator.
  health.motion_capture_ok = tick.robot.vehicle_valid() && drivers.autopilot->Status().ok();
  if (const auto battery = drivers.autopilot->battery(); std::isfinite(battery.voltage_v)) {
    health.battery_voltage = battery.voltage_v;
  }
  health.drivers = {HealthOf("driver:autopilot", drivers.autopilot->Status()),
                    HealthOf("driver:arm", drivers.arm->Status()),
                    HealthOf("driver:gripper", drivers.gripper->Status()),
                    HealthOf("driver:tracker", drivers.tracker->Status())};
  feed.scene.push_back({console::SceneObject::Kind::kRobot, "robot", feed.pose, 0.6, 0.6, 0.15,
                        tick.engine.state_name()});
  for (const world::Slot& slot : world_.slots) {
    const Eigen::Matrix3d r = slot.pose.rotation();
    feed.scene.push_back({console::SceneObject::Kind::kSlot, slot.name,
                          console::Pose{slot.pose.translation().x(), slot.pose.translation().y(),
                                        slot.pose.translation().z(), std::atan2(r(1, 0), r(0, 0))},
                          slot.footprint.x(), slot.footprint.y(), 0.02, ""});
  }
  console_.Publish(feed);
}

}  // namespace sortie::app
