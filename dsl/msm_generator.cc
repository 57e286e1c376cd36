#include "dsl/msm_generator.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <vector>

namespace sortie::dsl {

namespace {

// MSM rows go into boost::mpl::vectorN chunks of at most this many rows (the largest numbered
// vector with preprocessed headers), joined with mpl::joint_view: no MPL limit needs raising.
constexpr int kRowsPerChunk = 50;

struct MsmRow {
  int source = -1;
  int event = -1;
  int transition = -1;
  bool fallback = false;  // the retry-exhausted row of `transition`
  // The leaf this MSM row enters (-1: internal). A target that shallow history decides at run
  // time gets one MSM row per leaf it may resume (variant 0, 1, ...), each guarded by the
  // Engine's choice (EngineHooks::TargetLeaf); `variants` is their number (1: a fixed target).
  int target = -1;
  int variant = 0;
  int variants = 1;
};

// The leaves entering `state` as a target may end in (a composite with history: any leaf its
// sub-states may enter; otherwise that of its initial sub-state), in declaration order.
void EntryCandidates(const MissionModel& model, int state, std::vector<int>& out) {
  if (state < 0) return;
  const State& s = model.states[static_cast<std::size_t>(state)];
  if (s.children.empty()) {
    if (std::find(out.begin(), out.end(), state) == out.end()) out.push_back(state);
  } else if (s.history) {
    for (int child : s.children) EntryCandidates(model, child, out);
  } else {
    EntryCandidates(model, s.initial_child, out);
  }
}

// Rows in MSM table order: per (state, event), the reverse of the try order, where the try order
// is dispatch order with each retry row immediately followed by its fallback row, and a row whose
// target history decides by its variants, one per leaf.
std::vector<MsmRow> TableRows(const MissionModel& model) {
  std::vector<MsmRow> table;
  std::vector<int> leaves;
  for (std::size_t s = 0; s < model.dispatch.size(); ++s) {
    for (std::size_t e = 0; e < model.dispatch[s].size(); ++e) {
      std::vector<MsmRow> try_order;
      const auto add = [&](int r, bool fallback, int named, int fixed) {
        leaves.clear();
        EntryCandidates(model, named >= 0 ? named : fixed, leaves);
        if (leaves.empty()) leaves.push_back(fixed);  // internal rows: fixed = -1
        for (std::size_t v = 0; v < leaves.size(); ++v) {
          try_order.push_back({static_cast<int>(s), static_cast<int>(e), r, fallback, leaves[v],
                               static_cast<int>(v), static_cast<int>(leaves.size())});
        }
      };
      for (int r : model.dispatch[s][e]) {
        const Transition& t = model.transitions[static_cast<std::size_t>(r)];
        if (t.internal) {
          add(r, false, -1, -1);
        } else {
          add(r, false, t.declared_target, t.target);
        }
        if (t.retry) add(r, true, t.retry->declared_fallback, t.retry->fallback_state);
      }
      table.insert(table.end(), try_order.rbegin(), try_order.rend());
    }
  }
  return table;
}

void GuardExpression(const Guard& guard, int transition, int node, std::string& out) {
  const GuardNode& n = guard.nodes[static_cast<std::size_t>(node)];
  switch (n.kind) {
    case GuardNode::Kind::kCall:
      out += "e.EvaluateGuard(" + std::to_string(transition) + ", " + std::to_string(n.call) + ")";
      return;
    case GuardNode::Kind::kNot:
      out += "!";
      GuardExpression(guard, transition, n.left, out);
      return;
    case GuardNode::Kind::kAnd:
    case GuardNode::Kind::kOr:
      out += "(";
      GuardExpression(guard, transition, n.left, out);
      out += n.kind == GuardNode::Kind::kAnd ? " && " : " || ";
      GuardExpression(guard, transition, n.right, out);
      out += ")";
      return;
  }
}

// A C++ comment must not be ended early by mission text.
std::string CommentSafe(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '*' && i + 1 < text.size() && text[i + 1] == '/') out += ' ';
  }
  return out;
}

// Canonical dump for the fingerprint.
void Dump(std::ostream& out, const Value& v) {
  if (v.shape != Value::Shape::kScalar) {
    out << (v.shape == Value::Shape::kList ? '[' : '(');
    for (const Value& item : v.items) Dump(out, item);
    out << (v.shape == Value::Shape::kList ? ']' : ')');
    return;
  }
  out << static_cast<int>(v.type) << ':' << static_cast<int>(v.dimension) << ':';
  char number[40];
  std::snprintf(number, sizeof number, "%.17g", v.number);
  out << number << ':' << v.integer << ':' << v.boolean << ':' << v.text.size() << '"' << v.text
      << ';';
}

void Dump(std::ostream& out, const BehaviourCall& call) {
  out << "call " << call.name << '#' << call.behaviour << '(';
  for (const Value& v : call.arguments) Dump(out, v);
  out << ")\n";
}

}  // namespace

std::string MsmIdentifier(std::string_view mission_name) {
  std::string id;
  for (char c : mission_name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    id += ok ? c : '_';
  }
  if (id.empty() || (id[0] >= '0' && id[0] <= '9')) id = "_" + id;
  return id;
}

std::string ModelFingerprint(const MissionModel& model) {
  std::ostringstream out;
  out << "mission " << model.name << '\n' << "initial " << model.initial_state << '\n';
  for (const State& s : model.states) {
    out << "state " << s.name << ' ' << s.is_final << ' ' << s.parent << ' ' << s.initial_child
        << '\n';
    if (s.history) out << "history\n";  // only when declared: older fingerprints stay valid
    for (const auto& c : s.entry) Dump(out, c);
    out << "exit\n";
    for (const auto& c : s.exit) Dump(out, c);
    for (const auto& ia : s.internal_actions) {
      out << "while " << ia.event << ' ';
      Dump(out, ia.call);
    }
    if (s.timeout) {
      char seconds[40];
      std::snprintf(seconds, sizeof seconds, "%.17g", s.timeout->seconds);
      out << "timeout " << seconds << ' ' << s.timeout->event << '\n';
    }
  }
  for (const Event& e : model.events) {
    out << "event " << e.name;
    for (const Parameter& p : e.parameters) {
      out << ' ' << p.name << ':' << static_cast<int>(p.type) << ':'
          << static_cast<int>(p.dimension);
    }
    out << '\n';
  }
  for (const Transition& t : model.transitions) {
    out << "row " << static_cast<int>(t.source_kind) << ' ' << t.source << ' ' << t.event << ' '
        << t.target << ' ' << t.internal << '\n';
    if (t.guard) {
      out << "guard " << t.guard->text << '\n';
      for (const auto& c : t.guard->calls) Dump(out, c);
      for (const GuardNode& n : t.guard->nodes) {
        out << static_cast<int>(n.kind) << ',' << n.call << ',' << n.left << ',' << n.right << ';';
      }
      out << '\n';
    }
    out << "actions\n";
    for (const auto& c : t.actions) Dump(out, c);
    out << "declared " << t.declared_target << '\n';
    for (const EventRaise& raise : t.raises) {
      out << "raise " << raise.event << '(';
      for (const Value& v : raise.arguments) Dump(out, v);
      out << ")\n";
    }
    if (t.retry) {
      out << "retry " << t.retry->max_attempts << ' ' << t.retry->fallback_state << ' '
          << t.retry->declared_fallback << ' ' << t.retry->counter << '\n';
      for (const auto& c : t.retry->actions) Dump(out, c);
      for (const EventRaise& raise : t.retry->raises) {
        out << "fallback raise " << raise.event << '(';
        for (const Value& v : raise.arguments) Dump(out, v);
        out << ")\n";
      }
    }
  }
  for (std::size_t s = 0; s < model.dispatch.size(); ++s) {
    for (std::size_t e = 0; e < model.dispatch[s].size(); ++e) {
      if (model.dispatch[s][e].empty()) continue;
      out << "dispatch " << s << ' ' << e << ':';
      for (int r : model.dispatch[s][e]) out << ' ' << r;
      out << '\n';
    }
  }
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : out.str()) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

int MsmRowCount(const MissionModel& model) { return static_cast<int>(TableRows(model).size()); }

std::string GenerateMsmHeader(const MissionModel& model, const MsmGeneratorOptions& options) {
  const std::string id = MsmIdentifier(model.name);
  const std::string name_space =
      options.name_space.empty() ? "sortie::generated::" + id : options.name_space;
  const std::vector<MsmRow> rows = TableRows(model);
  std::ostringstream out;
  out << "// Generated by `sortie compile`";
  if (!options.source_path.empty()) out << " from " << CommentSafe(options.source_path);
  out << ": the Boost.MSM machine of mission " << CommentSafe(model.name) << ".\n"
      << "// Do not edit. " << model.states.size() << " states, " << model.events.size()
      << " events, " << model.transitions.size() << " mission rows, " << rows.size()
      << " MSM rows.\n"
      << "// The MissionModel passed to Make() must have fingerprint " << ModelFingerprint(model)
      << ".\n"
      << "#pragma once\n\n"
      << "#include <boost/mpl/joint_view.hpp>\n"
      << "#include <boost/mpl/vector/vector50.hpp>\n"
      << "#include <boost/msm/back/state_machine.hpp>\n"
      << "#include <boost/msm/front/functor_row.hpp>\n"
      << "#include <boost/msm/front/state_machine_def.hpp>\n"
      << "#include <memory>\n\n"
      << "#include \"dsl/interpreter_hooks.h\"\n\n"
      << "namespace " << name_space << " {\n\n"
      << "inline constexpr char kMissionName[] = \"" << model.name << "\";\n"
      << "inline constexpr char kFingerprint[] = \"" << ModelFingerprint(model) << "\";\n\n"
      << "namespace msmf = ::boost::msm::front;\n\n"
      << "// State i of the MissionModel.\n"
      << "template <int S>\n"
      << "struct St : msmf::state<> {\n"
      << "  template <class Event, class Fsm>\n"
      << "  void on_entry(const Event&, Fsm& fsm) { fsm.engine->EnterState(S); }\n"
      << "  template <class Event, class Fsm>\n"
      << "  void on_exit(const Event&, Fsm& fsm) { fsm.engine->ExitState(S); }\n"
      << "};\n\n"
      << "// Event i of the MissionModel (its arguments travel through the Engine).\n"
      << "template <int E>\n"
      << "struct Ev {};\n\n"
      << "// The actions of row R.\n"
      << "template <int R>\n"
      << "struct Act {\n"
      << "  template <class Event, class Fsm, class Source, class Target>\n"
      << "  void operator()(const Event&, Fsm& fsm, Source&, Target&) const {\n"
      << "    fsm.engine->RunActions(R);\n"
      << "  }\n"
      << "};\n\n"
      << "// The actions of retry row R's fallback (`retry N then F / actions`).\n"
      << "template <int R>\n"
      << "struct FallbackAct {\n"
      << "  template <class Event, class Fsm, class Source, class Target>\n"
      << "  void operator()(const Event&, Fsm& fsm, Source&, Target&) const {\n"
      << "    fsm.engine->RunFallbackActions(R);\n"
      << "  }\n"
      << "};\n\n"
      << "// The fallback row of retry row R: taken when R's retries are spent.\n"
      << "template <int R>\n"
      << "struct Spent {\n"
      << "  template <class Event, class Fsm, class Source, class Target>\n"
      << "  bool operator()(const Event&, Fsm& fsm, Source&, Target&) const {\n"
      << "    return fsm.engine->TakeExhausted(R);\n"
      << "  }\n"
      << "};\n\n";
  if (std::any_of(rows.begin(), rows.end(), [](const MsmRow& row) { return row.variants > 1; })) {
    out << "// A target decided by shallow history: one row per leaf L it may enter. The first\n"
        << "// variant (in try order) runs row R's guard G; it and the others fire only for the\n"
        << "// leaf the Engine chose (EngineHooks::TargetLeaf), so exactly one of them is taken.\n"
        << "template <class G, int R, int L>\n"
        << "struct FiresInto {\n"
        << "  template <class Event, class Fsm, class Source, class Target>\n"
        << "  bool operator()(const Event& ev, Fsm& fsm, Source& s, Target& t) const {\n"
        << "    return G{}(ev, fsm, s, t) && fsm.engine->TargetLeaf(R, false) == L;\n"
        << "  }\n"
        << "};\n"
        << "template <int R, int L>\n"
        << "struct AlsoInto {\n"
        << "  template <class Event, class Fsm, class Source, class Target>\n"
        << "  bool operator()(const Event&, Fsm& fsm, Source&, Target&) const {\n"
        << "    return fsm.engine->TargetLeaf(R, false) == L;\n"
        << "  }\n"
        << "};\n"
        << "template <int R, int L>\n"
        << "struct SpentInto {\n"
        << "  template <class Event, class Fsm, class Source, class Target>\n"
        << "  bool operator()(const Event&, Fsm& fsm, Source&, Target&) const {\n"
        << "    return fsm.engine->TakeExhausted(R) && fsm.engine->TargetLeaf(R, true) == L;\n"
        << "  }\n"
        << "};\n\n";
  }

  // Guard functors, one per mission row (shared by the states a group/any row expands to).
  std::vector<bool> used(model.transitions.size(), false);
  for (const MsmRow& row : rows) used[static_cast<std::size_t>(row.transition)] = true;
  for (std::size_t r = 0; r < model.transitions.size(); ++r) {
    if (!used[r]) continue;
    const Transition& t = model.transitions[r];
    std::string expression;
    if (t.guard && !t.guard->nodes.empty()) {
      GuardExpression(*t.guard, static_cast<int>(r), static_cast<int>(t.guard->nodes.size()) - 1,
                      expression);
    } else {
      expression = "true";
    }
    out << "// Row " << r << ": "
        << CommentSafe(model.events[static_cast<std::size_t>(t.event)].name);
    if (t.guard) out << " [" << CommentSafe(t.guard->text) << "]";
    out << "\n"
        << "struct Guard" << r << " {\n"
        << "  template <class Event, class Fsm, class Source, class Target>\n"
        << "  bool operator()(const Event&, Fsm& fsm, Source&, Target&) const {\n"
        << "    ::sortie::dsl::EngineHooks& e = *fsm.engine;\n"
        << "    " << (expression == "true" ? "(void)e;\n    " : "") << "return e.TryRow(" << r
        << ", " << expression << ");\n"
        << "  }\n"
        << "};\n";
  }

  out << "\n// Names: ";
  for (std::size_t s = 0; s < model.states.size(); ++s) {
    out << (s ? ", " : "") << "St<" << s << "> " << CommentSafe(model.states[s].name);
  }
  out << ".\n";

  out << "struct Front : msmf::state_machine_def<Front> {\n"
      << "  using no_message_queue = int;     // the Engine queues events (FIFO)\n"
      << "  using no_exception_thrown = int;  // behaviours do not throw\n"
      << "  ::sortie::dsl::EngineHooks* engine = nullptr;\n"
      << "  using initial_state = St<" << model.initial_state << ">;\n";
  const int chunks =
      rows.empty() ? 0 : (static_cast<int>(rows.size()) + kRowsPerChunk - 1) / kRowsPerChunk;
  for (int c = 0; c < chunks; ++c) {
    const int begin = c * kRowsPerChunk;
    const int end = std::min(static_cast<int>(rows.size()), begin + kRowsPerChunk);
    out << "  using Table" << c << " = ::boost::mpl::vector" << (end - begin) << "<\n";
    for (int i = begin; i < end; ++i) {
      const MsmRow& row = rows[static_cast<std::size_t>(i)];
      const Transition& t = model.transitions[static_cast<std::size_t>(row.transition)];
      out << "      msmf::Row<St<" << row.source << ">, Ev<" << row.event << ">, ";
      const std::string r = std::to_string(row.transition);
      const std::string leaf = std::to_string(row.target);
      if (row.fallback) {
        out << "St<" << row.target << ">, ";
        if (t.retry->actions.empty() && t.retry->raises.empty()) {
          out << "msmf::none, ";
        } else {
          out << "FallbackAct<" << r << ">, ";
        }
        if (row.variants > 1) {
          out << "SpentInto<" << r << ", " << leaf << ">>";
        } else {
          out << "Spent<" << r << ">>";
        }
      } else {
        if (t.internal) {
          out << "msmf::none, ";
        } else {
          out << "St<" << row.target << ">, ";
        }
        if (t.actions.empty() && t.raises.empty()) {
          out << "msmf::none, ";
        } else {
          out << "Act<" << r << ">, ";
        }
        if (row.variants == 1) {
          out << "Guard" << r << ">";
        } else if (row.variant == 0) {
          out << "FiresInto<Guard" << r << ", " << r << ", " << leaf << ">>";
        } else {
          out << "AlsoInto<" << r << ", " << leaf << ">>";
        }
      }
      out << (i + 1 < end ? "," : "") << "  // "
          << CommentSafe(model.states[static_cast<std::size_t>(row.source)].name) << " "
          << CommentSafe(model.events[static_cast<std::size_t>(row.event)].name)
          << (row.fallback ? " (retries spent)" : "")
          << (row.variants > 1
                  ? " (history: " +
                        CommentSafe(model.states[static_cast<std::size_t>(row.target)].name) + ")"
                  : "")
          << "\n";
    }
    out << "  >;\n";
  }
  if (chunks == 0) {
    out << "  using transition_table = ::boost::mpl::vector0<>;\n";
  } else {
    // joint_view<T0, joint_view<T1, ...>>
    std::string table = "Table" + std::to_string(chunks - 1);
    for (int c = chunks - 2; c >= 0; --c) {
      table = "::boost::mpl::joint_view<Table" + std::to_string(c) + ", " + table + ">";
    }
    out << "  using transition_table = " << table << ";\n";
  }
  out << "  // A rejected event is the Engine's to record: it knows which rows were tried.\n"
      << "  template <class Fsm, class Event>\n"
      << "  void no_transition(const Event&, Fsm&, int) {}\n"
      << "};\n\n"
      << "using Back = ::boost::msm::back::state_machine<Front>;\n\n"
      << "class Dispatcher final : public ::sortie::dsl::MsmDispatcher {\n"
      << " public:\n"
      << "  explicit Dispatcher(::sortie::dsl::EngineHooks& hooks) { fsm_.engine = &hooks; }\n"
      << "  void Start() override { fsm_.start(); }\n"
      << "  void Dispatch(int event) override {\n"
      << "    switch (event) {\n";
  for (std::size_t e = 0; e < model.events.size(); ++e) {
    out << "      case " << e << ":  // " << CommentSafe(model.events[e].name) << "\n"
        << "        fsm_.process_event(Ev<" << e << ">{});\n"
        << "        return;\n";
  }
  out << "      default:\n"
      << "        return;\n"
      << "    }\n"
      << "  }\n\n"
      << " private:\n"
      << "  Back fsm_;\n"
      << "};\n\n"
      << "inline std::unique_ptr<::sortie::dsl::MsmDispatcher> MakeDispatcher(\n"
      << "    ::sortie::dsl::EngineHooks& hooks) {\n"
      << "  return std::make_unique<Dispatcher>(hooks);\n"
      << "}\n\n"
      << "// The entry app/ lists in its table of compiled machines.\n"
      << "inline const ::sortie::dsl::CompiledMachine kMachine{kMissionName, kFingerprint, "
         "&MakeDispatcher};\n\n"
      << "}  // namespace " << name_space << "\n";
  return out.str();
}

}  // namespace sortie::dsl
