// MAVLink enumeration values sortie uses (common.xml) and the flight-stack specific mode numbers
// (PX4's px4_custom_mode.h layout, ArduCopter's mode numbers), with names for records.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace sortie::hw::mavlink {

// MAV_CMD
inline constexpr std::uint16_t kCmdNavLand = 21;
inline constexpr std::uint16_t kCmdNavTakeoff = 22;
inline constexpr std::uint16_t kCmdDoSetMode = 176;
inline constexpr std::uint16_t kCmdComponentArmDisarm = 400;

// MAV_RESULT
inline constexpr std::uint8_t kResultAccepted = 0;
inline constexpr std::uint8_t kResultTemporarilyRejected = 1;
inline constexpr std::uint8_t kResultDenied = 2;
inline constexpr std::uint8_t kResultUnsupported = 3;
inline constexpr std::uint8_t kResultFailed = 4;
inline constexpr std::uint8_t kResultInProgress = 5;

// MAV_TYPE, MAV_AUTOPILOT, MAV_STATE, MAV_MODE_FLAG
inline constexpr std::uint8_t kTypeQuadrotor = 2;
inline constexpr std::uint8_t kTypeGcs = 6;
inline constexpr std::uint8_t kTypeOnboardController = 18;
inline constexpr std::uint8_t kAutopilotArduPilot = 3;
inline constexpr std::uint8_t kAutopilotInvalid = 8;
inline constexpr std::uint8_t kAutopilotPx4 = 12;
inline constexpr std::uint8_t kStateUninit = 0;
inline constexpr std::uint8_t kStateBoot = 1;
inline constexpr std::uint8_t kStateCalibrating = 2;
inline constexpr std::uint8_t kStateStandby = 3;
inline constexpr std::uint8_t kStateActive = 4;
inline constexpr std::uint8_t kStateCritical = 5;
inline constexpr std::uint8_t kModeFlagCustomModeEnabled = 1;
inline constexpr std::uint8_t kModeFlagSafetyArmed = 128;

// MAV_LANDED_STATE
inline constexpr std::uint8_t kLandedUndefined = 0;
inline constexpr std::uint8_t kLandedOnGround = 1;
inline constexpr std::uint8_t kLandedInAir = 2;
inline constexpr std::uint8_t kLandedTakeoff = 3;
inline constexpr std::uint8_t kLandedLanding = 4;

// MAV_SEVERITY
inline constexpr std::uint8_t kSeverityCritical = 2;
inline constexpr std::uint8_t kSeverityError = 3;
inline constexpr std::uint8_t kSeverityWarning = 4;
inline constexpr std::uint8_t kSeverityInfo = 6;

// MAV_FRAME_LOCAL_NED; POSITION_TARGET_TYPEMASK and ATTITUDE_TARGET_TYPEMASK bits.
inline constexpr std::uint8_t kFrameLocalNed = 1;
inline constexpr std::uint8_t kFrameBodyFrd = 12;                // MAV_FRAME_BODY_FRD
inline constexpr std::uint8_t kLandingTargetVisionFiducial = 2;  // LANDING_TARGET_TYPE
inline constexpr std::uint16_t kIgnorePosition = 1 | 2 | 4;
inline constexpr std::uint16_t kIgnoreVelocity = 8 | 16 | 32;
inline constexpr std::uint16_t kIgnoreAcceleration = 64 | 128 | 256;
inline constexpr std::uint16_t kIgnoreYaw = 1024;
inline constexpr std::uint16_t kIgnoreYawRate = 2048;
inline constexpr std::uint8_t kIgnoreBodyRollRate = 1;
inline constexpr std::uint8_t kIgnoreBodyPitchRate = 2;
inline constexpr std::uint8_t kIgnoreBodyYawRate = 4;
inline constexpr std::uint8_t kIgnoreThrottle = 64;
inline constexpr std::uint8_t kIgnoreAttitude = 128;

// The flight stack on the other end decides the mode numbers.
enum class Dialect { kPx4, kArduPilot };
std::string_view ToString(Dialect dialect);

// What sortie needs to know about a mode.
enum class VehicleMode {
  kOffboard,  // PX4 OFFBOARD / ArduPilot GUIDED: the computer commands
  kHold,      // PX4 AUTO_LOITER / ArduPilot LOITER (BRAKE is reported as hold too)
  kLand,      // PX4 AUTO_LAND / ArduPilot LAND
  kTakeoff,   // PX4 AUTO_TAKEOFF
  kManual,    // a pilot's mode: PX4 MANUAL, ALTCTL, POSCTL, STABILIZED, ACRO; ArduPilot STABILIZE,
              // ALT_HOLD...
  kOther,     // anything else (missions, RTL...)
};
std::string_view ToString(VehicleMode mode);

// HEARTBEAT.custom_mode ↔ VehicleMode. PX4: main mode in bits 16-23, sub mode in 24-31.
VehicleMode ModeFromCustomMode(Dialect dialect, std::uint32_t custom_mode);
std::uint32_t CustomModeFor(Dialect dialect, VehicleMode mode);
// MAV_CMD_DO_SET_MODE parameters 2 and 3 for a mode.
void SetModeParameters(Dialect dialect, VehicleMode mode, float* param2, float* param3);
// The custom mode a DO_SET_MODE command asks for (parameters 2 and 3).
std::uint32_t CustomModeFromSetMode(Dialect dialect, float param2, float param3);

std::string CommandName(std::uint16_t command);
std::string ResultName(std::uint8_t result);
std::string_view LandedStateName(std::uint8_t landed_state);

}  // namespace sortie::hw::mavlink
