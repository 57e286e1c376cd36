#include "hw/driver_status.h"

namespace sortie::hw {

std::string_view ToString(DriverHealth health) {
  switch (health) {
    case DriverHealth::kOk:
      return "ok";
    case DriverHealth::kDegraded:
      return "degraded";
    case DriverHealth::kNotResponding:
      return "not_responding";
    case DriverHealth::kFault:
      return "fault";
  }
  return "unknown";
}

std::string_view ToString(CommandResult result) {
  switch (result) {
    case CommandResult::kAccepted:
      return "accepted";
    case CommandResult::kRejectedNoComputerControl:
      return "rejected_no_computer_control";
    case CommandResult::kRejectedWrongMode:
      return "rejected_wrong_mode";
    case CommandResult::kRejectedInvalid:
      return "rejected_invalid";
    case CommandResult::kRejectedNotPowered:
      return "rejected_not_powered";
    case CommandResult::kRejectedNotResponding:
      return "rejected_not_responding";
  }
  return "unknown";
}

}  // namespace sortie::hw
