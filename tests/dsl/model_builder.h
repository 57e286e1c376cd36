// Builds MissionModels by hand for engine tests and benchmarks, the way the checker would:
// behaviour ids by first use, dispatch tables in the documented order (a state's own rows in file
// order, then group and `any` rows in file order). Guards are written as text over bare names:
// "a && !b || (c && d)".
#pragma once

#include <cctype>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "dsl/mission_model.h"

namespace sortie::dsl::testing {

class ModelBuilder {
 public:
  explicit ModelBuilder(std::string name) { model_.name = std::move(name); }

  ModelBuilder& Event(const std::string& name, std::vector<Parameter> parameters = {}) {
    dsl::Event e;
    e.name = name;
    e.parameters = std::move(parameters);
    model_.events.push_back(std::move(e));
    return *this;
  }

  // Declares a state (the first declared is the initial state unless Initial() says otherwise).
  ModelBuilder& State(const std::string& name, bool is_final = false) {
    dsl::State s;
    s.name = name;
    s.is_final = is_final;
    model_.states.push_back(std::move(s));
    current_state_ = static_cast<int>(model_.states.size()) - 1;
    if (model_.initial_state < 0) model_.initial_state = 0;
    return *this;
  }
  // Declares a sub-state of composite `parent` (declared before); the first sub-state declared
  // is the composite's initial sub-state unless InitialChild() says otherwise.
  ModelBuilder& SubState(const std::string& parent, const std::string& name,
                         bool is_final = false) {
    const int p = StateIndex(parent);
    State(name, is_final);
    model_.states.back().parent = p;
    dsl::State& composite = model_.states[static_cast<std::size_t>(p)];
    composite.children.push_back(current_state_);
    if (composite.initial_child < 0) composite.initial_child = current_state_;
    return *this;
  }
  ModelBuilder& InitialChild(const std::string& parent, const std::string& child) {
    model_.states[static_cast<std::size_t>(StateIndex(parent))].initial_child = StateIndex(child);
    return *this;
  }
  ModelBuilder& Entry(const std::string& call, std::vector<Value> arguments = {}) {
    Current().entry.push_back(Call(call, std::move(arguments)));
    return *this;
  }
  ModelBuilder& Exit(const std::string& call, std::vector<Value> arguments = {}) {
    Current().exit.push_back(Call(call, std::move(arguments)));
    return *this;
  }
  ModelBuilder& While(const std::string& call, const std::string& event,
                      std::vector<Value> arguments = {}) {
    Current().internal_actions.push_back({Call(call, std::move(arguments)), EventIndex(event)});
    return *this;
  }
  ModelBuilder& Timeout(double seconds, const std::string& event) {
    Current().timeout = dsl::Timeout{seconds, EventIndex(event), {}};
    return *this;
  }

  ModelBuilder& Group(const std::string& name, const std::vector<std::string>& states) {
    dsl::Group g;
    g.name = name;
    for (const auto& s : states) g.states.push_back(StateIndex(s));
    model_.groups.push_back(std::move(g));
    return *this;
  }

  ModelBuilder& Initial(const std::string& state) {
    model_.initial_state = StateIndex(state);
    return *this;
  }

  // A row from a state. Follow with Guard/Actions/Retry/Internal.
  ModelBuilder& Row(const std::string& from, const std::string& event, const std::string& to) {
    return AddRow(Transition::SourceKind::kState, StateIndex(from), event, to);
  }
  ModelBuilder& GroupRow(const std::string& group, const std::string& event,
                         const std::string& to) {
    return AddRow(Transition::SourceKind::kGroup, GroupIndex(group), event, to);
  }
  ModelBuilder& AnyRow(const std::string& event, const std::string& to) {
    return AddRow(Transition::SourceKind::kAny, -1, event, to);
  }
  // An internal row of a state: actions only, no exit/entry.
  ModelBuilder& InternalRow(const std::string& state, const std::string& event) {
    AddRow(Transition::SourceKind::kState, StateIndex(state), event, state);
    model_.transitions.back().internal = true;
    return *this;
  }
  ModelBuilder& Guard(const std::string& text) {
    dsl::Guard g;
    g.text = text;
    std::size_t position = 0;
    ParseOr(text, position, g);
    if (position != text.size()) Fail("bad guard text: " + text);
    model_.transitions.back().guard = std::move(g);
    return *this;
  }
  ModelBuilder& Actions(const std::vector<std::string>& calls) {
    for (const auto& c : calls) model_.transitions.back().actions.push_back(Call(c, {}));
    return *this;
  }
  ModelBuilder& Action(const std::string& call, std::vector<Value> arguments) {
    model_.transitions.back().actions.push_back(Call(call, std::move(arguments)));
    return *this;
  }
  ModelBuilder& Retry(int attempts, const std::string& fallback) {
    model_.transitions.back().retry = dsl::Retry{attempts, StateIndex(fallback), {}};
    model_.transitions.back().recovery = true;
    return *this;
  }
  // `retry NAME N then F`: rows naming one counter share it.
  ModelBuilder& Retry(const std::string& counter, int attempts, const std::string& fallback) {
    Retry(attempts, fallback);
    int index = -1;
    for (std::size_t c = 0; c < model_.retry_counters.size(); ++c) {
      if (model_.retry_counters[c].name == counter) index = static_cast<int>(c);
    }
    if (index < 0) {
      index = static_cast<int>(model_.retry_counters.size());
      model_.retry_counters.push_back({counter, {}});
    }
    model_.retry_counters[static_cast<std::size_t>(index)].rows.push_back(
        static_cast<int>(model_.transitions.size()) - 1);
    model_.transitions.back().retry->counter = index;
    return *this;
  }
  // `then F / calls`: the last row's fallback actions.
  ModelBuilder& FallbackActions(const std::vector<std::string>& calls) {
    for (const auto& c : calls) model_.transitions.back().retry->actions.push_back(Call(c, {}));
    return *this;
  }
  // `raise E` in the last row's actions (or, with fallback = true, its fallback's).
  ModelBuilder& Raise(const std::string& event, bool fallback = false) {
    EventRaise raise;
    raise.event = EventIndex(event);
    (fallback ? model_.transitions.back().retry->raises : model_.transitions.back().raises)
        .push_back(std::move(raise));
    return *this;
  }

  MissionModel Build() const {
    MissionModel m = model_;
    for (std::size_t s = 0; s < m.states.size(); ++s) {
      for (int g = 0; g < static_cast<int>(m.groups.size()); ++g) {
        for (int member : m.groups[static_cast<std::size_t>(g)].states) {
          if (member == static_cast<int>(s)) m.states[s].groups.push_back(g);
        }
      }
    }
    // Composite targets and fallbacks enter their initial leaf; the initial state too.
    const auto leaf = [&](int s) {
      while (s >= 0 && !m.states[static_cast<std::size_t>(s)].children.empty()) {
        s = m.states[static_cast<std::size_t>(s)].initial_child;
      }
      return s;
    };
    m.initial_state = leaf(m.initial_state);
    for (Transition& t : m.transitions) {
      if (t.internal) {
        if (t.source_kind == Transition::SourceKind::kState &&
            !m.states[static_cast<std::size_t>(t.source)].children.empty()) {
          t.target = -1;
        }
      } else {
        t.declared_target = t.target;
        t.target = leaf(t.target);
      }
      if (t.retry) {
        t.retry->declared_fallback = t.retry->fallback_state;
        t.retry->fallback_state = leaf(t.retry->fallback_state);
      }
    }
    // Per leaf: its own rows, then each enclosing composite's (innermost first), then group
    // and `any` rows, each in file order.
    m.dispatch.assign(m.states.size(), std::vector<std::vector<int>>(m.events.size()));
    for (std::size_t s = 0; s < m.states.size(); ++s) {
      if (!m.states[s].children.empty()) continue;
      for (int x = static_cast<int>(s); x >= 0; x = m.states[static_cast<std::size_t>(x)].parent) {
        for (std::size_t r = 0; r < m.transitions.size(); ++r) {
          const Transition& t = m.transitions[r];
          if (t.source_kind == Transition::SourceKind::kState && t.source == x) {
            m.dispatch[s][static_cast<std::size_t>(t.event)].push_back(static_cast<int>(r));
          }
        }
      }
      for (std::size_t r = 0; r < m.transitions.size(); ++r) {
        const Transition& t = m.transitions[r];
        bool applies = t.source_kind == Transition::SourceKind::kAny;
        if (t.source_kind == Transition::SourceKind::kGroup) {
          for (int member : m.groups[static_cast<std::size_t>(t.source)].states) {
            applies = applies || member == static_cast<int>(s);
          }
        }
        if (applies) {
          m.dispatch[s][static_cast<std::size_t>(t.event)].push_back(static_cast<int>(r));
        }
      }
    }
    return m;
  }

 private:
  [[noreturn]] static void Fail(const std::string& message) {
    std::cerr << "ModelBuilder: " << message << "\n";
    std::abort();
  }
  dsl::State& Current() {
    if (current_state_ < 0) Fail("no state declared");
    return model_.states[static_cast<std::size_t>(current_state_)];
  }
  int StateIndex(const std::string& name) const {
    const int i = model_.FindState(name);
    if (i < 0) Fail("unknown state " + name);
    return i;
  }
  int EventIndex(const std::string& name) const {
    const int i = model_.FindEvent(name);
    if (i < 0) Fail("unknown event " + name);
    return i;
  }
  int GroupIndex(const std::string& name) const {
    for (std::size_t g = 0; g < model_.groups.size(); ++g) {
      if (model_.groups[g].name == name) return static_cast<int>(g);
    }
    Fail("unknown group " + name);
  }
  BehaviourCall Call(const std::string& name, std::vector<Value> arguments) {
    auto [it, inserted] = behaviour_ids_.emplace(name, static_cast<int>(behaviour_ids_.size()));
    (void)inserted;
    BehaviourCall c;
    c.name = name;
    c.behaviour = it->second;
    c.arguments = std::move(arguments);
    return c;
  }
  ModelBuilder& AddRow(Transition::SourceKind kind, int source, const std::string& event,
                       const std::string& to) {
    Transition t;
    t.source_kind = kind;
    t.source = source;
    t.event = EventIndex(event);
    t.target = StateIndex(to);
    model_.transitions.push_back(std::move(t));
    return *this;
  }

  // Guard text grammar: or := and ('||' and)*; and := unary ('&&' unary)*;
  // unary := '!' unary | '(' or ')' | name.
  static void SkipSpaces(const std::string& text, std::size_t& p) {
    while (p < text.size() && text[p] == ' ') ++p;
  }
  int ParseOr(const std::string& text, std::size_t& p, dsl::Guard& g) {
    int left = ParseAnd(text, p, g);
    SkipSpaces(text, p);
    while (text.compare(p, 2, "||") == 0) {
      p += 2;
      const int right = ParseAnd(text, p, g);
      g.nodes.push_back({GuardNode::Kind::kOr, -1, left, right});
      left = static_cast<int>(g.nodes.size()) - 1;
      SkipSpaces(text, p);
    }
    return left;
  }
  int ParseAnd(const std::string& text, std::size_t& p, dsl::Guard& g) {
    int left = ParseUnary(text, p, g);
    SkipSpaces(text, p);
    while (text.compare(p, 2, "&&") == 0) {
      p += 2;
      const int right = ParseUnary(text, p, g);
      g.nodes.push_back({GuardNode::Kind::kAnd, -1, left, right});
      left = static_cast<int>(g.nodes.size()) - 1;
      SkipSpaces(text, p);
    }
    return left;
  }
  int ParseUnary(const std::string& text, std::size_t& p, dsl::Guard& g) {
    SkipSpaces(text, p);
    if (p < text.size() && text[p] == '!') {
      ++p;
      const int operand = ParseUnary(text, p, g);
      g.nodes.push_back({GuardNode::Kind::kNot, -1, operand, -1});
      return static_cast<int>(g.nodes.size()) - 1;
    }
    if (p < text.size() && text[p] == '(') {
      ++p;
      const int inner = ParseOr(text, p, g);
      SkipSpaces(text, p);
      if (p >= text.size() || text[p] != ')') Fail("missing ) in guard " + text);
      ++p;
      return inner;
    }
    const std::size_t start = p;
    while (p < text.size() &&
           (std::isalnum(static_cast<unsigned char>(text[p])) || text[p] == '_')) {
      ++p;
    }
    if (p == start) Fail("expected a name in guard " + text);
    g.calls.push_back(Call(text.substr(start, p - start), {}));
    g.nodes.push_back({GuardNode::Kind::kCall, static_cast<int>(g.calls.size()) - 1, -1, -1});
    return static_cast<int>(g.nodes.size()) - 1;
  }

  MissionModel model_;
  int current_state_ = -1;
  std::map<std::string, int> behaviour_ids_;
};

}  // namespace sortie::dsl::testing
