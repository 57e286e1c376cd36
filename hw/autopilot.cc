#include "hw/autopilot.h"

namespace sortie::hw {

std::string_view ToString(FlightMode mode) {
  switch (mode) {
    case FlightMode::kLanded:
      return "landed";
    case FlightMode::kTakingOff:
      return "taking_off";
    case FlightMode::kHovering:
      return "hovering";
    case FlightMode::kPositionGoal:
      return "position_goal";
    case FlightMode::kVelocityGoal:
      return "velocity_goal";
    case FlightMode::kRpyt:
      return "rpyt";
    case FlightMode::kLanding:
      return "landing";
  }
  return "unknown";
}

}  // namespace sortie::hw
