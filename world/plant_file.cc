#include "world/plant_file.h"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "world/toml_support.h"
#include "world/world_file.h"

namespace sortie::world {

PlantDescription PlantDescription::AllEnabled() {
  PlantDescription plant;
  plant.rotor_drag.enabled = true;
  plant.body_drag.enabled = true;
  plant.ground_effect.enabled = true;
  plant.downwash.enabled = true;
  plant.magnet.enabled = true;
  plant.package_placement.enabled = true;
  plant.turbulence.enabled = true;
  plant.motion_capture.enabled = true;
  plant.attitude_bias.enabled = true;
  plant.motor_lag.enabled = true;
  plant.battery_sag.enabled = true;
  plant.camera.enabled = true;
  return plant;
}

namespace {

class PlantReader {
 public:
  PlantReader(const std::filesystem::path& file, const toml::table& table, std::string path)
      : file_(file), table_(table), path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message,
                         const toml::node* node) const {
    int line = 0, column = 0;
    if (node != nullptr && node->source().begin) {
      line = static_cast<int>(node->source().begin.line);
      column = static_cast<int>(node->source().begin.column);
    }
    throw WorldFileError(file_, key, message, line, column);
  }

  std::string Key(std::string_view key) const { return path_ + "." + std::string(key); }

  void Bool(std::string_view key, bool& value) {
    Claim(key);
    const toml::node* node = table_.get(key);
    if (node == nullptr) return;
    if (!node->is_boolean())
      Fail(Key(key), "expected a boolean, found " + TomlTypeName(*node), node);
    value = node->as_boolean()->get();
  }

  double Number(const toml::node& node, const std::string& key, double min, double max) const {
    double value = 0.0;
    if (node.is_floating_point()) {
      value = node.as_floating_point()->get();
    } else if (node.is_integer()) {
      value = static_cast<double>(node.as_integer()->get());
    } else {
      Fail(key, "expected a number, found " + TomlTypeName(node), &node);
    }
    if (!std::isfinite(value) || value < min || value > max) {
      std::ostringstream out;
      out << "expected a number in [" << min << ", " << max << "], found " << value;
      Fail(key, out.str(), &node);
    }
    return value;
  }

  void Double(std::string_view key, double& value, double min, double max) {
    Claim(key);
    if (const toml::node* node = table_.get(key)) value = Number(*node, Key(key), min, max);
  }

  void Int(std::string_view key, int& value, int min, int max) {
    Claim(key);
    const toml::node* node = table_.get(key);
    if (node == nullptr) return;
    if (!node->is_integer()) {
      Fail(Key(key), "expected an integer, found " + TomlTypeName(*node), node);
    }
    const std::int64_t v = node->as_integer()->get();
    if (v < min || v > max) {
      Fail(Key(key),
           "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
               "], found " + std::to_string(v),
           node);
    }
    value = static_cast<int>(v);
  }

  template <int N>
  void Vector(std::string_view key, Eigen::Matrix<double, N, 1>& value, double min, double max) {
    Claim(key);
    const toml::node* node = table_.get(key);
    if (node == nullptr) return;
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != static_cast<std::size_t>(N)) {
      Fail(Key(key), "expected an array of " + std::to_string(N) + " numbers", node);
    }
    for (int i = 0; i < N; ++i) {
      value[i] = Number(*array->get(static_cast<std::size_t>(i)),
                        Key(key) + "[" + std::to_string(i) + "]", min, max);
    }
  }

  // After reading: every key present must have been claimed.
  void CheckNoOthers() const {
    for (const auto& [key, node] : table_) {
      if (claimed_.find(std::string(key.str())) == claimed_.end()) {
        std::string list;
        for (const auto& [name, unused] : claimed_) list += (list.empty() ? "" : ", ") + name;
        Fail(Key(key.str()), "unknown key; expected one of: " + list, &node);
      }
    }
  }

 private:
  void Claim(std::string_view key) { claimed_[std::string(key)] = true; }

  const std::filesystem::path& file_;
  const toml::table& table_;
  std::string path_;
  std::map<std::string, bool> claimed_;
};

using EffectReader = std::function<void(PlantReader&, PlantDescription&)>;

const std::map<std::string, EffectReader>& Effects() {
  static const std::map<std::string, EffectReader> effects = {
      {"rotor_drag",
       [](PlantReader& r, PlantDescription& p) {
         p.rotor_drag.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.rotor_drag.enabled);
         r.Double("coefficient_s_per_m", p.rotor_drag.coefficient_s_per_m, 0.0, 1.0);
       }},
      {"body_drag",
       [](PlantReader& r, PlantDescription& p) {
         p.body_drag.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.body_drag.enabled);
         r.Vector<3>("cd_area_m2", p.body_drag.cd_area_m2, 0.0, 10.0);
       }},
      {"ground_effect",
       [](PlantReader& r, PlantDescription& p) {
         p.ground_effect.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.ground_effect.enabled);
         r.Double("rotor_radius_m", p.ground_effect.rotor_radius_m, 0.01, 2.0);
         r.Double("z_min_over_r", p.ground_effect.z_min_over_r, 0.3, 10.0);
       }},
      {"downwash",
       [](PlantReader& r, PlantDescription& p) {
         p.downwash.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.downwash.enabled);
         r.Int("rotor_count", p.downwash.rotor_count, 1, 12);
         r.Double("rotor_radius_m", p.downwash.rotor_radius_m, 0.01, 2.0);
         r.Double("drag_coefficient", p.downwash.drag_coefficient, 0.0, 3.0);
         r.Double("core_length_m", p.downwash.core_length_m, 0.0, 5.0);
         r.Double("spread", p.downwash.spread, 0.0, 1.0);
       }},
      {"magnet",
       [](PlantReader& r, PlantDescription& p) {
         p.magnet.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.magnet.enabled);
         r.Double("holding_force_n", p.magnet.holding_force_n, 0.0, 1000.0);
         r.Double("shear_friction", p.magnet.shear_friction, 0.01, 2.0);
       }},
      {"package_placement",
       [](PlantReader& r, PlantDescription& p) {
         p.package_placement.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.package_placement.enabled);
         r.Vector<2>("position_jitter_m", p.package_placement.position_jitter_m, 0.0, 0.5);
         r.Double("yaw_jitter_rad", p.package_placement.yaw_jitter_rad, 0.0, 3.15);
       }},
      {"turbulence",
       [](PlantReader& r, PlantDescription& p) {
         p.turbulence.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.turbulence.enabled);
         r.Vector<3>("sigma_mps", p.turbulence.sigma_mps, 0.0, 10.0);
         r.Double("length_scale_m", p.turbulence.length_scale_m, 0.01, 1000.0);
         r.Double("min_airspeed_mps", p.turbulence.min_airspeed_mps, 0.01, 100.0);
       }},
      {"motion_capture",
       [](PlantReader& r, PlantDescription& p) {
         p.motion_capture.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.motion_capture.enabled);
         r.Double("latency_s", p.motion_capture.latency_s, 0.0, 0.5);
         r.Double("jitter_s", p.motion_capture.jitter_s, 0.0, 0.1);
         r.Double("dropout_start_probability", p.motion_capture.dropout_start_probability, 0.0,
                  1.0);
       }},
      {"attitude_bias",
       [](PlantReader& r, PlantDescription& p) {
         p.attitude_bias.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.attitude_bias.enabled);
         r.Double("sigma_rad", p.attitude_bias.sigma_rad, 0.0, 0.2);
       }},
      {"motor_lag",
       [](PlantReader& r, PlantDescription& p) {
         p.motor_lag.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.motor_lag.enabled);
         r.Double("time_constant_s", p.motor_lag.time_constant_s, 0.0, 1.0);
       }},
      {"battery_sag",
       [](PlantReader& r, PlantDescription& p) {
         p.battery_sag.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.battery_sag.enabled);
         r.Double("internal_resistance_ohm", p.battery_sag.internal_resistance_ohm, 0.0, 1.0);
         r.Double("nominal_voltage_v", p.battery_sag.nominal_voltage_v, 1.0, 100.0);
         r.Double("hover_current_a", p.battery_sag.hover_current_a, 0.0, 500.0);
       }},
      {"camera",
       [](PlantReader& r, PlantDescription& p) {
         p.camera.enabled = true;  // a table given turns its effect on
         r.Bool("enabled", p.camera.enabled);
         r.Int("width_px", p.camera.width_px, 16, 20000);
         r.Int("height_px", p.camera.height_px, 16, 20000);
         r.Double("pixel_noise_px", p.camera.pixel_noise_px, 0.0, 10.0);
         r.Double("min_perimeter_rate", p.camera.min_perimeter_rate, 0.0, 4.0);
         r.Double("latency_s", p.camera.latency_s, 0.0, 1.0);
       }},
  };
  return effects;
}

}  // namespace

PlantDescription ReadPlantSection(const toml::node& node, const std::filesystem::path& file) {
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    throw WorldFileError(file, "plant", "expected a table, found " + TomlTypeName(node),
                         static_cast<int>(node.source().begin.line),
                         static_cast<int>(node.source().begin.column));
  }
  PlantDescription plant;
  for (const auto& [key, value] : *table) {
    const std::string name(key.str());
    const std::string path = "plant." + name;
    const auto effect = Effects().find(name);
    if (effect == Effects().end()) {
      std::string list;
      for (const auto& [known, unused] : Effects()) list += (list.empty() ? "" : ", ") + known;
      throw WorldFileError(file, path, "unknown plant effect; expected one of: " + list,
                           static_cast<int>(value.source().begin.line),
                           static_cast<int>(value.source().begin.column));
    }
    const toml::table* effect_table = value.as_table();
    if (effect_table == nullptr) {
      throw WorldFileError(file, path, "expected a table, found " + TomlTypeName(value),
                           static_cast<int>(value.source().begin.line),
                           static_cast<int>(value.source().begin.column));
    }
    PlantReader reader(file, *effect_table, path);
    effect->second(reader, plant);
    reader.CheckNoOthers();
  }
  return plant;
}

}  // namespace sortie::world
