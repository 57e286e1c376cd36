#include "dsl/mission_model.h"

#include <algorithm>

namespace sortie::dsl {

namespace {
template <typename T>
int IndexByName(const std::vector<T>& items, const std::string& name) {
  const auto it = std::find_if(items.begin(), items.end(),
                               [&](const T& item) { return item.name == name; });
  return it == items.end() ? -1 : static_cast<int>(it - items.begin());
}
}  // namespace

int MissionModel::FindState(const std::string& state_name) const {
  return IndexByName(states, state_name);
}

int MissionModel::FindEvent(const std::string& event_name) const {
  return IndexByName(events, event_name);
}

}  // namespace sortie::dsl
