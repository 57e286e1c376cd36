#include "app/trials/pick_observer.h"

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "app/behaviours/behaviour_notes.h"

namespace sortie::app {

namespace {

// The integer after `prefix` at the start of `text` ("marker 12 effector ..." -> 12).
std::optional<int> LeadingId(std::string_view text, std::string_view prefix) {
  if (text.substr(0, prefix.size()) != prefix) return std::nullopt;
  std::size_t i = prefix.size();
  if (i >= text.size() || text[i] < '0' || text[i] > '9') return std::nullopt;
  int id = 0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') id = id * 10 + (text[i++] - '0');
  return id;
}

std::string DestinationSlotName(const world::WorldDescription& world, int marker) {
  for (const world::Package& package : world.packages) {
    if (package.marker_id != marker) continue;
    for (const world::Slot& slot : world.slots) {
      if (slot.id == package.destination_slot) return slot.name;
    }
    return std::to_string(package.destination_slot);
  }
  return "";
}

}  // namespace

std::vector<PickRecord> PicksFromTrace(const std::vector<dsl::TraceRecord>& trace,
                                       const world::WorldDescription& world,
                                       const std::function<bool(double, int)>& held_physically) {
  std::vector<PickRecord> picks;
  int open = -1;  // the cycle in progress
  double cycle_start = 0.0;
  std::optional<int> held;
  for (const dsl::TraceRecord& record : trace) {
    if (record.kind != dsl::TraceRecord::Kind::kNote) continue;
    const std::string_view what = record.event;
    const std::string_view detail = record.detail;
    if (what == note::kVisualServoPrePick) {
      const auto marker = LeadingId(detail, note::kMarkerPrefix);
      if (!marker) continue;  // refused: no package in view
      if (open < 0 || picks[open].object_marker != *marker) {
        // A package dropped earlier is picked again: its record counts the new attempt.
        open = -1;
        for (std::size_t i = 0; i < picks.size(); ++i) {
          if (picks[i].object_marker == *marker && !picks[i].place_time) {
            open = static_cast<int>(i);
          }
        }
        if (open >= 0) cycle_start = record.time;
      }
      if (open < 0) {
        PickRecord pick;
        pick.object_marker = *marker;
        pick.destination_slot = DestinationSlotName(world, *marker);
        picks.push_back(pick);
        open = static_cast<int>(picks.size()) - 1;
        cycle_start = record.time;
      }
    } else if (what == note::kPokeGrasp) {
      // A poke that refused (no package selected, its marker not in view) moved nothing.
      if (detail.rfind(note::kRefused, 0) != 0 && open >= 0) ++picks[open].attempts;
    } else if (what == note::kGripperEngaged) {
      const auto marker = LeadingId(detail, note::kPackagePrefix);
      if (marker && !held && held_physically(record.time, *marker)) {
        held = marker;
        if (open >= 0) picks[open].pick_time = record.time - cycle_start;
      }
    } else if (what == note::kGripperRelease) {
      if (detail.rfind(note::kRefused, 0) == 0) continue;  // the gripper kept the package
      if (held && open >= 0) picks[open].place_time = record.time - cycle_start;
      held.reset();
      open = -1;
    } else if (what == note::kObjectDropped) {
      held.reset();
      open = -1;
    }
  }
  return picks;
}

std::vector<TimeInterval> PickingIntervals(const std::vector<dsl::TraceRecord>& trace) {
  std::vector<TimeInterval> intervals;
  std::optional<double> open;  // start of the attempt in progress
  const auto close = [&](double t) {
    if (open && t > *open) intervals.push_back({*open, t});
    open.reset();
  };
  for (const dsl::TraceRecord& record : trace) {
    if (record.kind != dsl::TraceRecord::Kind::kNote) continue;
    const std::string_view what = record.event;
    if (what == note::kVisualServoPrePick) {
      close(record.time);
      if (LeadingId(record.detail, note::kMarkerPrefix)) open = record.time;  // not "refused: ..."
    } else if (what == note::kGripperEngaged || what == note::kAbortControllers ||
               what == note::kObjectDropped || what == note::kGripperRelease) {
      close(record.time);
    }
  }
  if (!trace.empty()) close(trace.back().time);
  return intervals;
}

PackageTally ObservePackages(const std::vector<dsl::TraceRecord>& trace,
                             const world::WorldDescription& world,
                             const world::Simulation& simulation,
                             const std::vector<PlateContact>& contacts) {
  PackageTally tally;
  tally.total = static_cast<int>(world.packages.size());
  // The switch's word that a package is held counts only where the world had a plate against
  // the gripper face then (a switch stuck closed reports a plate that is not there).
  tally.picks = PicksFromTrace(trace, world, [&contacts](double time, int) {
    for (const PlateContact& contact : contacts) {
      if (contact.end >= time - kSwitchLag && contact.start <= time) return true;
    }
    return false;
  });
  std::vector<bool> in_slot(world.packages.size(), false);
  for (int i = 0; i < simulation.package_count(); ++i) {
    const auto slot = simulation.PackageSlot(i);
    in_slot[i] = slot && *slot == world.packages[i].destination_slot;
    if (in_slot[i]) ++tally.placed;
  }
  for (PickRecord& pick : tally.picks) {
    for (std::size_t i = 0; i < world.packages.size(); ++i) {
      if (world.packages[i].marker_id == pick.object_marker) {
        pick.success = in_slot[i] && pick.place_time.has_value();
      }
    }
  }
  return tally;
}

void RecordPackages(const PackageTally& packages, TrialResult* result) {
  result->picks = packages.picks;
  result->packages_placed = packages.placed;
  result->packages_total = packages.total;
}

}  // namespace sortie::app
