// The health every hardware driver reports, and the result of every command. Internal actions
// (`while tracking_lost(for: 0.5 s)`, `while battery_below(20 %)`) and the robot system's
// connectors read these values; nothing in the control loop throws.
//
// Times are seconds on the caller's clock (sim time in simulation, the hardware clock on a
// robot), never the system clock.
#pragma once

#include <limits>
#include <string_view>

namespace sortie::hw {

enum class DriverHealth {
  kOk,             // data fresh and within specification
  kDegraded,       // working with reduced quality (dropouts, stale samples inside the timeout)
  kNotResponding,  // no data for longer than the driver's timeout
  kFault,          // the device reports a failure (or a fault is injected)
};

struct DriverStatus {
  DriverHealth health = DriverHealth::kOk;
  // Time of the last good data from the device, s; -inf before the first.
  double last_update_s = -std::numeric_limits<double>::infinity();
  // Why, when not kOk: static text naming the condition ("no frames within timeout"), so that
  // reporting status never allocates.
  std::string_view reason = "";

  bool ok() const { return health == DriverHealth::kOk; }
  // Usable data: ok or degraded.
  bool usable() const { return health == DriverHealth::kOk || health == DriverHealth::kDegraded; }
};

enum class CommandResult {
  kAccepted,
  kRejectedNoComputerControl,  // the autopilot has not granted control to the computer
  kRejectedWrongMode,          // e.g. RPYT while landed, take-off while airborne
  kRejectedInvalid,            // non-finite or out-of-range values
  kRejectedNotPowered,         // the device is powered off
  kRejectedNotResponding,      // the driver lost its device
};

std::string_view ToString(DriverHealth health);
std::string_view ToString(CommandResult result);

}  // namespace sortie::hw
