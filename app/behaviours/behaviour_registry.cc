#include "app/behaviours/behaviour_registry.h"

#include <algorithm>
#include <map>

namespace sortie::app {

void BehaviourRegistry::Register(BehaviourDefinition definition) {
  definitions_.push_back(std::move(definition));
}

const BehaviourDefinition* BehaviourRegistry::Find(std::string_view name) const {
  for (const BehaviourDefinition& definition : definitions_) {
    if (definition.name == name) return &definition;
  }
  return nullptr;
}

const BehaviourRegistry& RobotBehaviours() {
  static const BehaviourRegistry registry = [] {
    BehaviourRegistry r;
    RegisterFlightBehaviours(r);
    RegisterMonitorBehaviours(r);
    RegisterArmBehaviours(r);
    RegisterGripperBehaviours(r);
    RegisterServoingBehaviours(r);
    RegisterPackageBehaviours(r);
    return r;
  }();
  return registry;
}

std::vector<std::string> AuditRegistry(const BehaviourRegistry& registry) {
  std::vector<std::string> problems;
  std::map<std::string, int, std::less<>> count;
  for (const BehaviourDefinition& definition : registry.All()) {
    const std::string who = "behaviour '" + definition.name + "'";
    if (++count[definition.name] == 2) problems.push_back(who + " is registered twice");
    if (definition.name.empty()) problems.push_back("a behaviour has no name");
    if (definition.description.empty()) problems.push_back(who + " has no description");
    const bool code_matches_kind =
        (definition.kind == dsl::BehaviourKind::kAction && definition.action != nullptr &&
         definition.guard == nullptr && definition.internal_action == nullptr) ||
        (definition.kind == dsl::BehaviourKind::kGuard && definition.guard != nullptr &&
         definition.action == nullptr && definition.internal_action == nullptr) ||
        (definition.kind == dsl::BehaviourKind::kInternalAction &&
         definition.internal_action != nullptr && definition.action == nullptr &&
         definition.guard == nullptr);
    if (!code_matches_kind) problems.push_back(who + " has no code of its kind");
    std::map<std::string, int, std::less<>> parameter_count;
    for (const ParameterSpec& parameter : definition.parameters) {
      const std::string what = who + " parameter '" + parameter.name + "'";
      if (++parameter_count[parameter.name] == 2) problems.push_back(what + " is declared twice");
      if (parameter.description.empty()) problems.push_back(what + " has no description");
      if (parameter.type == dsl::ValueType::kNumber && !parameter.list &&
          parameter.dimension == dsl::Dimension::kNone) {
        problems.push_back(what + " is a number without a unit");
      }
      if (parameter.default_value && (parameter.default_value->type != parameter.type ||
                                      parameter.default_value->dimension != parameter.dimension)) {
        problems.push_back(what + " has a default of another type or unit");
      }
      if (parameter.default_value && !parameter.choices.empty() &&
          std::find(parameter.choices.begin(), parameter.choices.end(),
                    parameter.default_value->text) == parameter.choices.end()) {
        problems.push_back(what + " has a default outside its choices");
      }
    }
  }
  return problems;
}

}  // namespace sortie::app
