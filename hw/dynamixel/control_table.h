// Control-table addresses and units of the DYNAMIXEL X series (ROBOTIS e-Manual, XM430-W350 and
// XM540-W270 pages; both models share the addresses below, the XM540 adds the external ports).
// Values are little-endian; "EEPROM" items can only be written with Torque Enable = 0.
#pragma once

#include <cstdint>
#include <numbers>

namespace sortie::hw::dynamixel {

struct ControlItem {
  std::uint16_t address;
  std::uint16_t size;  // bytes
};

namespace xseries {
// EEPROM area.
inline constexpr ControlItem kModelNumber{0, 2};
inline constexpr ControlItem kFirmwareVersion{6, 1};
inline constexpr ControlItem kId{7, 1};
inline constexpr ControlItem kOperatingMode{11, 1};
inline constexpr ControlItem kTemperatureLimit{31, 1};
inline constexpr ControlItem kVelocityLimit{44, 4};
inline constexpr ControlItem kMaxPositionLimit{48, 4};
inline constexpr ControlItem kMinPositionLimit{52, 4};
inline constexpr ControlItem kExternalPortMode1{56, 1};  // XM540 only
inline constexpr ControlItem kShutdown{63, 1};
inline constexpr std::uint16_t kEepromEnd = 64;  // addresses below are EEPROM
// RAM area.
inline constexpr ControlItem kTorqueEnable{64, 1};
inline constexpr ControlItem kHardwareErrorStatus{70, 1};
inline constexpr ControlItem kGoalVelocity{104, 4};
inline constexpr ControlItem kProfileVelocity{112, 4};
inline constexpr ControlItem kGoalPosition{116, 4};
inline constexpr ControlItem kMoving{122, 1};
inline constexpr ControlItem kPresentVelocity{128, 4};
inline constexpr ControlItem kPresentPosition{132, 4};
inline constexpr ControlItem kPresentTemperature{146, 1};
inline constexpr ControlItem kExternalPortData1{152, 2};  // XM540 only
// Present Velocity (128) and Present Position (132) are contiguous: one 8-byte read.
inline constexpr ControlItem kPresentVelocityAndPosition{128, 8};

inline constexpr std::uint16_t kXm430W350ModelNumber = 1020;

// Operating Mode (11) values.
inline constexpr std::uint8_t kVelocityControlMode = 1;
inline constexpr std::uint8_t kPositionControlMode = 3;

// External Port Mode values (XM540).
inline constexpr std::uint8_t kExternalPortDigitalInputPullUp = 2;

// Hardware Error Status (70) and Shutdown (63) bits.
inline constexpr std::uint8_t kInputVoltageErrorBit = 0x01;
inline constexpr std::uint8_t kOverheatingErrorBit = 0x04;
inline constexpr std::uint8_t kMotorEncoderErrorBit = 0x08;
inline constexpr std::uint8_t kElectricalShockErrorBit = 0x10;
inline constexpr std::uint8_t kOverloadErrorBit = 0x20;

// Units: a position pulse is 1/4096 turn (0.088 deg), 2048 the middle of the range; a velocity
// unit is 0.229 rev/min (Goal/Present/Profile Velocity and Velocity Limit).
inline constexpr double kRadiansPerPulse = 2.0 * std::numbers::pi / 4096.0;
inline constexpr double kRadiansPerSecondPerVelocityUnit = 0.229 * 2.0 * std::numbers::pi / 60.0;
inline constexpr std::int32_t kCenterPulse = 2048;
}  // namespace xseries

}  // namespace sortie::hw::dynamixel
