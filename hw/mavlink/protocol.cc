#include "hw/mavlink/protocol.h"

namespace sortie::hw::mavlink {
namespace {

// PX4 main modes (px4_custom_mode.h).
constexpr std::uint32_t kPx4Manual = 1;
constexpr std::uint32_t kPx4Altctl = 2;
constexpr std::uint32_t kPx4Posctl = 3;
constexpr std::uint32_t kPx4Auto = 4;
constexpr std::uint32_t kPx4Acro = 5;
constexpr std::uint32_t kPx4Offboard = 6;
constexpr std::uint32_t kPx4Stabilized = 7;
// PX4 auto sub modes.
constexpr std::uint32_t kPx4AutoTakeoff = 2;
constexpr std::uint32_t kPx4AutoLoiter = 3;
constexpr std::uint32_t kPx4AutoLand = 6;
// ArduCopter modes.
constexpr std::uint32_t kCopterStabilize = 0;
constexpr std::uint32_t kCopterAcro = 1;
constexpr std::uint32_t kCopterAltHold = 2;
constexpr std::uint32_t kCopterGuided = 4;
constexpr std::uint32_t kCopterLoiter = 5;
constexpr std::uint32_t kCopterLand = 9;
constexpr std::uint32_t kCopterPosHold = 16;
constexpr std::uint32_t kCopterBrake = 17;

std::uint32_t Px4(std::uint32_t main_mode, std::uint32_t sub_mode = 0) {
  return (main_mode << 16) | (sub_mode << 24);
}

}  // namespace

std::string_view ToString(Dialect dialect) {
  return dialect == Dialect::kPx4 ? "px4" : "ardupilot";
}

std::string_view ToString(VehicleMode mode) {
  switch (mode) {
    case VehicleMode::kOffboard:
      return "offboard";
    case VehicleMode::kHold:
      return "hold";
    case VehicleMode::kLand:
      return "land";
    case VehicleMode::kTakeoff:
      return "takeoff";
    case VehicleMode::kManual:
      return "manual";
    case VehicleMode::kOther:
      return "other";
  }
  return "other";
}

VehicleMode ModeFromCustomMode(Dialect dialect, std::uint32_t custom_mode) {
  if (dialect == Dialect::kPx4) {
    const std::uint32_t main_mode = (custom_mode >> 16) & 0xFF;
    const std::uint32_t sub_mode = (custom_mode >> 24) & 0xFF;
    switch (main_mode) {
      case kPx4Offboard:
        return VehicleMode::kOffboard;
      case kPx4Manual:
      case kPx4Altctl:
      case kPx4Posctl:
      case kPx4Acro:
      case kPx4Stabilized:
        return VehicleMode::kManual;
      case kPx4Auto:
        if (sub_mode == kPx4AutoLoiter) return VehicleMode::kHold;
        if (sub_mode == kPx4AutoLand) return VehicleMode::kLand;
        if (sub_mode == kPx4AutoTakeoff) return VehicleMode::kTakeoff;
        return VehicleMode::kOther;
      default:
        return VehicleMode::kOther;
    }
  }
  switch (custom_mode) {
    case kCopterGuided:
      return VehicleMode::kOffboard;
    case kCopterLoiter:
    case kCopterBrake:
      return VehicleMode::kHold;
    case kCopterLand:
      return VehicleMode::kLand;
    case kCopterStabilize:
    case kCopterAcro:
    case kCopterAltHold:
    case kCopterPosHold:
      return VehicleMode::kManual;
    default:
      return VehicleMode::kOther;
  }
}

std::uint32_t CustomModeFor(Dialect dialect, VehicleMode mode) {
  if (dialect == Dialect::kPx4) {
    switch (mode) {
      case VehicleMode::kOffboard:
        return Px4(kPx4Offboard);
      case VehicleMode::kHold:
        return Px4(kPx4Auto, kPx4AutoLoiter);
      case VehicleMode::kLand:
        return Px4(kPx4Auto, kPx4AutoLand);
      case VehicleMode::kTakeoff:
        return Px4(kPx4Auto, kPx4AutoTakeoff);
      case VehicleMode::kManual:
        return Px4(kPx4Posctl);
      case VehicleMode::kOther:
        return Px4(kPx4Auto, 5);  // AUTO_RTL
    }
  }
  switch (mode) {
    case VehicleMode::kOffboard:
      return kCopterGuided;
    case VehicleMode::kHold:
      return kCopterLoiter;
    case VehicleMode::kLand:
      return kCopterLand;
    case VehicleMode::kTakeoff:
      return kCopterGuided;  // ArduCopter takes off in GUIDED (MAV_CMD_NAV_TAKEOFF)
    case VehicleMode::kManual:
      return kCopterAltHold;
    case VehicleMode::kOther:
      return 6;  // RTL
  }
  return 0;
}

void SetModeParameters(Dialect dialect, VehicleMode mode, float* param2, float* param3) {
  const std::uint32_t custom_mode = CustomModeFor(dialect, mode);
  if (dialect == Dialect::kPx4) {
    *param2 = static_cast<float>((custom_mode >> 16) & 0xFF);
    *param3 = static_cast<float>((custom_mode >> 24) & 0xFF);
  } else {
    *param2 = static_cast<float>(custom_mode);
    *param3 = 0.0f;
  }
}

std::uint32_t CustomModeFromSetMode(Dialect dialect, float param2, float param3) {
  if (!(param2 >= 0.0f && param2 < 256.0f) || !(param3 >= 0.0f && param3 < 256.0f)) return 0;
  const auto main_mode = static_cast<std::uint32_t>(param2);
  const auto sub_mode = static_cast<std::uint32_t>(param3);
  return dialect == Dialect::kPx4 ? Px4(main_mode, sub_mode) : main_mode;
}

std::string CommandName(std::uint16_t command) {
  switch (command) {
    case kCmdNavLand:
      return "MAV_CMD_NAV_LAND";
    case kCmdNavTakeoff:
      return "MAV_CMD_NAV_TAKEOFF";
    case kCmdDoSetMode:
      return "MAV_CMD_DO_SET_MODE";
    case kCmdComponentArmDisarm:
      return "MAV_CMD_COMPONENT_ARM_DISARM";
  }
  return "MAV_CMD " + std::to_string(command);
}

std::string ResultName(std::uint8_t result) {
  switch (result) {
    case kResultAccepted:
      return "MAV_RESULT_ACCEPTED";
    case kResultTemporarilyRejected:
      return "MAV_RESULT_TEMPORARILY_REJECTED";
    case kResultDenied:
      return "MAV_RESULT_DENIED";
    case kResultUnsupported:
      return "MAV_RESULT_UNSUPPORTED";
    case kResultFailed:
      return "MAV_RESULT_FAILED";
    case kResultInProgress:
      return "MAV_RESULT_IN_PROGRESS";
  }
  return "MAV_RESULT " + std::to_string(result);
}

std::string_view LandedStateName(std::uint8_t landed_state) {
  switch (landed_state) {
    case kLandedOnGround:
      return "on_ground";
    case kLandedInAir:
      return "in_air";
    case kLandedTakeoff:
      return "takeoff";
    case kLandedLanding:
      return "landing";
  }
  return "undefined";
}

}  // namespace sortie::hw::mavlink
