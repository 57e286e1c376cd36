// The hardware configuration of `sortie run MISSION --hardware robot.toml`: which autopilot
// driver at which endpoint, its MAVLink parameters, the geofence and the arming checks. The keys
// are listed in docs/hardware.md; examples are in missions/hardware/.
//
// Bad input (a missing or unknown key, a value of the wrong type or out of range, a malformed
// endpoint or signing key) is a problem "LINE:COLUMN: KEY: what was expected, what was found"
// (hw/config_problem.h). The reader records every problem and carries on with the default for
// the bad value (issue 19); ParseHardwareConfig then throws one HardwareConfigError whose what()
// lists them all, one "FILE:LINE:COLUMN: KEY: ..." per line, sorted by line.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <vector>

#include "hw/config_problem.h"
#include "hw/dynamixel/dynamixel_config.h"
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
  // `autopilot.override_event`: the mission event a pilot's mode switch posts ("" : none; the
  // override is still recorded and sortie stops commanding). Checked against the mission by
  // the run.
  std::string override_event;
  // [arm] and [gripper] (hw/dynamixel/dynamixel_config.h), read when either table is present.
  bool has_arm = false;
  bool has_gripper = false;
  bool has_camera = false;  // [camera] present
  // [camera] as read (hw/camera/camera_config.h; only when sortie is built with OpenCV): the
  // source, the mounting and the tracker's timeouts. `source = "mavlink"` is the camera path over
  // the autopilot's link (LANDING_TARGET, hw/mavlink/marker_targets.h), the one that is flown;
  // a device source is checked but not flown yet (docs/hardware.md).
  struct Camera {
    std::string source;
    Eigen::Isometry3d camera_in_body = Eigen::Isometry3d::Identity();
    double frame_timeout_s = 0.5;
    double forget_after_s = 1.0;
  };
  std::optional<Camera> camera;
  std::optional<hw::dynamixel::ArmGripperConfig> arm_gripper;
};

// Every problem of the file, appended to `problems` sorted by (line, column); a TOML syntax
// error is the one problem. The config returned holds defaults where values were bad and is
// only meant to be flown when no problem was added.
HardwareConfig ReadHardwareConfig(std::string_view text, const std::string& source_name,
                                  std::vector<hw::ConfigProblem>& problems,
                                  bool read_devices = true);
// "FILE:LINE:COLUMN: message", or "FILE: message" for a problem without a place.
std::string FormatConfigProblem(const std::string& source_name, const hw::ConfigProblem& problem);

// Throws HardwareConfigError listing every problem. `read_devices` false skips [arm] and [gripper]
// (their own reader lists all their problems: app/hardware/hardware_check.h); the tables are still
// accepted.
HardwareConfig ParseHardwareConfig(std::string_view text, const std::string& source_name,
                                   bool read_devices = true);
// Reads and parses a file; a file that cannot be read is a HardwareConfigError too.
HardwareConfig LoadHardwareConfig(const std::filesystem::path& path);

}  // namespace sortie::app
