#include "hw/sim/sim_autopilot.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "world/simulation.h"

namespace sortie::hw::sim {

namespace {
constexpr double kLandingGearHeight = 0.15;  // m from the body centre to the landing gear's feet
}  // namespace
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

SimAutopilot::SimAutopilot(world::Simulation& simulation, SimAutopilotConfig config,
                           std::uint64_t trial_seed)
    : simulation_(simulation),
      config_(config),
      thrust_model_(config.thrust),
      battery_(config.battery),
      attitude_loop_(config.attitude),
      position_controller_(config.position_controller),
      link_(config.command_latency_s),
      imu_random_(trial_seed, "imu"),
      mixer_(config.rotors) {
  const controllers::QuadrotorState vehicle = TrueVehicle();
  attitude_loop_.Reset(vehicle.yaw());
  reported_.time_s = simulation_.time();
  reported_.vehicle = vehicle;
  reported_.battery_percent = battery_.percent();
}

// The autopilot's own estimate: the truth with its attitude bias (plant.attitude_bias).
controllers::QuadrotorState SimAutopilot::TrueVehicle() const {
  const world::BodyState body = simulation_.QuadrotorState();
  const Eigen::Matrix3d rotation = body.pose.linear();
  controllers::QuadrotorState vehicle;
  vehicle.position = body.pose.translation();
  vehicle.velocity = body.linear_velocity;
  // EulerFromRotation (two atan2 and an asin) is a pure function of the rotation matrix; the
  // bitwise comparison keeps -0 and +0 apart, so that the cached angles are exactly its own.
  if (std::memcmp(rotation.data(), euler_rotation_.data(), sizeof(double) * 9) != 0) {
    euler_rotation_ = rotation;
    euler_angles_ = controllers::EulerFromRotation(rotation);
  }
  vehicle.euler_angles = euler_angles_;
  vehicle.euler_angles.x() += config_.attitude_bias_rad.x();
  vehicle.euler_angles.y() += config_.attitude_bias_rad.y();
  vehicle.angular_velocity = rotation.transpose() * body.angular_velocity;
  return vehicle;
}

double SimAutopilot::TrueThrustGain() const {
  return thrust_model_.ThrustGain(battery_.percent(), simulation_.RobotMass(),
                                  applied_thrust_ > 1.0 ? applied_thrust_ : 50.0);
}

AutopilotState SimAutopilot::State() const { return reported_; }

DriverStatus SimAutopilot::Status() const {
  DriverStatus status;
  status.last_update_s = reported_.time_s;
  if (simulation_.Crash().crashed) {
    status.health = DriverHealth::kFault;
    status.reason = "vehicle crashed";
  } else if (battery_.percent() <= 0.0) {
    status.health = DriverHealth::kFault;
    status.reason = "battery empty";
  }
  return status;
}

CommandResult SimAutopilot::EnableComputerControl() {
  computer_control_ = true;
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::DisableComputerControl() {
  computer_control_ = false;
  link_.Clear();
  if (mode_ == FlightMode::kRpyt || mode_ == FlightMode::kVelocityGoal ||
      mode_ == FlightMode::kPositionGoal) {
    EnterHover();
  }
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::Takeoff() {
  if (!computer_control_) return CommandResult::kRejectedNoComputerControl;
  if (mode_ != FlightMode::kLanded) return CommandResult::kRejectedWrongMode;
  link_.Push(simulation_.time(), TakeoffCommand{});
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::Land() {
  if (!computer_control_) return CommandResult::kRejectedNoComputerControl;
  if (!Airborne()) return CommandResult::kRejectedWrongMode;
  link_.Push(simulation_.time(), LandCommand{});
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::Hover() {
  if (!computer_control_) return CommandResult::kRejectedNoComputerControl;
  if (!Airborne()) return CommandResult::kRejectedWrongMode;
  link_.Push(simulation_.time(), HoverCommand{});
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::CommandRpyt(const controllers::RpytCommand& command) {
  if (!computer_control_) return CommandResult::kRejectedNoComputerControl;
  if (!controllers::AllFinite(command)) return CommandResult::kRejectedInvalid;
  if (!Airborne()) return CommandResult::kRejectedWrongMode;
  link_.Push(simulation_.time(), command);
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::CommandPositionYaw(const PositionYawGoal& goal) {
  if (!computer_control_) return CommandResult::kRejectedNoComputerControl;
  if (!Finite(goal.position) || !std::isfinite(goal.yaw)) return CommandResult::kRejectedInvalid;
  if (!Airborne()) return CommandResult::kRejectedWrongMode;
  link_.Push(simulation_.time(), goal);
  return CommandResult::kAccepted;
}

CommandResult SimAutopilot::CommandVelocityYawRate(const VelocityYawRateGoal& goal) {
  if (!computer_control_) return CommandResult::kRejectedNoComputerControl;
  if (!Finite(goal.velocity) || !std::isfinite(goal.yaw_rate)) {
    return CommandResult::kRejectedInvalid;
  }
  if (!Airborne()) return CommandResult::kRejectedWrongMode;
  link_.Push(simulation_.time(), goal);
  return CommandResult::kAccepted;
}

void SimAutopilot::EnterHover() {
  const controllers::QuadrotorState vehicle = TrueVehicle();
  mode_ = FlightMode::kHovering;
  reference_ = controllers::ReferencePoint{};
  reference_.position = vehicle.position;
  reference_.yaw = vehicle.yaw();
}

void SimAutopilot::Apply(const Pending& command) {
  const double now = simulation_.time();
  const controllers::QuadrotorState vehicle = TrueVehicle();
  auto start_reference_here = [&] {
    reference_ = controllers::ReferencePoint{};
    reference_.position = vehicle.position;
    reference_.yaw = vehicle.yaw();
  };
  if (std::holds_alternative<TakeoffCommand>(command)) {
    if (mode_ != FlightMode::kLanded) return;
    mode_ = FlightMode::kTakingOff;
    start_reference_here();
    goal_position_ = vehicle.position + Eigen::Vector3d(0.0, 0.0, config_.takeoff_height_m);
    attitude_loop_.Reset(vehicle.yaw());
    return;
  }
  if (!Airborne()) return;  // everything else needs the vehicle in the air
  if (std::holds_alternative<LandCommand>(command)) {
    mode_ = FlightMode::kLanding;
    start_reference_here();
    ground_contact_s_ = 0.0;
  } else if (std::holds_alternative<HoverCommand>(command)) {
    EnterHover();
  } else if (const auto* rpyt = std::get_if<controllers::RpytCommand>(&command)) {
    mode_ = FlightMode::kRpyt;
    rpyt_ = *rpyt;
    last_refresh_s_ = now;
  } else if (const auto* goal = std::get_if<PositionYawGoal>(&command)) {
    if (mode_ != FlightMode::kPositionGoal && mode_ != FlightMode::kHovering) {
      start_reference_here();
    }
    mode_ = FlightMode::kPositionGoal;
    goal_position_ = goal->position;
    goal_yaw_ = goal->yaw;
  } else if (const auto* velocity = std::get_if<VelocityYawRateGoal>(&command)) {
    if (mode_ != FlightMode::kVelocityGoal) start_reference_here();
    mode_ = FlightMode::kVelocityGoal;
    velocity_goal_ = *velocity;
    last_refresh_s_ = now;
  }
}

controllers::RpytCommand SimAutopilot::BuiltInCommand(const controllers::QuadrotorState& vehicle,
                                                      double dt) {
  // The flight controller knows its hover throttle (its own thrust estimate is good).
  position_controller_.set_thrust_gain(TrueThrustGain());
  reference_.velocity.setZero();
  reference_.acceleration.setZero();
  reference_.yaw_rate = 0.0;
  switch (mode_) {
    case FlightMode::kTakingOff: {
      const double remaining = goal_position_.z() - reference_.position.z();
      const double step = std::min(remaining, config_.climb_rate_mps * dt);
      reference_.position.z() += step;
      if (remaining > 1e-9) reference_.velocity.z() = config_.climb_rate_mps;
      if (remaining <= 1e-9 && std::abs(vehicle.position.z() - goal_position_.z()) < 0.05 &&
          vehicle.velocity.norm() < 0.1) {
        mode_ = FlightMode::kHovering;
      }
      break;
    }
    case FlightMode::kPositionGoal: {
      const Eigen::Vector3d remaining = goal_position_ - reference_.position;
      const double distance = remaining.norm();
      const double step = config_.goal_speed_mps * dt;
      if (distance > step) {
        reference_.velocity = remaining / distance * config_.goal_speed_mps;
        reference_.position += reference_.velocity * dt;
      } else {
        reference_.position = goal_position_;
      }
      reference_.yaw = goal_yaw_;
      break;
    }
    case FlightMode::kVelocityGoal:
      reference_.velocity = velocity_goal_.velocity;
      reference_.position += velocity_goal_.velocity * dt;
      reference_.yaw_rate = velocity_goal_.yaw_rate;
      reference_.yaw = controllers::WrapAngle(reference_.yaw + velocity_goal_.yaw_rate * dt);
      break;
    case FlightMode::kLanding: {
      // Descend until the vehicle presses on whatever is below it for half a second, slowing
      // down over the last half metre as autopilots do with their ground-range sensor, so the
      // touchdown is gentle (1/4 of the descent rate at contact).
      const world::RayHit below =
          simulation_.RayCast(vehicle.position, vehicle.position - Eigen::Vector3d(0.0, 0.0, 3.0));
      const double clearance =
          below.hit ? std::max(0.0, 3.0 * below.fraction - kLandingGearHeight) : 3.0;
      const double rate = config_.descent_rate_mps * std::clamp(clearance / 0.5, 0.25, 1.0);
      reference_.position.z() =
          std::max(reference_.position.z() - rate * dt, vehicle.position.z() - 0.5);
      reference_.velocity.z() = -rate;
      const bool resting = reference_.position.z() < vehicle.position.z() - 0.2 &&
                           std::abs(vehicle.velocity.z()) < 0.05;
      ground_contact_s_ = resting ? ground_contact_s_ + dt : 0.0;
      if (ground_contact_s_ > 0.5) mode_ = FlightMode::kLanded;
      break;
    }
    default:
      break;
  }
  return position_controller_.Compute(vehicle, reference_).command;
}

void SimAutopilot::BeforeStep() {
  const double now = simulation_.time();
  const double dt = simulation_.time_step();
  if (std::optional<Pending> command = link_.Pop(now)) Apply(*command);
  if ((mode_ == FlightMode::kRpyt || mode_ == FlightMode::kVelocityGoal) &&
      now - last_refresh_s_ > config_.command_timeout_s) {
    EnterHover();
  }
  const controllers::QuadrotorState vehicle = TrueVehicle();
  controllers::RpytCommand command;
  if (mode_ == FlightMode::kRpyt) {
    command = rpyt_;
    command.roll += command_bias_.x();
    command.pitch += command_bias_.y();
  } else if (mode_ != FlightMode::kLanded) {
    command = BuiltInCommand(vehicle, dt);
  }
  if (mode_ == FlightMode::kLanded) {
    attitude_loop_.Reset(vehicle.yaw());
    applied_thrust_ = 0.0;
    lagged_force_ = 0.0;
    lagged_torque_.setZero();
    propulsion_fault_acted_ = false;
    simulation_.SetRotorWrench(0.0, Eigen::Vector3d::Zero());
    return;
  }
  const Eigen::Vector3d euler_rates =
      controllers::EulerRatesFromBodyRates(vehicle.euler_angles, vehicle.angular_velocity);
  const Eigen::Vector3d euler_accelerations = attitude_loop_.Update(
      vehicle.euler_angles, euler_rates, command.roll, command.pitch, command.yaw_rate, dt);
  const Eigen::Vector3d torque =
      AttitudeLoop::BodyTorque(simulation_.world().robot.body_inertia_diagonal,
                               vehicle.euler_angles, euler_rates, euler_accelerations);
  applied_thrust_ = std::clamp(command.thrust, 0.0, config_.thrust.max_command);
  double force = thrust_model_.Force(applied_thrust_, battery_.percent());
  Eigen::Vector3d applied_torque = torque;
  if (config_.motor_time_constant_s > 0.0) {
    // Rotor speed dynamics: thrust and torques follow their commands through a first-order lag.
    const double alpha = 1.0 - std::exp(-dt / config_.motor_time_constant_s);
    lagged_force_ += alpha * (force - lagged_force_);
    lagged_torque_ += alpha * (torque - lagged_torque_);
    force = lagged_force_;
    applied_torque = lagged_torque_;
  }
  propulsion_fault_acted_ = false;
  if (propulsion_fault_) {
    const double max_per_rotor =
        thrust_model_.Force(propulsion_fault_->max_command, battery_.percent()) / 4.0;
    const RotorWrench delivered =
        mixer_.Apply({force, applied_torque}, propulsion_fault_->efficiency, max_per_rotor);
    propulsion_fault_acted_ = std::abs(delivered.thrust - force) > 1e-3 ||
                              (delivered.torque - applied_torque).norm() > 1e-4;
    force = delivered.thrust;
    applied_torque = delivered.torque;
  }
  simulation_.SetRotorWrench(force, applied_torque);
}

void SimAutopilot::AfterStep() {
  const double dt = simulation_.time_step();
  battery_.Drain(dt, applied_thrust_);
  const controllers::QuadrotorState vehicle = TrueVehicle();
  // The accelerometer measures in the true body frame, whatever the attitude estimate says.
  const Eigen::Matrix3d rotation = simulation_.QuadrotorState().pose.linear();
  Eigen::Vector3d accelerometer_noise, gyro_noise;
  for (int i = 0; i < 3; ++i)
    accelerometer_noise[i] = imu_random_.Normal(0.0, config_.accelerometer_noise_mps2);
  for (int i = 0; i < 3; ++i) gyro_noise[i] = imu_random_.Normal(0.0, config_.gyro_noise_radps);
  reported_.time_s = simulation_.time();
  reported_.vehicle = vehicle;
  reported_.vehicle.angular_velocity += gyro_noise;
  reported_.body_acceleration =
      rotation.transpose() * simulation_.QuadrotorAcceleration() + accelerometer_noise;
  reported_.battery_percent = battery_.percent();
  reported_.mode = mode_;
  reported_.computer_control = computer_control_;
}

}  // namespace sortie::hw::sim
