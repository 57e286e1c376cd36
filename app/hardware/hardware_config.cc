#include "app/hardware/hardware_config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>

#include "world/toml_support.h"

namespace sortie::app {
namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message,
                         const toml::node* node) const {
    std::ostringstream out;
    out << source_;
    if (node != nullptr && node->source().begin) {
      out << ":" << node->source().begin.line << ":" << node->source().begin.column;
    }
    out << ": " << key << ": " << message;
    throw HardwareConfigError(out.str());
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

  const toml::table& Table(const toml::table& root, std::string_view key, bool required) const {
    static const toml::table empty;
    const toml::node* node = root.get(key);
    if (node == nullptr) {
      if (required) Fail(std::string(key), "missing required table", &root);
      return empty;
    }
    if (!node->is_table()) {
      Fail(std::string(key), "expected a table, found " + world::TomlTypeName(*node), node);
    }
    return *node->as_table();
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
    }
    if (!std::isfinite(value) || value < min || value > max) {
      std::ostringstream out;
      out << "expected a number in [" << min << ", " << max << "], found " << value;
      Fail(Join(path, key), out.str(), node);
    }
    return value;
  }

  bool Bool(const toml::table& table, const std::string& path, std::string_view key,
            bool fallback) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) {
      Fail(Join(path, key), "expected true or false, found " + world::TomlTypeName(*node), node);
    }
    return node->as_boolean()->get();
  }

  std::optional<std::string> String(const toml::table& table, const std::string& path,
                                    std::string_view key, bool required) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) {
      if (required) Fail(Join(path, key), "missing required key", &table);
      return std::nullopt;
    }
    if (!node->is_string()) {
      Fail(Join(path, key), "expected a string, found " + world::TomlTypeName(*node), node);
    }
    return node->as_string()->get();
  }

  Eigen::Vector3d Vector(const toml::table& table, const std::string& path, std::string_view key,
                         const Eigen::Vector3d& fallback) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != 3) {
      Fail(Join(path, key), "expected an array of 3 numbers [x, y, z] in metres", node);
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
      }
      if (!std::isfinite(v[i])) Fail(Join(path, key), "expected finite numbers", &element);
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
  std::string source_;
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

HardwareConfig ParseHardwareConfig(std::string_view text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    std::ostringstream out;
    out << source_name << ":" << error.source().begin.line << ":" << error.source().begin.column
        << ": " << error.description();
    throw HardwareConfigError(out.str());
  }
  const Reader reader(source_name);
  reader.CheckKeys(root, "", {"autopilot", "geofence", "arming"});
  HardwareConfig config;
  config.source = source_name;

  const toml::table& autopilot = reader.Table(root, "autopilot", true);
  reader.CheckKeys(
      autopilot, "autopilot",
      {"driver", "dialect", "world_x_heading_deg", "heartbeat_timeout_s", "connect_timeout_s",
       "setpoint_rate_hz", "thrust_scale", "signing_key_hex", "system_id", "takeoff_height_m"});
  config.autopilot_driver = *reader.String(autopilot, "autopilot", "driver", true);
  if (config.autopilot_driver.rfind("mavlink:", 0) != 0) {
    reader.Fail(
        "autopilot.driver",
        "expected a MAVLink endpoint \"mavlink:udp://HOST:PORT\", "
        "\"mavlink:udpout://HOST:PORT\" or \"mavlink:serial:///dev/DEVICE:BAUD\", found \"" +
            config.autopilot_driver + "\"",
        reader.Node(autopilot, "driver"));
  }
  std::string endpoint_error;
  const auto endpoint = hw::mavlink::ParseEndpoint(config.autopilot_driver, &endpoint_error);
  if (!endpoint) reader.Fail("autopilot.driver", endpoint_error, reader.Node(autopilot, "driver"));
  config.endpoint = *endpoint;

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

  const toml::table& geofence = reader.Table(root, "geofence", true);
  reader.CheckKeys(geofence, "geofence", {"min", "max"});
  if (!reader.Node(geofence, "min") || !reader.Node(geofence, "max")) {
    reader.Fail("geofence", "expected both min = [x, y, z] and max = [x, y, z]", &geofence);
  }
  config.geofence.min = reader.Vector(geofence, "geofence", "min", Eigen::Vector3d::Zero());
  config.geofence.max = reader.Vector(geofence, "geofence", "max", Eigen::Vector3d::Zero());
  if (!(config.geofence.min.array() < config.geofence.max.array()).all()) {
    reader.Fail("geofence.max", "expected every coordinate above geofence.min's",
                reader.Node(geofence, "max"));
  }

  const toml::table& arming = reader.Table(root, "arming", false);
  reader.CheckKeys(arming, "arming",
                   {"min_battery_percent", "require_local_position", "max_tilt_deg"});
  config.arming.min_battery_percent =
      reader.Number(arming, "arming", "min_battery_percent", 50.0, 0.0, 100.0);
  config.arming.require_local_position =
      reader.Bool(arming, "arming", "require_local_position", true);
  config.arming.max_tilt_rad =
      reader.Number(arming, "arming", "max_tilt_deg", 10.0, 0.0, 90.0) * std::numbers::pi / 180.0;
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
