// Injected vs diagnosed (issue 16): how often each fault the simulator injected, and that took
// effect, was diagnosed as the Table 6.4 failure mode it stands for, as another mode, or not at
// all (the trial succeeded); and the failures of trials in which no fault took effect.
//
// The diagnosis (app/trials/failure_diagnosis.h) never sees the injected faults; this file is the
// only place that sets the two side by side, after the fact, from the trial database.
//
// Rows: one per fault name that took effect in at least one trial, in Table 6.4's order, then
// other faults by name, then "" (the trials in which no fault took effect). A trial in which two
// faults took effect is counted in both rows. Faults injected without effect are only counted
// (no_effect): they are never blamed for anything.
#pragma once

#include <iosfwd>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "app/trials/trial_database.h"

namespace sortie::app {

// The diagnosed column of a successful trial.
inline constexpr std::string_view kDiagnosedSuccess = "success";

struct ConfusionRow {
  std::string fault;          // injected fault that took effect; "": none took effect
  std::string expected_mode;  // the Table 6.4 mode it stands for; "" outside the table
  int trials = 0;
  std::map<std::string, int> diagnosed;  // failure mode, or kDiagnosedSuccess -> trials

  // Trials diagnosed as expected_mode (0 when there is none).
  int AsItself() const;
  friend bool operator==(const ConfusionRow&, const ConfusionRow&) = default;
};

struct ConfusionMatrix {
  std::vector<ConfusionRow> rows;
  std::map<std::string, int> no_effect;  // fault -> trials it was injected in without effect
  friend bool operator==(const ConfusionMatrix&, const ConfusionMatrix&) = default;
};

// The Table 6.4 failure mode (failure_mode:: id) a fault of hw/sim/fault_scenario.h stands for,
// "" for faults outside the table (wind gusts, battery sag, marker occlusion, id confusion).
std::string_view Table64ModeOfFault(std::string_view fault);

ConfusionMatrix BuildConfusionMatrix(const std::vector<InjectedVsDiagnosed>& trials);

// A text table: a row per injected fault, a column per diagnosed mode.
void WriteConfusionTable(std::ostream& out, const ConfusionMatrix& matrix);
// {"rows": [{"fault", "expected_mode", "trials", "as_itself", "diagnosed": {...}}], "no_effect"}
std::string ConfusionJson(const ConfusionMatrix& matrix);

}  // namespace sortie::app
