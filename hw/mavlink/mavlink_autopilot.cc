#include "hw/mavlink/mavlink_autopilot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace sortie::hw::mavlink {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string StatusTextString(const Statustext& text) {
  const auto end = std::find(text.text.begin(), text.text.end(), '\0');
  return std::string(text.text.begin(), end);
}

}  // namespace

std::string_view ToString(LinkRecord::Kind kind) {
  switch (kind) {
    case LinkRecord::Kind::kCommandAck:
      return "command_ack";
    case LinkRecord::Kind::kStatusText:
      return "status_text";
    case LinkRecord::Kind::kControl:
      return "control";
    case LinkRecord::Kind::kOverride:
      return "override";
    case LinkRecord::Kind::kLink:
      return "link";
    case LinkRecord::Kind::kFailsafe:
      return "failsafe";
  }
  return "unknown";
}

std::string_view ToString(ControlState state) {
  switch (state) {
    case ControlState::kIdle:
      return "idle";
    case ControlState::kStreaming:
      return "streaming";
    case ControlState::kArming:
      return "arming";
    case ControlState::kSwitchingMode:
      return "switching_mode";
    case ControlState::kConfirmingMode:
      return "confirming_mode";
    case ControlState::kGranted:
      return "granted";
    case ControlState::kLanding:
      return "landing";
    case ControlState::kReleased:
      return "released";
    case ControlState::kRefused:
      return "refused";
    case ControlState::kOverridden:
      return "overridden";
    case ControlState::kLinkLost:
      return "link_lost";
  }
  return "unknown";
}

MavlinkAutopilot::MavlinkAutopilot(std::unique_ptr<Transport> transport, const Clock& clock,
                                   MavlinkAutopilotConfig config, LinkConfig link_config)
    : clock_(clock), config_(std::move(config)), link_(std::move(transport), clock, link_config) {
  battery_.voltage_v = kNaN;
  battery_.current_a = kNaN;
}

MavlinkAutopilot::~MavlinkAutopilot() { StopSetpointSender(); }

// ---- The setpoint sender ------------------------------------------------------------------

void MavlinkAutopilot::StartSetpointSender() {
  if (sender_.joinable()) return;
  {
    const std::lock_guard lock(stream_mutex_);
    sender_stop_ = false;
  }
  sender_ = std::thread([this] { SenderLoop(); });
}

void MavlinkAutopilot::StopSetpointSender() {
  if (!sender_.joinable()) return;
  {
    const std::lock_guard lock(stream_mutex_);
    sender_stop_ = true;
  }
  sender_wake_.notify_all();
  sender_.join();
}

MavlinkAutopilot::StreamStatistics MavlinkAutopilot::stream_statistics() const {
  const std::lock_guard lock(stream_mutex_);
  return stream_statistics_;
}

void MavlinkAutopilot::SenderLoop() {
  const double period = config_.setpoint_period_s;
  std::unique_lock lock(stream_mutex_);
  while (!sender_stop_) {
    const double now = clock_.Now();
    ++stream_statistics_.sender_wakeups;
    double wait = period;
    if (stream_.active && now - stream_.published_s > config_.stream_keepalive_s) {
      ++stream_statistics_.stale_wakeups;  // the owner's loop is silent: let the vehicle decide
    } else if (stream_.active) {
      if (now - stream_.last_sent_s >= period) {
        SendStreamLocked(now);
        ++stream_statistics_.sent_by_sender;
      }
      wait = stream_.last_sent_s + period - now;
    }
    // Sleep until the next setpoint is due (at least 1 ms, at most one period).
    wait = std::clamp(wait, 1e-3, period);
    sender_wake_.wait_for(lock, std::chrono::duration<double>(wait),
                          [this] { return sender_stop_; });
  }
}

void MavlinkAutopilot::SendStreamLocked(double now) {
  const auto time_boot_ms = static_cast<std::uint32_t>(std::max(0.0, now) * 1000.0);
  stream_.last_sent_s = now;
  if (stream_.expires && now > stream_.expires_s) {
    SetPositionTargetLocalNed hold = stream_.fallback;
    hold.time_boot_ms = time_boot_ms;
    ++stream_statistics_.fallback_holds;
    link_.Send(hold);
    return;
  }
  std::visit(
      [&](auto message) {
        message.time_boot_ms = time_boot_ms;
        link_.Send(message);
      },
      stream_.message);
}

void MavlinkAutopilot::StopStream() {
  const std::lock_guard lock(stream_mutex_);
  stream_.active = false;
}

// ---- Receiving ----------------------------------------------------------------------------

void MavlinkAutopilot::Poll() {
  link_.Poll([this](const ReceivedMessage& received) { Handle(received); });
  const double now = clock_.Now();

  const bool up = LinkUp(now);
  if (up != link_up_reported_) {
    link_up_reported_ = up;
    Record(LinkRecord::Kind::kLink, !up,
           up ? "vehicle heartbeat received (system " + std::to_string(target_system_) + ")"
              : "vehicle heartbeat lost for " + std::to_string(config_.heartbeat_timeout_s) + " s");
    if (!up && control_ != ControlState::kIdle && control_ != ControlState::kRefused &&
        control_ != ControlState::kReleased && control_ != ControlState::kOverridden) {
      commands_.clear();
      EndControl(ControlState::kLinkLost);
    }
  }

  if (now - last_heartbeat_sent_s_ >= config_.heartbeat_period_s) {
    Heartbeat heartbeat;
    heartbeat.type = kTypeOnboardController;
    heartbeat.autopilot = kAutopilotInvalid;
    heartbeat.system_status = kStateActive;
    link_.Send(heartbeat);
    last_heartbeat_sent_s_ = now;
  }
  if (up) {
    ServiceCommands(now);
    StepControl(now);
  }
  StreamSetpoint(now, false);  // publishes (or stops) the stream for the sender, too
}

void MavlinkAutopilot::Handle(const ReceivedMessage& received) {
  const double now = clock_.Now();
  if (const auto* heartbeat = std::get_if<Heartbeat>(&received.message)) {
    if (heartbeat->autopilot == kAutopilotInvalid || heartbeat->type == kTypeGcs) return;
    if (target_system_ == 0) target_system_ = received.header.system_id;
    if (received.header.system_id != target_system_) return;
    last_heartbeat_s_ = now;
    vehicle_system_status_ = heartbeat->system_status;
    armed_ = (heartbeat->base_mode & kModeFlagSafetyArmed) != 0;
    const VehicleMode mode = ModeFromCustomMode(config_.dialect, heartbeat->custom_mode);
    if (mode != vehicle_mode_ || heartbeat->custom_mode != custom_mode_) {
      if (custom_mode_ != 0 || vehicle_mode_ != VehicleMode::kOther) {
        Record(LinkRecord::Kind::kControl, false,
               "vehicle mode " + std::string(ToString(vehicle_mode_)) + " -> " +
                   std::string(ToString(mode)));
      }
      vehicle_mode_ = mode;
      custom_mode_ = heartbeat->custom_mode;
      // Who changed it? Inside the hand-over or while holding control, anything but offboard
      // (or the landing sortie asked for) is the pilot's doing.
      const bool holding = control_ == ControlState::kGranted;
      const bool landing_ok = control_ == ControlState::kLanding && mode == VehicleMode::kLand;
      if (holding && mode != VehicleMode::kOffboard && !landing_ok) {
        ++override_count_;
        override_pending_ = true;
        Record(LinkRecord::Kind::kOverride, false,
               "pilot override: vehicle switched to " + std::string(ToString(mode)) +
                   " while sortie held offboard control");
        commands_.clear();
        EndControl(ControlState::kOverridden);
      } else if (control_ == ControlState::kLanding && mode != VehicleMode::kLand) {
        ++override_count_;
        override_pending_ = true;
        Record(LinkRecord::Kind::kOverride, false,
               "pilot override during landing: vehicle switched to " + std::string(ToString(mode)));
        EndControl(ControlState::kOverridden);
      }
    }
    return;
  }
  if (target_system_ == 0 || received.header.system_id != target_system_) return;

  if (const auto* target = std::get_if<LandingTarget>(&received.message)) {
    if (landing_target_handler_) landing_target_handler_(*target, now);
    return;
  }
  const FrameConvention& frames = config_.frames;
  if (const auto* attitude = std::get_if<Attitude>(&received.message)) {
    const Eigen::Vector3d euler =
        frames.WorldEulerFromNed(Eigen::Vector3d(attitude->roll, attitude->pitch, attitude->yaw));
    vehicle_.euler_angles = euler;
    rotation_ = controllers::RotationFromEuler(euler);
    vehicle_.angular_velocity = FrameConvention::FluFromFrd(
        Eigen::Vector3d(attitude->rollspeed, attitude->pitchspeed, attitude->yawspeed));
  } else if (const auto* quaternion = std::get_if<AttitudeQuaternion>(&received.message)) {
    rotation_ = frames.WorldFluFromNedFrd(RotationFromMavlinkQuaternion(
        quaternion->q1, quaternion->q2, quaternion->q3, quaternion->q4));
    vehicle_.euler_angles = controllers::EulerFromRotation(rotation_);
    vehicle_.angular_velocity = FrameConvention::FluFromFrd(
        Eigen::Vector3d(quaternion->rollspeed, quaternion->pitchspeed, quaternion->yawspeed));
  } else if (const auto* position = std::get_if<LocalPositionNed>(&received.message)) {
    vehicle_.position = frames.WorldFromNed(Eigen::Vector3d(position->x, position->y, position->z));
    vehicle_.velocity =
        frames.WorldFromNed(Eigen::Vector3d(position->vx, position->vy, position->vz));
    last_position_s_ = now;
    ++pose_sequence_;
  } else if (const auto* imu = std::get_if<HighresImu>(&received.message)) {
    // Specific force f (FRD) to a_b = Rᵀ p̈ = f_FLU + Rᵀ g of (6.8).
    const Eigen::Vector3d specific_force =
        FrameConvention::FluFromFrd(Eigen::Vector3d(imu->xacc, imu->yacc, imu->zacc));
    body_acceleration_ = specific_force + rotation_.transpose() * controllers::kGravityVector;
  } else if (const auto* scaled = std::get_if<ScaledImu>(&received.message)) {
    constexpr double kMilliG = controllers::kGravity / 1000.0;
    const Eigen::Vector3d specific_force = FrameConvention::FluFromFrd(
        Eigen::Vector3d(scaled->xacc, scaled->yacc, scaled->zacc) * kMilliG);
    body_acceleration_ = specific_force + rotation_.transpose() * controllers::kGravityVector;
  } else if (const auto* battery = std::get_if<BatteryStatus>(&received.message)) {
    if (battery->battery_remaining >= 0) battery_.remaining_percent = battery->battery_remaining;
    if (battery->current_battery >= 0) battery_.current_a = battery->current_battery / 100.0;
    double volts = 0.0;
    for (std::uint16_t cell : battery->voltages) {
      if (cell != 0xFFFF) volts += cell / 1000.0;
    }
    if (volts > 0.0) battery_.voltage_v = volts;
    battery_.time_s = now;
  } else if (const auto* status = std::get_if<SysStatus>(&received.message)) {
    if (status->battery_remaining >= 0) battery_.remaining_percent = status->battery_remaining;
    if (status->voltage_battery != 0xFFFF) battery_.voltage_v = status->voltage_battery / 1000.0;
    if (status->current_battery >= 0) battery_.current_a = status->current_battery / 100.0;
    battery_.time_s = now;
  } else if (const auto* extended = std::get_if<ExtendedSysState>(&received.message)) {
    landed_state_ = extended->landed_state;
  } else if (const auto* text = std::get_if<Statustext>(&received.message)) {
    last_status_text_ = StatusTextString(*text);
    Record(LinkRecord::Kind::kStatusText, text->severity <= kSeverityWarning,
           "severity " + std::to_string(text->severity) + ": " + last_status_text_);
  } else if (const auto* ack = std::get_if<CommandAck>(&received.message)) {
    HandleAck(*ack);
  }
}

// ---- Commands (COMMAND_LONG with retransmission) ---------------------------------------------

void MavlinkAutopilot::Queue(std::uint16_t command, Purpose purpose, float p1, float p2, float p3,
                             float p7) {
  PendingCommand pending;
  pending.command.command = command;
  pending.command.target_system = target_system_;
  pending.command.target_component = config_.target_component;
  pending.command.param1 = p1;
  pending.command.param2 = p2;
  pending.command.param3 = p3;
  pending.command.param7 = p7;
  pending.purpose = purpose;
  commands_.push_back(pending);
}

void MavlinkAutopilot::QueueSetMode(VehicleMode mode, Purpose purpose) {
  float p2 = 0.0f;
  float p3 = 0.0f;
  SetModeParameters(config_.dialect, mode, &p2, &p3);
  Queue(kCmdDoSetMode, purpose, kModeFlagCustomModeEnabled, p2, p3);
}

void MavlinkAutopilot::ServiceCommands(double now) {
  if (commands_.empty()) return;
  PendingCommand& front = commands_.front();
  if (front.attempts > 0 && now - front.first_sent_s >= config_.command_ack_timeout_s) {
    const PendingCommand failed = front;
    commands_.pop_front();
    std::ostringstream why;
    why << CommandName(failed.command.command) << ": "
        << (failed.last_result == 0xFF ? std::string("no COMMAND_ACK")
                                       : "still " + ResultName(failed.last_result))
        << " within " << config_.command_ack_timeout_s << " s (" << failed.attempts
        << (failed.attempts == 1 ? " attempt)" : " attempts)");
    CommandFinished(failed.purpose, false, why.str());
    return;
  }
  if (front.attempts > 0 && (front.in_progress || now - front.sent_s < front.retry_s)) return;
  if (front.attempts == 0) {
    front.first_sent_s = now;
    front.retry_s = config_.command_retry_s;
  } else {
    front.retry_s = std::min(2.0 * front.retry_s, config_.command_retry_max_s);
  }
  front.command.confirmation = static_cast<std::uint8_t>(std::min(front.attempts, 255));
  front.command.target_system = target_system_;
  link_.Send(front.command);
  front.sent_s = now;
  ++front.attempts;
}

void MavlinkAutopilot::HandleAck(const CommandAck& ack) {
  std::string text = CommandName(ack.command) + ": " + ResultName(ack.result);
  const bool accepted = ack.result == kResultAccepted;
  if (!accepted && !last_status_text_.empty()) text += " (\"" + last_status_text_ + "\")";
  const bool ours = !commands_.empty() && commands_.front().command.command == ack.command;
  if (ack.result == kResultInProgress || ack.result == kResultTemporarilyRejected) {
    // Not final: in progress waits (the bound restarts), temporarily rejected is retried.
    Record(LinkRecord::Kind::kCommandAck, false, text);
    if (ours) {
      PendingCommand& front = commands_.front();
      front.last_result = ack.result;
      front.in_progress = ack.result == kResultInProgress;
      if (front.in_progress) front.first_sent_s = clock_.Now();
    }
    return;
  }
  Record(LinkRecord::Kind::kCommandAck, !accepted, text);
  if (!ours) return;
  const Purpose purpose = commands_.front().purpose;
  commands_.pop_front();
  CommandFinished(purpose, accepted, text);
}

void MavlinkAutopilot::CommandFinished(Purpose purpose, bool accepted, const std::string& why) {
  const double now = clock_.Now();
  switch (purpose) {
    case Purpose::kArm:
      if (control_ != ControlState::kArming) return;
      if (!accepted) {
        Refuse("arming refused: " + why);
        return;
      }
      armed_by_sortie_ = true;
      QueueSetMode(VehicleMode::kOffboard, Purpose::kSetOffboard);
      control_ = ControlState::kSwitchingMode;
      control_since_s_ = now;
      return;
    case Purpose::kSetOffboard:
      if (control_ != ControlState::kSwitchingMode) return;
      if (!accepted) {
        Refuse(std::string(config_.dialect == Dialect::kPx4 ? "offboard" : "guided") +
               " mode refused: " + why);
        return;
      }
      control_ = ControlState::kConfirmingMode;
      control_since_s_ = now;
      return;
    case Purpose::kLand:
      if (!accepted) {
        // The vehicle will not land on command: hold where it is and say so.
        Record(LinkRecord::Kind::kFailsafe, true, "landing refused, holding: " + why);
        if (control_ == ControlState::kLanding) {
          control_ = ControlState::kGranted;
          HoldHere();
        }
      }
      return;
    case Purpose::kTakeoff:
      if (!accepted) {
        Record(LinkRecord::Kind::kFailsafe, true, "take-off refused: " + why);
        if (setpoint_ == SetpointKind::kTakeoff) HoldHere();
      }
      return;
    case Purpose::kDisarm:
    case Purpose::kSetHold:
      if (!accepted) Record(LinkRecord::Kind::kFailsafe, true, why);
      return;
  }
}

// ---- The hand-over sequence and the stream ----------------------------------------------------

void MavlinkAutopilot::StepControl(double now) {
  switch (control_) {
    case ControlState::kStreaming:
      if (now - control_since_s_ >= config_.stream_before_mode_s) {
        if (armed_) {
          QueueSetMode(VehicleMode::kOffboard, Purpose::kSetOffboard);
          control_ = ControlState::kSwitchingMode;
        } else {
          Queue(kCmdComponentArmDisarm, Purpose::kArm, 1.0f);
          control_ = ControlState::kArming;
        }
        control_since_s_ = now;
      }
      break;
    case ControlState::kConfirmingMode:
      if (vehicle_mode_ == VehicleMode::kOffboard) {
        control_ = ControlState::kGranted;
        Record(LinkRecord::Kind::kControl, false,
               "computer control granted (" +
                   std::string(config_.dialect == Dialect::kPx4 ? "PX4 OFFBOARD" : "GUIDED") + ")");
        if (takeoff_on_grant_ && setpoint_ == SetpointKind::kTakeoff) {
          Queue(kCmdNavTakeoff, Purpose::kTakeoff, 0, 0, 0,
                static_cast<float>(config_.takeoff_height_m));
        }
        takeoff_on_grant_ = false;
      } else if (now - control_since_s_ > config_.mode_confirm_timeout_s) {
        Refuse("mode change acknowledged but the heartbeat still reports " +
               std::string(ToString(vehicle_mode_)));
      }
      break;
    case ControlState::kGranted:
      if ((setpoint_ == SetpointKind::kRpyt || setpoint_ == SetpointKind::kVelocity) &&
          now - setpoint_refreshed_s_ > config_.command_timeout_s) {
        Record(LinkRecord::Kind::kFailsafe, false,
               "no new command within " + std::to_string(config_.command_timeout_s) +
                   " s: holding position");
        HoldHere();
      }
      if (setpoint_ == SetpointKind::kTakeoff &&
          std::abs(vehicle_.position.z() - setpoint_position_.z()) < config_.takeoff_tolerance_m &&
          landed_state_ != kLandedOnGround) {
        setpoint_ = SetpointKind::kHold;
      }
      break;
    case ControlState::kLanding:
      if (landed_state_ == kLandedOnGround && vehicle_mode_ == VehicleMode::kLand) {
        Record(LinkRecord::Kind::kControl, false, "landed");
        setpoint_ = SetpointKind::kNone;
        control_ = ControlState::kIdle;
        StopStream();
      }
      break;
    default:
      break;
  }
}

void MavlinkAutopilot::StreamSetpoint(double now, bool force) {
  const bool streaming =
      control_ == ControlState::kStreaming || control_ == ControlState::kArming ||
      control_ == ControlState::kSwitchingMode || control_ == ControlState::kConfirmingMode ||
      control_ == ControlState::kGranted;
  if (!streaming || setpoint_ == SetpointKind::kNone) {
    StopStream();
    return;
  }
  // The message (time_boot_ms is set when it is sent), and the hold it becomes when an RPYT or
  // velocity setpoint is not refreshed within command_timeout_s (StepControl's HoldHere).
  const FrameConvention& frames = config_.frames;
  std::variant<SetPositionTargetLocalNed, SetAttitudeTarget> message;
  SetPositionTargetLocalNed hold;
  hold.target_system = target_system_;
  hold.target_component = config_.target_component;
  hold.coordinate_frame = kFrameLocalNed;
  {
    const Eigen::Vector3d p = frames.NedFromWorld(vehicle_.position);
    hold.x = static_cast<float>(p.x());
    hold.y = static_cast<float>(p.y());
    hold.z = static_cast<float>(p.z());
    hold.yaw = static_cast<float>(frames.NedYawFromWorld(vehicle_.yaw()));
    hold.type_mask = kIgnoreVelocity | kIgnoreAcceleration | kIgnoreYawRate;
  }
  if (setpoint_ == SetpointKind::kRpyt) {
    // Roll and pitch from the command, yaw from the current estimate; the yaw rate as a body
    // rate (the Euler rate ψ̇ equals the body z rate in level flight).
    SetAttitudeTarget target;
    const Eigen::Matrix3d attitude =
        controllers::RotationFromEuler(Eigen::Vector3d(rpyt_.roll, rpyt_.pitch, vehicle_.yaw()));
    const Eigen::Vector4f q = MavlinkQuaternionFromRotation(frames.NedFrdFromWorldFlu(attitude));
    target.q = {q[0], q[1], q[2], q[3]};
    target.body_yaw_rate = static_cast<float>(-rpyt_.yaw_rate);
    target.thrust =
        static_cast<float>(std::clamp(rpyt_.thrust / 100.0 * config_.thrust_scale, 0.0, 1.0));
    target.type_mask = kIgnoreBodyRollRate | kIgnoreBodyPitchRate;
    target.target_system = target_system_;
    target.target_component = config_.target_component;
    message = target;
  } else {
    SetPositionTargetLocalNed target;
    target.target_system = target_system_;
    target.target_component = config_.target_component;
    target.coordinate_frame = kFrameLocalNed;
    if (setpoint_ == SetpointKind::kVelocity) {
      const Eigen::Vector3d v = frames.NedFromWorld(setpoint_velocity_);
      target.vx = static_cast<float>(v.x());
      target.vy = static_cast<float>(v.y());
      target.vz = static_cast<float>(v.z());
      target.yaw_rate = static_cast<float>(-setpoint_yaw_rate_);
      target.type_mask = kIgnorePosition | kIgnoreAcceleration | kIgnoreYaw;
    } else {
      const Eigen::Vector3d p = frames.NedFromWorld(setpoint_position_);
      target.x = static_cast<float>(p.x());
      target.y = static_cast<float>(p.y());
      target.z = static_cast<float>(p.z());
      target.yaw = static_cast<float>(frames.NedYawFromWorld(setpoint_yaw_));
      target.type_mask = kIgnoreVelocity | kIgnoreAcceleration | kIgnoreYawRate;
    }
    message = target;
  }
  const std::lock_guard lock(stream_mutex_);
  stream_.active = true;
  stream_.message = message;
  stream_.expires = setpoint_ == SetpointKind::kRpyt || setpoint_ == SetpointKind::kVelocity;
  stream_.expires_s = setpoint_refreshed_s_ + config_.command_timeout_s;
  stream_.fallback = hold;
  stream_.published_s = now;
  if (!force && now - stream_.last_sent_s < config_.setpoint_period_s) return;
  SendStreamLocked(now);
  ++stream_statistics_.sent_by_poll;
}

void MavlinkAutopilot::Refuse(const std::string& why) {
  Record(LinkRecord::Kind::kControl, true, why);
  commands_.clear();
  if (armed_by_sortie_ && !Airborne()) {
    Queue(kCmdComponentArmDisarm, Purpose::kDisarm, 0.0f);
    armed_by_sortie_ = false;
  }
  EndControl(ControlState::kRefused);
}

void MavlinkAutopilot::EndControl(ControlState state) {
  takeoff_on_grant_ = false;
  control_ = state;
  control_since_s_ = clock_.Now();
  setpoint_ = SetpointKind::kNone;
  StopStream();
}

void MavlinkAutopilot::HoldHere() {
  setpoint_ = SetpointKind::kHold;
  setpoint_position_ = vehicle_.position;
  setpoint_yaw_ = vehicle_.yaw();
  setpoint_refreshed_s_ = clock_.Now();
}

void MavlinkAutopilot::Record(LinkRecord::Kind kind, bool refusal, std::string text) {
  if (records_.size() >= config_.max_records) {
    records_.pop_front();
    ++dropped_records_;
  }
  records_.push_back({clock_.Now(), kind, refusal, std::move(text)});
}

std::vector<LinkRecord> MavlinkAutopilot::TakeRecords() {
  std::vector<LinkRecord> out(records_.begin(), records_.end());
  records_.clear();
  return out;
}

bool MavlinkAutopilot::TakeOverride() {
  const bool pending = override_pending_;
  override_pending_ = false;
  return pending;
}

bool MavlinkAutopilot::LinkUp(double now) const {
  return last_heartbeat_s_ && now - *last_heartbeat_s_ <= config_.heartbeat_timeout_s;
}

bool MavlinkAutopilot::Airborne() const {
  return landed_state_ == kLandedInAir || landed_state_ == kLandedTakeoff ||
         landed_state_ == kLandedLanding;
}

// ---- The Autopilot interface ------------------------------------------------------------------

AutopilotState MavlinkAutopilot::State() const {
  AutopilotState state;
  state.time_s = last_position_s_.value_or(0.0);
  state.vehicle = vehicle_;
  state.body_acceleration = body_acceleration_;
  state.battery_percent = battery_.remaining_percent;
  state.computer_control = control_ == ControlState::kGranted || control_ == ControlState::kLanding;
  if (!Airborne()) {
    state.mode = setpoint_ == SetpointKind::kTakeoff ? FlightMode::kTakingOff : FlightMode::kLanded;
  } else if (control_ == ControlState::kLanding || landed_state_ == kLandedLanding ||
             vehicle_mode_ == VehicleMode::kLand) {
    state.mode = FlightMode::kLanding;
  } else if (landed_state_ == kLandedTakeoff || setpoint_ == SetpointKind::kTakeoff) {
    state.mode = FlightMode::kTakingOff;
  } else if (control_ != ControlState::kGranted) {
    state.mode = FlightMode::kHovering;  // the vehicle's own hold (or a pilot)
  } else {
    switch (setpoint_) {
      case SetpointKind::kPosition:
        state.mode = FlightMode::kPositionGoal;
        break;
      case SetpointKind::kVelocity:
        state.mode = FlightMode::kVelocityGoal;
        break;
      case SetpointKind::kRpyt:
        state.mode = FlightMode::kRpyt;
        break;
      default:
        state.mode = FlightMode::kHovering;
    }
  }
  return state;
}

DriverStatus MavlinkAutopilot::Status() const {
  const double now = clock_.Now();
  if (!last_heartbeat_s_) {
    return {DriverHealth::kNotResponding, -std::numeric_limits<double>::infinity(),
            "no heartbeat from the vehicle yet"};
  }
  if (!LinkUp(now))
    return {DriverHealth::kNotResponding, *last_heartbeat_s_, "vehicle heartbeat lost"};
  if (!last_position_s_ || now - *last_position_s_ > config_.telemetry_timeout_s) {
    return {DriverHealth::kDegraded, *last_heartbeat_s_, "no recent LOCAL_POSITION_NED"};
  }
  return {DriverHealth::kOk, std::max(*last_heartbeat_s_, *last_position_s_), ""};
}

CommandResult MavlinkAutopilot::CheckCommandable(bool need_airborne) const {
  if (!LinkUp(clock_.Now())) return CommandResult::kRejectedNotResponding;
  if (control_ != ControlState::kGranted) return CommandResult::kRejectedNoComputerControl;
  if (need_airborne && !Airborne()) return CommandResult::kRejectedWrongMode;
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::EnableComputerControl() {
  const double now = clock_.Now();
  if (!LinkUp(now)) return CommandResult::kRejectedNotResponding;
  if (!last_position_s_) return CommandResult::kRejectedNotResponding;  // nothing to hold yet
  switch (control_) {
    case ControlState::kStreaming:
    case ControlState::kArming:
    case ControlState::kSwitchingMode:
    case ControlState::kConfirmingMode:
    case ControlState::kGranted:
      return CommandResult::kAccepted;
    default:
      break;
  }
  Record(LinkRecord::Kind::kControl, false, "requesting computer control");
  HoldHere();
  control_ = ControlState::kStreaming;
  control_since_s_ = now;
  StreamSetpoint(now, true);
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::DisableComputerControl() {
  if (!LinkUp(clock_.Now())) return CommandResult::kRejectedNotResponding;
  if (control_ == ControlState::kIdle || control_ == ControlState::kReleased ||
      control_ == ControlState::kRefused || control_ == ControlState::kOverridden) {
    return CommandResult::kAccepted;
  }
  commands_.clear();
  if (Airborne()) {
    QueueSetMode(VehicleMode::kHold, Purpose::kSetHold);
  } else if (armed_by_sortie_) {
    Queue(kCmdComponentArmDisarm, Purpose::kDisarm, 0.0f);
    armed_by_sortie_ = false;
  }
  Record(LinkRecord::Kind::kControl, false, "computer control released");
  EndControl(ControlState::kReleased);
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::Takeoff() {
  // During the hand-over the take-off is the streamed setpoint, flown once control is granted
  // (a mission's take-off action asks for control and takes off in one tick).
  const bool handing_over =
      control_ == ControlState::kStreaming || control_ == ControlState::kArming ||
      control_ == ControlState::kSwitchingMode || control_ == ControlState::kConfirmingMode;
  if (handing_over) {
    if (!LinkUp(clock_.Now())) return CommandResult::kRejectedNotResponding;
  } else if (const CommandResult r = CheckCommandable(false); r != CommandResult::kAccepted) {
    return r;
  }
  if (Airborne()) return CommandResult::kRejectedWrongMode;
  setpoint_ = SetpointKind::kTakeoff;
  setpoint_position_ = vehicle_.position + Eigen::Vector3d(0.0, 0.0, config_.takeoff_height_m);
  setpoint_yaw_ = vehicle_.yaw();
  setpoint_refreshed_s_ = clock_.Now();
  if (config_.dialect == Dialect::kArduPilot) {
    if (handing_over) {
      takeoff_on_grant_ = true;
    } else {
      Queue(kCmdNavTakeoff, Purpose::kTakeoff, 0, 0, 0,
            static_cast<float>(config_.takeoff_height_m));
    }
  }
  StreamSetpoint(clock_.Now(), true);
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::Land() {
  if (const CommandResult r = CheckCommandable(true); r != CommandResult::kAccepted) return r;
  commands_.clear();
  Queue(kCmdNavLand, Purpose::kLand);
  control_ = ControlState::kLanding;
  setpoint_ = SetpointKind::kNone;
  StopStream();
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::Hover() {
  if (const CommandResult r = CheckCommandable(true); r != CommandResult::kAccepted) return r;
  HoldHere();
  StreamSetpoint(clock_.Now(), true);
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::CommandRpyt(const controllers::RpytCommand& command) {
  if (const CommandResult r = CheckCommandable(true); r != CommandResult::kAccepted) return r;
  if (!controllers::AllFinite(command) || std::abs(command.roll) >= std::numbers::pi / 2.0 ||
      std::abs(command.pitch) >= std::numbers::pi / 2.0 || command.thrust < 0.0 ||
      command.thrust > 100.0) {
    return CommandResult::kRejectedInvalid;
  }
  rpyt_ = command;
  setpoint_ = SetpointKind::kRpyt;
  setpoint_refreshed_s_ = clock_.Now();
  StreamSetpoint(clock_.Now(), true);
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::CommandPositionYaw(const PositionYawGoal& goal) {
  if (const CommandResult r = CheckCommandable(true); r != CommandResult::kAccepted) return r;
  if (!goal.position.allFinite() || !std::isfinite(goal.yaw)) {
    return CommandResult::kRejectedInvalid;
  }
  setpoint_ = SetpointKind::kPosition;
  setpoint_position_ = goal.position;
  setpoint_yaw_ = goal.yaw;
  setpoint_refreshed_s_ = clock_.Now();
  StreamSetpoint(clock_.Now(), true);
  return CommandResult::kAccepted;
}

CommandResult MavlinkAutopilot::CommandVelocityYawRate(const VelocityYawRateGoal& goal) {
  if (const CommandResult r = CheckCommandable(true); r != CommandResult::kAccepted) return r;
  if (!goal.velocity.allFinite() || !std::isfinite(goal.yaw_rate)) {
    return CommandResult::kRejectedInvalid;
  }
  setpoint_ = SetpointKind::kVelocity;
  setpoint_velocity_ = goal.velocity;
  setpoint_yaw_rate_ = goal.yaw_rate;
  setpoint_refreshed_s_ = clock_.Now();
  StreamSetpoint(clock_.Now(), true);
  return CommandResult::kAccepted;
}

std::optional<PoseMeasurement> MavlinkAutopilot::Latest() const {
  if (!last_position_s_) return std::nullopt;
  PoseMeasurement pose;
  pose.stamp_s = *last_position_s_;
  pose.sequence = pose_sequence_;
  pose.pose.linear() = rotation_;
  pose.pose.translation() = vehicle_.position;
  pose.velocity = vehicle_.velocity;
  return pose;
}

}  // namespace sortie::hw::mavlink
