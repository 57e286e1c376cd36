// The hardware configuration of `sortie run MISSION --hardware robot.toml`: which autopilot
// driver at which endpoint, its MAVLink parameters, the geofence and the arming checks. The keys
// are listed in docs/hardware.md; examples are in missions/hardware/.
//
// Bad input (a missing or unknown key, a value of the wrong type or out of range, a malformed
// endpoint or signing key) is a HardwareConfigError whose what() reads
// "FILE:LINE:COLUMN: KEY: what was expected, what was found".
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hw/mavlink/link.h"
#include "hw/mavlink/mavlink_autopilot.h"
#include "hw/mavlink/transport.h"

namespace sortie::app {

class HardwareConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A box in sortie's world frame, m.
struct Geofence {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1e9);
  bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct ArmingChecks {
  double min_battery_percent = 50.0;
  bool require_local_position = true;
  double max_tilt_rad = 10.0 * 3.14159265358979323846 / 180.0;
};

struct HardwareConfig {
  std::string source;                     // the file, for messages
  std::string autopilot_driver;           // as written ("mavlink:udp://0.0.0.0:14540")
  hw::mavlink::EndpointAddress endpoint;  // parsed
  hw::mavlink::MavlinkAutopilotConfig autopilot;
  hw::mavlink::LinkConfig link;
  double connect_timeout_s = 10.0;  // no heartbeat within this: exit 2 before arming
  Geofence geofence;
  ArmingChecks arming;
};

HardwareConfig ParseHardwareConfig(std::string_view text, const std::string& source_name);
// Reads and parses a file; a file that cannot be read is a HardwareConfigError too.
HardwareConfig LoadHardwareConfig(const std::filesystem::path& path);

}  // namespace sortie::app
