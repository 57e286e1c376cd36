#include "dsl/checker.h"
#include "dsl/dimension_text.h"

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <unordered_map>

#include "dsl/ast.h"
#include "dsl/event_script.h"
#include "dsl/parser.h"
#include "dsl/text.h"

namespace sortie::dsl {

int CheckResult::ErrorCount() const {
  return static_cast<int>(std::count_if(diagnostics.begin(), diagnostics.end(), [](const auto& d) {
    return d.severity == Severity::kError;
  }));
}

int CheckResult::WarningCount() const {
  return static_cast<int>(diagnostics.size()) - ErrorCount();
}

namespace {

constexpr int kMaxImportDepth = 16;
// The dispatch table has states x events cells; beyond this the input is not a real mission.
constexpr std::size_t kMaxDispatchCells = 1u << 20;

// The identity of a file for cycle and duplicate detection: its canonical path when the file
// system can tell, else the path as written.
std::string FileKey(const std::string& path) {
  std::error_code error;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, error);
  return error ? path : canonical.string();
}

std::optional<std::string> ReadFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;
  std::ifstream stream(path, std::ios::binary);
  if (!stream) return std::nullopt;
  std::ostringstream text;
  text << stream.rdbuf();
  if (stream.bad()) return std::nullopt;
  return std::move(text).str();
}

std::string DimensionName(Dimension dimension) {
  const DimensionText& text = TextOf(dimension);
  if (dimension == Dimension::kNone) return text.phrase;
  return std::string(text.phrase) + " (" + text.written_units + ")";
}

const char* ExampleUnit(Dimension dimension) { return TextOf(dimension).display_unit; }

std::string TypeName(const Parameter& parameter) {
  switch (parameter.type) {
    case ValueType::kNumber:
      return DimensionName(parameter.dimension);
    case ValueType::kInteger:
      return "an integer";
    case ValueType::kBoolean:
      return "true or false";
    case ValueType::kString:
      return "a string";
  }
  return "a value";
}

std::string ParameterSummary(const Parameter& parameter) {
  std::string text = parameter.name + ": ";
  switch (parameter.type) {
    case ValueType::kNumber:
      text += parameter.dimension == Dimension::kNone ? "number" : ExampleUnit(parameter.dimension);
      break;
    case ValueType::kInteger:
      text += "int";
      break;
    case ValueType::kBoolean:
      text += "bool";
      break;
    case ValueType::kString:
      text += "string";
      break;
  }
  if (parameter.default_value) text += " = default";
  return text;
}

std::string SignatureText(const BehaviourSignature& signature) {
  std::string text = signature.name + "(";
  for (std::size_t i = 0; i < signature.parameters.size(); ++i) {
    if (i > 0) text += ", ";
    text += ParameterSummary(signature.parameters[i]);
  }
  return text + ")";
}

const char* KindName(BehaviourKind kind) {
  switch (kind) {
    case BehaviourKind::kAction:
      return "action";
    case BehaviourKind::kGuard:
      return "guard";
    case BehaviourKind::kInternalAction:
      return "internal action";
  }
  return "behaviour";
}

std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

// "did you mean 'x'?" for the closest candidate: at most max(2, a third of the name's length)
// edits (1 for three-character names, and no guess at all for names of one or two characters,
// where every short name is "close": 'B' must not suggest 'A').
std::string DidYouMean(const std::string& name, const std::vector<std::string>& candidates) {
  if (name.size() > 64 || name.size() < 3) return "";
  const std::string* best = nullptr;
  const std::size_t allowed = name.size() == 3 ? 1 : std::max<std::size_t>(2, name.size() / 3);
  std::size_t best_distance = allowed + 1;
  for (const std::string& candidate : candidates) {
    if (candidate.size() > 64) continue;
    const std::size_t longer = std::max(candidate.size(), name.size());
    const std::size_t shorter = std::min(candidate.size(), name.size());
    if (longer - shorter >= best_distance) continue;
    const std::size_t distance = EditDistance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = &candidate;
    }
  }
  return best ? "did you mean '" + *best + "'?" : "";
}

struct SourceFile {
  std::string path;
  std::string key;  // FileKey(path)
  std::string text;
  ast::MissionFile tree;
};

class Checker {
 public:
  Checker(const Vocabulary& vocabulary, const ImportResolver& resolver, Diagnostics& diagnostics,
          const CheckOptions& options)
      : vocabulary_(vocabulary),
        resolver_(resolver),
        diagnostics_(diagnostics),
        options_(options) {}

  std::optional<MissionModel> Run(std::string_view text, const std::string& file_name) {
    std::vector<std::string> stack;
    if (!Load(std::string(text), file_name, stack, 0)) return std::nullopt;
    root_ = files_.back().get();
    syntax_errors_ = diagnostics_.error_count();
    if (diagnostics_.error_count() > 0 && diagnostics_.saturated()) return std::nullopt;
    DeclareParams();
    ApplyOverrides();
    CheckSettings();
    DeclareEvents();
    DeclareStates();
    DeclareGroups();
    FillStateBodies();
    BuildTransitions();
    ResolveInitial();
    CheckSuccessConditions();
    CheckOperatorSection();
    if (diagnostics_.saturated()) return std::nullopt;
    if (model_.states.size() * model_.events.size() > kMaxDispatchCells) {
      Error("E032", *root_, {1, 1, 1},
            "mission too large: " + std::to_string(model_.states.size()) + " states x " +
                std::to_string(model_.events.size()) + " events (the limit is " +
                std::to_string(kMaxDispatchCells) + " pairs)",
            "split it into smaller missions");
      return std::nullopt;
    }
    std::size_t dispatch_entries = 0;
    for (const Transition& row : model_.transitions) {
      dispatch_entries += row.source_kind == Transition::SourceKind::kState ? 1
                          : row.source_kind == Transition::SourceKind::kAny
                              ? model_.states.size()
                              : model_.groups[row.source].states.size();
    }
    if (dispatch_entries > kMaxDispatchCells) {
      Error("E032", *root_, {1, 1, 1},
            "mission too large: its rows apply to " + std::to_string(dispatch_entries) +
                " (state, row) pairs (the limit is " + std::to_string(kMaxDispatchCells) + ")",
            "split it into smaller missions");
      return std::nullopt;
    }
    BuildDispatch();
    BuildEdges();
    LintRows();
    // After a syntax error rows may be missing: "no row handles E" would be a phantom.
    if (syntax_errors_ == 0) LintRaisedEvents();
    const bool has_errors = diagnostics_.error_count() > 0;
    if (!has_errors) {
      LintParams();
      LintOutcomes();
      LintShadowedRows();
      LintUnboundedCycles();
      LintReachability();
      LintDeadEnds();
      LintOutcomeTimeouts();
      LintRecoveryLoops();
      LintAirborneSafety();
      LintEvents();
    }
    if (has_errors) return std::nullopt;
    model_.source_files.push_back(root_->path);
    for (const auto& file : files_) {
      if (file.get() != root_) model_.source_files.push_back(file->path);
    }
    model_.source_text = root_->text;
    return std::move(model_);
  }

 private:
  // ---- diagnostics helpers -------------------------------------------------------------------
  void Error(const std::string& code, const SourceFile& file, const ast::Position& position,
             std::string message, std::string hint = "") {
    diagnostics_.Error(code, {file.path, position.line, position.column}, position.length,
                       std::move(message), std::move(hint), file.text);
  }
  void Warning(const std::string& code, const SourceLocation& location, int length,
               std::string message, std::string hint = "") {
    diagnostics_.Warning(code, location, length, std::move(message), std::move(hint),
                         TextOf(location.file));
  }
  std::string_view TextOf(const std::string& path) const {
    for (const auto& file : files_) {
      if (file->path == path) return file->text;
    }
    return {};
  }
  static SourceLocation Locate(const SourceFile& file, const ast::Position& position) {
    return {file.path, position.line, position.column};
  }
  std::string Where(const SourceLocation& location) const {
    return location.file + ":" + std::to_string(location.line);
  }

  // ---- loading and imports -------------------------------------------------------------------
  // Parses `text` and, depth first, its imports; files_ ends up in dependency order (imports
  // before importers, the root last). Returns false only if the root itself is unusable.
  bool Load(std::string text, const std::string& path, std::vector<std::string>& stack, int depth) {
    auto file = std::make_unique<SourceFile>();
    file->path = path;
    file->text = std::move(text);
    if (file->text.size() > kMaxMissionFileBytes) {
      diagnostics_.Error("E005", {path, 1, 1}, 1,
                         "file is too large (" + std::to_string(file->text.size()) +
                             " bytes; the limit is " + std::to_string(kMaxMissionFileBytes) + ")",
                         "is this really a mission file?", "");
      return false;
    }
    file->tree = ParseMission(file->text, path, diagnostics_);
    file->key = FileKey(path);
    display_path_[file->key] = path;
    stack.push_back(file->key);
    for (const ast::Import& import : file->tree.imports) {
      if (diagnostics_.saturated()) break;
      if (depth + 1 > kMaxImportDepth) {
        Error("E028", *file, import.position,
              "imports nested more than " + std::to_string(kMaxImportDepth) + " deep");
        continue;
      }
      const std::optional<ImportedFile> imported = resolver_(path, import.path);
      if (!imported) {
        Error("E028", *file, import.position, "cannot read imported file '" + import.path + "'",
              "imports are resolved relative to the importing file's directory");
        continue;
      }
      const std::string key = FileKey(imported->path);
      const auto in_stack = std::find(stack.begin(), stack.end(), key);
      if (in_stack != stack.end()) {
        std::string cycle;
        for (auto it = in_stack; it != stack.end(); ++it) {
          cycle += display_path_[*it] + " -> ";
        }
        Error("E029", *file, import.position, "import cycle: " + cycle + imported->path,
              "move the shared definitions into a file both can import");
        continue;
      }
      if (std::any_of(files_.begin(), files_.end(), [&](const auto& f) { return f->key == key; })) {
        continue;  // already loaded through another import
      }
      Load(imported->text, imported->path, stack, depth + 1);
    }
    stack.pop_back();
    files_.push_back(std::move(file));
    return true;
  }

  // ---- settings -------------------------------------------------------------------------------
  // The root's setting, else the first import (in dependency order) that has one.
  std::pair<const ast::Setting*, const SourceFile*> FindSetting(
      std::optional<ast::Setting> ast::MissionFile::*member) const {
    if (root_->tree.*member) return {&*(root_->tree.*member), root_};
    for (const auto& file : files_) {
      if (file->tree.*member) return {&*(file->tree.*member), file.get()};
    }
    return {nullptr, nullptr};
  }

  void CheckSettings() {
    if (!root_->tree.mission) {
      Error("E006", *root_, {1, 1, 1}, "missing `mission NAME` declaration",
            "start the file with `mission my_mission`");
    } else {
      model_.name = root_->tree.mission->name->text;
    }
    if (const auto [robot, file] = FindSetting(&ast::MissionFile::robot); robot) {
      model_.robot = robot->name->text;
    }
    if (const auto [world, file] = FindSetting(&ast::MissionFile::world); world) {
      model_.world = world->value->text;
    }
    if (const auto [tick, file] = FindSetting(&ast::MissionFile::tick); tick) {
      const ast::Literal& value = *tick->value;
      const UnitInfo* unit = FindUnit(value.unit);
      if (value.unit.empty()) {
        std::ostringstream example;
        example << value.number;
        Error("E023", *file, value.position, "tick rate needs a unit",
              "write `tick " + example.str() + " Hz`");
      } else if (unit == nullptr || unit->dimension != Dimension::kFrequency) {
        Error("E022", *file, value.unit_position,
              "tick rate must be a frequency (Hz), found '" + value.unit + "'");
      } else if (!(value.number >= 0.1) || value.number > 1000.0) {
        Error("E031", *file, value.position, "tick rate must be between 0.1 Hz and 1000 Hz",
              "internal actions are polled once per tick; 50 Hz is typical");
      } else {
        model_.tick_hz = value.number;
      }
    }
  }

  void ResolveInitial() {
    const auto [initial, file] = FindSetting(&ast::MissionFile::initial);
    if (!initial) {
      Error("E006", *root_, {1, 1, 1}, "missing `initial STATE` declaration",
            "say which state the mission starts in, e.g. `initial Landed`");
      return;
    }
    model_.initial_state = Leaf(ResolveState(*file, *initial->name));
  }

  // The leaf a state resolves to when entered: itself, or a composite's initial leaf.
  int Leaf(int state) const {
    int guard = 0;
    while (state >= 0 && !model_.states[state].children.empty() &&
           guard++ < static_cast<int>(model_.states.size())) {
      state = model_.states[state].initial_child;
    }
    return state;
  }
  // Every leaf under `state` (itself if it is one), in declaration order.
  void LeavesOf(int state, std::vector<int>& out) const {
    if (model_.states[state].children.empty()) {
      out.push_back(state);
      return;
    }
    for (int child : model_.states[state].children) LeavesOf(child, out);
  }
  bool IsComposite(int state) const { return !model_.states[state].children.empty(); }

  // ---- declarations ---------------------------------------------------------------------------
  void DeclareEvents() {
    for (const auto& file : files_) {
      for (const ast::EventDecl& decl : file->tree.events) {
        const int existing = EventIndex(decl.name.text);
        if (existing >= 0) {
          Error("E016", *file, decl.name.position, "event '" + decl.name.text + "' declared twice",
                "first declared at " + Where(model_.events[existing].location));
          continue;
        }
        Event event;
        event.name = decl.name.text;
        event.operator_event = decl.operator_event;
        event.abort_event = decl.abort_event;
        event.location = Locate(*file, decl.name.position);
        for (const ast::EventParameter& parameter : decl.parameters) {
          if (std::any_of(event.parameters.begin(), event.parameters.end(),
                          [&](const Parameter& p) { return p.name == parameter.name.text; })) {
            Error("E020", *file, parameter.name.position,
                  "parameter '" + parameter.name.text + "' declared twice");
            continue;
          }
          Parameter typed;
          typed.name = parameter.name.text;
          const std::string& type = parameter.type.text;
          if (type == "int" || type == "integer") {
            typed.type = ValueType::kInteger;
          } else if (type == "bool") {
            typed.type = ValueType::kBoolean;
          } else if (type == "string") {
            typed.type = ValueType::kString;
          } else if (type == "number") {
            typed.type = ValueType::kNumber;
          } else if (const UnitInfo* unit = FindUnit(type)) {
            typed.type = ValueType::kNumber;
            typed.dimension = unit->dimension;
          } else {
            Error("E035", *file, parameter.type.position, "unknown parameter type '" + type + "'",
                  "a type is a unit (m, s, Hz, %, rad, m/s, ...) or int, bool, string, number");
            continue;
          }
          event.parameters.push_back(std::move(typed));
        }
        event_index_.emplace(event.name, static_cast<int>(model_.events.size()));
        model_.events.push_back(std::move(event));
      }
    }
  }

  void DeclareStates() {
    for (const auto& file : files_) {
      std::vector<int>& model_index = decl_state_[file.get()];
      model_index.assign(file->tree.states.size(), -1);
      for (std::size_t d = 0; d < file->tree.states.size(); ++d) {
        const ast::StateDecl& decl = file->tree.states[d];
        if (decl.is_extension) {
          model_index[d] = StateIndex(decl.name.text);
          continue;
        }
        const int existing = StateIndex(decl.name.text);
        if (existing >= 0) {
          Error("E015", *file, decl.name.position, "state '" + decl.name.text + "' declared twice",
                "first declared at " + Where(model_.states[existing].location) +
                    "; to add to an imported state write `extend state " + decl.name.text +
                    " { ... }`");
          continue;
        }
        State state;
        state.name = decl.name.text;
        state.is_final = decl.is_final;
        state.is_safe = decl.is_safe;
        state.location = Locate(*file, decl.name.position);
        const int index = static_cast<int>(model_.states.size());
        if (decl.parent >= 0 && model_index[decl.parent] >= 0) {
          state.parent = model_index[decl.parent];
          model_.states[state.parent].children.push_back(index);
        }
        model_index[d] = index;
        state_index_.emplace(state.name, index);
        model_.states.push_back(std::move(state));
        state_decl_length_.push_back(decl.name.position.length);
      }
    }
    // Composites: initial sub-state, no `final`, history; outcomes on final states only.
    initial_written_.assign(model_.states.size(), false);
    for (const auto& file : files_) {
      const std::vector<int>& model_index = decl_state_[file.get()];
      for (std::size_t d = 0; d < file->tree.states.size(); ++d) {
        const ast::StateDecl& decl = file->tree.states[d];
        const int index = model_index[d];
        if (index < 0) continue;
        State& state = model_.states[index];
        if (decl.outcome) CheckOutcome(*file, decl, state);
        if (decl.history) {
          if (state.children.empty()) {
            Error("E044", *file, decl.history_position,
                  "`history` on state '" + state.name + "', which has no sub-states",
                  "shallow history belongs to a composite state: one whose body declares states");
          } else {
            state.history = true;
          }
        }
        if (decl.initial) {
          initial_written_[index] = true;
          const int initial = StateIndex(decl.initial->text);
          if (initial < 0 || model_.states[initial].parent != index) {
            std::vector<std::string> children;
            for (int child : state.children) children.push_back(model_.states[child].name);
            std::string hint = DidYouMean(decl.initial->text, children);
            if (hint.empty()) hint = "the initial sub-state is declared inside the state's body";
            Error("E044", *file, decl.initial->position,
                  "'" + decl.initial->text + "' is not a sub-state of '" + state.name + "'", hint);
          } else {
            state.initial_child = initial;
          }
        }
      }
    }
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      State& state = model_.states[s];
      if (state.children.empty()) continue;
      const SourceFile& file = FileOf(state.location);
      const ast::Position at{state.location.line, state.location.column, state_decl_length_[s]};
      if (state.is_final) {
        Error("E044", file, at, "composite state '" + state.name + "' cannot be `final`",
              "make one of its sub-states final");
      }
      if (state.initial_child < 0 && !initial_written_[s]) {
        Error("E044", file, at, "composite state '" + state.name + "' needs an initial sub-state",
              "add `initial " + model_.states[state.children[0]].name + "` to its body");
      }
    }
  }

  const SourceFile& FileOf(const SourceLocation& location) const {
    for (const auto& file : files_) {
      if (file->path == location.file) return *file;
    }
    return *root_;
  }

  static bool IsSnakeCase(const std::string& text) {
    if (text.empty() || !(text[0] >= 'a' && text[0] <= 'z')) return false;
    return std::all_of(text.begin(), text.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    });
  }

  void CheckOutcome(const SourceFile& file, const ast::StateDecl& decl, State& state) {
    const ast::OutcomeDecl& outcome = *decl.outcome;
    if (!state.is_final) {
      Error("E040", file, outcome.position,
            "state '" + state.name + "' declares an outcome but is not `final`",
            "only final states have outcomes: `final state " + state.name + " " +
                outcome.kind.text + (outcome.failure_mode ? " " + outcome.failure_mode->text : "") +
                "`");
      return;
    }
    if (state.outcome.kind != Outcome::Kind::kNone) {
      Error("E030", file, outcome.position, "state '" + state.name + "' has a second outcome",
            "its outcome is declared at " + Where(state.outcome.location));
      return;
    }
    if (outcome.failure_mode && !IsSnakeCase(outcome.failure_mode->text)) {
      Error("E041", file, outcome.failure_mode->position,
            "failure mode '" + outcome.failure_mode->text + "' is not a snake_case identifier",
            "failure modes are written like operator_abort or grasp_failed");
      return;
    }
    state.outcome.kind =
        outcome.kind.text == "success" ? Outcome::Kind::kSuccess : Outcome::Kind::kFailure;
    if (outcome.failure_mode) state.outcome.failure_mode = outcome.failure_mode->text;
    if (outcome.description) state.outcome.description = outcome.description->text;
    state.outcome.location = Locate(file, outcome.position);
  }

  std::vector<std::string> StateNames() const {
    std::vector<std::string> names;
    for (const State& state : model_.states) names.push_back(state.name);
    return names;
  }
  std::vector<std::string> EventNames() const {
    std::vector<std::string> names;
    for (const Event& event : model_.events) names.push_back(event.name);
    return names;
  }

  int StateIndex(const std::string& name) const {
    const auto it = state_index_.find(name);
    return it == state_index_.end() ? -1 : it->second;
  }
  int ResolveState(const SourceFile& file, const ast::Name& name) {
    const int index = StateIndex(name.text);
    if (index < 0) {
      Error("E010", file, name.position, "unknown state '" + name.text + "'",
            DidYouMean(name.text, StateNames()));
    }
    return index;
  }
  int EventIndex(const std::string& name) const {
    const auto it = event_index_.find(name);
    return it == event_index_.end() ? -1 : it->second;
  }
  int ResolveEvent(const SourceFile& file, const ast::Name& name) {
    const int index = EventIndex(name.text);
    if (index < 0) {
      std::string hint = DidYouMean(name.text, EventNames());
      if (hint.empty()) hint = "declare it: `event " + name.text + "`";
      Error("E011", file, name.position, "unknown event '" + name.text + "'", hint);
    }
    return index;
  }
  int FindGroup(const std::string& name) const {
    for (std::size_t i = 0; i < model_.groups.size(); ++i) {
      if (model_.groups[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }

  void DeclareGroups() {
    for (const auto& file : files_) {
      for (const ast::GroupDecl& decl : file->tree.groups) {
        const int existing = FindGroup(decl.name.text);
        if (existing >= 0) {
          Error("E017", *file, decl.name.position, "group '" + decl.name.text + "' declared twice",
                "first declared at " + Where(model_.groups[existing].location));
          continue;
        }
        Group group;
        group.name = decl.name.text;
        group.airborne = decl.airborne;
        group.location = Locate(*file, decl.name.position);
        const int group_index = static_cast<int>(model_.groups.size());
        for (const ast::Name& member : decl.members) {
          const int state = ResolveState(*file, member);
          if (state < 0) continue;
          std::vector<int> leaves;
          LeavesOf(state, leaves);
          for (int leaf : leaves) {
            if (std::find(group.states.begin(), group.states.end(), leaf) != group.states.end()) {
              Warning("W009", Locate(*file, member.position), member.position.length,
                      "state '" + model_.states[leaf].name + "' is listed twice in group '" +
                          group.name + "'");
              continue;
            }
            group.states.push_back(leaf);
            model_.states[leaf].groups.push_back(group_index);
          }
        }
        model_.groups.push_back(std::move(group));
      }
    }
  }

  // ---- parameters -------------------------------------------------------------------------------
  struct ParamInfo {
    const SourceFile* file = nullptr;
    ast::ParamValue value;  // effective (an override replaces the declared value)
    ast::Position position;
    bool used = false;
    int index = -1;  // into model_.parameters
  };

  void DeclareParams() {
    for (const auto& file : files_) {
      for (const ast::ParamDecl& decl : file->tree.params) {
        if (const auto it = params_.find(decl.name.text); it != params_.end()) {
          Error("E050", *file, decl.name.position,
                "parameter '" + decl.name.text + "' declared twice",
                "first declared at " +
                    Where(model_.parameters[static_cast<std::size_t>(it->second.index)].location));
          continue;
        }
        std::optional<Value> value = ParamValueOf(*file, decl.value);
        if (!value) continue;
        ParamInfo info;
        info.file = file.get();
        info.value = decl.value;
        info.position = decl.name.position;
        info.index = static_cast<int>(model_.parameters.size());
        MissionParameter parameter;
        parameter.name = decl.name.text;
        parameter.value = std::move(*value);
        parameter.text = TextOfSpan(file->text, decl.value.position);
        parameter.location = Locate(*file, decl.name.position);
        model_.parameters.push_back(std::move(parameter));
        params_.emplace(decl.name.text, std::move(info));
      }
    }
  }

  static std::string TextOfSpan(std::string_view text, const ast::Position& position) {
    const std::string_view line = SourceLineOf(text, position.line);
    const std::size_t begin = static_cast<std::size_t>(std::max(position.column - 1, 0));
    if (begin >= line.size()) return "";
    return std::string(line.substr(begin, static_cast<std::size_t>(position.length)));
  }

  // A literal's value in SI with the dimension its unit gives (no expected type).
  std::optional<Value> LiteralValue(const SourceFile& file, const ast::Literal& literal) {
    switch (literal.kind) {
      case ast::Literal::Kind::kString:
        return Value::String(literal.text);
      case ast::Literal::Kind::kBoolean:
        return Value::Boolean(literal.boolean);
      case ast::Literal::Kind::kNumber:
        break;
    }
    if (literal.unit.empty()) {
      return literal.is_integer ? Value::Integer(literal.integer) : Value::Number(literal.number);
    }
    const UnitInfo* unit = FindUnit(literal.unit);
    if (unit == nullptr) {
      Error("E025", file, literal.unit_position, "unknown unit '" + literal.unit + "'");
      return std::nullopt;
    }
    return Value::Number(literal.number * unit->to_si, unit->dimension);
  }

  std::optional<Value> ParamValueOf(const SourceFile& file, const ast::ParamValue& value) {
    if (value.kind == ast::ParamValue::Kind::kLiteral) return LiteralValue(file, value.literal);
    std::vector<Value> items;
    for (const ast::ParamValue& item : value.items) {
      std::optional<Value> converted = ParamValueOf(file, item);
      if (!converted) return std::nullopt;
      items.push_back(std::move(*converted));
    }
    if (value.kind == ast::ParamValue::Kind::kList) {
      // Every item of a list has one shape: all scalars of one type and dimension, or all tuples
      // of one arity with matching element types.
      for (std::size_t i = 1; i < items.size(); ++i) {
        if (!SameShape(items[0], items[i])) {
          Error(
              "E054", file, value.items[i].position,
              "list item " + std::to_string(i + 1) + " differs in shape, type or unit from item 1",
              "every item of a list has the same form, e.g. `[(1 m, 0 deg), (2 m, 90 deg)]`");
          return std::nullopt;
        }
      }
      return Value::List(std::move(items));
    }
    return Value::List(std::move(items), Value::Shape::kTuple);
  }

  static bool SameShape(const Value& a, const Value& b) {
    if (a.shape != b.shape) return false;
    if (a.shape == Value::Shape::kScalar) {
      const bool numeric_a = a.type == ValueType::kNumber || a.type == ValueType::kInteger;
      const bool numeric_b = b.type == ValueType::kNumber || b.type == ValueType::kInteger;
      if (numeric_a && numeric_b) return a.dimension == b.dimension;
      return a.type == b.type;
    }
    if (a.shape == Value::Shape::kList) {  // any length; items of one form
      return a.items.empty() || b.items.empty() || SameShape(a.items[0], b.items[0]);
    }
    if (a.items.size() != b.items.size()) return false;
    for (std::size_t i = 0; i < a.items.size(); ++i) {
      if (!SameShape(a.items[i], b.items[i])) return false;
    }
    return true;
  }

  // `name=value` per-run overrides (CheckOptions::overrides): the value is parsed as a mission
  // parameter value and must have the declared parameter's shape, type and unit dimension.
  void ApplyOverrides() {
    for (const std::string& text : options_.overrides) {
      const std::size_t equals = text.find('=');
      auto override_error = [&](const std::string& code, std::string message, std::string hint) {
        diagnostics_.Error(code, {"--set", 1, 1},
                           static_cast<int>(std::max<std::size_t>(1, text.size())),
                           std::move(message), std::move(hint), text);
      };
      if (equals == std::string::npos || equals == 0) {
        override_error("E053", "malformed override '" + text + "'",
                       "write `--set name=value`, e.g. `--set approach_height=1.9m`");
        continue;
      }
      const std::string name(TrimSpaces(std::string_view(text).substr(0, equals)));
      const auto it = params_.find(name);
      if (it == params_.end()) {
        std::vector<std::string> names;
        for (const auto& [known, info] : params_) names.push_back(known);
        std::string hint = DidYouMean(name, names);
        if (hint.empty()) {
          hint = names.empty() ? "the mission declares no parameters"
                               : "the mission's parameters are " + JoinNames(names);
        }
        override_error("E051", "mission has no parameter '" + name + "'", hint);
        continue;
      }
      // Parse "param NAME = VALUE" with the mission parser (a value may have a unit glued on:
      // 1.9m is lexed as 1.9 m).
      auto file = std::make_unique<SourceFile>();
      file->path = "--set";
      file->text = "param " + name + " = " + SpaceUnits(text.substr(equals + 1));
      Diagnostics scratch;
      file->tree = ParseMission(file->text, file->path, scratch);
      std::optional<Value> value;
      if (scratch.error_count() == 0 && file->tree.params.size() == 1) {
        value = ParamValueOf(*file, file->tree.params[0].value);
      }
      if (!value) {
        override_error("E053", "cannot read the value of override '" + text + "'",
                       "write a literal with its unit, e.g. `" + name + "=1.9m`");
        continue;
      }
      MissionParameter& parameter = model_.parameters[static_cast<std::size_t>(it->second.index)];
      if (!SameShape(parameter.value, *value)) {
        override_error("E052",
                       "override '" + text + "' does not match parameter '" + name + "' (" +
                           ShapePhrase(parameter.value) + ")",
                       "declared as `param " + name + " = " + parameter.text + "`");
        continue;
      }
      parameter.value = std::move(*value);
      parameter.overridden = true;
      parameter.text = std::string(TrimSpaces(std::string_view(text).substr(equals + 1)));
      it->second.value = file->tree.params[0].value;
      it->second.file = file.get();
      override_files_.push_back(std::move(file));
    }
  }

  // "1.9m" -> "1.9 m", "30%" -> "30 %": a unit written against its number.
  static std::string SpaceUnits(const std::string& text) {
    std::string out;
    for (std::size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      out += c;
      const bool digit = (c >= '0' && c <= '9') || c == '.';
      if (digit && i + 1 < text.size()) {
        const char next = text[i + 1];
        const bool unit_start = (next >= 'a' && next <= 'z' && next != 'e') ||
                                (next >= 'A' && next <= 'Z' && next != 'E') || next == '%';
        if (unit_start) out += ' ';
      }
    }
    return out;
  }

  static std::string JoinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
    return out;
  }

  static std::string ShapePhrase(const Value& value) {
    if (value.shape == Value::Shape::kList) {
      return "a list of " +
             (value.items.empty() ? std::string("values") : ShapePhrase(value.items[0]) + " items");
    }
    if (value.shape == Value::Shape::kTuple) {
      std::string out = "(";
      for (std::size_t i = 0; i < value.items.size(); ++i) {
        out += (i ? ", " : "") + ShapePhrase(value.items[i]);
      }
      return out + ")";
    }
    if (value.type == ValueType::kNumber || value.type == ValueType::kInteger) {
      return value.dimension == Dimension::kNone ? std::string(TypePhrase(value.type))
                                                 : DimensionName(value.dimension);
    }
    return TypePhrase(value.type);
  }

  // A literal as written, or the scalar parameter it names (positioned at the reference).
  bool Substitute(const SourceFile& file, const ast::Literal& literal, ast::Literal& out) {
    if (literal.param.empty()) {
      out = literal;
      return true;
    }
    const auto it = params_.find(literal.param);
    if (it == params_.end()) {
      std::vector<std::string> names;
      for (const auto& [known, info] : params_) names.push_back(known);
      std::string hint = DidYouMean(literal.param, names);
      if (hint.empty()) {
        hint = "declare it: `param " + literal.param +
               " = 1 m` (a value is a number with its unit, true, false or a string)";
      }
      Error("E051", file, literal.position, "unknown parameter '" + literal.param + "'", hint);
      return false;
    }
    it->second.used = true;
    if (it->second.value.kind != ast::ParamValue::Kind::kLiteral) {
      Error("E054", file, literal.position,
            "parameter '" + literal.param + "' is " +
                ShapePhrase(model_.parameters[static_cast<std::size_t>(it->second.index)].value) +
                " where one value is expected",
            "a list parameter can be passed only to a behaviour parameter that takes a list");
      return false;
    }
    out = it->second.value.literal;
    out.position = literal.position;
    out.unit_position = literal.position;
    return true;
  }

  std::optional<Value> ConvertListArgument(const SourceFile& file, const ast::Literal& literal,
                                           const Parameter& parameter, const std::string& what) {
    const auto it = literal.param.empty() ? params_.end() : params_.find(literal.param);
    if (literal.param.empty() || it == params_.end() ||
        it->second.value.kind != ast::ParamValue::Kind::kList) {
      if (!literal.param.empty() && it == params_.end()) {
        ast::Literal ignored;
        return Substitute(file, literal, ignored), std::nullopt;
      }
      Error("E054", file, literal.position, what + " takes a list",
            "declare it, e.g. `param route = [(1 m, 0 m, 2 m, 0 deg), (2 m, 1 m, 2 m, 90 deg)]`, "
            "and pass its name");
      return std::nullopt;
    }
    it->second.used = true;
    std::vector<Value> items;
    for (const ast::ParamValue& item : it->second.value.items) {
      const SourceFile& from = *it->second.file;
      if (parameter.fields.empty()) {
        if (item.kind != ast::ParamValue::Kind::kLiteral) {
          Error("E054", file, literal.position, what + " takes a list of single values");
          return std::nullopt;
        }
        Parameter element = parameter;
        element.list = false;
        auto value = ConvertArgument(from, item.literal, element, what);
        if (!value) return std::nullopt;
        items.push_back(std::move(*value));
        continue;
      }
      if (item.kind != ast::ParamValue::Kind::kTuple ||
          item.items.size() != parameter.fields.size()) {
        std::string fields;
        for (const Parameter& field : parameter.fields) {
          fields += (fields.empty() ? "" : ", ") + field.name;
        }
        Error("E054", file, literal.position,
              what + " takes a list of (" + fields + ") tuples; parameter '" + literal.param +
                  "' has an item that is not one",
              "each item is written `(" + fields + ")` with units");
        return std::nullopt;
      }
      std::vector<Value> tuple;
      for (std::size_t f = 0; f < parameter.fields.size(); ++f) {
        if (item.items[f].kind != ast::ParamValue::Kind::kLiteral) return std::nullopt;
        auto value = ConvertArgument(from, item.items[f].literal, parameter.fields[f], what);
        if (!value) return std::nullopt;
        tuple.push_back(std::move(*value));
      }
      items.push_back(Value::List(std::move(tuple), Value::Shape::kTuple));
    }
    return Value::List(std::move(items));
  }

  void LintParams() {
    for (const auto& [name, info] : params_) {
      if (info.used) continue;
      const MissionParameter& parameter = model_.parameters[static_cast<std::size_t>(info.index)];
      Warning("W013", parameter.location, static_cast<int>(name.size()),
              "parameter '" + name + "' is never used", "remove it or use it as a value");
    }
  }

  // ---- behaviour calls --------------------------------------------------------------------------
  std::optional<Value> ConvertArgument(const SourceFile& file, const ast::Literal& written,
                                       const Parameter& parameter, const std::string& owner) {
    const std::string what = "parameter '" + parameter.name + "' of '" + owner + "'";
    if (parameter.list) return ConvertListArgument(file, written, parameter, what);
    ast::Literal literal;
    if (!Substitute(file, written, literal)) return std::nullopt;
    auto type_error = [&](const char* found) {
      Error("E021", file, literal.position,
            what + " expects " + TypeName(parameter) + ", found " + found);
      return std::nullopt;
    };
    switch (parameter.type) {
      case ValueType::kBoolean:
        if (literal.kind != ast::Literal::Kind::kBoolean) {
          return type_error(literal.kind == ast::Literal::Kind::kString ? "a string" : "a number");
        }
        return Value::Boolean(literal.boolean);
      case ValueType::kString:
        if (literal.kind != ast::Literal::Kind::kString) {
          return type_error(literal.kind == ast::Literal::Kind::kBoolean ? "a boolean"
                                                                         : "a number");
        }
        if (!parameter.choices.empty() &&
            std::find(parameter.choices.begin(), parameter.choices.end(), literal.text) ==
                parameter.choices.end()) {
          std::string allowed;
          for (const std::string& choice : parameter.choices) {
            allowed += (allowed.empty() ? "\"" : ", \"") + choice + "\"";
          }
          Error("E031", file, literal.position, what + " cannot be \"" + literal.text + "\"",
                "expected one of " + allowed);
          return std::nullopt;
        }
        return Value::String(literal.text);
      case ValueType::kInteger:
        if (literal.kind != ast::Literal::Kind::kNumber) {
          return type_error(literal.kind == ast::Literal::Kind::kString ? "a string" : "a boolean");
        }
        if (!literal.is_integer) return type_error("a fractional number");
        if (!literal.unit.empty())
          return type_error(("a quantity in '" + literal.unit + "'").c_str());
        return Value::Integer(literal.integer);
      case ValueType::kNumber:
        break;
    }
    if (literal.kind != ast::Literal::Kind::kNumber) {
      return type_error(literal.kind == ast::Literal::Kind::kString ? "a string" : "a boolean");
    }
    if (parameter.dimension == Dimension::kNone) {
      if (!literal.unit.empty()) {
        Error("E022", file, literal.unit_position,
              what + " is a plain number, found unit '" + literal.unit + "'", "drop the unit");
        return std::nullopt;
      }
      return Value::Number(literal.number);
    }
    if (literal.unit.empty()) {
      // A fraction written for a percentage is most likely meant as one: 0.3 -> 30 %.
      const bool fraction = parameter.dimension == Dimension::kRatio && literal.number > 0.0 &&
                            literal.number <= 1.0 && !literal.is_integer;
      std::ostringstream example;
      example << (fraction ? literal.number * 100.0 : literal.number);
      Error("E023", file, literal.position,
            what + " is " + DimensionName(parameter.dimension) + " and needs a unit",
            std::string("write `") + example.str() + " " + ExampleUnit(parameter.dimension) + "`");
      return std::nullopt;
    }
    const UnitInfo* unit = FindUnit(literal.unit);
    if (unit == nullptr || unit->dimension != parameter.dimension) {
      Error("E022", file, literal.unit_position,
            what + " expects " + DimensionName(parameter.dimension) + ", found '" + literal.unit +
                "' (" + (unit ? DimensionName(unit->dimension) : "unknown") + ")");
      return std::nullopt;
    }
    return Value::Number(literal.number * unit->to_si, parameter.dimension);
  }

  std::vector<std::string> NamesOfKind(BehaviourKind kind) const {
    std::vector<std::string> names;
    for (const BehaviourSignature& signature : vocabulary_.All()) {
      if (signature.kind == kind) names.push_back(signature.name);
    }
    return names;
  }

  std::optional<BehaviourCall> CheckCall(const SourceFile& file, const ast::Call& call,
                                         BehaviourKind kind) {
    const int id = vocabulary_.Find(call.name.text);
    if (id < 0) {
      std::string hint = DidYouMean(call.name.text, NamesOfKind(kind));
      if (hint.empty()) {
        hint = "the robot '" + model_.robot + "' has no such " + KindName(kind) +
               "; `sortie check --list-behaviours` lists them";
      }
      Error("E012", file, call.name.position,
            std::string("unknown ") + KindName(kind) + " '" + call.name.text + "'", hint);
      return std::nullopt;
    }
    const BehaviourSignature& signature = vocabulary_.Get(id);
    if (signature.kind != kind) {
      std::string hint = std::string("a ") + KindName(signature.kind) + " is used ";
      if (signature.kind == BehaviourKind::kInternalAction) {
        hint += "in a state body as `while " + signature.name + "(...) => Event`";
      } else if (signature.kind == BehaviourKind::kGuard) {
        hint += "in [brackets] on a row";
      } else {
        hint += "after '/' on a row or in entry/exit";
      }
      Error("E013", file, call.name.position,
            "'" + call.name.text + "' is " +
                (signature.kind == BehaviourKind::kAction ? "an " : "a ") +
                KindName(signature.kind) + ", not " +
                (kind == BehaviourKind::kAction ? "an " : "a ") + KindName(kind),
            hint);
      return std::nullopt;
    }
    std::vector<std::optional<Value>> values(signature.parameters.size());
    std::vector<bool> given(signature.parameters.size(), false);
    bool ok = true;
    bool seen_named = false;
    std::size_t positional = 0;
    for (const ast::Argument& argument : call.arguments) {
      std::size_t index = 0;
      if (argument.name) {
        seen_named = true;
        const auto it =
            std::find_if(signature.parameters.begin(), signature.parameters.end(),
                         [&](const Parameter& p) { return p.name == argument.name->text; });
        if (it == signature.parameters.end()) {
          std::vector<std::string> names;
          for (const Parameter& p : signature.parameters) names.push_back(p.name);
          std::string hint = DidYouMean(argument.name->text, names);
          if (hint.empty()) hint = "the signature is " + SignatureText(signature);
          Error("E018", file, argument.name->position,
                "'" + signature.name + "' has no parameter '" + argument.name->text + "'", hint);
          ok = false;
          continue;
        }
        index = static_cast<std::size_t>(it - signature.parameters.begin());
      } else {
        if (seen_named) {
          Error("E024", file, argument.value.position, "positional argument after a named one",
                "name it: the signature is " + SignatureText(signature));
          ok = false;
          continue;
        }
        if (positional >= signature.parameters.size()) {
          Error("E024", file, argument.value.position,
                "too many arguments for '" + signature.name + "' (it takes " +
                    std::to_string(signature.parameters.size()) + ")",
                "the signature is " + SignatureText(signature));
          ok = false;
          continue;
        }
        index = positional++;
      }
      const Parameter& parameter = signature.parameters[index];
      if (given[index]) {
        Error("E020", file, argument.name ? argument.name->position : argument.value.position,
              "parameter '" + parameter.name + "' of '" + signature.name + "' given twice");
        ok = false;
        continue;
      }
      given[index] = true;
      values[index] = ConvertArgument(file, argument.value, parameter, signature.name);
      if (!values[index]) ok = false;
    }
    for (std::size_t i = 0; i < signature.parameters.size(); ++i) {
      const Parameter& parameter = signature.parameters[i];
      if (given[i]) continue;
      if (parameter.default_value) {
        values[i] = parameter.default_value;
        continue;
      }
      Error("E019", file, call.name.position,
            "'" + signature.name + "' needs parameter '" + parameter.name + "' (" +
                TypeName(parameter) + ")",
            "the signature is " + SignatureText(signature));
      ok = false;
    }
    if (!ok) return std::nullopt;
    BehaviourCall result;
    result.name = signature.name;
    result.behaviour = id;
    result.location = Locate(file, call.name.position);
    for (auto& value : values) result.arguments.push_back(std::move(*value));
    return result;
  }

  std::vector<BehaviourCall> CheckCalls(const SourceFile& file, const std::vector<ast::Call>& calls,
                                        BehaviourKind kind) {
    std::vector<BehaviourCall> result;
    for (const ast::Call& call : calls) {
      if (auto checked = CheckCall(file, call, kind)) result.push_back(std::move(*checked));
    }
    return result;
  }

  // ---- state bodies -----------------------------------------------------------------------------
  void FillStateBodies() {
    for (const auto& file : files_) {
      for (std::size_t d = 0; d < file->tree.states.size(); ++d) {
        const ast::StateDecl& decl = file->tree.states[d];
        const int index = decl_state_[file.get()][d];
        if (decl.is_extension) {
          if (index < 0) {
            Error("E010", *file, decl.name.position,
                  "cannot extend unknown state '" + decl.name.text + "'",
                  DidYouMean(decl.name.text, StateNames()));
            continue;
          }
          if (decl.is_final) model_.states[index].is_final = true;
          if (decl.is_safe) model_.states[index].is_safe = true;
        } else if (index < 0) {
          continue;  // a duplicate, already reported
        }
        State& state = model_.states[index];
        for (auto& call : CheckCalls(*file, decl.entry, BehaviourKind::kAction)) {
          state.entry.push_back(std::move(call));
        }
        for (auto& call : CheckCalls(*file, decl.exit, BehaviourKind::kAction)) {
          state.exit.push_back(std::move(call));
        }
        for (const ast::InternalAction& action : decl.internal_actions) {
          auto call = CheckCall(*file, action.call, BehaviourKind::kInternalAction);
          const int event = ResolveEvent(*file, action.event);
          if (!call || event < 0) continue;
          InternalAction internal;
          internal.call = std::move(*call);
          internal.event = event;
          state.internal_actions.push_back(std::move(internal));
          raised_.push_back({index, event, Locate(*file, action.event.position),
                             action.event.position.length, false});
        }
        for (const ast::Timeout& timeout : decl.timeouts) {
          if (state.timeout) {
            Error("E030", *file, timeout.position,
                  "state '" + state.name + "' has a second timeout",
                  "its timeout is set at " + Where(state.timeout->location));
            continue;
          }
          const int event = ResolveEvent(*file, timeout.event);
          Parameter duration;
          duration.name = "timeout";
          duration.dimension = Dimension::kTime;
          ast::Literal substituted;
          if (!Substitute(*file, timeout.duration, substituted)) continue;
          const ast::Literal& literal = substituted;
          std::optional<double> seconds;
          if (literal.unit.empty()) {
            std::ostringstream example;
            example << literal.number;
            Error("E023", *file, literal.position, "timeout needs a unit",
                  "write `timeout " + example.str() + " s => ...`");
          } else if (const UnitInfo* unit = FindUnit(literal.unit);
                     unit == nullptr || unit->dimension != Dimension::kTime) {
            Error("E022", *file, literal.unit_position,
                  "timeout must be a duration (s, ms, min), found '" + literal.unit + "'");
          } else if (!(literal.number > 0.0)) {
            Error("E031", *file, literal.position, "timeout must be positive");
          } else {
            seconds = literal.number * unit->to_si;
          }
          if (!seconds || event < 0) continue;
          Timeout checked;
          checked.seconds = *seconds;
          checked.event = event;
          checked.location = Locate(*file, timeout.position);
          state.timeout = checked;
          raised_.push_back({index, event, Locate(*file, timeout.event.position),
                             timeout.event.position.length, true});
        }
      }
    }
  }

  // ---- transitions ------------------------------------------------------------------------------
  void BuildTransitions() {
    for (const auto& file : files_) {
      for (const ast::Transition& row : file->tree.transitions) {
        if (diagnostics_.saturated()) return;
        Transition transition;
        transition.location = Locate(*file, row.position);
        bool ok = true;
        switch (row.source_kind) {
          case ast::Transition::SourceKind::kState:
            transition.source_kind = Transition::SourceKind::kState;
            transition.source = ResolveState(*file, row.source);
            ok = transition.source >= 0;
            break;
          case ast::Transition::SourceKind::kGroup: {
            transition.source_kind = Transition::SourceKind::kGroup;
            transition.source = FindGroup(row.source.text);
            if (transition.source < 0) {
              std::vector<std::string> names;
              for (const Group& group : model_.groups) names.push_back(group.name);
              std::string hint = DidYouMean(row.source.text, names);
              if (hint.empty() && model_.FindState(row.source.text) >= 0) {
                hint = "'" + row.source.text + "' is a state; write `" + row.source.text +
                       " --Event--> ...` without `any`";
              }
              Error("E014", *file, row.source.position, "unknown group '" + row.source.text + "'",
                    hint);
              ok = false;
            }
            break;
          }
          case ast::Transition::SourceKind::kAny:
            transition.source_kind = Transition::SourceKind::kAny;
            break;
        }
        transition.event = ResolveEvent(*file, row.event);
        ok = ok && transition.event >= 0;
        transition.internal = row.internal;
        if (row.internal) {
          transition.target = transition.source_kind == Transition::SourceKind::kState &&
                                      transition.source >= 0 && !IsComposite(transition.source)
                                  ? transition.source
                                  : -1;
        } else {
          transition.declared_target = ResolveState(*file, row.target);
          transition.target = Leaf(transition.declared_target);
          ok = ok && transition.target >= 0;
        }
        if (row.guard) {
          bool guard_ok = true;
          transition.guard = CheckGuard(*file, *row.guard, guard_ok);
          ok = ok && guard_ok;
        }
        const std::size_t action_count = row.actions.size();
        transition.actions = CheckCalls(*file, row.actions, BehaviourKind::kAction);
        ok = ok && transition.actions.size() == action_count;
        ok = CheckRaises(*file, row.raises, transition.raises) && ok;
        if (row.retry) {
          Retry retry;
          retry.location = Locate(*file, row.retry->position);
          const std::size_t fallback_count = row.retry->actions.size();
          retry.actions = CheckCalls(*file, row.retry->actions, BehaviourKind::kAction);
          ok = ok && retry.actions.size() == fallback_count;
          ok = CheckRaises(*file, row.retry->raises, retry.raises) && ok;
          const std::string counter_name = row.retry->counter ? row.retry->counter->text : "";
          retry.counter = static_cast<int>(model_.retry_counters.size());
          if (!counter_name.empty()) {
            for (std::size_t c = 0; c < model_.retry_counters.size(); ++c) {
              if (model_.retry_counters[c].name == counter_name)
                retry.counter = static_cast<int>(c);
            }
          }
          if (retry.counter == static_cast<int>(model_.retry_counters.size())) {
            model_.retry_counters.push_back({counter_name, {}});
          }
          const ast::Literal& count = row.retry->count;
          if (!count.is_integer || count.integer < 1 || count.integer > 1000000) {
            Error("E031", *file, count.position,
                  "retry count must be a whole number from 1 to 1000000",
                  "write `retry 3 then Hovering`");
            ok = false;
          } else {
            retry.max_attempts = static_cast<int>(count.integer);
          }
          retry.declared_fallback = ResolveState(*file, row.retry->fallback);
          retry.fallback_state = Leaf(retry.declared_fallback);
          ok = ok && retry.fallback_state >= 0;
          transition.retry = retry;
        }
        transition.recovery = row.marked_recovery || row.retry.has_value();
        row_lengths_.push_back(row.source.position.length);
        if (ok) {
          if (transition.retry) {
            model_.retry_counters[static_cast<std::size_t>(transition.retry->counter)]
                .rows.push_back(static_cast<int>(model_.transitions.size()));
          }
          model_.transitions.push_back(std::move(transition));
        } else {
          row_lengths_.pop_back();
        }
      }
    }
  }

  Guard CheckGuard(const SourceFile& file, const ast::Guard& written, bool& ok) {
    Guard guard;
    guard.text = written.text;
    for (const ast::Call& call : written.calls) {
      auto checked = CheckCall(file, call, BehaviourKind::kGuard);
      if (!checked) {
        ok = false;
        continue;
      }
      guard.calls.push_back(std::move(*checked));
    }
    for (const ast::GuardNode& node : written.nodes) {
      GuardNode converted;
      converted.kind = static_cast<GuardNode::Kind>(node.kind);
      converted.call = node.call;
      converted.left = node.left;
      converted.right = node.right;
      guard.nodes.push_back(converted);
    }
    return guard;
  }

  // `raise Event(args)`: the event must be declared; positional or named arguments are checked
  // against its parameters like a behaviour's (no defaults).
  bool CheckRaises(const SourceFile& file, const std::vector<ast::Call>& written,
                   std::vector<EventRaise>& out) {
    bool ok = true;
    for (const ast::Call& call : written) {
      const int event = ResolveEvent(file, call.name);
      if (event < 0) {
        ok = false;
        continue;
      }
      const Event& declared = model_.events[static_cast<std::size_t>(event)];
      BehaviourSignature signature;
      signature.name = declared.name;
      signature.parameters = declared.parameters;
      std::vector<std::optional<Value>> values(signature.parameters.size());
      std::size_t positional = 0;
      bool call_ok = true;
      for (const ast::Argument& argument : call.arguments) {
        std::size_t index = positional;
        if (argument.name) {
          const auto it =
              std::find_if(signature.parameters.begin(), signature.parameters.end(),
                           [&](const Parameter& p) { return p.name == argument.name->text; });
          if (it == signature.parameters.end()) {
            Error("E018", file, argument.name->position,
                  "event '" + declared.name + "' has no parameter '" + argument.name->text + "'",
                  "the event is declared at " + Where(declared.location));
            call_ok = false;
            continue;
          }
          index = static_cast<std::size_t>(it - signature.parameters.begin());
        } else {
          ++positional;
        }
        if (index >= signature.parameters.size()) {
          Error("E024", file, argument.value.position,
                "too many arguments for event '" + declared.name + "'");
          call_ok = false;
          continue;
        }
        values[index] =
            ConvertArgument(file, argument.value, signature.parameters[index], declared.name);
        if (!values[index]) call_ok = false;
      }
      for (std::size_t i = 0; i < values.size() && call_ok; ++i) {
        if (values[i]) continue;
        Error("E019", file, call.name.position,
              "raising '" + declared.name + "' needs argument '" + signature.parameters[i].name +
                  "' (" + TypeName(signature.parameters[i]) + ")");
        call_ok = false;
      }
      if (!call_ok) {
        ok = false;
        continue;
      }
      EventRaise raise;
      raise.event = event;
      raise.location = Locate(file, call.name.position);
      for (auto& value : values) raise.arguments.push_back(std::move(*value));
      out.push_back(std::move(raise));
      raised_rows_.push_back(event);
    }
    return ok;
  }

  void CheckSuccessConditions() {
    for (const auto& file : files_) {
      for (const ast::SuccessCondition& condition : file->tree.success_conditions) {
        bool ok = true;
        Guard guard = CheckGuard(*file, condition.guard, ok);
        if (ok) model_.success_conditions.push_back(std::move(guard));
        success_locations_.push_back(Locate(*file, condition.position));
      }
    }
  }

  // `operator { ... }`: event-script lines, checked against the mission now.
  void CheckOperatorSection() {
    const ast::OperatorSection* section = nullptr;
    const SourceFile* section_file = nullptr;
    for (const auto& file : files_) {
      for (const ast::OperatorSection& candidate : file->tree.operator_sections) {
        if (section != nullptr) {
          Error("E030", *file, candidate.position, "a second `operator` section",
                "the operator section is at " + Where(Locate(*section_file, section->position)));
          continue;
        }
        section = &candidate;
        section_file = file.get();
      }
    }
    if (section == nullptr) return;
    model_.operator_declared = true;
    model_.operator_location = Locate(*section_file, section->position);
    for (const ast::OperatorLine& line : section->lines) {
      std::string error;
      const std::optional<EventScript> script = ParseEventScript(line.text, "", &error);
      if (!script) {
        // "":LINE: reason -> reason
        const std::size_t colon = error.find(": ");
        Error("E043", *section_file, line.position,
              "operator line: " + (colon == std::string::npos ? error : error.substr(colon + 2)),
              "write `at 0.5 s Takeoff`, `on enter Hovering StartPicking` or `once on enter "
              "Hovering after 1 s Go(x: 1 m)`");
        continue;
      }
      bool ok = true;
      for (const ScriptProblem& problem : CheckEventScript(model_, *script)) {
        ast::Position at = line.position;
        const std::size_t found =
            problem.text.empty() ? std::string::npos : line.text.find(problem.text);
        if (found != std::string::npos) {
          at.column += static_cast<int>(found);
          at.length = static_cast<int>(problem.text.size());
        }
        Error(problem.code, *section_file, at, problem.message, problem.hint);
        ok = false;
      }
      for (const ScriptEntry& entry : script->entries) {
        const int event = EventIndex(entry.call.name);
        if (event >= 0 && !model_.events[static_cast<std::size_t>(event)].operator_event) {
          ast::Position at = line.position;
          const std::size_t found = line.text.find(entry.call.name);
          if (found != std::string::npos) {
            at.column += static_cast<int>(found);
            at.length = static_cast<int>(entry.call.name.size());
          }
          Error("E042", *section_file, at, "'" + entry.call.name + "' is not an operator event",
                "the operator sends only `operator event`s; declare it `operator event " +
                    entry.call.name + "`");
          ok = false;
        }
        if (event >= 0) operator_sent_.push_back(event);
      }
      if (ok) model_.operator_script += line.text + "\n";
    }
  }

  // Leaf states a row can leave from.
  std::vector<int> SourceStates(const Transition& row) const {
    switch (row.source_kind) {
      case Transition::SourceKind::kState: {
        std::vector<int> leaves;
        LeavesOf(row.source, leaves);
        return leaves;
      }
      case Transition::SourceKind::kGroup:
        return model_.groups[row.source].states;
      case Transition::SourceKind::kAny: {
        std::vector<int> all;
        for (std::size_t i = 0; i < model_.states.size(); ++i) {
          if (model_.states[i].children.empty()) all.push_back(static_cast<int>(i));
        }
        return all;
      }
    }
    return {};
  }

  // Per leaf and event: the leaf's own rows, then each enclosing composite's rows (innermost
  // first), each in file order; then group and `any` rows in file order. Composites get none.
  void BuildDispatch() {
    model_.dispatch.assign(model_.states.size(),
                           std::vector<std::vector<int>>(model_.events.size()));
    std::vector<std::vector<int>> rows_from(model_.states.size());
    for (std::size_t r = 0; r < model_.transitions.size(); ++r) {
      const Transition& row = model_.transitions[r];
      if (row.source_kind == Transition::SourceKind::kState) {
        rows_from[row.source].push_back(static_cast<int>(r));
      }
    }
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      if (!model_.states[s].children.empty()) continue;
      for (int x = static_cast<int>(s); x >= 0; x = model_.states[x].parent) {
        for (int r : rows_from[x]) model_.dispatch[s][model_.transitions[r].event].push_back(r);
      }
    }
    for (std::size_t r = 0; r < model_.transitions.size(); ++r) {
      const Transition& row = model_.transitions[r];
      if (row.source_kind == Transition::SourceKind::kState) continue;
      for (int state : SourceStates(row)) {
        model_.dispatch[state][row.event].push_back(static_cast<int>(r));
      }
    }
  }

  // ---- lints ------------------------------------------------------------------------------------
  int RowLength(std::size_t row) const { return row_lengths_[row]; }

  void LintRows() {
    // Key: (source kind, source, event). Two unguarded rows on one key: the second never fires
    // and the author probably meant something else (E026); a guarded row after an unguarded one
    // is dead (W008).
    std::map<std::tuple<int, int, int>, int> first_unguarded;
    for (std::size_t r = 0; r < model_.transitions.size(); ++r) {
      const Transition& row = model_.transitions[r];
      const auto key = std::make_tuple(
          static_cast<int>(row.source_kind),
          row.source_kind == Transition::SourceKind::kAny ? -1 : row.source, row.event);
      const auto it = first_unguarded.find(key);
      if (it != first_unguarded.end()) {
        const Transition& first = model_.transitions[it->second];
        const std::string event = model_.events[row.event].name;
        if (!row.guard) {
          diagnostics_.Error("E026", row.location, RowLength(r),
                             "second unguarded row for event '" + event + "' from the same source",
                             "the row at " + Where(first.location) +
                                 " is tried first and always fires; add a guard to one of them",
                             TextOf(row.location.file));
        } else {
          Warning("W008", row.location, RowLength(r),
                  "this row for event '" + event + "' can never fire",
                  "the unguarded row at " + Where(first.location) + " is tried first");
        }
        continue;
      }
      if (!row.guard) first_unguarded.emplace(key, static_cast<int>(r));
    }
  }

  void LintRaisedEvents() {
    for (const RaisedEvent& raised : raised_) {
      std::vector<int> leaves;
      LeavesOf(raised.state, leaves);
      int unhandled = -1;
      for (int leaf : leaves) {
        if (model_.dispatch[leaf][raised.event].empty()) {
          unhandled = leaf;
          break;
        }
      }
      if (unhandled < 0) continue;
      const std::string& state = model_.states[unhandled].name;
      const std::string& event = model_.events[raised.event].name;
      diagnostics_.Error("E027", raised.location, raised.length,
                         "state '" + state + "' can raise '" + event + "' " +
                             (raised.from_timeout ? "by its timeout" : "by an internal action") +
                             " but no row handles '" + event + "' in '" + state + "'",
                         "add a row `" + state + " --" + event + "--> Target` (or an `any` row)",
                         TextOf(raised.location.file));
    }
  }

  // The machine as a graph: for each state, every (target, row) a row can take it to,
  // including a retry row's fallback. Built once from the dispatch table.
  struct Edge {
    int target;
    int row;
  };
  void BuildEdges() {
    edges_.assign(model_.states.size(), {});
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      for (const auto& rows : model_.dispatch[s]) {
        for (int r : rows) {
          const Transition& row = model_.transitions[r];
          if (!row.internal && row.target >= 0) edges_[s].push_back({row.target, r});
          if (row.retry && row.retry->fallback_state >= 0) {
            edges_[s].push_back({row.retry->fallback_state, r});
          }
        }
      }
    }
  }

  template <typename Filter>
  std::vector<bool> Reachable(const std::vector<int>& from, Filter row_filter) const {
    std::vector<bool> seen(model_.states.size(), false);
    std::deque<int> queue;
    for (int state : from) {
      if (state >= 0 && !seen[state]) seen[state] = true, queue.push_back(state);
    }
    while (!queue.empty()) {
      const int state = queue.front();
      queue.pop_front();
      for (const Edge& edge : edges_[state]) {
        if (!seen[edge.target] && row_filter(model_.transitions[edge.row])) {
          seen[edge.target] = true;
          queue.push_back(edge.target);
        }
      }
    }
    return seen;
  }

  // Strongly connected components of the graph restricted to rows passing `row_filter`
  // (Kosaraju, iterative so that long chains cannot overflow the stack).
  template <typename Filter>
  std::vector<int> Components(Filter row_filter) const {
    const std::size_t n = model_.states.size();
    std::vector<std::vector<int>> forward(n), backward(n);
    for (std::size_t s = 0; s < n; ++s) {
      for (const Edge& edge : edges_[s]) {
        if (!row_filter(model_.transitions[edge.row])) continue;
        forward[s].push_back(edge.target);
        backward[edge.target].push_back(static_cast<int>(s));
      }
    }
    std::vector<int> order;
    std::vector<bool> visited(n, false);
    std::vector<std::pair<int, std::size_t>> stack;
    for (std::size_t root = 0; root < n; ++root) {
      if (visited[root]) continue;
      visited[root] = true;
      stack.push_back({static_cast<int>(root), 0});
      while (!stack.empty()) {
        auto& [node, next] = stack.back();
        if (next < forward[node].size()) {
          const int child = forward[node][next++];
          if (!visited[child]) {
            visited[child] = true;
            stack.push_back({child, 0});
          }
        } else {
          order.push_back(node);
          stack.pop_back();
        }
      }
    }
    std::vector<int> component(n, -1);
    int count = 0;
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      if (component[*it] >= 0) continue;
      std::vector<int> work = {*it};
      component[*it] = count;
      while (!work.empty()) {
        const int node = work.back();
        work.pop_back();
        for (int parent : backward[node]) {
          if (component[parent] < 0) component[parent] = count, work.push_back(parent);
        }
      }
      ++count;
    }
    return component;
  }

  void StateWarning(const std::string& code, int state, std::string message,
                    std::string hint = "") {
    Warning(code, model_.states[state].location, state_decl_length_[state], std::move(message),
            std::move(hint));
  }

  void LintOutcomes() {
    if (success_locations_.empty()) return;
    const bool any_success =
        std::any_of(model_.states.begin(), model_.states.end(),
                    [](const State& st) { return st.outcome.kind == Outcome::Kind::kSuccess; });
    if (any_success) return;
    Warning("W010", success_locations_[0], 7,
            "`success when` is never evaluated: no final state declares `success`",
            "declare the state a successful run ends in: `final state Done success`");
  }

  // A state's own unguarded row that swallows an event (an internal row) or handles an `abort`
  // event, placed before a group or `any` row for the same event: that row never fires there.
  void LintShadowedRows() {
    std::set<std::pair<int, int>> reported;  // (row, shadowed row)
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      for (std::size_t e = 0; e < model_.events.size(); ++e) {
        const std::vector<int>& rows = model_.dispatch[s][e];
        if (rows.size() < 2) continue;
        const Transition& first = model_.transitions[rows[0]];
        if (first.source_kind != Transition::SourceKind::kState || first.guard) continue;
        if (!first.internal) continue;
        for (std::size_t i = 1; i < rows.size(); ++i) {
          const Transition& later = model_.transitions[rows[i]];
          if (later.source_kind == Transition::SourceKind::kState) continue;
          if (!reported.insert({rows[0], rows[i]}).second) break;
          const std::string source = later.source_kind == Transition::SourceKind::kAny
                                         ? std::string("any")
                                         : "any " + model_.groups[later.source].name;
          Warning("W011", first.location, RowLength(static_cast<std::size_t>(rows[0])),
                  "this row shadows the `" + source + " --" + model_.events[e].name +
                      "-->` row at " + Where(later.location) + " in state '" +
                      model_.states[s].name + "'",
                  first.internal ? "an internal row swallows the event; guard it, or remove it so "
                                   "that the `" +
                                       source + "` row applies"
                                 : "guard this row, or let the `" + source + "` row handle it");
          break;
        }
      }
    }
  }

  // A cycle of states over machine-raised events (no operator event) with no retry bound and no
  // row marked `recovery` (those are W004's): it may run forever without anyone acting.
  void LintUnboundedCycles() {
    const auto machine = [&](const Transition& row) {
      return !model_.events[row.event].operator_event;
    };
    const std::vector<int> component = Components(machine);
    const std::size_t n = model_.states.size();
    std::vector<int> size(n, 0);
    for (std::size_t s = 0; s < n; ++s) ++size[component[s]];
    std::vector<bool> bounded(n, false), reported(n, false);
    for (std::size_t s = 0; s < n; ++s) {
      for (const Edge& edge : edges_[s]) {
        const Transition& row = model_.transitions[edge.row];
        if (!machine(row) || component[edge.target] != component[s]) continue;
        if (row.retry || row.recovery) bounded[component[s]] = true;
      }
    }
    for (std::size_t s = 0; s < n; ++s) {
      const int c = component[s];
      if (reported[c] || bounded[c] || size[c] < 2) continue;
      reported[c] = true;
      std::string members;
      int listed = 0;
      for (std::size_t t = s; t < n && listed < 4; ++t) {
        if (component[t] != c) continue;
        members += (listed++ ? ", " : "") + model_.states[t].name;
      }
      if (size[c] > 4) members += ", ...";
      StateWarning(
          "W012", static_cast<int>(s),
          "states " + members + " form a loop over machine-raised events with no retry bound",
          "add `retry N then FallbackState` to a row of the loop, or mark its rows "
          "`recovery` if the loop is intended");
    }
  }

  void LintReachability() {
    auto seen = Reachable({model_.initial_state}, [](const Transition&) { return true; });
    for (std::size_t s = 0; s < model_.states.size(); ++s) {  // a composite: via its leaves
      if (!seen[s]) continue;
      for (int p = model_.states[s].parent; p >= 0; p = model_.states[p].parent) seen[p] = true;
    }
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      if (!seen[s]) {
        StateWarning("W001", static_cast<int>(s),
                     "state '" + model_.states[s].name + "' is unreachable from '" +
                         model_.states[model_.initial_state].name + "'",
                     "add a row into it or remove it");
      }
    }
  }

  void LintDeadEnds() {
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      if (model_.states[s].is_final || IsComposite(static_cast<int>(s))) continue;
      if (std::any_of(edges_[s].begin(), edges_[s].end(),
                      [&](const Edge& edge) { return edge.target != static_cast<int>(s); })) {
        continue;
      }
      StateWarning(
          "W002", static_cast<int>(s),
          "state '" + model_.states[s].name + "' is a dead end but not `final`",
          "add a row out of it, or declare it `final state " + model_.states[s].name + "`");
    }
  }

  void LintOutcomeTimeouts() {
    // The first outcome-waiting action of a row into each state (one pass over the rows).
    std::vector<std::string> entering(model_.states.size());
    for (const Transition& row : model_.transitions) {
      if (row.internal || row.target < 0 || !entering[row.target].empty()) continue;
      for (const BehaviourCall& call : row.actions) {
        if (vocabulary_.Get(call.behaviour).waits_for_outcome) {
          entering[row.target] = call.name;
          break;
        }
      }
    }
    for (std::size_t s = 0; s < model_.states.size(); ++s) {
      const State& state = model_.states[s];
      if (state.timeout || state.is_final || IsComposite(static_cast<int>(s))) continue;
      bool timed = false;  // an enclosing composite's timeout bounds the wait too
      for (int p = state.parent; p >= 0; p = model_.states[p].parent) {
        timed = timed || model_.states[p].timeout.has_value();
      }
      if (timed) continue;
      std::string waiting;
      for (const BehaviourCall& call : state.entry) {
        if (vocabulary_.Get(call.behaviour).waits_for_outcome) waiting = call.name;
      }
      if (waiting.empty()) waiting = entering[s];
      if (waiting.empty()) continue;
      StateWarning("W003", static_cast<int>(s),
                   "state '" + state.name + "' waits for the outcome of '" + waiting +
                       "' but has no timeout",
                   "add `timeout 20 s => Abort` (or another event) to its body");
    }
  }

  void LintRecoveryLoops() {
    // An unbounded recovery loop: a machine-raised recovery row without a retry whose target
    // leads back to its source over machine-raised (non-operator) rows none of which carries a
    // retry bound, i.e. source and target in one component of that graph.
    const auto unbounded = [&](const Transition& row) {
      return !row.retry && !model_.events[row.event].operator_event;
    };
    std::vector<int> component;
    for (std::size_t r = 0; r < model_.transitions.size(); ++r) {
      const Transition& row = model_.transitions[r];
      if (!row.recovery || !unbounded(row) || row.internal || row.target < 0) continue;
      if (component.empty()) component = Components(unbounded);
      const auto sources = SourceStates(row);
      if (std::none_of(sources.begin(), sources.end(),
                       [&](int s) { return component[s] == component[row.target]; })) {
        continue;
      }
      Warning("W004", row.location, RowLength(r), "recovery loop through this row has no bound",
              "add `retry N then FallbackState` to this row or another row of the loop");
    }
  }

  void LintAirborneSafety() {
    std::vector<bool> abort_event(model_.events.size(), false);
    int first_abort = -1;
    for (std::size_t e = 0; e < model_.events.size(); ++e) {
      if (!model_.events[e].abort_event) continue;
      abort_event[e] = true;
      if (first_abort < 0) first_abort = static_cast<int>(e);
    }
    // States from which abort rows lead to a safe state: a backward search from the safe states.
    const std::size_t n = model_.states.size();
    std::vector<std::vector<int>> backward(n);
    for (std::size_t s = 0; s < n; ++s) {
      for (const Edge& edge : edges_[s]) {
        if (abort_event[model_.transitions[edge.row].event]) {
          backward[edge.target].push_back(static_cast<int>(s));
        }
      }
    }
    std::vector<bool> safe(n, false);
    std::vector<int> work;
    for (std::size_t s = 0; s < n; ++s) {
      if (model_.states[s].is_safe) safe[s] = true, work.push_back(static_cast<int>(s));
    }
    while (!work.empty()) {
      const int node = work.back();
      work.pop_back();
      for (int parent : backward[node]) {
        if (!safe[parent]) safe[parent] = true, work.push_back(parent);
      }
    }
    for (std::size_t s = 0; s < n; ++s) {
      const State& state = model_.states[s];
      const bool airborne = std::any_of(state.groups.begin(), state.groups.end(),
                                        [&](int g) { return model_.groups[g].airborne; });
      if (!airborne || safe[s] || IsComposite(static_cast<int>(s))) continue;
      const std::string abort_name =
          first_abort < 0 ? std::string("Abort") : model_.events[first_abort].name;
      StateWarning("W005", static_cast<int>(s),
                   "airborne state '" + state.name + "' has no path to a safe state under " +
                       (first_abort < 0 ? std::string("an abort event") : "'" + abort_name + "'"),
                   first_abort < 0
                       ? "declare `abort event Abort` and rows from airborne states to a `safe "
                         "state`"
                       : "add `any " + model_.groups[state.groups[0]].name + " --" + abort_name +
                             "--> SafeState`");
    }
  }

  void LintEvents() {
    std::vector<bool> handled(model_.events.size(), false), raised(model_.events.size(), false);
    for (const Transition& row : model_.transitions) handled[row.event] = true;
    for (const RaisedEvent& event : raised_) raised[event.event] = true;
    for (int event : raised_rows_) raised[event] = true;
    for (std::size_t e = 0; e < model_.events.size(); ++e) {
      const Event& event = model_.events[e];
      const int length = static_cast<int>(event.name.size());
      if (!handled[e] && !raised[e]) {
        Warning("W006", event.location, length, "event '" + event.name + "' is never used",
                "remove it, or add a row that handles it");
      } else if (handled[e] && !raised[e] && !event.operator_event) {
        Warning("W007", event.location, length,
                "event '" + event.name + "' is handled but nothing raises it",
                "declare it `operator event " + event.name +
                    "` if a user sends it, or raise it with `while ... => " + event.name + "`");
      }
    }
  }

  struct RaisedEvent {
    int state;
    int event;
    SourceLocation location;
    int length;
    bool from_timeout;
  };

  const Vocabulary& vocabulary_;
  const ImportResolver& resolver_;
  Diagnostics& diagnostics_;
  std::vector<std::unique_ptr<SourceFile>> files_;
  std::map<std::string, std::string> display_path_;  // FileKey -> path as shown
  const SourceFile* root_ = nullptr;
  MissionModel model_;
  std::vector<RaisedEvent> raised_;
  std::vector<int> raised_rows_;    // events raised by `raise` in rows
  std::vector<int> operator_sent_;  // events the operator section sends
  std::vector<SourceLocation> success_locations_;
  std::map<std::string, ParamInfo> params_;
  std::vector<std::unique_ptr<SourceFile>> override_files_;
  std::unordered_map<std::string, int> state_index_, event_index_;
  std::map<const SourceFile*, std::vector<int>> decl_state_;  // per file: decl -> model state
  std::vector<bool> initial_written_;
  int syntax_errors_ = 0;  // errors from lexing and parsing
  const CheckOptions& options_;
  std::vector<int> state_decl_length_;
  std::vector<int> row_lengths_;  // per model_.transitions entry
  std::vector<std::vector<Edge>> edges_;
};

}  // namespace

ImportResolver FileSystemImportResolver() {
  return [](const std::string& importing_file,
            const std::string& import_path) -> std::optional<ImportedFile> {
    namespace fs = std::filesystem;
    fs::path path(import_path);
    if (path.is_relative()) path = fs::path(importing_file).parent_path() / path;
    std::error_code error;
    fs::path canonical = fs::weakly_canonical(path, error);
    if (error) canonical = path.lexically_normal();
    auto text = ReadFile(canonical.string());
    if (!text) return std::nullopt;
    // Show paths relative to the working directory when that is shorter.
    fs::path shown = canonical.lexically_relative(fs::current_path(error));
    if (error || shown.empty() || shown.string().size() > canonical.string().size()) {
      shown = canonical;
    }
    return ImportedFile{shown.string(), std::move(*text)};
  };
}

ImportResolver InMemoryImportResolver(std::vector<ImportedFile> files) {
  return [files = std::move(files)](const std::string&,
                                    const std::string& import_path) -> std::optional<ImportedFile> {
    for (const ImportedFile& file : files) {
      if (file.path == import_path) return file;
    }
    return std::nullopt;
  };
}

CheckResult CheckMissionText(std::string_view text, const std::string& file_name,
                             const Vocabulary& vocabulary, const ImportResolver& resolver,
                             const CheckOptions& options) {
  Diagnostics diagnostics;
  Checker checker(vocabulary, resolver, diagnostics, options);
  CheckResult result;
  result.model = checker.Run(text, file_name);
  if (diagnostics.error_count() > 0) result.model.reset();
  result.diagnostics = diagnostics.Take();
  // Line order within each file; files in the order they first appear; E099 last.
  std::map<std::string, int> file_rank;
  for (const Diagnostic& d : result.diagnostics) {
    file_rank.emplace(d.location.file, static_cast<int>(file_rank.size()));
  }
  std::stable_sort(result.diagnostics.begin(), result.diagnostics.end(),
                   [&](const Diagnostic& a, const Diagnostic& b) {
                     const bool a_last = a.code == "E099", b_last = b.code == "E099";
                     if (a_last != b_last) return b_last;
                     const int fa = file_rank[a.location.file], fb = file_rank[b.location.file];
                     if (fa != fb) return fa < fb;
                     if (a.location.line != b.location.line) {
                       return a.location.line < b.location.line;
                     }
                     return a.location.column < b.location.column;
                   });
  return result;
}

std::optional<std::string> DeclaredRobot(std::string_view text) {
  if (text.size() > kMaxMissionFileBytes) return std::nullopt;
  Diagnostics scratch;
  const ast::MissionFile tree = ParseMission(text, "", scratch);
  if (!tree.robot || !tree.robot->name) return std::nullopt;
  return tree.robot->name->text;
}

CheckResult CheckMissionFile(const std::string& path, const Vocabulary& vocabulary,
                             const CheckOptions& options) {
  std::optional<std::string> text = ReadFile(path);
  if (!text) {
    CheckResult result;
    result.input_unreadable = true;
    Diagnostic diagnostic;
    diagnostic.code = "E000";
    diagnostic.location = {path, 0, 0};
    diagnostic.message = "cannot read mission file";
    diagnostic.hint = "check the path and its permissions";
    result.diagnostics.push_back(std::move(diagnostic));
    return result;
  }
  return CheckMissionText(*text, path, vocabulary, FileSystemImportResolver(), options);
}

}  // namespace sortie::dsl
