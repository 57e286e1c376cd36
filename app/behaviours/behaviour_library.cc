#include "app/behaviours/behaviour_library.h"

#include <string>

namespace sortie::app {

BehaviourLibrary::BehaviourLibrary(const dsl::MissionModel& model,
                                   const dsl::Vocabulary& vocabulary, RobotSystem& robot,
                                   const world::WorldDescription& world,
                                   const world::CollisionWorld* collision,
                                   const dsl::MissionClock& clock, dsl::TraceSink* notes,
                                   const BehaviourRegistry& registry)
    : context_(model, robot, world, collision, clock, notes),
      definitions_(vocabulary.size(), nullptr) {
  for (std::size_t id = 0; id < vocabulary.size(); ++id) {
    const dsl::BehaviourSignature& signature = vocabulary.Get(static_cast<int>(id));
    const BehaviourDefinition* definition = registry.Find(signature.name);
    if (definition != nullptr && definition->kind == signature.kind &&
        definition->parameters.size() == signature.parameters.size()) {
      definitions_[id] = definition;
    }
  }
  auto require = [&](const dsl::BehaviourCall& call, dsl::BehaviourKind kind) {
    const bool known =
        call.behaviour >= 0 && static_cast<std::size_t>(call.behaviour) < definitions_.size() &&
        definitions_[call.behaviour] != nullptr && definitions_[call.behaviour]->kind == kind;
    if (!known) {
      throw MissingBehaviourError("behaviour '" + call.name + "' (" + call.location.file + ":" +
                                  std::to_string(call.location.line) +
                                  ") has no definition of its kind in the behaviour registry");
    }
  };
  for (const dsl::State& state : model.states) {
    for (const auto& call : state.entry) require(call, dsl::BehaviourKind::kAction);
    for (const auto& call : state.exit) require(call, dsl::BehaviourKind::kAction);
    for (const auto& internal : state.internal_actions) {
      require(internal.call, dsl::BehaviourKind::kInternalAction);
    }
  }
  for (const dsl::Transition& row : model.transitions) {
    for (const auto& call : row.actions) require(call, dsl::BehaviourKind::kAction);
    if (row.guard) {
      for (const auto& call : row.guard->calls) require(call, dsl::BehaviourKind::kGuard);
    }
  }
  for (const dsl::Guard& condition : model.success_conditions) {
    for (const auto& call : condition.calls) require(call, dsl::BehaviourKind::kGuard);
  }
}

const BehaviourDefinition& BehaviourLibrary::Definition(const dsl::BehaviourCall& call) const {
  return *definitions_[call.behaviour];
}

void BehaviourLibrary::RunAction(const dsl::BehaviourCall& call,
                                 dsl::EventArguments event_arguments) {
  const BehaviourDefinition& definition = Definition(call);
  context_.ObserveRelease();
  definition.action(context_, Arguments(definition, call), event_arguments);
}

bool BehaviourLibrary::EvaluateGuard(const dsl::BehaviourCall& call,
                                     dsl::EventArguments event_arguments) {
  const BehaviourDefinition& definition = Definition(call);
  context_.ObserveRelease();
  const BehaviourContext& context = context_;  // guards see the context as const
  return definition.guard(context, Arguments(definition, call), event_arguments);
}

bool BehaviourLibrary::PollInternalAction(const dsl::BehaviourCall& call, double now,
                                          std::vector<dsl::Value>& event_arguments) {
  const BehaviourDefinition& definition = Definition(call);
  context_.ObserveRelease();
  return definition.internal_action(context_, Arguments(definition, call), call, now,
                                    event_arguments);
}

}  // namespace sortie::app
