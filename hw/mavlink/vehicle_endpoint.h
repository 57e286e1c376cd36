// A MAVLink vehicle served from any sortie Autopilot (the simulator's, or a test's): what
// `sortie vehicle` runs so the hardware path is tested end to end. It behaves as PX4 does for an
// offboard computer:
//   * heartbeats (1 Hz) with the mode and the armed flag; ATTITUDE, ATTITUDE_QUATERNION,
//     LOCAL_POSITION_NED and HIGHRES_IMU at the telemetry rate; EXTENDED_SYS_STATE, SYS_STATUS
//     and BATTERY_STATUS at the status rate;
//   * arming accepted on the ground; OFFBOARD (GUIDED for the ArduPilot dialect) accepted only
//     when armed and after a setpoint stream (min_stream_setpoints within the offboard timeout),
//     with a COMMAND_ACK and, on a refusal, a STATUSTEXT saying why;
//   * in offboard: position setpoints become a take-off (PX4 dialect: from the ground, to a
//     height above it; ArduPilot: MAV_CMD_NAV_TAKEOFF only) and then position goals, velocity
//     setpoints velocity goals, attitude targets RPYT commands;
//   * no setpoint for offboard_timeout_s, or no heartbeat from the computer for gcs_timeout_s,
//     while in offboard: falls back to hold (AUTO_LOITER) with a STATUSTEXT;
//   * MAV_CMD_NAV_LAND lands (AUTO_LAND), MAV_CMD_NAV_TAKEOFF takes off.
// It can be told to misbehave for tests: drop the link, refuse arming, refuse the mode, and a
// pilot's mode change (to POSCTL, or the dialect's manual mode) that leaves it hovering.
//
// Start-up as PX4's: with `start_ready` false the vehicle is starting until SetReady(): its
// heartbeat says MAV_STATE_BOOT, every command is answered MAV_RESULT_TEMPORARILY_REJECTED
// ("retrying later should work") and setpoints are ignored; telemetry flows. A computer waits for a
// heartbeat past BOOT before commanding (MavlinkAutopilot::VehicleReady).
//
// Poll() receives and sends; the owner advances the backing autopilot (simulation steps).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "hw/autopilot.h"
#include "hw/mavlink/clock.h"
#include "hw/mavlink/frames.h"
#include "hw/mavlink/link.h"
#include "hw/mavlink/protocol.h"

namespace sortie::hw::mavlink {

struct VehicleEndpointConfig {
  Dialect dialect = Dialect::kPx4;
  FrameConvention frames;
  double heartbeat_period_s = 1.0;
  double telemetry_period_s = 0.02;  // 50 Hz attitude, position, IMU
  double status_period_s = 0.5;      // landed state, battery
  double offboard_timeout_s = 0.5;   // PX4 COM_OF_LOSS_T
  int min_stream_setpoints = 5;      // setpoints needed before offboard is accepted
  double gcs_timeout_s = 3.0;        // data-link loss
  double thrust_scale = 1.0;         // as MavlinkAutopilotConfig: thrust = 100 * mavlink / scale
  double takeoff_threshold_m = 0.2;  // a setpoint this far above a landed vehicle is a take-off
  double battery_voltage_full_v = 16.8;
  bool start_ready = true;  // false: MAV_STATE_BOOT until SetReady()
};

struct Misbehaviour {
  bool drop_link = false;      // neither send nor listen (a cut radio)
  bool refuse_arming = false;  // "Arming denied: preflight checks failed"
  bool refuse_mode = false;    // offboard / guided denied
};

class VehicleEndpoint {
 public:
  VehicleEndpoint(std::unique_ptr<Transport> transport, const Clock& clock, Autopilot& autopilot,
                  VehicleEndpointConfig config, LinkConfig link_config = DefaultLinkConfig());

  static LinkConfig DefaultLinkConfig() {
    LinkConfig config;
    config.system_id = 1;
    config.component_id = 1;
    return config;
  }

  void Poll();

  Misbehaviour& misbehaviour() { return misbehaviour_; }
  // Start-up is over: commands are served, and the next Poll sends a heartbeat saying STANDBY.
  void SetReady() {
    ready_ = true;
    last_heartbeat_sent_s_ = -1e9;
  }
  bool ready() const { return ready_; }
  // The pilot flips the mode switch: manual mode, the autopilot's computer control released
  // (it hovers in place).
  void SimulatePilotModeChange();
  // A STATUSTEXT from the vehicle (what its own monitors say: a sensor or power failure).
  void Announce(std::uint8_t severity, std::string_view text) { Say(severity, text); }
  // A camera frame's LANDING_TARGET (hw/mavlink/marker_targets.h), sent at once; nothing while
  // the link is dropped.
  void SendLandingTarget(const LandingTarget& target);

  bool armed() const { return armed_; }
  VehicleMode mode() const { return mode_; }
  std::uint8_t LandedState() const;
  Link& link() { return link_; }
  std::uint64_t setpoints_received() const { return setpoints_received_; }

 private:
  void Handle(const ReceivedMessage& received);
  void HandleCommand(const CommandLong& command, const FrameHeader& from);
  void Ack(const CommandLong& command, std::uint8_t result, const FrameHeader& from);
  void Say(std::uint8_t severity, std::string_view text);
  void SetMode(VehicleMode mode);
  void EnterHold(std::string_view why);
  void ApplySetpoint(const SetPositionTargetLocalNed& target);
  void ApplyAttitude(const SetAttitudeTarget& target);
  void SendTelemetry(double now);
  void SendHeartbeat();
  bool StreamAlive(double now) const;

  const Clock& clock_;
  Autopilot& autopilot_;
  VehicleEndpointConfig config_;
  Link link_;
  Misbehaviour misbehaviour_;

  bool armed_ = false;
  VehicleMode mode_ = VehicleMode::kHold;
  std::optional<double> last_gcs_heartbeat_s_;
  std::optional<double> last_setpoint_s_;
  double stream_started_s_ = 0.0;
  int stream_count_ = 0;
  std::uint64_t setpoints_received_ = 0;
  double last_heartbeat_sent_s_ = -1e9;
  double last_telemetry_sent_s_ = -1e9;
  double last_status_sent_s_ = -1e9;
  bool takeoff_requested_ = false;
  double start_s_ = 0.0;
  bool ready_ = true;
};

}  // namespace sortie::hw::mavlink
