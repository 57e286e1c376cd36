#include "app/stats/confusion_matrix.h"

#include <algorithm>
#include <array>
#include <ostream>
#include <set>
#include <utility>

#include "app/trials/trial_result.h"

namespace sortie::app {

namespace {

// The seven Table 6.4 faults of hw/sim/fault_scenario.h (FaultName) and the mode each stands for.
constexpr std::array<std::pair<std::string_view, std::string_view>, 7> kTable64 = {{
    {"object_misplaced_on_shelf", failure_mode::kObjectMisplaced},
    {"gripper_fails_to_hold", failure_mode::kGripperFailedToHold},
    {"mocap_lost_while_gripping", failure_mode::kMotionCaptureLost},
    {"controller_failure", failure_mode::kControllerFailed},
    {"gripper_switch_fails_to_detect", failure_mode::kGripperSwitchFailed},
    {"object_out_of_workspace", failure_mode::kObjectOutOfWorkspace},
    {"camera_stops", failure_mode::kCameraStopped},
}};

int Table64Rank(std::string_view fault) {
  for (std::size_t i = 0; i < kTable64.size(); ++i) {
    if (kTable64[i].first == fault) return static_cast<int>(i);
  }
  return static_cast<int>(kTable64.size());
}

}  // namespace

std::string_view Table64ModeOfFault(std::string_view fault) {
  for (const auto& [name, mode] : kTable64) {
    if (name == fault) return mode;
  }
  return "";
}

int ConfusionRow::AsItself() const {
  if (expected_mode.empty()) return 0;
  const auto it = diagnosed.find(expected_mode);
  return it == diagnosed.end() ? 0 : it->second;
}

ConfusionMatrix BuildConfusionMatrix(const std::vector<InjectedVsDiagnosed>& trials) {
  // Per trial: its diagnosis and the faults that took effect (each once).
  struct Trial {
    std::string diagnosed;
    std::set<std::string> effective;
    std::set<std::string> without_effect;
  };
  std::map<int, Trial> by_index;
  for (const InjectedVsDiagnosed& row : trials) {
    Trial& trial = by_index[row.trial_index];
    trial.diagnosed = row.diagnosed.empty() ? std::string(kDiagnosedSuccess) : row.diagnosed;
    if (row.fault.empty()) continue;
    (row.took_effect ? trial.effective : trial.without_effect).insert(row.fault);
  }
  ConfusionMatrix matrix;
  std::map<std::string, ConfusionRow> rows;
  for (const auto& [index, trial] : by_index) {
    for (const std::string& fault : trial.without_effect) {
      if (!trial.effective.contains(fault)) ++matrix.no_effect[fault];
    }
    std::vector<std::string> keys(trial.effective.begin(), trial.effective.end());
    if (keys.empty()) keys.push_back("");
    for (const std::string& fault : keys) {
      ConfusionRow& row = rows[fault];
      row.fault = fault;
      row.expected_mode = std::string(Table64ModeOfFault(fault));
      ++row.trials;
      ++row.diagnosed[trial.diagnosed];
    }
  }
  for (auto& [fault, row] : rows) matrix.rows.push_back(std::move(row));
  std::stable_sort(matrix.rows.begin(), matrix.rows.end(),
                   [](const ConfusionRow& a, const ConfusionRow& b) {
                     // Table 6.4 first, then others by name, "" (no fault) last.
                     const auto key = [](const ConfusionRow& r) {
                       return std::pair(r.fault.empty() ? 1 : 0, Table64Rank(r.fault));
                     };
                     return key(a) < key(b);
                   });
  return matrix;
}

void WriteConfusionTable(std::ostream& out, const ConfusionMatrix& matrix) {
  // Columns: success first, then the diagnosed modes by name.
  std::set<std::string> modes;
  for (const ConfusionRow& row : matrix.rows) {
    for (const auto& [mode, count] : row.diagnosed) {
      if (mode != kDiagnosedSuccess) modes.insert(mode);
    }
  }
  std::vector<std::string> columns = {"injected fault (took effect)", "trials", "as itself",
                                      std::string(kDiagnosedSuccess)};
  columns.insert(columns.end(), modes.begin(), modes.end());
  std::vector<std::vector<std::string>> cells;
  for (const ConfusionRow& row : matrix.rows) {
    std::vector<std::string> line = {
        row.fault.empty() ? "(no fault took effect)" : row.fault, std::to_string(row.trials),
        row.expected_mode.empty() ? "-" : std::to_string(row.AsItself())};
    for (std::size_t c = 3; c < columns.size(); ++c) {
      const auto it = row.diagnosed.find(columns[c]);
      line.push_back(it == row.diagnosed.end() ? "." : std::to_string(it->second));
    }
    cells.push_back(std::move(line));
  }
  std::vector<std::size_t> width(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    width[c] = columns[c].size();
    for (const auto& line : cells) width[c] = std::max(width[c], line[c].size());
  }
  const auto print = [&](const std::vector<std::string>& line) {
    for (std::size_t c = 0; c < line.size(); ++c) {
      out << "  " << line[c]
          << std::string(c + 1 < line.size() ? width[c] - line[c].size() : 0, ' ');
    }
    out << "\n";
  };
  out << "Injected vs diagnosed failure mode (rows: the fault that took effect; columns: the\n"
         "diagnosis, made without the fault record; a trial with two effective faults is in "
         "both rows)\n";
  print(columns);
  for (const auto& line : cells) print(line);
  if (!matrix.no_effect.empty()) {
    out << "  injected without effect (never blamed):";
    for (const auto& [fault, count] : matrix.no_effect) out << " " << fault << " " << count;
    out << "\n";
  }
}

std::string ConfusionJson(const ConfusionMatrix& matrix) {
  std::string out = "{\"rows\": [";
  for (std::size_t r = 0; r < matrix.rows.size(); ++r) {
    const ConfusionRow& row = matrix.rows[r];
    out += (r > 0 ? ", " : "");
    out += "{\"fault\": " + (row.fault.empty() ? std::string("null") : JsonString(row.fault)) +
           ", \"expected_mode\": " +
           (row.expected_mode.empty() ? std::string("null") : JsonString(row.expected_mode)) +
           ", \"trials\": " + std::to_string(row.trials) +
           ", \"as_itself\": " + std::to_string(row.AsItself()) + ", \"diagnosed\": {";
    bool first = true;
    for (const auto& [mode, count] : row.diagnosed) {
      out += (first ? "" : ", ") + JsonString(mode) + ": " + std::to_string(count);
      first = false;
    }
    out += "}}";
  }
  out += "], \"no_effect\": {";
  bool first = true;
  for (const auto& [fault, count] : matrix.no_effect) {
    out += (first ? "" : ", ") + JsonString(fault) + ": " + std::to_string(count);
    first = false;
  }
  return out + "}}";
}

}  // namespace sortie::app
