#include "app/hardware/hardware_session.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "controllers/types.h"

namespace sortie::app {

ConnectResult ConnectAutopilot(const HardwareConfig& config, const hw::mavlink::Clock& clock) {
  ConnectResult result;
  std::string error;
  auto transport = hw::mavlink::OpenTransport(config.endpoint, &error);
  if (!transport) {
    result.error = "autopilot " + config.autopilot_driver + ": " + error;
    return result;
  }
  auto autopilot = std::make_unique<hw::mavlink::MavlinkAutopilot>(std::move(transport), clock,
                                                                   config.autopilot, config.link);
  constexpr double kWait = 0.05;
  const double start = clock.Now();
  const int max_polls = static_cast<int>(std::ceil(config.connect_timeout_s / kWait)) + 1;
  for (int i = 0; i < max_polls && clock.Now() - start <= config.connect_timeout_s; ++i) {
    autopilot->Poll();
    const bool position_ok = !config.arming.require_local_position || autopilot->Latest();
    // Ready: its heartbeat says it has finished starting (not MAV_STATE_BOOT), so it serves the
    // commands that follow; a vehicle still starting answers none, or "temporarily rejected".
    if (autopilot->VehicleReady() && position_ok) {
      result.autopilot = std::move(autopilot);
      return result;
    }
    autopilot->link().WaitReadable(kWait);
  }
  std::ostringstream out;
  out << "autopilot " << config.autopilot_driver << ": "
      << (!autopilot->HeartbeatSeen() ? "no heartbeat from the vehicle"
          : !autopilot->VehicleReady()
              ? "the vehicle's heartbeat still says it is starting (MAV_STATE " +
                    std::to_string(autopilot->vehicle_system_status()) + ")"
              : "no LOCAL_POSITION_NED (is the estimator running?)")
      << " within " << config.connect_timeout_s << " s";
  const auto stats = autopilot->link().statistics().parser;
  if (stats.signature_errors + stats.unsigned_rejected > 0) {
    out << " (" << stats.signature_errors + stats.unsigned_rejected
        << " frames failed signing: check signing_key_hex)";
  }
  result.error = out.str();
  return result;
}

std::vector<std::string> ArmingCheckFailures(const HardwareConfig& config,
                                             const hw::mavlink::MavlinkAutopilot& autopilot) {
  std::vector<std::string> failures;
  const auto state = autopilot.State();
  const double percent = autopilot.battery().remaining_percent;
  if (percent < config.arming.min_battery_percent) {
    std::ostringstream out;
    out << "battery " << percent << " % is below arming.min_battery_percent "
        << config.arming.min_battery_percent << " %";
    failures.push_back(out.str());
  }
  const auto pose = autopilot.Latest();
  if (config.arming.require_local_position && !pose) {
    failures.push_back("no local position from the autopilot (arming.require_local_position)");
  }
  const Eigen::Matrix3d rotation = controllers::RotationFromEuler(state.vehicle.euler_angles);
  const double tilt = std::acos(std::clamp(rotation(2, 2), -1.0, 1.0));
  if (tilt > config.arming.max_tilt_rad) {
    std::ostringstream out;
    out << "tilted " << tilt * 180.0 / std::numbers::pi << "° (arming.max_tilt_deg "
        << config.arming.max_tilt_rad * 180.0 / std::numbers::pi << "°)";
    failures.push_back(out.str());
  }
  if (pose && !config.geofence.Contains(state.vehicle.position)) {
    std::ostringstream out;
    out << "position (" << state.vehicle.position.transpose() << ") m is outside the geofence";
    failures.push_back(out.str());
  }
  if (!autopilot.Status().usable()) {
    failures.push_back("autopilot driver " + std::string(hw::ToString(autopilot.Status().health)) +
                       ": " + std::string(autopilot.Status().reason));
  }
  return failures;
}

}  // namespace sortie::app
