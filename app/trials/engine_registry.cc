#include "app/trials/engine_registry.h"

#include "app/trials/msm_machine_table.h"
#include "app/trials/msm_on_demand.h"
#include "dsl/msm_generator.h"

namespace sortie::app {

std::optional<EngineKind> ParseEngineKind(std::string_view text) {
  if (text == "interp" || text == "interpreter") return EngineKind::kInterpreter;
  if (text == "msm") return EngineKind::kMsm;
  return std::nullopt;
}

const char* EngineKindName(EngineKind kind) { return kind == EngineKind::kMsm ? "msm" : "interp"; }

std::vector<std::string> CompiledMissionNames() {
  std::vector<std::string> names;
  for (const dsl::CompiledMachine* machine : CompiledMachineTable()) {
    names.push_back(machine->mission);
  }
  return names;
}

const dsl::CompiledMachine* FindCompiledMachine(const dsl::MissionModel& model,
                                                std::string* error) {
  const std::string fingerprint = dsl::ModelFingerprint(model);
  if (const dsl::CompiledMachine* loaded = LoadedOnDemandMachine(model.name, fingerprint)) {
    return loaded;
  }
  for (const dsl::CompiledMachine* machine : CompiledMachineTable()) {
    if (model.name != machine->mission) continue;
    if (fingerprint == machine->fingerprint) return machine;
    if (error) {
      *error = "the compiled machine of mission '" + model.name + "' is stale (built from " +
               machine->fingerprint + ", the mission is now " + fingerprint +
               ") and none was compiled on demand; `sortie run/test --engine msm` compile it "
               "(docs/engine.md), or use --engine interp";
    }
    return nullptr;
  }
  if (error) {
    std::string names;
    for (const std::string& name : CompiledMissionNames())
      names += (names.empty() ? "" : ", ") + name;
    *error = "mission '" + model.name +
             "' is not compiled into this sortie (compiled: " + (names.empty() ? "none" : names) +
             ") and none was compiled on demand; `sortie run/test --engine msm` compile it, or use "
             "--engine interp";
  }
  return nullptr;
}

const dsl::CompiledMachine* PrepareMsmMachine(const dsl::MissionModel& model,
                                              std::ostream* progress, std::string* error) {
  if (const dsl::CompiledMachine* machine = FindCompiledMachine(model, nullptr)) return machine;
  const auto loaded = LoadOnDemandMachine(model, MsmEnvironment::FromProcess(), progress, error);
  return loaded ? loaded->machine : nullptr;
}

std::unique_ptr<dsl::Engine> MakeEngine(EngineKind kind, const dsl::MissionModel& model,
                                        dsl::BehaviourHost& host, dsl::MissionClock& clock,
                                        std::string* error) {
  if (kind == EngineKind::kInterpreter) {
    return std::make_unique<dsl::Interpreter>(model, host, clock);
  }
  const dsl::CompiledMachine* machine = FindCompiledMachine(model, error);
  if (machine == nullptr) return nullptr;
  return std::make_unique<dsl::CompiledEngine>(*machine, model, host, clock);
}

}  // namespace sortie::app
