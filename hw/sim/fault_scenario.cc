#include "hw/sim/fault_scenario.h"

#include <toml++/toml.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "hw/sim/random_stream.h"
#include "world/toml_support.h"

namespace sortie::hw::sim {
namespace {

struct KindName {
  FaultKind kind;
  std::string_view name;
};

constexpr std::array<KindName, kFaultKindCount> kKindNames = {{
    {FaultKind::kObjectMisplacedOnShelf, "object_misplaced_on_shelf"},
    {FaultKind::kGripperFailsToHold, "gripper_fails_to_hold"},
    {FaultKind::kMocapLostWhileGripping, "mocap_lost_while_gripping"},
    {FaultKind::kControllerFailure, "controller_failure"},
    {FaultKind::kGripperSwitchFailsToDetect, "gripper_switch_fails_to_detect"},
    {FaultKind::kObjectOutOfWorkspace, "object_out_of_workspace"},
    {FaultKind::kCameraStops, "camera_stops"},
    {FaultKind::kWindGusts, "wind_gusts"},
    {FaultKind::kBatterySag, "battery_sag"},
    {FaultKind::kMarkerOcclusion, "marker_occlusion"},
    {FaultKind::kTrackerIdConfusion, "tracker_id_confusion"},
}};

constexpr std::array<FaultKind, kFaultKindCount> kAllKinds = {
    FaultKind::kObjectMisplacedOnShelf,
    FaultKind::kGripperFailsToHold,
    FaultKind::kMocapLostWhileGripping,
    FaultKind::kControllerFailure,
    FaultKind::kGripperSwitchFailsToDetect,
    FaultKind::kObjectOutOfWorkspace,
    FaultKind::kCameraStops,
    FaultKind::kWindGusts,
    FaultKind::kBatterySag,
    FaultKind::kMarkerOcclusion,
    FaultKind::kTrackerIdConfusion};

// Failures real hardware has that this simulator has no model for. Naming one is an error, so a
// campaign never silently runs without the fault its author asked for.
constexpr std::array<std::string_view, 7> kUnproducible = {
    "motor_failure",  "propeller_damage",         "imu_failure", "gps_loss", "radio_link_loss",
    "servo_overload", "magnetometer_interference"};

constexpr std::array<std::string_view, 4> kCommonKeys = {"probability", "window", "onset",
                                                         "duration_s"};

std::vector<std::string_view> SpecificKeys(FaultKind kind) {
  switch (kind) {
    case FaultKind::kObjectMisplacedOnShelf:
      return {"offset_m", "impulse_n_s", "direction"};
    case FaultKind::kGripperFailsToHold:
      return {"delay_s", "holding_force_n"};
    case FaultKind::kMocapLostWhileGripping:
      return {"delay_s", "mode", "extra_latency_s"};
    case FaultKind::kControllerFailure:
      return {"mode", "bias_rad", "motor", "efficiency", "max_thrust_command"};
    case FaultKind::kGripperSwitchFailsToDetect:
      return {"mode"};
    case FaultKind::kObjectOutOfWorkspace:
      return {"object", "distance_m", "impulse_n_s", "direction"};
    case FaultKind::kCameraStops:
      return {};
    case FaultKind::kWindGusts:
      return {"mean_velocity_mps", "gust_std_mps", "correlation_time_s", "drag_n_per_mps"};
    case FaultKind::kBatterySag:
      return {"drop_percent", "extra_drain_percent_per_s"};
    case FaultKind::kMarkerOcclusion:
      return {"marker_id"};
    case FaultKind::kTrackerIdConfusion:
      return {"swap", "probability_per_frame"};
  }
  return {};
}

std::string KnownFaultList() {
  std::string list;
  for (const KindName& entry : kKindNames) {
    if (!list.empty()) list += ", ";
    list += entry.name;
  }
  return list;
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const toml::node& node, const std::string& key,
                         const std::string& message) const {
    throw FaultScenarioError(file_, static_cast<int>(node.source().begin.line), key, message);
  }

  double Number(const toml::node& node, const std::string& key) const {
    if (const auto* value = node.as_floating_point()) {
      if (std::isnan(value->get())) Fail(node, key, "expected a number, found nan");
      return value->get();
    }
    if (const auto* value = node.as_integer()) return static_cast<double>(value->get());
    Fail(node, key, "expected a number, found " + world::TomlTypeName(node));
  }

  double FiniteAtLeast(const toml::node& node, const std::string& key, double minimum,
                       std::string_view unit) const {
    const double value = Number(node, key);
    if (!std::isfinite(value) || value < minimum) {
      Fail(node, key,
           "expected a finite value >= " + Format(minimum) + " " + std::string(unit) + ", found " +
               Format(value));
    }
    return value;
  }

  double Positive(const toml::node& node, const std::string& key, bool allow_infinite) const {
    const double value = Number(node, key);
    if (!(value > 0.0) || (!allow_infinite && std::isinf(value))) {
      Fail(node, key,
           std::string("expected a ") + (allow_infinite ? "" : "finite ") + "value > 0, found " +
               Format(value));
    }
    return value;
  }

  double Probability(const toml::node& node, const std::string& key) const {
    const double value = Number(node, key);
    if (!(value >= 0.0 && value <= 1.0)) {
      Fail(node, key, "expected a probability in [0, 1], found " + Format(value));
    }
    return value;
  }

  std::string String(const toml::node& node, const std::string& key) const {
    if (const auto* value = node.as_string()) return value->get();
    Fail(node, key, "expected a string, found " + world::TomlTypeName(node));
  }

  int Integer(const toml::node& node, const std::string& key) const {
    if (const auto* value = node.as_integer()) {
      const std::int64_t v = value->get();
      if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
        Fail(node, key, "integer out of range");
      }
      return static_cast<int>(v);
    }
    Fail(node, key, "expected an integer, found " + world::TomlTypeName(node));
  }

  const toml::array& ArrayOf(const toml::node& node, const std::string& key,
                             std::size_t size) const {
    const auto* array = node.as_array();
    if (array == nullptr) {
      Fail(node, key,
           "expected an array of " + std::to_string(size) + ", found " + world::TomlTypeName(node));
    }
    if (array->size() != size) {
      Fail(
          node, key,
          "expected " + std::to_string(size) + " elements, found " + std::to_string(array->size()));
    }
    return *array;
  }

  TimeWindow Window(const toml::node& node, const std::string& key) const {
    const toml::array& array = ArrayOf(node, key, 2);
    TimeWindow window;
    window.start_s = Number(*array.get(0), key);
    window.end_s = Number(*array.get(1), key);
    if (!std::isfinite(window.start_s) || window.start_s < 0.0) {
      Fail(node, key, "window start must be a finite time >= 0 s, found " + Format(window.start_s));
    }
    if (!(window.end_s > window.start_s)) {
      Fail(node, key,
           "window end must be after its start, found [" + Format(window.start_s) + ", " +
               Format(window.end_s) + "]");
    }
    return window;
  }

  static std::string Format(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

void ReadSpecific(const Reader& reader, const toml::node& node, const std::string& key,
                  std::string_view name, FaultSpec& spec) {
  FaultParameters& p = spec.parameters;
  if (name == "offset_m") {
    p.offset_m = reader.Positive(node, key, false);
  } else if (name == "delay_s") {
    if (node.is_array()) {
      const toml::array& array = reader.ArrayOf(node, key, 2);
      p.delay_min_s = reader.FiniteAtLeast(*array.get(0), key, 0.0, "s");
      p.delay_max_s = reader.FiniteAtLeast(*array.get(1), key, 0.0, "s");
      if (p.delay_max_s < p.delay_min_s) {
        reader.Fail(node, key, "expected [low, high] with low <= high");
      }
    } else {
      p.delay_min_s = p.delay_max_s = reader.FiniteAtLeast(node, key, 0.0, "s");
    }
  } else if (name == "mode" && spec.kind == FaultKind::kControllerFailure) {
    const std::string mode = reader.String(node, key);
    if (mode == "motor_degraded") {
      p.controller_mode = ControllerFailureMode::kMotorDegraded;
    } else if (mode == "actuator_saturation") {
      p.controller_mode = ControllerFailureMode::kActuatorSaturation;
    } else if (mode == "corrupt_commands") {
      p.controller_mode = ControllerFailureMode::kCorruptCommands;
    } else if (mode == "report_critical") {
      reader.Fail(node, key,
                  "mode \"report_critical\" is gone: faults act on the plant only, and the "
                  "controller status monitor must detect what follows; use \"motor_degraded\", "
                  "\"actuator_saturation\" or \"corrupt_commands\"");
    } else {
      reader.Fail(node, key,
                  "the simulator cannot produce controller failure mode '" + mode +
                      "'; expected \"motor_degraded\", \"actuator_saturation\" or "
                      "\"corrupt_commands\"");
    }
  } else if (name == "mode" && spec.kind == FaultKind::kMocapLostWhileGripping) {
    const std::string mode = reader.String(node, key);
    if (mode == "dropout") {
      p.mocap_mode = MocapFailureMode::kDropout;
    } else if (mode == "freeze") {
      p.mocap_mode = MocapFailureMode::kFreeze;
    } else if (mode == "lag") {
      p.mocap_mode = MocapFailureMode::kLag;
    } else {
      reader.Fail(node, key,
                  "the simulator cannot produce motion-capture failure mode '" + mode +
                      "'; expected \"dropout\", \"freeze\" or \"lag\"");
    }
  } else if (name == "impulse_n_s") {
    p.impulse_n_s = reader.Positive(node, key, false);
    if (*p.impulse_n_s > 5.0) reader.Fail(node, key, "expected an impulse within (0, 5] N s");
  } else if (name == "holding_force_n") {
    p.holding_force_n = reader.FiniteAtLeast(node, key, 0.0, "N");
  } else if (name == "extra_latency_s") {
    p.extra_latency_s = reader.Positive(node, key, false);
    if (p.extra_latency_s > 10.0) reader.Fail(node, key, "expected a latency within (0, 10] s");
  } else if (name == "motor") {
    p.motor = reader.Integer(node, key);
    if (p.motor < -1 || p.motor > 3) reader.Fail(node, key, "expected a rotor 0-3, or -1");
  } else if (name == "efficiency") {
    p.efficiency = reader.FiniteAtLeast(node, key, 0.0, "");
    if (p.efficiency >= 1.0) reader.Fail(node, key, "expected an efficiency in [0, 1)");
  } else if (name == "max_thrust_command") {
    p.max_thrust_command = reader.FiniteAtLeast(node, key, 0.0, "");
    if (p.max_thrust_command > 100.0) reader.Fail(node, key, "expected a command in [0, 100]");
  } else if (name == "mode") {
    const std::string mode = reader.String(node, key);
    if (mode == "stuck_open") {
      p.switch_mode = SwitchFailureMode::kStuckOpen;
    } else if (mode == "stuck_closed") {
      p.switch_mode = SwitchFailureMode::kStuckClosed;
    } else {
      reader.Fail(node, key,
                  "the simulator cannot produce switch failure mode '" + mode +
                      "'; expected \"stuck_open\" or \"stuck_closed\"");
    }
  } else if (name == "bias_rad") {
    p.bias_rad = reader.Number(node, key);
    if (!std::isfinite(p.bias_rad) || std::abs(p.bias_rad) > 0.6) {
      reader.Fail(node, key,
                  "expected a bias within [-0.6, 0.6] rad, found " + Reader::Format(p.bias_rad));
    }
  } else if (name == "object") {
    p.object = reader.String(node, key);
    if (p.object.empty()) reader.Fail(node, key, "expected a world object id, found \"\"");
  } else if (name == "distance_m") {
    p.distance_m = reader.Positive(node, key, false);
  } else if (name == "direction") {
    const toml::array& array = reader.ArrayOf(node, key, 2);
    Eigen::Vector2d direction;
    for (int i = 0; i < 2; ++i) {
      direction[i] = reader.Number(*array.get(static_cast<std::size_t>(i)), key);
    }
    if (!direction.allFinite() || direction.norm() < 1e-6) {
      reader.Fail(node, key, "expected a horizontal direction [x, y] that is not zero");
    }
    p.direction = direction.normalized();
  } else if (name == "mean_velocity_mps") {
    const toml::array& array = reader.ArrayOf(node, key, 3);
    for (int i = 0; i < 3; ++i) {
      p.mean_velocity_mps[i] = reader.Number(*array.get(static_cast<std::size_t>(i)), key);
      if (!std::isfinite(p.mean_velocity_mps[i]) || std::abs(p.mean_velocity_mps[i]) > 30.0) {
        reader.Fail(node, key, "expected wind components within [-30, 30] m/s");
      }
    }
  } else if (name == "gust_std_mps") {
    p.gust_std_mps = reader.FiniteAtLeast(node, key, 0.0, "m/s");
  } else if (name == "correlation_time_s") {
    p.correlation_time_s = reader.Positive(node, key, false);
  } else if (name == "drag_n_per_mps") {
    p.drag_n_per_mps = reader.FiniteAtLeast(node, key, 0.0, "N/(m/s)");
  } else if (name == "drop_percent") {
    p.drop_percent = reader.FiniteAtLeast(node, key, 0.0, "%");
    if (p.drop_percent > 100.0) {
      reader.Fail(node, key,
                  "expected a drop within [0, 100] %, found " + Reader::Format(p.drop_percent));
    }
  } else if (name == "extra_drain_percent_per_s") {
    p.extra_drain_percent_per_s = reader.FiniteAtLeast(node, key, 0.0, "%/s");
  } else if (name == "marker_id") {
    p.marker_id = reader.Integer(node, key);
    if (p.marker_id < -1) reader.Fail(node, key, "expected a marker id >= 0, or -1 for all");
  } else if (name == "swap") {
    const toml::array& array = reader.ArrayOf(node, key, 2);
    const int a = reader.Integer(*array.get(0), key);
    const int b = reader.Integer(*array.get(1), key);
    if (a < 0 || b < 0 || a == b) reader.Fail(node, key, "expected two different marker ids");
    p.swap = std::pair{a, b};
  } else if (name == "probability_per_frame") {
    p.probability_per_frame = reader.Probability(node, key);
  }
}

FaultSpec ReadFault(const Reader& reader, const toml::node& node, const std::string& key,
                    FaultKind kind) {
  const auto* table = node.as_table();
  if (table == nullptr)
    reader.Fail(node, key, "expected a table, found " + world::TomlTypeName(node));
  FaultSpec spec;
  spec.kind = kind;
  spec.key = key;
  spec.line = static_cast<int>(node.source().begin.line);
  spec.parameters = DefaultFaultParameters(kind);
  const std::vector<std::string_view> specific = SpecificKeys(kind);
  bool has_onset = false;
  for (auto&& [name_key, value] : *table) {
    const std::string_view name = name_key.str();
    const std::string value_key = key + "." + std::string(name);
    if (name == "probability") {
      spec.probability = reader.Probability(value, value_key);
    } else if (name == "window") {
      spec.window = reader.Window(value, value_key);
    } else if (name == "onset") {
      const std::string onset = reader.String(value, value_key);
      if (IsEventTriggered(kind)) {
        reader.Fail(value, value_key,
                    "fault '" + std::string(FaultName(kind)) +
                        "' starts on a gripper event; it takes delay_s, not onset");
      }
      if (onset == "uniform") {
        spec.uniform_onset = true;
      } else if (onset != "start") {
        reader.Fail(value, value_key, "expected \"start\" or \"uniform\", found \"" + onset + "\"");
      }
      has_onset = true;
    } else if (name == "duration_s") {
      spec.duration_s = reader.Positive(value, value_key, true);
    } else if (std::find(specific.begin(), specific.end(), name) != specific.end()) {
      ReadSpecific(reader, value, value_key, name, spec);
    } else {
      std::string allowed;
      for (const std::string_view k : kCommonKeys)
        allowed += std::string(allowed.empty() ? "" : ", ") + std::string(k);
      for (const std::string_view k : specific) allowed += ", " + std::string(k);
      reader.Fail(value, value_key,
                  "unknown key '" + std::string(name) + "' for fault '" +
                      std::string(FaultName(kind)) + "'; expected one of: " + allowed);
    }
  }
  if (has_onset && spec.uniform_onset && std::isinf(spec.window.end_s)) {
    reader.Fail(node, key + ".onset", "onset = \"uniform\" needs a window with a finite end");
  }
  return spec;
}

}  // namespace

std::string_view FaultName(FaultKind kind) {
  for (const KindName& entry : kKindNames) {
    if (entry.kind == kind) return entry.name;
  }
  return "unknown";
}

std::optional<FaultKind> FaultKindFromName(std::string_view name) {
  for (const KindName& entry : kKindNames) {
    if (entry.name == name) return entry.kind;
  }
  return std::nullopt;
}

bool IsEventTriggered(FaultKind kind) {
  return kind == FaultKind::kObjectMisplacedOnShelf || kind == FaultKind::kGripperFailsToHold ||
         kind == FaultKind::kMocapLostWhileGripping;
}

std::span<const FaultKind> AllFaultKinds() { return kAllKinds; }

FaultParameters DefaultFaultParameters(FaultKind kind) {
  FaultParameters parameters;
  if (kind == FaultKind::kGripperFailsToHold) {
    parameters.delay_min_s = 1.0;
    parameters.delay_max_s = 5.0;
  } else if (kind == FaultKind::kMocapLostWhileGripping) {
    parameters.delay_min_s = 0.0;
    parameters.delay_max_s = 0.5;
  }
  return parameters;
}

FaultScenarioError::FaultScenarioError(std::string file, int line, std::string key,
                                       const std::string& message)
    : std::runtime_error(file + ":" + (line > 0 ? std::to_string(line) + ":" : std::string()) +
                         " " + (key.empty() ? std::string() : key + ": ") + message),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

FaultScenario ParseFaultScenario(std::string_view text, const std::string& file_name) {
  toml::table root;
  try {
    root = toml::parse(text, file_name);
  } catch (const toml::parse_error& error) {
    throw FaultScenarioError(file_name, static_cast<int>(error.source().begin.line), "",
                             std::string(error.description()));
  }
  const Reader reader(file_name);
  FaultScenario scenario;
  scenario.file = file_name;
  for (auto&& [top_key, top_node] : root) {
    const std::string top(top_key.str());
    if (top == "scenario") {
      const auto* table = top_node.as_table();
      if (table == nullptr) reader.Fail(top_node, top, "expected a table");
      for (auto&& [k, v] : *table) {
        const std::string key = top + "." + std::string(k.str());
        if (k.str() == "name") {
          scenario.name = reader.String(v, key);
        } else if (k.str() == "description") {
          scenario.description = reader.String(v, key);
        } else {
          reader.Fail(v, key, "unknown key; expected name or description");
        }
      }
    } else if (top == "faults") {
      const auto* table = top_node.as_table();
      if (table == nullptr) reader.Fail(top_node, top, "expected a table of faults");
      for (auto&& [fault_key, fault_node] : *table) {
        const std::string name(fault_key.str());
        const std::string key = "faults." + name;
        if (std::find(kUnproducible.begin(), kUnproducible.end(), name) != kUnproducible.end()) {
          reader.Fail(fault_node, key,
                      "the simulator cannot produce fault '" + name +
                          "' (it has no model of it); remove it or run on hardware");
        }
        const std::optional<FaultKind> kind = FaultKindFromName(name);
        if (!kind) {
          reader.Fail(fault_node, key,
                      "unknown fault '" + name + "'; known faults: " + KnownFaultList());
        }
        if (const auto* array = fault_node.as_array()) {
          if (array->empty()) reader.Fail(fault_node, key, "expected at least one table");
          for (std::size_t i = 0; i < array->size(); ++i) {
            scenario.faults.push_back(
                ReadFault(reader, *array->get(i), key + "[" + std::to_string(i) + "]", *kind));
          }
        } else {
          scenario.faults.push_back(ReadFault(reader, fault_node, key, *kind));
        }
      }
    } else {
      reader.Fail(top_node, top, "unknown key; expected [scenario] or [faults.<name>]");
    }
  }
  return scenario;
}

FaultScenario LoadFaultScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FaultScenarioError(path, 0, "", "cannot open fault scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseFaultScenario(text.str(), path);
}

FaultSchedule FaultSchedule::Draw(const FaultScenario& scenario, std::uint64_t trial_seed) {
  FaultSchedule schedule;
  std::array<int, kFaultKindCount> ordinal_of_kind{};
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    const FaultSpec& spec = scenario.faults[i];
    // Named by kind and ordinal among that kind, so inserting another fault changes nothing here.
    const std::string stream = std::string(FaultName(spec.kind)) + "/" +
                               std::to_string(ordinal_of_kind[static_cast<int>(spec.kind)]++);
    RandomStream random(trial_seed, "fault/" + stream);
    ScheduledFault fault;
    fault.spec = spec;
    fault.index = i;
    // Always draw the same count, so each value means the same thing whatever the others are.
    const double occurs_draw = random.Uniform();
    const double onset_draw = random.Uniform();
    const double delay_draw = random.Uniform();
    fault.effect_seed = DeriveStreamSeed(trial_seed, "fault-effect/" + stream);
    fault.occurs = occurs_draw < spec.probability;
    if (!IsEventTriggered(spec.kind)) {
      fault.onset_s =
          spec.uniform_onset
              ? spec.window.start_s + onset_draw * (spec.window.end_s - spec.window.start_s)
              : spec.window.start_s;
    }
    fault.delay_s = spec.parameters.delay_min_s +
                    delay_draw * (spec.parameters.delay_max_s - spec.parameters.delay_min_s);
    schedule.faults_.push_back(std::move(fault));
  }
  return schedule;
}

int FaultSchedule::OccurringCount() const {
  return static_cast<int>(
      std::count_if(faults_.begin(), faults_.end(), [](const auto& f) { return f.occurs; }));
}

}  // namespace sortie::hw::sim
