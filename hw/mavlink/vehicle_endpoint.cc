#include "hw/mavlink/vehicle_endpoint.h"

#include <algorithm>
#include <cmath>

#include "controllers/types.h"

namespace sortie::hw::mavlink {

VehicleEndpoint::VehicleEndpoint(std::unique_ptr<Transport> transport, const Clock& clock,
                                 Autopilot& autopilot, VehicleEndpointConfig config,
                                 LinkConfig link_config)
    : clock_(clock),
      autopilot_(autopilot),
      config_(std::move(config)),
      link_(std::move(transport), clock, link_config),
      start_s_(clock.Now()),
      ready_(config_.start_ready) {}

void VehicleEndpoint::Poll() {
  link_.Poll([this](const ReceivedMessage& received) {
    if (!misbehaviour_.drop_link) Handle(received);
  });
  const double now = clock_.Now();
  if (mode_ == VehicleMode::kOffboard) {
    if (!StreamAlive(now)) {
      EnterHold("Offboard lost: no setpoints, holding");
    } else if (last_gcs_heartbeat_s_ && now - *last_gcs_heartbeat_s_ > config_.gcs_timeout_s) {
      EnterHold("Data link lost: holding");
    }
  }
  const AutopilotState state = autopilot_.State();
  if (mode_ == VehicleMode::kLand && state.mode == FlightMode::kLanded && armed_) {
    armed_ = false;  // PX4 disarms after landing
    SetMode(VehicleMode::kHold);
    Say(kSeverityInfo, "Landing detected, disarmed");
  }
  if (state.mode == FlightMode::kHovering) takeoff_requested_ = false;
  if (misbehaviour_.drop_link) return;
  if (now - last_heartbeat_sent_s_ >= config_.heartbeat_period_s) {
    SendHeartbeat();
    last_heartbeat_sent_s_ = now;
  }
  if (now - last_telemetry_sent_s_ >= config_.telemetry_period_s) {
    SendTelemetry(now);
    last_telemetry_sent_s_ = now;
  }
}

bool VehicleEndpoint::StreamAlive(double now) const {
  return last_setpoint_s_ && now - *last_setpoint_s_ <= config_.offboard_timeout_s &&
         stream_count_ >= config_.min_stream_setpoints;
}

void VehicleEndpoint::SimulatePilotModeChange() {
  SetMode(VehicleMode::kManual);
  autopilot_.DisableComputerControl();  // the vehicle hovers in place under the pilot
  Say(kSeverityInfo, "Pilot switched to manual position control");
}

std::uint8_t VehicleEndpoint::LandedState() const {
  switch (autopilot_.State().mode) {
    case FlightMode::kLanded:
      return kLandedOnGround;
    case FlightMode::kTakingOff:
      return kLandedTakeoff;
    case FlightMode::kLanding:
      return kLandedLanding;
    default:
      return kLandedInAir;
  }
}

void VehicleEndpoint::Handle(const ReceivedMessage& received) {
  const double now = clock_.Now();
  if (const auto* heartbeat = std::get_if<Heartbeat>(&received.message)) {
    if (heartbeat->autopilot == kAutopilotInvalid) last_gcs_heartbeat_s_ = now;
    return;
  }
  if (const auto* command = std::get_if<CommandLong>(&received.message)) {
    if (command->target_system != 0 && command->target_system != link_.config().system_id) return;
    if (!ready_) {
      Ack(*command, kResultTemporarilyRejected, received.header);  // still starting
      return;
    }
    HandleCommand(*command, received.header);
    return;
  }
  const auto* position = std::get_if<SetPositionTargetLocalNed>(&received.message);
  const auto* attitude = std::get_if<SetAttitudeTarget>(&received.message);
  if (!position && !attitude) return;
  const std::uint8_t target = position ? position->target_system : attitude->target_system;
  if (target != 0 && target != link_.config().system_id) return;
  if (!ready_) return;
  if (!last_setpoint_s_ || now - *last_setpoint_s_ > config_.offboard_timeout_s) {
    stream_started_s_ = now;
    stream_count_ = 0;
  }
  ++stream_count_;
  ++setpoints_received_;
  last_setpoint_s_ = now;
  if (mode_ != VehicleMode::kOffboard || !armed_) return;
  if (position) ApplySetpoint(*position);
  if (attitude) ApplyAttitude(*attitude);
}

void VehicleEndpoint::HandleCommand(const CommandLong& command, const FrameHeader& from) {
  const AutopilotState state = autopilot_.State();
  const bool landed = state.mode == FlightMode::kLanded;
  switch (command.command) {
    case kCmdComponentArmDisarm:
      if (command.param1 >= 0.5f) {
        if (misbehaviour_.refuse_arming) {
          Say(kSeverityCritical, "Arming denied: preflight checks failed (simulated)");
          Ack(command, kResultDenied, from);
          return;
        }
        if (!armed_) {
          if (autopilot_.EnableComputerControl() != CommandResult::kAccepted) {
            Say(kSeverityCritical, "Arming denied: autopilot not ready");
            Ack(command, kResultDenied, from);
            return;
          }
          armed_ = true;
          Say(kSeverityInfo, "Armed by external command");
        }
        Ack(command, kResultAccepted, from);
      } else {
        if (!landed) {
          Say(kSeverityCritical, "Disarming denied: not landed");
          Ack(command, kResultDenied, from);
          return;
        }
        armed_ = false;
        if (mode_ == VehicleMode::kOffboard) SetMode(VehicleMode::kHold);
        Ack(command, kResultAccepted, from);
      }
      return;
    case kCmdDoSetMode: {
      const VehicleMode requested = ModeFromCustomMode(
          config_.dialect, CustomModeFromSetMode(config_.dialect, command.param2, command.param3));
      if (requested == VehicleMode::kOffboard) {
        const char* refusal = nullptr;
        if (misbehaviour_.refuse_mode) {
          refusal = "Offboard denied (simulated)";
        } else if (!armed_) {
          refusal = "Offboard denied: not armed";
        } else if (!StreamAlive(clock_.Now())) {
          refusal = "Offboard denied: no setpoint stream";
        }
        if (refusal) {
          Say(kSeverityCritical, refusal);
          Ack(command, kResultDenied, from);
          return;
        }
        SetMode(VehicleMode::kOffboard);
        Ack(command, kResultAccepted, from);
        return;
      }
      if (requested == VehicleMode::kHold) {
        SetMode(VehicleMode::kHold);
        if (!landed) autopilot_.Hover();
        Ack(command, kResultAccepted, from);
        return;
      }
      if (requested == VehicleMode::kLand) {
        if (landed || autopilot_.Land() != CommandResult::kAccepted) {
          Ack(command, kResultDenied, from);
          return;
        }
        SetMode(VehicleMode::kLand);
        Ack(command, kResultAccepted, from);
        return;
      }
      Ack(command, kResultUnsupported, from);
      return;
    }
    case kCmdNavLand:
      if (landed || autopilot_.Land() != CommandResult::kAccepted) {
        Say(kSeverityCritical, "Land denied: not flying under autopilot control");
        Ack(command, kResultDenied, from);
        return;
      }
      SetMode(VehicleMode::kLand);
      Ack(command, kResultAccepted, from);
      return;
    case kCmdNavTakeoff:
      if (!armed_ || !landed || autopilot_.Takeoff() != CommandResult::kAccepted) {
        Say(kSeverityCritical, "Takeoff denied: not armed on the ground");
        Ack(command, kResultDenied, from);
        return;
      }
      takeoff_requested_ = true;
      Ack(command, kResultAccepted, from);
      return;
    default:
      Ack(command, kResultUnsupported, from);
  }
}

void VehicleEndpoint::ApplySetpoint(const SetPositionTargetLocalNed& target) {
  const FrameConvention& frames = config_.frames;
  const AutopilotState state = autopilot_.State();
  const bool position_used = (target.type_mask & kIgnorePosition) != kIgnorePosition;
  const bool velocity_used = (target.type_mask & kIgnoreVelocity) != kIgnoreVelocity;
  if (position_used) {
    const Eigen::Vector3d goal = frames.WorldFromNed(Eigen::Vector3d(target.x, target.y, target.z));
    const double yaw =
        (target.type_mask & kIgnoreYaw) ? state.vehicle.yaw() : frames.WorldYawFromNed(target.yaw);
    if (state.mode == FlightMode::kLanded) {
      // PX4 takes off towards an offboard setpoint above it; ArduCopter needs NAV_TAKEOFF.
      if (config_.dialect == Dialect::kPx4 && !takeoff_requested_ &&
          goal.z() > state.vehicle.position.z() + config_.takeoff_threshold_m) {
        takeoff_requested_ = autopilot_.Takeoff() == CommandResult::kAccepted;
      }
      return;
    }
    if (state.mode == FlightMode::kTakingOff || state.mode == FlightMode::kLanding) return;
    autopilot_.CommandPositionYaw({goal, yaw});
  } else if (velocity_used) {
    if (state.mode == FlightMode::kLanded || state.mode == FlightMode::kTakingOff ||
        state.mode == FlightMode::kLanding) {
      return;
    }
    const Eigen::Vector3d velocity =
        frames.WorldFromNed(Eigen::Vector3d(target.vx, target.vy, target.vz));
    const double yaw_rate = (target.type_mask & kIgnoreYawRate) ? 0.0 : -target.yaw_rate;
    autopilot_.CommandVelocityYawRate({velocity, yaw_rate});
  }
}

void VehicleEndpoint::ApplyAttitude(const SetAttitudeTarget& target) {
  const AutopilotState state = autopilot_.State();
  if (state.mode == FlightMode::kLanded || state.mode == FlightMode::kTakingOff ||
      state.mode == FlightMode::kLanding) {
    return;
  }
  const Eigen::Matrix3d attitude = config_.frames.WorldFluFromNedFrd(
      RotationFromMavlinkQuaternion(target.q[0], target.q[1], target.q[2], target.q[3]));
  const Eigen::Vector3d euler = controllers::EulerFromRotation(attitude);
  controllers::RpytCommand command;
  command.roll = euler.x();
  command.pitch = euler.y();
  command.yaw_rate = (target.type_mask & kIgnoreBodyYawRate) ? 0.0 : -target.body_yaw_rate;
  command.thrust = std::clamp(target.thrust * 100.0 / config_.thrust_scale, 0.0, 100.0);
  autopilot_.CommandRpyt(command);
}

void VehicleEndpoint::SetMode(VehicleMode mode) { mode_ = mode; }

void VehicleEndpoint::EnterHold(std::string_view why) {
  SetMode(VehicleMode::kHold);
  if (autopilot_.State().mode != FlightMode::kLanded) autopilot_.Hover();
  Say(kSeverityWarning, why);
}

void VehicleEndpoint::Ack(const CommandLong& command, std::uint8_t result,
                          const FrameHeader& from) {
  if (misbehaviour_.drop_link) return;
  CommandAck ack;
  ack.command = command.command;
  ack.result = result;
  ack.target_system = from.system_id;
  ack.target_component = from.component_id;
  link_.Send(ack);
}

void VehicleEndpoint::Say(std::uint8_t severity, std::string_view text) {
  if (misbehaviour_.drop_link) return;
  Statustext message;
  message.severity = severity;
  std::copy_n(text.begin(), std::min(text.size(), message.text.size()), message.text.begin());
  link_.Send(message);
}

void VehicleEndpoint::SendLandingTarget(const LandingTarget& target) {
  if (misbehaviour_.drop_link) return;
  link_.Send(target);
}

void VehicleEndpoint::SendHeartbeat() {
  Heartbeat heartbeat;
  heartbeat.type = kTypeQuadrotor;
  heartbeat.autopilot = config_.dialect == Dialect::kPx4 ? kAutopilotPx4 : kAutopilotArduPilot;
  heartbeat.base_mode =
      static_cast<std::uint8_t>(kModeFlagCustomModeEnabled | (armed_ ? kModeFlagSafetyArmed : 0));
  heartbeat.custom_mode = CustomModeFor(config_.dialect, mode_);
  heartbeat.system_status = !ready_ ? kStateBoot : armed_ ? kStateActive : kStateStandby;
  link_.Send(heartbeat);
}

void VehicleEndpoint::SendTelemetry(double now) {
  const FrameConvention& frames = config_.frames;
  const AutopilotState state = autopilot_.State();
  const auto time_boot_ms = static_cast<std::uint32_t>(std::max(0.0, now - start_s_) * 1000.0);
  const Eigen::Matrix3d rotation = controllers::RotationFromEuler(state.vehicle.euler_angles);

  Attitude attitude;
  attitude.time_boot_ms = time_boot_ms;
  const Eigen::Vector3d euler = frames.NedEulerFromWorld(state.vehicle.euler_angles);
  const Eigen::Vector3d rates = FrameConvention::FrdFromFlu(state.vehicle.angular_velocity);
  attitude.roll = static_cast<float>(euler.x());
  attitude.pitch = static_cast<float>(euler.y());
  attitude.yaw = static_cast<float>(euler.z());
  attitude.rollspeed = static_cast<float>(rates.x());
  attitude.pitchspeed = static_cast<float>(rates.y());
  attitude.yawspeed = static_cast<float>(rates.z());
  link_.Send(attitude);

  LocalPositionNed position;
  position.time_boot_ms = time_boot_ms;
  const Eigen::Vector3d p = frames.NedFromWorld(state.vehicle.position);
  const Eigen::Vector3d v = frames.NedFromWorld(state.vehicle.velocity);
  position.x = static_cast<float>(p.x());
  position.y = static_cast<float>(p.y());
  position.z = static_cast<float>(p.z());
  position.vx = static_cast<float>(v.x());
  position.vy = static_cast<float>(v.y());
  position.vz = static_cast<float>(v.z());
  link_.Send(position);

  HighresImu imu;
  imu.time_usec = static_cast<std::uint64_t>(std::max(0.0, now - start_s_) * 1e6);
  // Specific force f = a_b - Rᵀ g (FLU), then FRD.
  const Eigen::Vector3d specific_force = FrameConvention::FrdFromFlu(
      state.body_acceleration - rotation.transpose() * controllers::kGravityVector);
  imu.xacc = static_cast<float>(specific_force.x());
  imu.yacc = static_cast<float>(specific_force.y());
  imu.zacc = static_cast<float>(specific_force.z());
  imu.xgyro = attitude.rollspeed;
  imu.ygyro = attitude.pitchspeed;
  imu.zgyro = attitude.yawspeed;
  imu.fields_updated = 0x3F;  // accelerometer and gyro
  link_.Send(imu);

  if (now - last_status_sent_s_ < config_.status_period_s) return;
  last_status_sent_s_ = now;
  ExtendedSysState extended;
  extended.landed_state = LandedState();
  link_.Send(extended);

  const double percent = std::clamp(state.battery_percent, 0.0, 100.0);
  const double volts = config_.battery_voltage_full_v * (0.8 + 0.2 * percent / 100.0);
  SysStatus status;
  status.voltage_battery = static_cast<std::uint16_t>(std::lround(volts * 1000.0));
  status.current_battery = -1;
  status.battery_remaining = static_cast<std::int8_t>(std::lround(percent));
  link_.Send(status);

  BatteryStatus battery;
  battery.voltages.fill(0xFFFF);
  battery.voltages[0] = status.voltage_battery;
  battery.current_battery = -1;
  battery.current_consumed = -1;
  battery.energy_consumed = -1;
  battery.temperature = 0x7FFF;
  battery.battery_function = 1;  // MAV_BATTERY_FUNCTION_ALL
  battery.type = 1;              // MAV_BATTERY_TYPE_LIPO
  battery.battery_remaining = status.battery_remaining;
  link_.Send(battery);
}

}  // namespace sortie::hw::mavlink
