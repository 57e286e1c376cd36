#include "app/behaviours/behaviour.h"

#include "base/check.h"

namespace sortie::app {

namespace {

ParameterSpec Quantity(std::string name, dsl::Dimension dimension, std::string description,
                       std::optional<double> default_si) {
  ParameterSpec spec;
  spec.name = std::move(name);
  spec.type = dsl::ValueType::kNumber;
  spec.dimension = dimension;
  if (default_si) spec.default_value = dsl::Value::Number(*default_si, dimension);
  spec.description = std::move(description);
  return spec;
}

BehaviourDefinition Make(std::string name, dsl::BehaviourKind kind, Capability needs,
                         std::string description, std::vector<ParameterSpec> parameters) {
  BehaviourDefinition definition;
  definition.name = std::move(name);
  definition.kind = kind;
  definition.needs = needs;
  definition.description = std::move(description);
  definition.parameters = std::move(parameters);
  return definition;
}

}  // namespace

ParameterSpec Length(std::string name, std::string description, std::optional<double> default_m) {
  return Quantity(std::move(name), dsl::Dimension::kLength, std::move(description), default_m);
}

ParameterSpec Angle(std::string name, std::string description, std::optional<double> default_rad) {
  return Quantity(std::move(name), dsl::Dimension::kAngle, std::move(description), default_rad);
}

ParameterSpec Duration(std::string name, std::string description, std::optional<double> default_s) {
  return Quantity(std::move(name), dsl::Dimension::kTime, std::move(description), default_s);
}

ParameterSpec Fraction(std::string name, std::string description,
                       std::optional<double> default_fraction) {
  return Quantity(std::move(name), dsl::Dimension::kRatio, std::move(description),
                  default_fraction);
}

ParameterSpec Integer(std::string name, std::string description) {
  ParameterSpec spec;
  spec.name = std::move(name);
  spec.type = dsl::ValueType::kInteger;
  spec.description = std::move(description);
  return spec;
}

ParameterSpec Choice(std::string name, std::vector<std::string> choices, std::string description) {
  ParameterSpec spec;
  spec.name = std::move(name);
  spec.type = dsl::ValueType::kString;
  spec.choices = std::move(choices);
  spec.description = std::move(description);
  return spec;
}

dsl::BehaviourSignature BehaviourDefinition::Signature() const {
  dsl::BehaviourSignature signature;
  signature.name = name;
  signature.kind = kind;
  signature.summary = description;
  signature.waits_for_outcome = waits_for_outcome;
  for (const ParameterSpec& spec : parameters) {
    dsl::Parameter parameter;
    parameter.name = spec.name;
    parameter.type = spec.type;
    parameter.dimension = spec.dimension;
    parameter.default_value = spec.default_value;
    parameter.choices = spec.choices;
    signature.parameters.push_back(std::move(parameter));
  }
  return signature;
}

int BehaviourDefinition::ParameterIndex(std::string_view parameter_name) const {
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    if (parameters[i].name == parameter_name) return static_cast<int>(i);
  }
  return -1;
}

BehaviourDefinition Action(std::string name, Capability needs, std::string description,
                           std::vector<ParameterSpec> parameters, ActionCode code,
                           bool waits_for_outcome) {
  BehaviourDefinition definition = Make(std::move(name), dsl::BehaviourKind::kAction, needs,
                                        std::move(description), std::move(parameters));
  definition.action = code;
  definition.waits_for_outcome = waits_for_outcome;
  return definition;
}

BehaviourDefinition Guard(std::string name, Capability needs, std::string description,
                          std::vector<ParameterSpec> parameters, GuardCode code) {
  BehaviourDefinition definition = Make(std::move(name), dsl::BehaviourKind::kGuard, needs,
                                        std::move(description), std::move(parameters));
  definition.guard = code;
  return definition;
}

BehaviourDefinition InternalAction(std::string name, Capability needs, std::string description,
                                   std::vector<ParameterSpec> parameters, InternalActionCode code) {
  BehaviourDefinition definition = Make(std::move(name), dsl::BehaviourKind::kInternalAction, needs,
                                        std::move(description), std::move(parameters));
  definition.internal_action = code;
  return definition;
}

Arguments::Arguments(const BehaviourDefinition& definition, const dsl::BehaviourCall& call,
                     ParameterReads* reads)
    : definition_(definition), call_(call), reads_(reads) {
  if (reads_ != nullptr) reads_->read.assign(definition.parameters.size(), false);
}

const dsl::Value& Arguments::Get(std::string_view name, dsl::ValueType type) const {
  const int index = definition_.ParameterIndex(name);
  SORTIE_CHECK(
      index >= 0 && definition_.parameters[index].type == type &&
          static_cast<std::size_t>(index) < call_.arguments.size(),
      "behaviour '" + definition_.name + "' reads parameter '" + std::string(name) +
          (index < 0 ? "' it does not declare" : "' as another type, or the call lacks it"));
  if (reads_ != nullptr) reads_->read[index] = true;
  return call_.arguments[index];
}

double Arguments::Number(std::string_view name) const {
  return Get(name, dsl::ValueType::kNumber).number;
}

std::int64_t Arguments::Integer(std::string_view name) const {
  return Get(name, dsl::ValueType::kInteger).integer;
}

const std::string& Arguments::Text(std::string_view name) const {
  return Get(name, dsl::ValueType::kString).text;
}

}  // namespace sortie::app
