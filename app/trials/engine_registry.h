// Choosing an engine for a checked mission: the interpreter (default, runs anything) or the
// generated Boost.MSM machine (`--engine msm`): the one compiled in at build time for a mission of
// missions/, found by mission name and fingerprint, else one compiled on demand into the user's
// cache and loaded (app/trials/msm_on_demand.h) by PrepareMsmMachine — which the commands call
// before any trial runs, so that MakeEngine then finds it. Command-line options naming an engine
// are app/cli's (command_options.h).
#pragma once

#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/interpreter.h"

namespace sortie::app {

enum class EngineKind { kInterpreter, kMsm };

// "interp" / "interpreter" or "msm"; nullopt otherwise.
std::optional<EngineKind> ParseEngineKind(std::string_view text);
const char* EngineKindName(EngineKind kind);

// The machine of `model` compiled in, or already loaded on demand by this process; nullptr with
// `error` saying why: none compiled in for that mission name, or a stale one (fingerprints differ).
const dsl::CompiledMachine* FindCompiledMachine(const dsl::MissionModel& model, std::string* error);

// For `--engine msm`: FindCompiledMachine's machine, else the one compiled on demand (cached, or
// compiled now with progress lines on `progress`) and loaded. nullptr with `error` when that fails
// (no compiler, a failed compile: see LoadOnDemandMachine); the commands then exit 2.
const dsl::CompiledMachine* PrepareMsmMachine(const dsl::MissionModel& model,
                                              std::ostream* progress, std::string* error);

// Names of the missions with a compiled machine, for messages.
std::vector<std::string> CompiledMissionNames();

// The engine of `kind` for `model`; nullptr with `error` when msm is asked for a mission that is
// not (or no longer) compiled in and was not prepared (PrepareMsmMachine). Never compiles.
std::unique_ptr<dsl::Engine> MakeEngine(EngineKind kind, const dsl::MissionModel& model,
                                        dsl::BehaviourHost& host, dsl::MissionClock& clock,
                                        std::string* error);

}  // namespace sortie::app
