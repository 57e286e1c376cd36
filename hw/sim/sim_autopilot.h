// The simulated autopilot over world::Simulation: RPYT commands through the second-order
// attitude loop of (4.1) into body torques and a rotor thrust for Bullet, the thrust falling with
// the battery (ThrustModel) and the thrust gain k_t = force / mass changing with the payload by
// physics; a transport delay on every command; the built-in modes of a flight controller
// (take-off, landing, position hold, position and velocity goals) flown by an internal
// controllers::AccelerationController that knows the true hover thrust; an IMU.
//
// Frames and units as hw/autopilot.h. SimHardware calls BeforeStep() and AfterStep() around
// every world step; the commands of the Autopilot interface are stamped with the simulation time
// at which they are given and act `command_latency_s` later.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <variant>

#include "controllers/acceleration_controller.h"
#include "hw/autopilot.h"
#include "hw/sim/attitude_loop.h"
#include "hw/sim/battery_model.h"
#include "hw/sim/delay_line.h"
#include "hw/sim/random_stream.h"
#include "hw/sim/rotor_mixer.h"

namespace sortie::world {
class Simulation;
}

namespace sortie::hw::sim {

struct SimAutopilotConfig {
  AttitudeLoopConfig attitude;
  ThrustModelConfig thrust;
  BatteryModelConfig battery;
  // UART link plus flight-controller scheduling (DJI Onboard SDK at 50 Hz control): 20 ms.
  double command_latency_s = 0.02;
  // RPYT and velocity goals must be refreshed within this or the autopilot hovers in place.
  double command_timeout_s = 0.5;
  double takeoff_height_m = 1.0;  // climb above the take-off point
  double climb_rate_mps = 0.6;
  double descent_rate_mps = 0.4;
  double goal_speed_mps = 1.0;  // built-in position goals fly at most this fast
  // The built-in position controller's gains (its thrust gain is set from the truth each step).
  controllers::AccelerationControllerConfig position_controller;
  // IMU noise (white, per axis).
  double accelerometer_noise_mps2 = 0.05;
  double gyro_noise_radps = 0.002;
  // Plant imperfections (world/plant.h; SimHardware sets them from the world's [plant]):
  // the first-order lag of the rotors on thrust and torques (0: none), and the bias of the
  // autopilot's attitude estimate (roll, pitch; added to what its loop holds and reports).
  double motor_time_constant_s = 0.0;
  Eigen::Vector2d attitude_bias_rad = Eigen::Vector2d::Zero();
  RotorMixerConfig rotors;
};

// A propulsion fault (Table 6.4 "controller failed", acting on the motors): per-rotor
// efficiency and a per-rotor thrust limit in normalised units (of the 0-100 collective scale).
struct PropulsionFault {
  Eigen::Vector4d efficiency = Eigen::Vector4d::Ones();
  double max_command = 100.0;
};

class SimAutopilot final : public Autopilot {
 public:
  SimAutopilot(world::Simulation& simulation, SimAutopilotConfig config, std::uint64_t trial_seed);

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

  // Simulation hooks.
  void BeforeStep();
  void AfterStep();

  // Fault hooks: a bias added to commanded roll and pitch (controller failure,
  // "corrupt_commands"), and the battery (sag).
  void set_command_bias(const Eigen::Vector2d& roll_pitch_bias) { command_bias_ = roll_pitch_bias; }
  void set_propulsion_fault(std::optional<PropulsionFault> fault) { propulsion_fault_ = fault; }
  // True when the last step's rotor thrusts differed from the wrench asked for (a degraded or
  // limited rotor made a difference), and the wrench delivered.
  bool propulsion_fault_acted() const { return propulsion_fault_acted_; }
  BatteryModel& battery() { return battery_; }

  // Truth, for tests and the trial database: k_t of (6.7) now, the thrust command applied in
  // the last step (after clamping, 0-100), the mode.
  double TrueThrustGain() const;
  double applied_thrust() const { return applied_thrust_; }
  FlightMode mode() const { return mode_; }
  const SimAutopilotConfig& config() const { return config_; }
  const ThrustModel& thrust_model() const { return thrust_model_; }

 private:
  struct TakeoffCommand {};
  struct LandCommand {};
  struct HoverCommand {};
  using Pending = std::variant<TakeoffCommand, LandCommand, HoverCommand, controllers::RpytCommand,
                               PositionYawGoal, VelocityYawRateGoal>;

  bool Airborne() const { return mode_ != FlightMode::kLanded; }
  void Apply(const Pending& command);
  void EnterHover();
  controllers::QuadrotorState TrueVehicle() const;
  controllers::RpytCommand BuiltInCommand(const controllers::QuadrotorState& vehicle, double dt);

  world::Simulation& simulation_;
  SimAutopilotConfig config_;
  ThrustModel thrust_model_;
  BatteryModel battery_;
  AttitudeLoop attitude_loop_;
  controllers::AccelerationController position_controller_;
  DelayLine<Pending> link_;
  RandomStream imu_random_;

  FlightMode mode_ = FlightMode::kLanded;
  bool computer_control_ = false;
  controllers::RpytCommand rpyt_;
  double last_refresh_s_ = 0.0;            // when the RPYT / velocity command in use arrived
  controllers::ReferencePoint reference_;  // built-in modes: the carrot the controller tracks
  Eigen::Vector3d goal_position_ = Eigen::Vector3d::Zero();
  double goal_yaw_ = 0.0;
  VelocityYawRateGoal velocity_goal_;
  double ground_contact_s_ = 0.0;  // landing: time spent pressing on the ground
  Eigen::Vector2d command_bias_ = Eigen::Vector2d::Zero();
  double applied_thrust_ = 0.0;
  RotorMixer mixer_;
  std::optional<PropulsionFault> propulsion_fault_;
  bool propulsion_fault_acted_ = false;
  double lagged_force_ = 0.0;
  Eigen::Vector3d lagged_torque_ = Eigen::Vector3d::Zero();

  AutopilotState reported_;
  // TrueVehicle's Euler angles for the rotation they were computed from (bit for bit): AfterStep
  // and the next step's BeforeStep read the same body state. NaN: nothing computed yet.
  mutable Eigen::Matrix3d euler_rotation_ =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  mutable Eigen::Vector3d euler_angles_ = Eigen::Vector3d::Zero();
};

}  // namespace sortie::hw::sim
