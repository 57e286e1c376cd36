#include "dsl/mission_model.h"

#include <iterator>

#include "dsl/dimension_text.h"

#include <algorithm>

namespace sortie::dsl {

namespace {
template <typename T>
int IndexByName(const std::vector<T>& items, const std::string& name) {
  const auto it =
      std::find_if(items.begin(), items.end(), [&](const T& item) { return item.name == name; });
  return it == items.end() ? -1 : static_cast<int>(it - items.begin());
}
}  // namespace

const DimensionText& TextOf(Dimension dimension) {
  static const DimensionText kNone{"a plain number", "", "", "", 1.0};
  static const DimensionText kTable[] = {
      /* kNone */ kNone,
      /* kLength */ {"a length", "m, cm, mm", "m", "m", 1.0},
      /* kTime */ {"a duration", "s, ms, min", "s", "s", 1.0},
      /* kFrequency */ {"a frequency", "Hz", "Hz", "Hz", 1.0},
      /* kRatio */ {"a percentage", "%", "ratio", "%", 100.0},
      /* kAngle */ {"an angle", "rad, deg", "rad", "rad", 1.0},
      /* kSpeed */ {"a speed", "m/s, cm/s", "m/s", "m/s", 1.0},
      /* kAngularSpeed */ {"an angular speed", "rad/s, deg/s", "rad/s", "rad/s", 1.0},
  };
  const auto index = static_cast<std::size_t>(dimension);
  return index < std::size(kTable) ? kTable[index] : kNone;
}

const char* DimensionPhrase(Dimension dimension) { return TextOf(dimension).phrase; }

const char* TypePhrase(ValueType type) {
  switch (type) {
    case ValueType::kNumber:
      return "a number";
    case ValueType::kInteger:
      return "an integer";
    case ValueType::kBoolean:
      return "a boolean";
    case ValueType::kString:
      return "a string";
  }
  return "a value";
}

int MissionModel::FindState(const std::string& state_name) const {
  return IndexByName(states, state_name);
}

bool MissionModel::Contains(int ancestor, int state) const {
  for (int s = state; s >= 0; s = states[static_cast<std::size_t>(s)].parent) {
    if (s == ancestor) return true;
  }
  return false;
}

int MissionModel::FindEvent(const std::string& event_name) const {
  return IndexByName(events, event_name);
}

}  // namespace sortie::dsl
