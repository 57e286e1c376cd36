// The MAVLink autopilot driver: a PX4 or ArduPilot flight controller as sortie's Autopilot and
// PoseSource (its estimator's local position and attitude), over a Link (UDP or serial).
//
// Poll() does all the work and must be called often (every control step, ≥ 50 Hz): it reads
// telemetry, sends the 1 Hz heartbeat, runs the control hand-over sequence and streams the
// current setpoint. Nothing blocks; every time is on the Clock given at construction.
//
// Computer control (EnableComputerControl) is the sequence PX4 requires for offboard control:
//   1. stream setpoints (hold here) for stream_before_mode_s at 1/setpoint_period_s (≥ 10 Hz);
//   2. arm (MAV_CMD_COMPONENT_ARM_DISARM) unless armed, wait for its COMMAND_ACK;
//   3. ask for OFFBOARD (PX4) / GUIDED (ArduPilot) with MAV_CMD_DO_SET_MODE, wait for its ACK;
//   4. control is granted when the vehicle's heartbeat reports that mode.
// A refusal at any step (an ACK other than ACCEPTED, no ACK after command_attempts, the mode not
// confirmed) ends the sequence: a refusal record with the ACK result and the latest STATUSTEXT,
// the stream stops and, if sortie armed a vehicle on the ground, it disarms it again.
//
// Takeoff() is accepted during the hand-over (steps 1-4) too: the take-off setpoint is streamed
// and flown when control is granted (for ArduPilot, MAV_CMD_NAV_TAKEOFF is sent then).
//
// Commands (RPYT as SET_ATTITUDE_TARGET, position and velocity goals as
// SET_POSITION_TARGET_LOCAL_NED) replace the streamed setpoint; RPYT and velocity goals not
// refreshed within command_timeout_s become a hold at the current position. Thrust mapping:
// MAVLink thrust (0..1) = clamp(thrust / 100 * thrust_scale, 0, 1), so sortie's thrust gain k_t of
// (6.7) is PX4's normalised-thrust gain divided by 100 / thrust_scale.
//
// A mode change that sortie did not ask for while it holds control (a pilot's switch on the
// transmitter) ends computer control at once: the setpoint stream stops, an override record is
// written and TakeOverride() returns true once — the app posts the mission's ManualOverride.
// Loss of the vehicle's heartbeat for heartbeat_timeout_s makes Status() kNotResponding (the
// vehicle's own failsafe holds or lands) and every command kRejectedNotResponding until the link
// returns and control is requested again.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/autopilot.h"
#include "hw/mavlink/clock.h"
#include "hw/mavlink/frames.h"
#include "hw/mavlink/link.h"
#include "hw/mavlink/protocol.h"
#include "hw/pose_source.h"

namespace sortie::hw::mavlink {

struct MavlinkAutopilotConfig {
  Dialect dialect = Dialect::kPx4;
  FrameConvention frames;
  std::uint8_t target_component = 1;  // MAV_COMP_ID_AUTOPILOT1; the system id is learned
  double heartbeat_period_s = 1.0;
  double heartbeat_timeout_s = 1.5;  // vehicle heartbeat loss → kNotResponding
  double setpoint_period_s = 0.05;   // 20 Hz stream
  double stream_before_mode_s = 0.5;
  double command_retry_s = 0.3;  // COMMAND_LONG retransmission until its ACK
  int command_attempts = 3;
  double mode_confirm_timeout_s = 1.5;  // after the ACK, the heartbeat must show the mode
  double command_timeout_s = 0.5;       // RPYT / velocity refresh, else hold
  double telemetry_timeout_s = 0.5;     // local position older than this: pose stale
  double takeoff_height_m = 1.0;
  double takeoff_tolerance_m = 0.15;
  double thrust_scale = 1.0;
  double pose_rate_hz = 50.0;  // nominal LOCAL_POSITION_NED rate
  std::size_t max_records = 1024;
};

// Something the trace must show: an ACK, a STATUSTEXT, a refusal, an override, a link event.
struct LinkRecord {
  enum class Kind { kCommandAck, kStatusText, kControl, kOverride, kLink, kFailsafe };
  double time_s = 0.0;
  Kind kind = Kind::kControl;
  bool refusal = false;  // the vehicle (or the lack of an answer) refused what sortie asked
  std::string text;
};
std::string_view ToString(LinkRecord::Kind kind);

enum class ControlState {
  kIdle,            // not requested
  kStreaming,       // step 1
  kArming,          // step 2
  kSwitchingMode,   // step 3
  kConfirmingMode,  // step 4
  kGranted,         // the computer commands
  kLanding,         // sortie commanded a landing; ends on the ground
  kReleased,        // sortie gave control back (hold)
  kRefused,         // the sequence was refused (see the records)
  kOverridden,      // a pilot took over
  kLinkLost,        // the heartbeat was lost while requesting or holding control
};
std::string_view ToString(ControlState state);

struct BatteryReading {
  double voltage_v = 0.0;  // NaN unknown
  double current_a = 0.0;  // NaN unknown
  double remaining_percent = 100.0;
  double time_s = -1.0;  // when last reported, -1 never
};

class MavlinkAutopilot final : public Autopilot, public PoseSource {
 public:
  MavlinkAutopilot(std::unique_ptr<Transport> transport, const Clock& clock,
                   MavlinkAutopilotConfig config, LinkConfig link_config = {});

  void Poll();

  // Autopilot
  AutopilotState State() const override;
  DriverStatus Status() const override;
  CommandResult EnableComputerControl() override;
  CommandResult DisableComputerControl() override;
  CommandResult Takeoff() override;
  CommandResult Land() override;
  CommandResult Hover() override;
  CommandResult CommandRpyt(const controllers::RpytCommand& command) override;
  CommandResult CommandPositionYaw(const PositionYawGoal& goal) override;
  CommandResult CommandVelocityYawRate(const VelocityYawRateGoal& goal) override;

  // PoseSource (the autopilot's estimate)
  std::optional<PoseMeasurement> Latest() const override;
  double RateHz() const override { return config_.pose_rate_hz; }

  // Vehicle facts
  bool HeartbeatSeen() const { return last_heartbeat_s_.has_value(); }
  bool armed() const { return armed_; }
  VehicleMode vehicle_mode() const { return vehicle_mode_; }
  std::uint8_t landed_state() const { return landed_state_; }
  std::uint8_t vehicle_system_id() const { return target_system_; }
  ControlState control_state() const { return control_; }
  BatteryReading battery() const { return battery_; }

  // Records for the trace, oldest first; TakeRecords() hands them over and clears them.
  std::vector<LinkRecord> TakeRecords();
  const std::deque<LinkRecord>& records() const { return records_; }
  std::uint64_t dropped_records() const { return dropped_records_; }
  // True once per pilot override (the app posts ManualOverride).
  bool TakeOverride();
  std::uint64_t override_count() const { return override_count_; }

  Link& link() { return link_; }
  // Every LANDING_TARGET from the vehicle's system (the camera path: hw/mavlink/marker_targets.h)
  // is handed to `handler` with the receive time; none by default.
  void set_landing_target_handler(std::function<void(const LandingTarget&, double)> handler) {
    landing_target_handler_ = std::move(handler);
  }

 private:
  enum class Purpose { kArm, kDisarm, kSetOffboard, kSetHold, kLand, kTakeoff };
  struct PendingCommand {
    CommandLong command;
    Purpose purpose;
    double sent_s = 0.0;
    int attempts = 0;
  };
  enum class SetpointKind { kNone, kHold, kTakeoff, kPosition, kVelocity, kRpyt };

  void Handle(const ReceivedMessage& received);
  void HandleAck(const CommandAck& ack);
  void CommandFinished(Purpose purpose, bool accepted, const std::string& why);
  void Queue(std::uint16_t command, Purpose purpose, float p1 = 0, float p2 = 0, float p3 = 0,
             float p7 = 0);
  void QueueSetMode(VehicleMode mode, Purpose purpose);
  void ServiceCommands(double now);
  void StepControl(double now);
  void StreamSetpoint(double now, bool force);
  void Refuse(const std::string& why);
  void EndControl(ControlState state);
  void Record(LinkRecord::Kind kind, bool refusal, std::string text);
  bool LinkUp(double now) const;
  bool Airborne() const;
  CommandResult CheckCommandable(bool need_airborne) const;
  void HoldHere();
  Eigen::Vector3d Position() const { return vehicle_.position; }

  const Clock& clock_;
  MavlinkAutopilotConfig config_;
  Link link_;

  // Vehicle
  std::uint8_t target_system_ = 0;  // 0 until the first autopilot heartbeat
  std::optional<double> last_heartbeat_s_;
  bool link_up_reported_ = false;
  bool armed_ = false;
  VehicleMode vehicle_mode_ = VehicleMode::kOther;
  std::uint32_t custom_mode_ = 0;
  std::uint8_t landed_state_ = kLandedUndefined;
  controllers::QuadrotorState vehicle_;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();  // body (FLU) in W
  Eigen::Vector3d body_acceleration_ = Eigen::Vector3d::Zero();
  std::optional<double> last_position_s_;
  std::uint64_t pose_sequence_ = 0;
  BatteryReading battery_;
  std::string last_status_text_;

  // Control
  ControlState control_ = ControlState::kIdle;
  double control_since_s_ = 0.0;
  bool armed_by_sortie_ = false;
  std::deque<PendingCommand> commands_;
  SetpointKind setpoint_ = SetpointKind::kNone;
  Eigen::Vector3d setpoint_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d setpoint_velocity_ = Eigen::Vector3d::Zero();
  double setpoint_yaw_ = 0.0;
  double setpoint_yaw_rate_ = 0.0;
  controllers::RpytCommand rpyt_;
  double setpoint_refreshed_s_ = 0.0;
  double last_setpoint_sent_s_ = -1e9;
  double last_heartbeat_sent_s_ = -1e9;

  std::deque<LinkRecord> records_;
  std::uint64_t dropped_records_ = 0;
  std::uint64_t override_count_ = 0;
  bool override_pending_ = false;
  bool takeoff_on_grant_ = false;  // ArduPilot: NAV_TAKEOFF once GUIDED is confirmed
  std::function<void(const LandingTarget&, double)> landing_target_handler_;
};

}  // namespace sortie::hw::mavlink
