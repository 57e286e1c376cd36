// The MAVLink messages sortie speaks: the one table of message ids, CRC_EXTRA bytes and field
// layouts (facts from MAVLink's message_definitions/v1.0/common.xml and minimal.xml). Each
// message is a struct whose members are its fields in wire order (MAVLink sorts the base fields
// by element size, largest first, and appends the extension fields in declaration order);
// Fields() names them once, and everything else (encoding, decoding, lengths, the CRC_EXTRA
// check, the conformance helper) is derived from that list.
//
// Units are MAVLink's, as common.xml states them (SI unless a field says otherwise: mV, cA,
// mrad/s...). Frames are MAVLink's: NED local frame, FRD body frame; hw/mavlink/frames.h maps them
// to sortie's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <variant>

namespace sortie::hw::mavlink {

// One field: its common.xml name, the member that holds it, and whether it is an extension
// field (MAVLink 2 only; not part of CRC_EXTRA; zero when absent from the wire).
template <typename Message, typename Value>
struct Field {
  std::string_view name;
  Value Message::*member;
  bool extension = false;
};

template <typename Message, typename Value>
constexpr Field<Message, Value> BaseField(std::string_view name, Value Message::*member) {
  return {name, member, false};
}
template <typename Message, typename Value>
constexpr Field<Message, Value> ExtensionField(std::string_view name, Value Message::*member) {
  return {name, member, true};
}

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::string_view kName = "HEARTBEAT";
  static constexpr std::uint8_t kCrcExtra = 50;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = 3;
  static constexpr auto Fields() {
    using M = Heartbeat;
    return std::tuple{BaseField("custom_mode", &M::custom_mode),
                      BaseField("type", &M::type),
                      BaseField("autopilot", &M::autopilot),
                      BaseField("base_mode", &M::base_mode),
                      BaseField("system_status", &M::system_status),
                      BaseField("mavlink_version", &M::mavlink_version)};
  }
};

struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  static constexpr std::string_view kName = "SYS_STATUS";
  static constexpr std::uint8_t kCrcExtra = 124;
  std::uint32_t onboard_control_sensors_present = 0;
  std::uint32_t onboard_control_sensors_enabled = 0;
  std::uint32_t onboard_control_sensors_health = 0;
  std::uint16_t load = 0;             // d%
  std::uint16_t voltage_battery = 0;  // mV, UINT16_MAX unknown
  std::int16_t current_battery = 0;   // cA, -1 unknown
  std::uint16_t drop_rate_comm = 0;
  std::uint16_t errors_comm = 0;
  std::uint16_t errors_count1 = 0;
  std::uint16_t errors_count2 = 0;
  std::uint16_t errors_count3 = 0;
  std::uint16_t errors_count4 = 0;
  std::int8_t battery_remaining = 0;  // %, -1 unknown
  std::uint32_t onboard_control_sensors_present_extended = 0;
  std::uint32_t onboard_control_sensors_enabled_extended = 0;
  std::uint32_t onboard_control_sensors_health_extended = 0;
  static constexpr auto Fields() {
    using M = SysStatus;
    return std::tuple{
        BaseField("onboard_control_sensors_present", &M::onboard_control_sensors_present),
        BaseField("onboard_control_sensors_enabled", &M::onboard_control_sensors_enabled),
        BaseField("onboard_control_sensors_health", &M::onboard_control_sensors_health),
        BaseField("load", &M::load),
        BaseField("voltage_battery", &M::voltage_battery),
        BaseField("current_battery", &M::current_battery),
        BaseField("drop_rate_comm", &M::drop_rate_comm),
        BaseField("errors_comm", &M::errors_comm),
        BaseField("errors_count1", &M::errors_count1),
        BaseField("errors_count2", &M::errors_count2),
        BaseField("errors_count3", &M::errors_count3),
        BaseField("errors_count4", &M::errors_count4),
        BaseField("battery_remaining", &M::battery_remaining),
        ExtensionField("onboard_control_sensors_present_extended",
                       &M::onboard_control_sensors_present_extended),
        ExtensionField("onboard_control_sensors_enabled_extended",
                       &M::onboard_control_sensors_enabled_extended),
        ExtensionField("onboard_control_sensors_health_extended",
                       &M::onboard_control_sensors_health_extended)};
  }
};

struct ScaledImu {
  static constexpr std::uint32_t kId = 26;
  static constexpr std::string_view kName = "SCALED_IMU";
  static constexpr std::uint8_t kCrcExtra = 170;
  std::uint32_t time_boot_ms = 0;
  std::int16_t xacc = 0;  // mG, FRD
  std::int16_t yacc = 0;
  std::int16_t zacc = 0;
  std::int16_t xgyro = 0;  // mrad/s, FRD
  std::int16_t ygyro = 0;
  std::int16_t zgyro = 0;
  std::int16_t xmag = 0;  // mgauss
  std::int16_t ymag = 0;
  std::int16_t zmag = 0;
  std::int16_t temperature = 0;  // cdegC
  static constexpr auto Fields() {
    using M = ScaledImu;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("xacc", &M::xacc),
                      BaseField("yacc", &M::yacc),
                      BaseField("zacc", &M::zacc),
                      BaseField("xgyro", &M::xgyro),
                      BaseField("ygyro", &M::ygyro),
                      BaseField("zgyro", &M::zgyro),
                      BaseField("xmag", &M::xmag),
                      BaseField("ymag", &M::ymag),
                      BaseField("zmag", &M::zmag),
                      ExtensionField("temperature", &M::temperature)};
  }
};

struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr std::string_view kName = "ATTITUDE";
  static constexpr std::uint8_t kCrcExtra = 39;
  std::uint32_t time_boot_ms = 0;
  float roll = 0.0f;  // rad, FRD in NED
  float pitch = 0.0f;
  float yaw = 0.0f;
  float rollspeed = 0.0f;  // rad/s
  float pitchspeed = 0.0f;
  float yawspeed = 0.0f;
  static constexpr auto Fields() {
    using M = Attitude;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("roll", &M::roll),
                      BaseField("pitch", &M::pitch),
                      BaseField("yaw", &M::yaw),
                      BaseField("rollspeed", &M::rollspeed),
                      BaseField("pitchspeed", &M::pitchspeed),
                      BaseField("yawspeed", &M::yawspeed)};
  }
};

struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  static constexpr std::string_view kName = "ATTITUDE_QUATERNION";
  static constexpr std::uint8_t kCrcExtra = 246;
  std::uint32_t time_boot_ms = 0;
  float q1 = 1.0f;  // w, x, y, z: FRD body in NED
  float q2 = 0.0f;
  float q3 = 0.0f;
  float q4 = 0.0f;
  float rollspeed = 0.0f;
  float pitchspeed = 0.0f;
  float yawspeed = 0.0f;
  std::array<float, 4> repr_offset_q{};
  static constexpr auto Fields() {
    using M = AttitudeQuaternion;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("q1", &M::q1),
                      BaseField("q2", &M::q2),
                      BaseField("q3", &M::q3),
                      BaseField("q4", &M::q4),
                      BaseField("rollspeed", &M::rollspeed),
                      BaseField("pitchspeed", &M::pitchspeed),
                      BaseField("yawspeed", &M::yawspeed),
                      ExtensionField("repr_offset_q", &M::repr_offset_q)};
  }
};

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr std::string_view kName = "LOCAL_POSITION_NED";
  static constexpr std::uint8_t kCrcExtra = 185;
  std::uint32_t time_boot_ms = 0;
  float x = 0.0f;  // m, NED
  float y = 0.0f;
  float z = 0.0f;
  float vx = 0.0f;  // m/s, NED
  float vy = 0.0f;
  float vz = 0.0f;
  static constexpr auto Fields() {
    using M = LocalPositionNed;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("x", &M::x),
                      BaseField("y", &M::y),
                      BaseField("z", &M::z),
                      BaseField("vx", &M::vx),
                      BaseField("vy", &M::vy),
                      BaseField("vz", &M::vz)};
  }
};

struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  static constexpr std::string_view kName = "COMMAND_LONG";
  static constexpr std::uint8_t kCrcExtra = 152;
  float param1 = 0.0f;
  float param2 = 0.0f;
  float param3 = 0.0f;
  float param4 = 0.0f;
  float param5 = 0.0f;
  float param6 = 0.0f;
  float param7 = 0.0f;
  std::uint16_t command = 0;  // MAV_CMD
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;
  static constexpr auto Fields() {
    using M = CommandLong;
    return std::tuple{BaseField("param1", &M::param1),
                      BaseField("param2", &M::param2),
                      BaseField("param3", &M::param3),
                      BaseField("param4", &M::param4),
                      BaseField("param5", &M::param5),
                      BaseField("param6", &M::param6),
                      BaseField("param7", &M::param7),
                      BaseField("command", &M::command),
                      BaseField("target_system", &M::target_system),
                      BaseField("target_component", &M::target_component),
                      BaseField("confirmation", &M::confirmation)};
  }
};

struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  static constexpr std::string_view kName = "COMMAND_ACK";
  static constexpr std::uint8_t kCrcExtra = 143;
  std::uint16_t command = 0;
  std::uint8_t result = 0;  // MAV_RESULT
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  static constexpr auto Fields() {
    using M = CommandAck;
    return std::tuple{BaseField("command", &M::command),
                      BaseField("result", &M::result),
                      ExtensionField("progress", &M::progress),
                      ExtensionField("result_param2", &M::result_param2),
                      ExtensionField("target_system", &M::target_system),
                      ExtensionField("target_component", &M::target_component)};
  }
};

struct SetAttitudeTarget {
  static constexpr std::uint32_t kId = 82;
  static constexpr std::string_view kName = "SET_ATTITUDE_TARGET";
  static constexpr std::uint8_t kCrcExtra = 49;
  std::uint32_t time_boot_ms = 0;
  std::array<float, 4> q{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z: FRD body in NED
  float body_roll_rate = 0.0f;                     // rad/s, FRD
  float body_pitch_rate = 0.0f;
  float body_yaw_rate = 0.0f;
  float thrust = 0.0f;  // normalised 0..1 (multicopter)
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t type_mask = 0;  // ATTITUDE_TARGET_TYPEMASK
  std::array<float, 3> thrust_body{};
  static constexpr auto Fields() {
    using M = SetAttitudeTarget;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("q", &M::q),
                      BaseField("body_roll_rate", &M::body_roll_rate),
                      BaseField("body_pitch_rate", &M::body_pitch_rate),
                      BaseField("body_yaw_rate", &M::body_yaw_rate),
                      BaseField("thrust", &M::thrust),
                      BaseField("target_system", &M::target_system),
                      BaseField("target_component", &M::target_component),
                      BaseField("type_mask", &M::type_mask),
                      ExtensionField("thrust_body", &M::thrust_body)};
  }
};

struct AttitudeTarget {
  static constexpr std::uint32_t kId = 83;
  static constexpr std::string_view kName = "ATTITUDE_TARGET";
  static constexpr std::uint8_t kCrcExtra = 22;
  std::uint32_t time_boot_ms = 0;
  std::array<float, 4> q{1.0f, 0.0f, 0.0f, 0.0f};
  float body_roll_rate = 0.0f;
  float body_pitch_rate = 0.0f;
  float body_yaw_rate = 0.0f;
  float thrust = 0.0f;
  std::uint8_t type_mask = 0;
  static constexpr auto Fields() {
    using M = AttitudeTarget;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("q", &M::q),
                      BaseField("body_roll_rate", &M::body_roll_rate),
                      BaseField("body_pitch_rate", &M::body_pitch_rate),
                      BaseField("body_yaw_rate", &M::body_yaw_rate),
                      BaseField("thrust", &M::thrust),
                      BaseField("type_mask", &M::type_mask)};
  }
};

struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kId = 84;
  static constexpr std::string_view kName = "SET_POSITION_TARGET_LOCAL_NED";
  static constexpr std::uint8_t kCrcExtra = 143;
  std::uint32_t time_boot_ms = 0;
  float x = 0.0f;  // m, NED
  float y = 0.0f;
  float z = 0.0f;
  float vx = 0.0f;  // m/s, NED
  float vy = 0.0f;
  float vz = 0.0f;
  float afx = 0.0f;  // m/s^2, NED
  float afy = 0.0f;
  float afz = 0.0f;
  float yaw = 0.0f;             // rad
  float yaw_rate = 0.0f;        // rad/s
  std::uint16_t type_mask = 0;  // POSITION_TARGET_TYPEMASK
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t coordinate_frame = 1;  // MAV_FRAME_LOCAL_NED
  static constexpr auto Fields() {
    using M = SetPositionTargetLocalNed;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("x", &M::x),
                      BaseField("y", &M::y),
                      BaseField("z", &M::z),
                      BaseField("vx", &M::vx),
                      BaseField("vy", &M::vy),
                      BaseField("vz", &M::vz),
                      BaseField("afx", &M::afx),
                      BaseField("afy", &M::afy),
                      BaseField("afz", &M::afz),
                      BaseField("yaw", &M::yaw),
                      BaseField("yaw_rate", &M::yaw_rate),
                      BaseField("type_mask", &M::type_mask),
                      BaseField("target_system", &M::target_system),
                      BaseField("target_component", &M::target_component),
                      BaseField("coordinate_frame", &M::coordinate_frame)};
  }
};

struct PositionTargetLocalNed {
  static constexpr std::uint32_t kId = 85;
  static constexpr std::string_view kName = "POSITION_TARGET_LOCAL_NED";
  static constexpr std::uint8_t kCrcExtra = 140;
  std::uint32_t time_boot_ms = 0;
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
  float vx = 0.0f;
  float vy = 0.0f;
  float vz = 0.0f;
  float afx = 0.0f;
  float afy = 0.0f;
  float afz = 0.0f;
  float yaw = 0.0f;
  float yaw_rate = 0.0f;
  std::uint16_t type_mask = 0;
  std::uint8_t coordinate_frame = 1;
  static constexpr auto Fields() {
    using M = PositionTargetLocalNed;
    return std::tuple{BaseField("time_boot_ms", &M::time_boot_ms),
                      BaseField("x", &M::x),
                      BaseField("y", &M::y),
                      BaseField("z", &M::z),
                      BaseField("vx", &M::vx),
                      BaseField("vy", &M::vy),
                      BaseField("vz", &M::vz),
                      BaseField("afx", &M::afx),
                      BaseField("afy", &M::afy),
                      BaseField("afz", &M::afz),
                      BaseField("yaw", &M::yaw),
                      BaseField("yaw_rate", &M::yaw_rate),
                      BaseField("type_mask", &M::type_mask),
                      BaseField("coordinate_frame", &M::coordinate_frame)};
  }
};

struct HighresImu {
  static constexpr std::uint32_t kId = 105;
  static constexpr std::string_view kName = "HIGHRES_IMU";
  static constexpr std::uint8_t kCrcExtra = 93;
  std::uint64_t time_usec = 0;
  float xacc = 0.0f;  // m/s^2, FRD, specific force (reads -9.81 on z at rest)
  float yacc = 0.0f;
  float zacc = 0.0f;
  float xgyro = 0.0f;  // rad/s, FRD
  float ygyro = 0.0f;
  float zgyro = 0.0f;
  float xmag = 0.0f;  // gauss
  float ymag = 0.0f;
  float zmag = 0.0f;
  float abs_pressure = 0.0f;   // hPa
  float diff_pressure = 0.0f;  // hPa
  float pressure_alt = 0.0f;   // m
  float temperature = 0.0f;    // degC
  std::uint16_t fields_updated = 0;
  std::uint8_t id = 0;
  static constexpr auto Fields() {
    using M = HighresImu;
    return std::tuple{BaseField("time_usec", &M::time_usec),
                      BaseField("xacc", &M::xacc),
                      BaseField("yacc", &M::yacc),
                      BaseField("zacc", &M::zacc),
                      BaseField("xgyro", &M::xgyro),
                      BaseField("ygyro", &M::ygyro),
                      BaseField("zgyro", &M::zgyro),
                      BaseField("xmag", &M::xmag),
                      BaseField("ymag", &M::ymag),
                      BaseField("zmag", &M::zmag),
                      BaseField("abs_pressure", &M::abs_pressure),
                      BaseField("diff_pressure", &M::diff_pressure),
                      BaseField("pressure_alt", &M::pressure_alt),
                      BaseField("temperature", &M::temperature),
                      BaseField("fields_updated", &M::fields_updated),
                      ExtensionField("id", &M::id)};
  }
};

struct BatteryStatus {
  static constexpr std::uint32_t kId = 147;
  static constexpr std::string_view kName = "BATTERY_STATUS";
  static constexpr std::uint8_t kCrcExtra = 154;
  std::int32_t current_consumed = 0;         // mAh, -1 unknown
  std::int32_t energy_consumed = 0;          // hJ, -1 unknown
  std::int16_t temperature = 0;              // cdegC, INT16_MAX unknown
  std::array<std::uint16_t, 10> voltages{};  // mV per cell, UINT16_MAX unknown
  std::int16_t current_battery = 0;          // cA, -1 unknown
  std::uint8_t id = 0;
  std::uint8_t battery_function = 0;
  std::uint8_t type = 0;
  std::int8_t battery_remaining = 0;  // %, -1 unknown
  std::int32_t time_remaining = 0;    // s
  std::uint8_t charge_state = 0;
  std::array<std::uint16_t, 4> voltages_ext{};
  std::uint8_t mode = 0;
  std::uint32_t fault_bitmask = 0;
  static constexpr auto Fields() {
    using M = BatteryStatus;
    return std::tuple{BaseField("current_consumed", &M::current_consumed),
                      BaseField("energy_consumed", &M::energy_consumed),
                      BaseField("temperature", &M::temperature),
                      BaseField("voltages", &M::voltages),
                      BaseField("current_battery", &M::current_battery),
                      BaseField("id", &M::id),
                      BaseField("battery_function", &M::battery_function),
                      BaseField("type", &M::type),
                      BaseField("battery_remaining", &M::battery_remaining),
                      ExtensionField("time_remaining", &M::time_remaining),
                      ExtensionField("charge_state", &M::charge_state),
                      ExtensionField("voltages_ext", &M::voltages_ext),
                      ExtensionField("mode", &M::mode),
                      ExtensionField("fault_bitmask", &M::fault_bitmask)};
  }
};

struct LandingTarget {
  static constexpr std::uint32_t kId = 149;
  static constexpr std::string_view kName = "LANDING_TARGET";
  static constexpr std::uint8_t kCrcExtra = 200;
  std::uint64_t time_usec = 0;  // us, the frame's capture time
  float angle_x = 0.0f;         // rad, offset from the image centre
  float angle_y = 0.0f;
  float distance = 0.0f;  // m
  float size_x = 0.0f;    // rad
  float size_y = 0.0f;
  std::uint8_t target_num = 0;  // the target's id
  std::uint8_t frame = 0;       // MAV_FRAME of x, y, z, q
  float x = 0.0f;               // m, in `frame`
  float y = 0.0f;
  float z = 0.0f;
  std::array<float, 4> q{};  // w, x, y, z: the target's orientation in `frame`
  std::uint8_t type = 0;     // LANDING_TARGET_TYPE
  std::uint8_t position_valid = 0;
  static constexpr auto Fields() {
    using M = LandingTarget;
    return std::tuple{BaseField("time_usec", &M::time_usec),
                      BaseField("angle_x", &M::angle_x),
                      BaseField("angle_y", &M::angle_y),
                      BaseField("distance", &M::distance),
                      BaseField("size_x", &M::size_x),
                      BaseField("size_y", &M::size_y),
                      BaseField("target_num", &M::target_num),
                      BaseField("frame", &M::frame),
                      ExtensionField("x", &M::x),
                      ExtensionField("y", &M::y),
                      ExtensionField("z", &M::z),
                      ExtensionField("q", &M::q),
                      ExtensionField("type", &M::type),
                      ExtensionField("position_valid", &M::position_valid)};
  }
};

struct ExtendedSysState {
  static constexpr std::uint32_t kId = 245;
  static constexpr std::string_view kName = "EXTENDED_SYS_STATE";
  static constexpr std::uint8_t kCrcExtra = 130;
  std::uint8_t vtol_state = 0;
  std::uint8_t landed_state = 0;  // MAV_LANDED_STATE
  static constexpr auto Fields() {
    using M = ExtendedSysState;
    return std::tuple{BaseField("vtol_state", &M::vtol_state),
                      BaseField("landed_state", &M::landed_state)};
  }
};

struct Statustext {
  static constexpr std::uint32_t kId = 253;
  static constexpr std::string_view kName = "STATUSTEXT";
  static constexpr std::uint8_t kCrcExtra = 83;
  std::uint8_t severity = 0;    // MAV_SEVERITY, 0 emergency .. 7 debug
  std::array<char, 50> text{};  // not NUL-terminated when 50 characters long
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;
  static constexpr auto Fields() {
    using M = Statustext;
    return std::tuple{BaseField("severity", &M::severity), BaseField("text", &M::text),
                      ExtensionField("id", &M::id), ExtensionField("chunk_seq", &M::chunk_seq)};
  }
};

// The table: every message sortie encodes or decodes. Adding one is a struct above and a name here.
template <typename... Messages>
struct MessageList {
  using Variant = std::variant<Messages...>;
  static constexpr std::size_t kSize = sizeof...(Messages);
};
using SortieMessages =
    MessageList<Heartbeat, SysStatus, ScaledImu, Attitude, AttitudeQuaternion, LocalPositionNed,
                CommandLong, CommandAck, SetAttitudeTarget, AttitudeTarget,
                SetPositionTargetLocalNed, PositionTargetLocalNed, HighresImu, BatteryStatus,
                LandingTarget, ExtendedSysState, Statustext>;
using AnyMessage = SortieMessages::Variant;

// ---- Layout facts derived from the field lists ----------------------------------------------

template <typename T>
struct FieldShape {
  using Element = T;
  static constexpr std::size_t kCount = 1;
};
template <typename T, std::size_t N>
struct FieldShape<std::array<T, N>> {
  using Element = T;
  static constexpr std::size_t kCount = N;
};

// MAVLink's name of an element type, as CRC_EXTRA hashes it.
template <typename T>
constexpr std::string_view MavlinkTypeName() {
  if constexpr (std::is_same_v<T, char>) return "char";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "uint8_t";
  if constexpr (std::is_same_v<T, std::int8_t>) return "int8_t";
  if constexpr (std::is_same_v<T, std::uint16_t>) return "uint16_t";
  if constexpr (std::is_same_v<T, std::int16_t>) return "int16_t";
  if constexpr (std::is_same_v<T, std::uint32_t>) return "uint32_t";
  if constexpr (std::is_same_v<T, std::int32_t>) return "int32_t";
  if constexpr (std::is_same_v<T, std::uint64_t>) return "uint64_t";
  if constexpr (std::is_same_v<T, std::int64_t>) return "int64_t";
  if constexpr (std::is_same_v<T, float>) return "float";
  if constexpr (std::is_same_v<T, double>) return "double";
}

template <typename Value>
constexpr std::size_t WireSize() {
  return sizeof(typename FieldShape<Value>::Element) * FieldShape<Value>::kCount;
}

// Calls visit(field) for every field in wire order.
template <typename Message, typename Visit>
constexpr void ForEachFieldSpec(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field), ...); }, Message::Fields());
}

// Payload length with every field present (max) and with the base fields only (min, the v1 and
// CRC_EXTRA length).
template <typename Message>
constexpr std::size_t MaxPayloadLength() {
  std::size_t length = 0;
  ForEachFieldSpec<Message>([&](const auto& field) {
    length += WireSize<std::remove_cvref_t<decltype(std::declval<Message>().*field.member)>>();
  });
  return length;
}
template <typename Message>
constexpr std::size_t MinPayloadLength() {
  std::size_t length = 0;
  ForEachFieldSpec<Message>([&](const auto& field) {
    if (!field.extension) {
      length += WireSize<std::remove_cvref_t<decltype(std::declval<Message>().*field.member)>>();
    }
  });
  return length;
}

// X.25 CRC-16/MCRF4XX accumulation of one byte, as MAVLink's checksum.h specifies.
constexpr std::uint16_t CrcAccumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
}
constexpr std::uint16_t kCrcInit = 0xFFFF;

constexpr std::uint16_t CrcAccumulate(std::string_view text, std::uint16_t crc) {
  for (char c : text) crc = CrcAccumulate(static_cast<std::uint8_t>(c), crc);
  return crc;
}

// CRC_EXTRA from the field list: the CRC of "NAME " and, per base field in wire order,
// "type name " and the array length byte for arrays; folded to one byte.
template <typename Message>
constexpr std::uint8_t ComputedCrcExtra() {
  std::uint16_t crc = CrcAccumulate(Message::kName, kCrcInit);
  crc = CrcAccumulate(static_cast<std::uint8_t>(' '), crc);
  ForEachFieldSpec<Message>([&](const auto& field) {
    if (field.extension) return;
    using Value = std::remove_cvref_t<decltype(std::declval<Message>().*field.member)>;
    crc = CrcAccumulate(MavlinkTypeName<typename FieldShape<Value>::Element>(), crc);
    crc = CrcAccumulate(static_cast<std::uint8_t>(' '), crc);
    crc = CrcAccumulate(field.name, crc);
    crc = CrcAccumulate(static_cast<std::uint8_t>(' '), crc);
    if constexpr (FieldShape<Value>::kCount > 1) {
      crc = CrcAccumulate(static_cast<std::uint8_t>(FieldShape<Value>::kCount), crc);
    }
  });
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

// Base fields must be sorted by element size, largest first (stable), extensions after them.
template <typename Message>
constexpr bool InWireOrder() {
  std::size_t previous = 8;
  bool extensions_started = false;
  bool ok = true;
  ForEachFieldSpec<Message>([&](const auto& field) {
    using Value = std::remove_cvref_t<decltype(std::declval<Message>().*field.member)>;
    if (field.extension) {
      extensions_started = true;
      return;
    }
    const std::size_t size = sizeof(typename FieldShape<Value>::Element);
    if (extensions_started || size > previous) ok = false;
    previous = size;
  });
  return ok;
}

template <typename... Messages>
constexpr bool TableConsistent(MessageList<Messages...>) {
  return ((ComputedCrcExtra<Messages>() == Messages::kCrcExtra && InWireOrder<Messages>() &&
           MaxPayloadLength<Messages>() <= 255) &&
          ...);
}
static_assert(TableConsistent(SortieMessages{}),
              "a message's field list disagrees with its CRC_EXTRA from common.xml");

// Run-time facts about a message id (for the parser and tools).
struct MessageInfo {
  std::uint32_t id = 0;
  std::string_view name;
  std::uint8_t crc_extra = 0;
  std::uint8_t min_length = 0;
  std::uint8_t max_length = 0;
};

template <typename... Messages>
constexpr std::array<MessageInfo, sizeof...(Messages)> MakeMessageInfos(MessageList<Messages...>) {
  return {MessageInfo{Messages::kId, Messages::kName, Messages::kCrcExtra,
                      static_cast<std::uint8_t>(MinPayloadLength<Messages>()),
                      static_cast<std::uint8_t>(MaxPayloadLength<Messages>())}...};
}
inline constexpr auto kMessageInfos = MakeMessageInfos(SortieMessages{});

// nullptr when sortie does not know the id.
constexpr const MessageInfo* FindMessageInfo(std::uint32_t id) {
  for (const MessageInfo& info : kMessageInfos) {
    if (info.id == id) return &info;
  }
  return nullptr;
}

}  // namespace sortie::hw::mavlink
