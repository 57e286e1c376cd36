#include "app/trials/diagnosis_observer.h"

#include <optional>
#include <string>

namespace sortie::app {

void PlateContactObserver::Observe(const world::Simulation& simulation) {
  const world::GripperState gripper = simulation.Gripper();
  const bool contact = gripper.switch_pressed || gripper.attached_package.has_value();
  const double now = simulation.time();
  if (contact && !in_contact_) {
    PlateContact started{now, now, -1};
    // Which plate: the attached one, else one the world puts within attach tolerance.
    std::optional<int> index = gripper.attached_package;
    for (int i = 0; !index && i < simulation.package_count(); ++i) {
      if (simulation.WithinAttachTolerance(i)) index = i;
    }
    if (index)
      started.marker = simulation.world().packages[static_cast<std::size_t>(*index)].marker_id;
    contacts_.push_back(started);
  } else if (contact) {
    contacts_.back().end = now;
  }
  in_contact_ = contact;
}

void DriverHealthObserver::Observe(const std::string& driver, const hw::DriverStatus& status,
                                   double now) {
  HealthObservation* last = nullptr;
  for (HealthObservation& seen : observations_) {
    if (seen.driver == driver) last = &seen;
  }
  const bool down = status.health == hw::DriverHealth::kNotResponding;
  if (down && (last == nullptr || last->recovered)) observations_.push_back({driver, now, false});
  if (!down && last != nullptr) last->recovered = true;
}

DiagnosisInputs ObserveDiagnosis(const std::vector<dsl::TraceRecord>& trace,
                                 const PackageTally& packages, const DriverHealthObserver& health,
                                 const PlateContactObserver& plate,
                                 const world::WorldDescription& world,
                                 const world::Simulation& simulation) {
  DiagnosisInputs inputs;
  inputs.trace = &trace;
  inputs.picks = packages.picks;
  inputs.health = health.observations();
  inputs.plate_contacts = plate.contacts();
  inputs.plate_contacts_observed = true;
  for (int i = 0; i < simulation.package_count(); ++i) {
    const world::Package& package = world.packages[static_cast<std::size_t>(i)];
    const std::optional<int> slot = simulation.PackageSlot(i);
    const Eigen::Vector3d at = simulation.PackageState(i).pose.translation();
    const world::Slot* resting = slot ? world.FindSlot(*slot) : nullptr;
    inputs.packages.push_back(
        {package.marker_id, slot && *slot == package.destination_slot, world.InPickArea(at),
         (resting != nullptr ? "in slot " + resting->name + ", " : std::string()) + "at (" +
             std::to_string(at.x()) + ", " + std::to_string(at.y()) + ", " +
             std::to_string(at.z()) + ") m"});
  }
  return inputs;
}

}  // namespace sortie::app
