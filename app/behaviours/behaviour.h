// One behaviour of the mission vocabulary, defined once: its name, kind, typed parameters with
// units, defaults and descriptions, and the code that runs it, reading its arguments by name.
// The checker's vocabulary (RobotVocabulary), `sortie check --list-behaviours` and the engines'
// dispatch (BehaviourLibrary) are all derived from the registry of these definitions
// (app/behaviours/behaviour_registry.h); nothing else names a behaviour.
//
// Kinds and what their code may do:
//   action           runs on entry/exit or as a row action; may command the robot and change the
//                    behaviours' mission state (BehaviourContext).
//   guard            evaluates a condition; receives the context as const: it cannot command the
//                    robot or change mission state (it may write a trace note).
//   internal action  polled once per tick while its state is active; may keep per-call timers
//                    and change mission state; fires by returning true, optionally filling the
//                    raised event's arguments.
//
// Units: every number parameter has a dimension; arguments arrive in SI (m, s, rad, fractions).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/behaviour_host.h"
#include "dsl/mission_model.h"
#include "dsl/vocabulary.h"

namespace sortie::app {

class BehaviourContext;
struct BehaviourDefinition;

// What a robot must have for a behaviour to be in its vocabulary.
enum class Capability {
  kQuadrotor,  // every robot: flight, autopilot, motion capture, battery
  kArm,        // the 2-DOF arm, magnetic gripper and camera of chapter 6 ("uav_arm")
};

// A typed parameter with its unit (dimension), default and a short description.
struct ParameterSpec {
  std::string name;
  dsl::ValueType type = dsl::ValueType::kNumber;
  dsl::Dimension dimension = dsl::Dimension::kNone;  // numbers: the unit's dimension
  std::optional<dsl::Value> default_value;           // absent: the mission must give it
  std::vector<std::string> choices;                  // strings: the allowed values (empty: any)
  std::string description;                           // one phrase, for --list-behaviours
  // A list parameter (issue 15): the argument is a list (a mission `param` such as a route) of
  // tuples with these fields, in order.
  bool list = false;
  std::vector<ParameterSpec> fields{};
};

// Parameter constructors (defaults in SI: metres, seconds, radians, fractions).
ParameterSpec Length(std::string name, std::string description,
                     std::optional<double> default_m = std::nullopt);
ParameterSpec Angle(std::string name, std::string description,
                    std::optional<double> default_rad = std::nullopt);
ParameterSpec Duration(std::string name, std::string description,
                       std::optional<double> default_s = std::nullopt);
ParameterSpec Fraction(std::string name, std::string description,
                       std::optional<double> default_fraction = std::nullopt);
ParameterSpec Integer(std::string name, std::string description);
ParameterSpec Choice(std::string name, std::vector<std::string> choices, std::string description);
// A list of waypoints `[(x, y, z, yaw), ...]`: x, y, z lengths in the world frame, yaw an angle.
ParameterSpec WaypointList(std::string name, std::string description);

// Records which parameters of a definition its code read (for the registry test); one flag per
// parameter, in declaration order.
struct ParameterReads {
  std::vector<bool> read;
};

// A call's arguments, read by parameter name. Reading a name the definition does not declare,
// or with the wrong type, is a programming error (aborts with the behaviour's name).
class Arguments {
 public:
  Arguments(const BehaviourDefinition& definition, const dsl::BehaviourCall& call,
            ParameterReads* reads = nullptr);

  double Number(std::string_view name) const;  // SI
  std::int64_t Integer(std::string_view name) const;
  const std::string& Text(std::string_view name) const;
  // A list parameter's items (tuples of its fields); empty for an argument that is not a list.
  const std::vector<dsl::Value>& List(std::string_view name) const;

 private:
  const dsl::Value& Get(std::string_view name, dsl::ValueType type) const;

  const BehaviourDefinition& definition_;
  const dsl::BehaviourCall& call_;
  ParameterReads* reads_;
};

using ActionCode = void (*)(BehaviourContext& context, const Arguments& arguments,
                            dsl::EventArguments event);
using GuardCode = bool (*)(const BehaviourContext& context, const Arguments& arguments,
                           dsl::EventArguments event);
using InternalActionCode = bool (*)(BehaviourContext& context, const Arguments& arguments,
                                    const dsl::BehaviourCall& call, double now,
                                    std::vector<dsl::Value>& raised);

struct BehaviourDefinition {
  std::string name;
  dsl::BehaviourKind kind = dsl::BehaviourKind::kAction;
  Capability needs = Capability::kQuadrotor;
  std::string description;  // one line, shown in hints, --list-behaviours and docs
  std::vector<ParameterSpec> parameters;
  // An action that starts something a state waits for (a flight, a grasp): its state should have
  // a timeout (lint).
  bool waits_for_outcome = false;
  // Exactly the one matching `kind` is set.
  ActionCode action = nullptr;
  GuardCode guard = nullptr;
  InternalActionCode internal_action = nullptr;

  // The checker's view: name, kind, parameters (without descriptions), summary.
  dsl::BehaviourSignature Signature() const;
  // -1 if `name` is not a declared parameter.
  int ParameterIndex(std::string_view parameter_name) const;
};

// Definition builders, one per kind.
BehaviourDefinition Action(std::string name, Capability needs, std::string description,
                           std::vector<ParameterSpec> parameters, ActionCode code,
                           bool waits_for_outcome = false);
BehaviourDefinition Guard(std::string name, Capability needs, std::string description,
                          std::vector<ParameterSpec> parameters, GuardCode code);
BehaviourDefinition InternalAction(std::string name, Capability needs, std::string description,
                                   std::vector<ParameterSpec> parameters, InternalActionCode code);

}  // namespace sortie::app
