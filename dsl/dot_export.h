// Graphviz DOT of a checked mission, in the style of the thesis's Figure 6.9: states as rounded
// boxes listing entry/exit actions, internal actions and the timeout; groups as (nested)
// clusters; edges labelled `Event [guard] / actions`; recovery rows red, operator events green,
// retries (and the fallback edge taken when they run out) and internal rows visible.
#pragma once

#include <string>

#include "dsl/mission_model.h"
#include "dsl/vocabulary.h"

namespace sortie::dsl {

// `vocabulary` must be the one the model was checked against (for parameter names and defaults;
// arguments equal to their default are not drawn).
std::string MissionToDot(const MissionModel& model, const Vocabulary& vocabulary);

// `name(p: 0.05 m, q: 2 s)` with SI units (ratios as %), arguments equal to their default
// omitted; the form used in graphs and traces.
std::string FormatCall(const BehaviourCall& call, const Vocabulary& vocabulary);

// A value in SI with its unit symbol: `0.05 m`, `30 %`, `3`, `true`, `"text"`.
std::string FormatValue(const Value& value);

}  // namespace sortie::dsl
