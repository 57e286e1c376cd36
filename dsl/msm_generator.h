// The Boost.MSM code generator behind `sortie compile`: prints a C++ header holding a functor
// front-end state machine (boost/msm/front/state_machine_def.hpp + functor_row.hpp, back end
// boost/msm/back/state_machine.hpp) for one checked mission. The generator is std-only; the
// header it prints is compiled in app/.
//
// The generated `Machine` derives from dsl::Engine (dsl/interpreter.h) and only replaces the
// row choice: states are msmf::state<> whose on_entry/on_exit call Engine::EnterState/ExitState;
// every row of `MissionModel::dispatch` becomes one MSM row per source state (group and `any`
// rows expanded), written in reverse dispatch order because MSM tries the rows of a (state, event)
// from the bottom of the table up; each row's guard functor evaluates the guard expression with
// the same short-circuit order as the interpreter and reports through Engine::TryRow; a retry row
// is followed (in try order) by its fallback row, guarded by Engine::TakeExhausted; internal rows
// have target msmf::none. A row whose target is a composite with shallow history (or enters one
// through initial sub-states) becomes one MSM row per leaf the history may resume; the first runs
// the guard, and each fires only for the leaf Engine::TargetLeaf chose, so the Engine's history
// decides in both engines. MSM's own event queue and exception handling are switched off: the
// Engine's FIFO queue does that job, identically for both engines.
//
// The generated Dispatcher (an MsmDispatcher, dsl/interpreter_hooks.h) is wrapped by a
// dsl::CompiledEngine. At run time the machine reads behaviour arguments from the MissionModel it
// is given, which must have the fingerprint it was generated from (ModelFingerprint); app/ refuses
// a stale one.
#pragma once

#include <string>
#include <string_view>

#include "dsl/mission_model.h"

namespace sortie::dsl {

struct MsmGeneratorOptions {
  // Shown in the header comment (the mission file as given on the command line).
  std::string source_path;
  // The namespace of the machine; empty: sortie::generated::<MsmIdentifier(name)>. Two machines
  // linked into one program need distinct namespaces (the generated names are inline).
  std::string name_space;
};

// The header text. The machine lives in namespace sortie::generated::<MsmIdentifier(name)> and is
// made by its `Make(model, host, clock)`; `kMissionName` and `kFingerprint` identify it.
std::string GenerateMsmHeader(const MissionModel& model, const MsmGeneratorOptions& options = {});

// A C++ identifier for a mission name: [A-Za-z0-9_] kept, anything else becomes '_', and a
// leading digit gets a '_' prefix.
std::string MsmIdentifier(std::string_view mission_name);

// 16 hex digits (FNV-1a, 64 bit) over a canonical dump of everything an engine reads from the
// model — states, actions and their arguments, internal actions, timeouts, events, rows, guards,
// retries, dispatch order — and nothing it does not (comments, layout, source locations).
std::string ModelFingerprint(const MissionModel& model);

// Number of MSM rows the generated table holds (rows expanded per source state, plus one
// fallback row per retry row per source state, times the leaves a history target may resume).
// For reports and tests.
int MsmRowCount(const MissionModel& model);

}  // namespace sortie::dsl
