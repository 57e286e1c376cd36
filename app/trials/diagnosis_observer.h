// What the failure diagnosis (app/trials/failure_diagnosis.h) is given, gathered in one place
// from what a simulated trial observed: the behaviours' trace, the drivers' health as the robot
// saw it, the world's physics at the gripper face during the trial, and where the packages rest
// at the end. Like the diagnosis, this file and its .cc must not include or read the fault
// injector's record; tests/app/trials/failure_diagnosis_test.cc fails if they do.
// (The trial runner reads that record for the injected_faults table; it hands these observers
// only the world, the drivers' statuses and the trace.)
#pragma once

#include <string>
#include <vector>

#include "app/trials/failure_diagnosis.h"
#include "app/trials/pick_observer.h"
#include "dsl/trace.h"
#include "hw/driver_status.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::app {

// The times a package's plate lay against the gripper face, from the world after each physics
// step: world::Simulation::Gripper()'s switch_pressed (the world's own contact test, not the
// switch driver's reading, which a stuck switch changes) or an attached package.
class PlateContactObserver {
 public:
  // Call after every physics step; reads the world only.
  void Observe(const world::Simulation& simulation);
  // In time order; the last one ends at the last observed step if still in contact.
  const std::vector<PlateContact>& contacts() const { return contacts_; }

 private:
  std::vector<PlateContact> contacts_;
  bool in_contact_ = false;
};

// Each time the robot saw a driver stop responding, and whether it came back.
class DriverHealthObserver {
 public:
  // `driver`: kCameraDriver, kMotionCaptureDriver; `now` on the mission clock.
  void Observe(const std::string& driver, const hw::DriverStatus& status, double now);
  const std::vector<HealthObservation>& observations() const { return observations_; }

 private:
  std::vector<HealthObservation> observations_;
};

// The diagnosis's inputs: `trace` (kept by pointer: it must outlive the result), the pick records
// of `packages`, the health and plate-contact observations, and where each package of `world`
// rests in `simulation` now (in its destination slot, in the pick area, where).
DiagnosisInputs ObserveDiagnosis(const std::vector<dsl::TraceRecord>& trace,
                                 const PackageTally& packages, const DriverHealthObserver& health,
                                 const PlateContactObserver& plate,
                                 const world::WorldDescription& world,
                                 const world::Simulation& simulation);

}  // namespace sortie::app
