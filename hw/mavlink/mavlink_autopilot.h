// The MAVLink autopilot driver: a PX4 or ArduPilot flight controller as sortie's Autopilot and
// PoseSource (its estimator's local position and attitude), over a Link (UDP or serial).
//
// Poll() does all the work and must be called often (every control step, ≥ 50 Hz): it reads
// telemetry, sends the 1 Hz heartbeat, runs the control hand-over sequence and streams the
// current setpoint. Nothing blocks; every time is on the Clock given at construction.
//
// The setpoint stream on its own schedule (StartSetpointSender): a thread of the driver's sends
// the latest setpoint every setpoint_period_s whatever the owner's loop is doing, so a slow
// servo-bus transaction, a planner or a late tick cannot starve PX4's offboard stream (its
// COM_OF_LOSS_T). The owner's thread still decides every setpoint (Poll and the commands publish
// it); the sender only repeats the latest one: while it is fresh (Poll ran within
// stream_keepalive_s, else the stream stops and the vehicle's own offboard failsafe acts, as it
// must for a hung computer), and an RPYT or velocity setpoint not refreshed within
// command_timeout_s becomes a hold at the position of its last publication, as Poll makes it.
// Without the sender (tests on a ManualClock) Poll alone streams, as before.
//
// Computer control (EnableComputerControl) is the sequence PX4 requires for offboard control:
//   1. stream setpoints (hold here) for stream_before_mode_s at 1/setpoint_period_s (≥ 10 Hz);
//   2. arm (MAV_CMD_COMPONENT_ARM_DISARM) unless armed, wait for its COMMAND_ACK;
//   3. ask for OFFBOARD (PX4) / GUIDED (ArduPilot) with MAV_CMD_DO_SET_MODE, wait for its ACK;
//   4. control is granted when the vehicle's heartbeat reports that mode.
// A refusal at any step (an ACK other than ACCEPTED, no final ACK within command_ack_timeout_s,
// the mode not confirmed) ends the sequence: a refusal record with the ACK result and the latest
// STATUSTEXT, the stream stops and, if sortie armed a vehicle on the ground, it disarms it again.
//
// Commands follow the MAVLink command protocol: a COMMAND_LONG without its COMMAND_ACK is sent
// again with `confirmation` counting up, the wait doubling from command_retry_s up to
// command_retry_max_s, until command_ack_timeout_s after the first transmission (the stated bound:
// sends at 0, 0.3, 0.9, 2.1, 3.3, 4.5 s, refused at 5 s with the defaults). MAV_RESULT_IN_PROGRESS
// stops the retransmissions and restarts that bound; MAV_RESULT_TEMPORARILY_REJECTED ("retrying
// later should work") is retried on the same schedule within the bound. Every other result ends
// the command.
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

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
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
  double command_retry_s = 0.3;        // first COMMAND_LONG retransmission without its ACK
  double command_retry_max_s = 1.2;    // the wait doubles per retransmission up to this
  double command_ack_timeout_s = 5.0;  // no final ACK this long after the first send: refused
  double stream_keepalive_s = 2.0;     // the sender repeats a setpoint Poll published this recently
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
  ~MavlinkAutopilot() override;
  MavlinkAutopilot(const MavlinkAutopilot&) = delete;
  MavlinkAutopilot& operator=(const MavlinkAutopilot&) = delete;

  void Poll();

  // Starts the setpoint sender thread (see the header comment); idempotent. The clock must be
  // safe to read from another thread (SteadyClock is; ManualClock is not). Stopped and joined by
  // StopSetpointSender() and the destructor.
  void StartSetpointSender();
  void StopSetpointSender();
  bool setpoint_sender_running() const { return sender_.joinable(); }
  struct StreamStatistics {
    std::uint64_t sent_by_poll = 0;    // by Poll and the commands (the owner's thread)
    std::uint64_t sent_by_sender = 0;  // by the sender thread, on its own schedule
    std::uint64_t sender_wakeups = 0;  // the sender's loop iterations
    std::uint64_t stale_wakeups = 0;   // wake-ups that sent nothing: Poll silent > keepalive
    std::uint64_t fallback_holds = 0;  // RPYT / velocity past command_timeout_s sent as a hold
  };
  StreamStatistics stream_statistics() const;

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
  // The vehicle's heartbeat says it has finished starting (system_status neither MAV_STATE_UNINIT,
  // BOOT nor CALIBRATING): it serves commands. `sortie vehicle` reports BOOT until its world and
  // camera are loaded, as PX4 and ArduPilot do during their own start-up.
  bool VehicleReady() const { return HeartbeatSeen() && vehicle_system_status_ >= kStateStandby; }
  std::uint8_t vehicle_system_status() const { return vehicle_system_status_; }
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
    double first_sent_s = 0.0;  // the bound command_ack_timeout_s runs from here
    double sent_s = 0.0;
    double retry_s = 0.0;  // the current wait before retransmitting
    int attempts = 0;
    bool in_progress = false;         // MAV_RESULT_IN_PROGRESS: wait, do not retransmit
    std::uint8_t last_result = 0xFF;  // the latest non-final ACK result, 0xFF none
  };
  // The setpoint stream's hand-over between the owner's thread and the sender (stream_mutex_).
  struct StreamSlot {
    bool active = false;
    std::variant<SetPositionTargetLocalNed, SetAttitudeTarget> message;
    bool expires = false;  // RPYT / velocity: `fallback` after expires_s
    double expires_s = 0.0;
    SetPositionTargetLocalNed fallback;  // hold at the position of the last publication
    double published_s = 0.0;            // the owner's last publication
    double last_sent_s = -1e9;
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
  void StopStream();
  void SendStreamLocked(double now);  // with stream_mutex_ held
  void SenderLoop();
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
  double last_heartbeat_sent_s_ = -1e9;
  std::uint8_t vehicle_system_status_ = kStateUninit;

  // The stream slot and the sender thread. Lock order: stream_mutex_, then the link's.
  mutable std::mutex stream_mutex_;
  StreamSlot stream_;
  StreamStatistics stream_statistics_;
  bool sender_stop_ = false;
  std::condition_variable sender_wake_;
  std::thread sender_;

  std::deque<LinkRecord> records_;
  std::uint64_t dropped_records_ = 0;
  std::uint64_t override_count_ = 0;
  bool override_pending_ = false;
  bool takeoff_on_grant_ = false;  // ArduPilot: NAV_TAKEOFF once GUIDED is confirmed
  std::function<void(const LandingTarget&, double)> landing_target_handler_;
};

}  // namespace sortie::hw::mavlink
