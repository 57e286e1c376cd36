#include "dsl/dot_export.h"
#include "dsl/dimension_text.h"

#include <algorithm>
#include <cstdio>
#include <functional>

namespace sortie::dsl {

namespace {

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

// Escapes text for a double-quoted DOT string; '\n' in `text` becomes a left-justified break.
std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\l";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Quote(const std::string& text) { return "\"" + Escape(text) + "\""; }

const char* kRecoveryColour = "#d62728";
const char* kOperatorColour = "#2ca02c";

}  // namespace

std::string FormatValue(const Value& value) {
  switch (value.type) {
    case ValueType::kInteger:
      return std::to_string(value.integer);
    case ValueType::kBoolean:
      return value.boolean ? "true" : "false";
    case ValueType::kString:
      return "\"" + value.text + "\"";
    case ValueType::kNumber:
      break;
  }
  const DimensionText& text = TextOf(value.dimension);
  if (value.dimension == Dimension::kNone) return Number(value.number);
  return Number(value.number * text.display_scale) + " " + text.display_unit;
}

std::string FormatCall(const BehaviourCall& call, const Vocabulary& vocabulary) {
  std::string text = call.name;
  if (call.behaviour < 0 || static_cast<std::size_t>(call.behaviour) >= vocabulary.size()) {
    return text;
  }
  const BehaviourSignature& signature = vocabulary.Get(call.behaviour);
  std::string arguments;
  for (std::size_t i = 0; i < call.arguments.size() && i < signature.parameters.size(); ++i) {
    const Parameter& parameter = signature.parameters[i];
    if (parameter.default_value && *parameter.default_value == call.arguments[i]) continue;
    if (!arguments.empty()) arguments += ", ";
    arguments += parameter.name + ": " + FormatValue(call.arguments[i]);
  }
  if (!arguments.empty()) text += "(" + arguments + ")";
  return text;
}

std::string MissionToDot(const MissionModel& model, const Vocabulary& vocabulary) {
  const auto calls = [&](const std::vector<BehaviourCall>& list) {
    std::string text;
    for (const BehaviourCall& call : list) {
      if (!text.empty()) text += ", ";
      text += FormatCall(call, vocabulary);
    }
    return text;
  };
  const auto event_name = [&](int event) {
    return event >= 0 && static_cast<std::size_t>(event) < model.events.size()
               ? model.events[event].name
               : std::string("?");
  };
  const auto is_composite = [&](int state) { return !model.states[state].children.empty(); };
  // A composite is a cluster; edges to and from it attach to a point inside (lhead/ltail).
  const auto state_id = [&](int state) {
    return is_composite(state) ? Quote("__in_" + model.states[state].name)
                               : Quote(model.states[state].name);
  };
  const auto cluster_of = [&](int state) {
    return Quote("cluster_state_" + model.states[state].name);
  };
  // A composite with shallow history holds an H node (UML's history pseudostate): rows that enter
  // the composite point at it, and it points (dashed) at the initial sub-state of a first entry.
  const auto history_of = [&](int state) {
    return is_composite(state) && model.states[state].history;
  };
  const auto history_id = [&](int state) { return Quote("__H_" + model.states[state].name); };
  // Where an edge entering `state` ends, and its lhead attribute (", lhead=..." or "").
  const auto entry_point = [&](int state, std::string& lhead) {
    lhead.clear();
    if (history_of(state)) return history_id(state);
    if (is_composite(state)) lhead = ", lhead=" + cluster_of(state);
    return state_id(state);
  };

  std::string out = "digraph " + Quote(model.name) + " {\n";
  out += "  rankdir=TB;\n  newrank=true;\n  compound=true;\n";
  out += "  graph [fontname=\"Helvetica\", fontsize=11, labeljust=l];\n";
  out += "  node [shape=box, style=\"rounded\", fontname=\"Helvetica\", fontsize=10];\n";
  out += "  edge [fontname=\"Helvetica\", fontsize=9];\n";
  out += "  __start [shape=point, width=0.15, label=\"\"];\n";

  // States, placed in the smallest group containing them; groups nest when one contains another.
  const std::size_t group_count = model.groups.size();
  const auto contains = [&](std::size_t outer, std::size_t inner) {
    const auto& a = model.groups[outer].states;
    return std::all_of(model.groups[inner].states.begin(), model.groups[inner].states.end(),
                       [&](int s) { return std::find(a.begin(), a.end(), s) != a.end(); });
  };
  std::vector<int> parent(group_count, -1);
  for (std::size_t g = 0; g < group_count; ++g) {
    for (std::size_t h = 0; h < group_count; ++h) {
      if (g == h || !contains(h, g)) continue;
      if (model.groups[h].states.size() == model.groups[g].states.size() && h > g) continue;
      if (parent[g] < 0 || model.groups[h].states.size() < model.groups[parent[g]].states.size()) {
        parent[g] = static_cast<int>(h);
      }
    }
  }
  std::vector<int> home(model.states.size(), -1);
  for (std::size_t s = 0; s < model.states.size(); ++s) {
    if (model.states[s].parent >= 0) continue;  // drawn inside its composite's cluster
    for (int g : model.states[s].groups) {
      if (home[s] < 0 || model.groups[g].states.size() < model.groups[home[s]].states.size()) {
        home[s] = g;
      }
    }
  }
  std::function<std::string(std::size_t, const std::string&)> state_node;
  const auto out_composite = [&](std::size_t s, const std::string& indent,
                                 const std::string& label) {
    out += indent + "subgraph " + cluster_of(static_cast<int>(s)) + " {\n";
    out += indent + "  label=" + Quote(label) + "; style=\"rounded\"; color=\"#333333\";\n";
    out += indent + "  " + state_id(static_cast<int>(s)) +
           " [shape=point, width=0.05, style=invis, label=\"\"];\n";
    if (history_of(static_cast<int>(s))) {
      out += indent + "  " + history_id(static_cast<int>(s)) +
             " [shape=circle, label=\"H\", width=0.3, height=0.3, fixedsize=true, "
             "fontsize=10, tooltip=\"shallow history: re-entry resumes the last sub-state\"];\n";
    }
    for (int child : model.states[s].children) {
      out += state_node(static_cast<std::size_t>(child), indent + "  ");
    }
    out += indent + "}\n";
  };
  state_node = [&](std::size_t s, const std::string& indent) -> std::string {
    const State& state = model.states[s];
    std::string label = state.name + "\n";
    if (!state.entry.empty()) label += "entry / " + calls(state.entry) + "\n";
    if (!state.exit.empty()) label += "exit / " + calls(state.exit) + "\n";
    for (const InternalAction& action : state.internal_actions) {
      label +=
          "while " + FormatCall(action.call, vocabulary) + " => " + event_name(action.event) + "\n";
    }
    if (state.timeout) {
      label += "timeout " + Number(state.timeout->seconds) + " s => " +
               event_name(state.timeout->event) + "\n";
    }
    if (is_composite(static_cast<int>(s))) {
      // A solid cluster labelled with the composite's own actions, holding its sub-states.
      std::string text = label;
      out_composite(s, indent, text);
      return std::string();
    }
    std::string attributes = "label=" + Quote(label);
    if (state.is_final) attributes += ", peripheries=2";
    if (state.is_safe) attributes += ", style=\"rounded,filled\", fillcolor=\"#e8f0fe\"";
    if (static_cast<int>(s) == model.initial_state) attributes += ", penwidth=2";
    return indent + state_id(static_cast<int>(s)) + " [" + attributes + "];\n";
  };
  std::function<void(int, const std::string&)> emit_group = [&](int g, const std::string& indent) {
    const Group& group = model.groups[g];
    out += indent + "subgraph " + Quote("cluster_" + group.name) + " {\n";
    out += indent + "  label=" +
           Quote(std::string(group.airborne ? "airborne group " : "group ") + group.name) +
           ";\n  " + indent + "style=\"dashed,rounded\"; color=\"#888888\";\n";
    for (std::size_t h = 0; h < group_count; ++h) {
      if (parent[h] == g) emit_group(static_cast<int>(h), indent + "  ");
    }
    for (std::size_t s = 0; s < model.states.size(); ++s) {
      if (home[s] == g && model.states[s].parent < 0) out += state_node(s, indent + "  ");
    }
    out += indent + "}\n";
  };
  for (std::size_t g = 0; g < group_count; ++g) {
    if (parent[g] < 0) emit_group(static_cast<int>(g), "  ");
  }
  for (std::size_t s = 0; s < model.states.size(); ++s) {
    if (home[s] < 0 && model.states[s].parent < 0) out += state_node(s, "  ");
  }
  if (model.initial_state >= 0) out += "  __start -> " + state_id(model.initial_state) + ";\n";
  for (std::size_t s = 0; s < model.states.size(); ++s) {
    const int initial = model.states[s].initial_child;
    if (!history_of(static_cast<int>(s)) || initial < 0) continue;
    std::string lhead;
    const std::string to = entry_point(initial, lhead);
    out += "  " + history_id(static_cast<int>(s)) + " -> " + to +
           " [style=dashed, label=\"first entry\\l\"" + lhead + "];\n";
  }

  // Pseudo-nodes for `any` and `any GROUP` sources.
  std::vector<bool> any_node(group_count + 1, false);
  const auto source_node = [&](const Transition& row) -> std::string {
    if (row.source_kind == Transition::SourceKind::kState) return state_id(row.source);
    const std::size_t slot =
        row.source_kind == Transition::SourceKind::kAny ? group_count : row.source;
    const std::string name = row.source_kind == Transition::SourceKind::kAny
                                 ? std::string("any")
                                 : "any " + model.groups[row.source].name;
    if (!any_node[slot]) {
      any_node[slot] = true;
      out += "  " + Quote("__" + name) + " [label=" + Quote(name) +
             ", shape=box, style=\"dashed,rounded\", color=\"#888888\"];\n";
    }
    return Quote("__" + name);
  };

  for (const Transition& row : model.transitions) {
    const Event& event = model.events[row.event];
    std::string label = event.name;
    if (row.guard) label += " [" + row.guard->text + "]";
    if (!row.actions.empty()) label += " / " + calls(row.actions);
    if (row.retry) label += "\nretry " + std::to_string(row.retry->max_attempts);
    if (row.internal) label = "internal: " + label;
    std::string attributes = "label=" + Quote(label + "\n");
    std::string colour;
    if (row.recovery) {
      colour = kRecoveryColour;
    } else if (event.operator_event) {
      colour = kOperatorColour;
    }
    if (!colour.empty()) attributes += ", color=\"" + colour + "\", fontcolor=\"" + colour + "\"";
    if (row.internal) attributes += ", style=dashed";
    const std::string from = source_node(row);
    std::string to;
    const int named_target = row.declared_target >= 0 ? row.declared_target : row.target;
    if (row.source_kind == Transition::SourceKind::kState && is_composite(row.source)) {
      attributes += ", ltail=" + cluster_of(row.source);
    }
    if (!row.internal) {
      std::string lhead;
      to = entry_point(named_target, lhead);
      attributes += lhead;
    } else if (row.source_kind == Transition::SourceKind::kState) {
      to = from;
    } else {
      to = from;  // an internal row of a group: drawn as a loop on the group's pseudo-node
    }
    out += "  " + from + " -> " + to + " [" + attributes + "];\n";
    if (row.retry && row.retry->fallback_state >= 0) {
      const int fallback = row.retry->declared_fallback >= 0 ? row.retry->declared_fallback
                                                             : row.retry->fallback_state;
      std::string lhead;
      const std::string to_fallback = entry_point(fallback, lhead);
      out +=
          "  " + from + " -> " + to_fallback + " [label=" +
          Quote(event.name + " after " + std::to_string(row.retry->max_attempts) + " retries\n") +
          ", color=\"" + kRecoveryColour + "\", fontcolor=\"" + kRecoveryColour +
          "\", style=dotted" + lhead + "];\n";
    }
  }
  out += "}\n";
  return out;
}

}  // namespace sortie::dsl
