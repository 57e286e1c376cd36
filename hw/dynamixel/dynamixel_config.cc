#include "hw/dynamixel/dynamixel_config.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "hw/dynamixel/protocol.h"

namespace sortie::hw::dynamixel {
namespace {

std::string TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

// Reads the keys of one table, remembering which were seen so that the rest are reported.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string prefix, std::vector<ConfigProblem>& problems)
      : table_(table), prefix_(std::move(prefix)), problems_(problems) {}

  void Problem(const toml::node* node, const std::string& key, const std::string& message) {
    ConfigProblem problem;
    const toml::source_region& source = node != nullptr ? node->source() : table_.source();
    problem.line = static_cast<int>(source.begin.line);
    problem.column = static_cast<int>(source.begin.column);
    problem.message = prefix_ + key + ": " + message;
    problems_.push_back(std::move(problem));
  }

  const toml::node* Get(const std::string& key) {
    seen_.insert(key);
    return table_.get(key);
  }

  void Integer(const std::string& key, long long min, long long max, auto& out) {
    const toml::node* node = Get(key);
    if (node == nullptr) return;
    const auto value = node->value_exact<long long>();
    if (!value || *value < min || *value > max) {
      std::ostringstream message;
      message << "expected an integer in " << min << ".." << max << ", found "
              << (value ? std::to_string(*value) : TypeName(*node));
      Problem(node, key, message.str());
      return;
    }
    out = static_cast<std::remove_reference_t<decltype(out)>>(*value);
  }

  void Number(const std::string& key, double min, double max, double& out) {
    const toml::node* node = Get(key);
    if (node == nullptr) return;
    const auto value = node->value<double>();  // integers are accepted as numbers
    if (!value || !std::isfinite(*value) || *value < min || *value > max) {
      std::ostringstream message;
      message << "expected a number in [" << min << ", " << max << "], found ";
      if (value) {
        message << *value;
      } else {
        message << TypeName(*node);
      }
      Problem(node, key, message.str());
      return;
    }
    out = *value;
  }

  void Boolean(const std::string& key, bool& out) {
    const toml::node* node = Get(key);
    if (node == nullptr) return;
    const auto value = node->value_exact<bool>();
    if (!value) {
      Problem(node, key, "expected a boolean, found " + TypeName(*node));
      return;
    }
    out = *value;
  }

  void String(const std::string& key, std::string& out) {
    const toml::node* node = Get(key);
    if (node == nullptr) return;
    const auto value = node->value_exact<std::string>();
    if (!value || value->empty()) {
      Problem(node, key, "expected a non-empty string, found " + TypeName(*node));
      return;
    }
    out = *value;
  }

  // One of `choices`; returns the index, -1 when absent or bad.
  int Choice(const std::string& key, const std::vector<std::string>& choices) {
    const toml::node* node = Get(key);
    if (node == nullptr) return -1;
    const auto value = node->value_exact<std::string>();
    for (std::size_t i = 0; value && i < choices.size(); ++i) {
      if (*value == choices[i]) return static_cast<int>(i);
    }
    std::string list;
    for (const std::string& choice : choices)
      list += (list.empty() ? "\"" : ", \"") + choice + "\"";
    Problem(
        node, key,
        "expected one of " + list + ", found " + (value ? "\"" + *value + "\"" : TypeName(*node)));
    return -1;
  }

  // True when the key is present and valid.
  bool Pair(const std::string& key, JointVector& out) {
    const toml::node* node = Get(key);
    if (node == nullptr) return false;
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != 2 || !array->get(0)->value<double>() ||
        !array->get(1)->value<double>()) {
      Problem(node, key,
              "expected [shoulder, elbow] in rad, found " +
                  (array != nullptr ? "an array of " + std::to_string(array->size())
                                    : TypeName(*node)));
      return false;
    }
    out = JointVector(*array->get(0)->value<double>(), *array->get(1)->value<double>());
    return true;
  }

  const toml::table* SubTable(const std::string& key) {
    const toml::node* node = Get(key);
    if (node == nullptr) return nullptr;
    if (!node->is_table()) {
      Problem(node, key, "expected a table, found " + TypeName(*node));
      return nullptr;
    }
    return node->as_table();
  }

  void ReportUnknownKeys() {
    for (const auto& [key, node] : table_) {
      if (seen_.count(std::string(key.str())) == 0) {
        Problem(&node, std::string(key.str()), "unknown key");
      }
    }
  }

  const std::string& prefix() const { return prefix_; }

 private:
  const toml::table& table_;
  std::string prefix_;
  std::vector<ConfigProblem>& problems_;
  std::set<std::string, std::less<>> seen_;
};

void ParseJoint(const toml::table& table, const std::string& prefix, JointServoConfig& joint,
                std::vector<ConfigProblem>& problems) {
  TableReader reader(table, prefix, problems);
  reader.Integer("id", 0, kMaxDeviceId, joint.id);
  reader.Integer("zero_pulse", 0, 4095, joint.zero_pulse);
  reader.Integer("direction", -1, 1, joint.direction);
  if (joint.direction == 0)
    reader.Problem(table.get("direction"), "direction", "expected 1 or -1, found 0");
  reader.Number("min_angle_rad", -3.14159, 3.14159, joint.min_angle_rad);
  reader.Number("max_angle_rad", -3.14159, 3.14159, joint.max_angle_rad);
  // Velocity Limit (44) of the X series: 0..1023 units of 0.229 rev/min (24.5 rad/s).
  reader.Number("max_velocity_rad_s", 0.01, 24.0, joint.max_velocity_rad_s);
  if (joint.min_angle_rad >= joint.max_angle_rad) {
    reader.Problem(table.get("max_angle_rad"), "max_angle_rad",
                   "must be greater than min_angle_rad");
  }
  reader.ReportUnknownKeys();
}

}  // namespace

ArmGripperConfig ParseArmGripperConfig(const toml::table& root,
                                       std::vector<ConfigProblem>& problems) {
  ArmGripperConfig config;
  ArmConfig& arm = config.arm;
  GripperConfig& gripper = config.gripper;
  if (const toml::node* node = root.get("arm")) {
    if (!node->is_table()) {
      problems.push_back({static_cast<int>(node->source().begin.line),
                          static_cast<int>(node->source().begin.column),
                          "arm: expected a table, found " + TypeName(*node)});
    } else {
      TableReader reader(*node->as_table(), "arm.", problems);
      reader.Choice("driver", {"dynamixel"});
      reader.String("port", arm.port);
      reader.Integer("baud_rate", 9600, 4500000, arm.baud_rate);
      long long timeout_ms = arm.response_timeout.count();
      reader.Integer("response_timeout_ms", 1, 1000, timeout_ms);
      arm.response_timeout = std::chrono::milliseconds(timeout_ms);
      reader.Integer("missed_polls_for_not_responding", 1, 100,
                     arm.missed_polls_for_not_responding);
      reader.Number("position_tolerance_rad", 1e-4, 0.5, arm.position_tolerance_rad);
      reader.Boolean("powered_at_start", arm.powered_at_start);
      const char* joint_names[kArmJointCount] = {"shoulder", "elbow"};
      for (int j = 0; j < kArmJointCount; ++j) {
        if (const toml::table* joint = reader.SubTable(joint_names[j])) {
          ParseJoint(*joint, std::string("arm.") + joint_names[j] + ".", arm.joints[j], problems);
        }
      }
      if (arm.joints[0].id == arm.joints[1].id) {
        reader.Problem(nullptr, "elbow.id", "the shoulder and elbow servos need different IDs");
      }
      if (const toml::table* poses = reader.SubTable("poses")) {
        TableReader pose_reader(*poses, "arm.poses.", problems);
        const std::pair<const char*, JointVector*> named[] = {{"folded", &arm.folded},
                                                              {"folded_right", &arm.folded_right},
                                                              {"extended", &arm.extended}};
        for (const auto& [name, pose] : named) {
          if (!pose_reader.Pair(name, *pose)) continue;
          for (int j = 0; j < kArmJointCount; ++j) {
            if (arm.joints[j].min_angle_rad >= arm.joints[j].max_angle_rad) continue;
            if ((*pose)[j] < arm.joints[j].min_angle_rad ||
                (*pose)[j] > arm.joints[j].max_angle_rad) {
              pose_reader.Problem(
                  poses->get(name), name,
                  std::string("the ") + joint_names[j] + " angle is outside the joint's limits");
              break;
            }
          }
        }
        pose_reader.ReportUnknownKeys();
      }
      reader.ReportUnknownKeys();
    }
  }
  if (const toml::node* node = root.get("gripper")) {
    if (!node->is_table()) {
      problems.push_back({static_cast<int>(node->source().begin.line),
                          static_cast<int>(node->source().begin.column),
                          "gripper: expected a table, found " + TypeName(*node)});
    } else {
      TableReader reader(*node->as_table(), "gripper.", problems);
      const int magnet = reader.Choice("magnet", {"servo", "autopilot_servo", "autopilot_relay"});
      if (magnet >= 0) gripper.magnet = static_cast<MagnetOutput>(magnet);
      reader.Integer("servo_id", 0, kMaxDeviceId, gripper.servo_id);
      reader.Number("engaged_angle_rad", -3.14159, 3.14159, gripper.engaged_angle_rad);
      reader.Number("released_angle_rad", -3.14159, 3.14159, gripper.released_angle_rad);
      reader.Integer("autopilot_servo_channel", 1, 16, gripper.autopilot_servo_channel);
      reader.Integer("engaged_pwm_us", 800, 2200, gripper.engaged_pwm_us);
      reader.Integer("released_pwm_us", 800, 2200, gripper.released_pwm_us);
      reader.Integer("autopilot_relay", 0, 15, gripper.autopilot_relay);
      const int contact = reader.Choice("contact", {"servo_port", "autopilot", "none"});
      if (contact >= 0) gripper.contact = static_cast<ContactInput>(contact);
      reader.Integer("contact_servo_id", 0, kMaxDeviceId, gripper.contact_servo_id);
      reader.Integer("contact_port", 1, 3, gripper.contact_port);
      reader.Boolean("contact_active_low", gripper.contact_active_low);
      if (gripper.magnet == MagnetOutput::kServo &&
          (gripper.servo_id == arm.joints[0].id || gripper.servo_id == arm.joints[1].id)) {
        reader.Problem(node->as_table()->get("servo_id"), "servo_id",
                       "the magnet servo's ID is already an arm joint's");
      }
      reader.ReportUnknownKeys();
    }
  }
  // toml++ iterates keys in name order: report in file order.
  std::stable_sort(problems.begin(), problems.end(),
                   [](const ConfigProblem& a, const ConfigProblem& b) {
                     return a.line != b.line ? a.line < b.line : a.column < b.column;
                   });
  return config;
}

ArmGripperConfig ParseArmGripperConfig(std::string_view text,
                                       std::vector<ConfigProblem>& problems) {
  toml::table root;
  try {
    root = toml::parse(text);
  } catch (const toml::parse_error& error) {
    problems.push_back({static_cast<int>(error.source().begin.line),
                        static_cast<int>(error.source().begin.column),
                        std::string("TOML syntax: ") + std::string(error.description())});
    return {};
  }
  return ParseArmGripperConfig(root, problems);
}

}  // namespace sortie::hw::dynamixel
