#include "app/hardware/hardware_config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <tuple>
#include <vector>

#include "world/toml_support.h"
#ifdef SORTIE_HAVE_CAMERA
#include "hw/camera/camera_config.h"
#endif

namespace sortie::app {
namespace {

// Records every problem (issue 19) and hands back a default for the bad value, so that reading
// carries on; the caller decides whether problems are an error.
class Reader {
 public:
  explicit Reader(std::vector<hw::ConfigProblem>& problems) : problems_(problems) {}

  void Fail(const std::string& key, const std::string& message, const toml::node* node) const {
    hw::ConfigProblem problem;
    if (node != nullptr && node->source().begin) {
      problem.line = static_cast<int>(node->source().begin.line);
      problem.column = static_cast<int>(node->source().begin.column);
    }
    problem.message = key + ": " + message;
    problems_.push_back(std::move(problem));
  }

  void CheckKeys(const toml::table& table, const std::string& path,
                 std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) != allowed.end()) continue;
      std::string list;
      for (std::string_view name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
      Fail(Join(path, key.str()), "unknown key; expected one of: " + list, &node);
    }
  }

  // nullptr when the table is absent (a problem if required) or not a table (a problem).
  const toml::table* Table(const toml::table& root, std::string_view key, bool required) const {
    const toml::node* node = root.get(key);
    if (node == nullptr) {
      if (required) Fail(std::string(key), "missing required table", &root);
      return nullptr;
    }
    if (!node->is_table()) {
      Fail(std::string(key), "expected a table, found " + world::TomlTypeName(*node), node);
      return nullptr;
    }
    return node->as_table();
  }

  double Number(const toml::table& table, const std::string& path, std::string_view key,
                double fallback, double min, double max) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    double value = 0.0;
    if (node->is_floating_point()) {
      value = node->as_floating_point()->get();
    } else if (node->is_integer()) {
      value = static_cast<double>(node->as_integer()->get());
    } else {
      Fail(Join(path, key), "expected a number, found " + world::TomlTypeName(*node), node);
      return fallback;
    }
    if (!std::isfinite(value) || value < min || value > max) {
      std::ostringstream out;
      out << "expected a number in [" << min << ", " << max << "], found " << value;
      Fail(Join(path, key), out.str(), node);
      return fallback;
    }
    return value;
  }

  bool Bool(const toml::table& table, const std::string& path, std::string_view key,
            bool fallback) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) {
      Fail(Join(path, key), "expected true or false, found " + world::TomlTypeName(*node), node);
      return fallback;
    }
    return node->as_boolean()->get();
  }

  // nullopt when absent (a problem if required) or not a string (a problem).
  std::optional<std::string> String(const toml::table& table, const std::string& path,
                                    std::string_view key, bool required) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) {
      if (required) Fail(Join(path, key), "missing required key", &table);
      return std::nullopt;
    }
    if (!node->is_string()) {
      Fail(Join(path, key), "expected a string, found " + world::TomlTypeName(*node), node);
      return std::nullopt;
    }
    return node->as_string()->get();
  }

  // nullopt when absent or malformed (a problem).
  std::optional<Eigen::Vector3d> Vector(const toml::table& table, const std::string& path,
                                        std::string_view key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return std::nullopt;
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != 3) {
      Fail(Join(path, key), "expected an array of 3 numbers [x, y, z] in metres", node);
      return std::nullopt;
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      const toml::node& element = *array->get(static_cast<std::size_t>(i));
      if (element.is_floating_point()) {
        v[i] = element.as_floating_point()->get();
      } else if (element.is_integer()) {
        v[i] = static_cast<double>(element.as_integer()->get());
      } else {
        Fail(Join(path, key), "expected numbers, found " + world::TomlTypeName(element), &element);
        return std::nullopt;
      }
      if (!std::isfinite(v[i])) {
        Fail(Join(path, key), "expected finite numbers", &element);
        return std::nullopt;
      }
    }
    return v;
  }

  const toml::node* Node(const toml::table& table, std::string_view key) const {
    return table.get(key);
  }

  static std::string Join(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }

 private:
  std::vector<hw::ConfigProblem>& problems_;
};

std::optional<hw::mavlink::SecretKey> ParseKey(std::string_view hex) {
  if (hex.size() != 64) return std::nullopt;
  hw::mavlink::SecretKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) {
    unsigned value = 0;
    const auto r = std::from_chars(hex.data() + 2 * i, hex.data() + 2 * i + 2, value, 16);
    if (r.ec != std::errc() || r.ptr != hex.data() + 2 * i + 2) return std::nullopt;
    key[i] = static_cast<std::uint8_t>(value);
  }
  return key;
}

}  // namespace

HardwareConfig ReadHardwareConfig(std::string_view text, const std::string& source_name,
                                  std::vector<hw::ConfigProblem>& problems, bool read_devices) {
  HardwareConfig config;
  config.source = source_name;
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    problems.push_back({static_cast<int>(error.source().begin.line),
                        static_cast<int>(error.source().begin.column),
                        std::string(error.description())});
    return config;
  }
  const Reader reader(problems);
  reader.CheckKeys(root, "", {"autopilot", "geofence", "arming", "arm", "gripper", "camera"});

  static const toml::table kEmpty;
  const toml::table* autopilot_table = reader.Table(root, "autopilot", true);
  const toml::table& autopilot = autopilot_table != nullptr ? *autopilot_table : kEmpty;
  reader.CheckKeys(autopilot, "autopilot",
                   {"driver", "dialect", "world_x_heading_deg", "heartbeat_timeout_s",
                    "connect_timeout_s", "setpoint_rate_hz", "thrust_scale", "signing_key_hex",
                    "system_id", "takeoff_height_m", "override_event"});
  // A missing [autopilot] is one problem, not also its missing driver.
  const std::optional<std::string> driver =
      autopilot_table != nullptr ? reader.String(autopilot, "autopilot", "driver", true)
                                 : std::nullopt;
  if (driver) {
    config.autopilot_driver = *driver;
    if (config.autopilot_driver.rfind("mavlink:", 0) != 0) {
      reader.Fail(
          "autopilot.driver",
          "expected a MAVLink endpoint \"mavlink:udp://HOST:PORT\", "
          "\"mavlink:udpout://HOST:PORT\" or \"mavlink:serial:///dev/DEVICE:BAUD\", found \"" +
              config.autopilot_driver + "\"",
          reader.Node(autopilot, "driver"));
    } else {
      std::string endpoint_error;
      const auto endpoint = hw::mavlink::ParseEndpoint(config.autopilot_driver, &endpoint_error);
      if (endpoint) {
        config.endpoint = *endpoint;
      } else {
        reader.Fail("autopilot.driver", endpoint_error, reader.Node(autopilot, "driver"));
      }
    }
  }

  const std::string dialect =
      reader.String(autopilot, "autopilot", "dialect", false).value_or("px4");
  if (dialect == "px4") {
    config.autopilot.dialect = hw::mavlink::Dialect::kPx4;
  } else if (dialect == "ardupilot") {
    config.autopilot.dialect = hw::mavlink::Dialect::kArduPilot;
  } else {
    reader.Fail("autopilot.dialect", "expected \"px4\" or \"ardupilot\", found \"" + dialect + "\"",
                reader.Node(autopilot, "dialect"));
  }
  config.autopilot.frames.world_x_heading =
      reader.Number(autopilot, "autopilot", "world_x_heading_deg", 0.0, -360.0, 360.0) *
      std::numbers::pi / 180.0;
  config.autopilot.heartbeat_timeout_s =
      reader.Number(autopilot, "autopilot", "heartbeat_timeout_s", 1.5, 1.1, 30.0);
  config.connect_timeout_s =
      reader.Number(autopilot, "autopilot", "connect_timeout_s", 10.0, 0.5, 600.0);
  config.autopilot.setpoint_period_s =
      1.0 / reader.Number(autopilot, "autopilot", "setpoint_rate_hz", 20.0, 10.0, 250.0);
  config.autopilot.thrust_scale =
      reader.Number(autopilot, "autopilot", "thrust_scale", 1.0, 0.1, 10.0);
  config.autopilot.takeoff_height_m =
      reader.Number(autopilot, "autopilot", "takeoff_height_m", 1.0, 0.3, 10.0);
  config.link.system_id =
      static_cast<std::uint8_t>(reader.Number(autopilot, "autopilot", "system_id", 245, 1, 255));
  if (const auto hex = reader.String(autopilot, "autopilot", "signing_key_hex", false)) {
    const auto key = ParseKey(*hex);
    if (!key) {
      reader.Fail("autopilot.signing_key_hex", "expected 64 hexadecimal digits (a 32-byte key)",
                  reader.Node(autopilot, "signing_key_hex"));
    }
    config.link.signing_key = key;
  }

  config.override_event =
      reader.String(autopilot, "autopilot", "override_event", false).value_or("");

  const toml::table* geofence_table = reader.Table(root, "geofence", true);
  if (geofence_table != nullptr) {
    const toml::table& geofence = *geofence_table;
    reader.CheckKeys(geofence, "geofence", {"min", "max"});
    if (!reader.Node(geofence, "min") || !reader.Node(geofence, "max")) {
      reader.Fail("geofence", "expected both min = [x, y, z] and max = [x, y, z]", &geofence);
    }
    const auto min = reader.Vector(geofence, "geofence", "min");
    const auto max = reader.Vector(geofence, "geofence", "max");
    if (min && max) {
      config.geofence.min = *min;
      config.geofence.max = *max;
      if (!(min->array() < max->array()).all()) {
        reader.Fail("geofence.max", "expected every coordinate above geofence.min's",
                    reader.Node(geofence, "max"));
      }
    }
  }

  const toml::table* arming_table = reader.Table(root, "arming", false);
  const toml::table& arming = arming_table != nullptr ? *arming_table : kEmpty;
  reader.CheckKeys(arming, "arming",
                   {"min_battery_percent", "require_local_position", "max_tilt_deg"});
  config.arming.min_battery_percent =
      reader.Number(arming, "arming", "min_battery_percent", 50.0, 0.0, 100.0);
  config.arming.require_local_position =
      reader.Bool(arming, "arming", "require_local_position", true);
  config.arming.max_tilt_rad =
      reader.Number(arming, "arming", "max_tilt_deg", 10.0, 0.0, 90.0) * std::numbers::pi / 180.0;

  // [arm] and [gripper]: the DYNAMIXEL configuration's own reader, every problem of its own.
  config.has_arm = root.contains("arm");
  config.has_gripper = root.contains("gripper");
  config.has_camera = root.contains("camera");
  if (read_devices && (config.has_arm || config.has_gripper)) {
    const std::size_t before = problems.size();
    auto arm_gripper = hw::dynamixel::ParseArmGripperConfig(root, problems);
    if (problems.size() == before) config.arm_gripper = std::move(arm_gripper);
  }
#ifdef SORTIE_HAVE_CAMERA
  if (read_devices && config.has_camera) {
    const hw::camera::CameraConfig camera = hw::camera::ParseCameraConfig(root, problems);
    config.camera =
        HardwareConfig::Camera{camera.source, camera.tracker.camera_in_body,
                               camera.tracker.frame_timeout_s, camera.tracker.forget_after_s};
  }
#endif
  std::stable_sort(problems.begin(), problems.end(),
                   [](const hw::ConfigProblem& a, const hw::ConfigProblem& b) {
                     return std::tie(a.line, a.column) < std::tie(b.line, b.column);
                   });
  return config;
}

std::string FormatConfigProblem(const std::string& source_name, const hw::ConfigProblem& problem) {
  std::ostringstream out;
  out << source_name;
  if (problem.line > 0) out << ":" << problem.line << ":" << problem.column;
  out << ": " << problem.message;
  return out.str();
}

HardwareConfig ParseHardwareConfig(std::string_view text, const std::string& source_name,
                                   bool read_devices) {
  std::vector<hw::ConfigProblem> problems;
  HardwareConfig config = ReadHardwareConfig(text, source_name, problems, read_devices);
  if (!problems.empty()) {
    std::string message;
    for (const hw::ConfigProblem& problem : problems) {
      if (!message.empty()) message += "\n";
      message += FormatConfigProblem(source_name, problem);
    }
    throw HardwareConfigError(message);
  }
  return config;
}

HardwareConfig LoadHardwareConfig(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw HardwareConfigError(path.string() + ": cannot read the hardware configuration");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseHardwareConfig(text.str(), path.string());
}

}  // namespace sortie::app
