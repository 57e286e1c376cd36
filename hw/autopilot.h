// The quadrotor autopilot (flight controller) as the framework sees it (§6.2.2, §6.3.1): it
// reports the vehicle state and accepts take-off, landing, roll-pitch-yaw-rate-thrust commands
// and its own built-in position and velocity goals, once the computer has been granted control.
// A DJI flight controller over UART, or the simulated autopilot in hw/sim, implement it.
//
// Frames and units (as controllers/types.h): world frame z up (ENU-like), metres, seconds,
// radians; body frame x forward, y left, z up along the thrust axis; attitude as ZYX Euler
// angles. Times are on the caller's clock (sim time in simulation).
//
// Commands are asynchronous: they return whether the autopilot accepted them, and take effect
// after the link latency. None throws.
#pragma once

#include <Eigen/Core>

#include "controllers/types.h"
#include "hw/driver_status.h"

namespace sortie::hw {

enum class FlightMode {
  kLanded,        // on the ground, motors idle
  kTakingOff,     // built-in climb to the take-off altitude, then kHovering
  kHovering,      // built-in position hold at the current point
  kPositionGoal,  // built-in flight to a position and yaw
  kVelocityGoal,  // built-in velocity and yaw-rate tracking
  kRpyt,          // the computer's roll-pitch-yaw-rate-thrust commands
  kLanding,       // built-in descent, then kLanded
};

std::string_view ToString(FlightMode mode);

struct AutopilotState {
  double time_s = 0.0;  // when the state was measured
  // Position, velocity (W), Euler angles (roll, pitch, yaw) and body angular rate ω (B).
  controllers::QuadrotorState vehicle;
  // The IMU's fused body acceleration: the world acceleration p̈ expressed in the body frame,
  // Rᵀ p̈, gravity not included (zero in hover), the a_b of (6.8). m/s^2.
  Eigen::Vector3d body_acceleration = Eigen::Vector3d::Zero();
  double battery_percent = 100.0;  // state of charge, 0-100 %
  FlightMode mode = FlightMode::kLanded;
  bool computer_control = false;  // the computer may command (the safety pilot has not taken over)
};

// A built-in position goal: the autopilot flies there and holds it.
struct PositionYawGoal {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // W, m
  double yaw = 0.0;                                    // rad
};

// A built-in velocity goal, held until replaced (the autopilot falls back to hovering when it
// does not get a new one within its command timeout).
struct VelocityYawRateGoal {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // W, m/s
  double yaw_rate = 0.0;                               // rad/s
};

class Autopilot {
 public:
  virtual ~Autopilot() = default;

  virtual AutopilotState State() const = 0;
  virtual DriverStatus Status() const = 0;

  // Computer control: every command below is rejected (kRejectedNoComputerControl) until it is
  // enabled. Disabling it, or a safety pilot's override, leaves the vehicle hovering in place.
  virtual CommandResult EnableComputerControl() = 0;
  virtual CommandResult DisableComputerControl() = 0;

  virtual CommandResult Takeoff() = 0;  // from kLanded
  virtual CommandResult Land() = 0;     // from any airborne mode
  virtual CommandResult Hover() = 0;    // built-in hold at the current position

  // RPYT (§6.3.1): roll and pitch in rad, yaw rate in rad/s, thrust normalised 0-100 whose metric
  // effect is the thrust gain of (6.7). Airborne only; the autopilot holds the last command and
  // falls back to hovering when none arrives within its timeout.
  virtual CommandResult CommandRpyt(const controllers::RpytCommand& command) = 0;
  virtual CommandResult CommandPositionYaw(const PositionYawGoal& goal) = 0;
  virtual CommandResult CommandVelocityYawRate(const VelocityYawRateGoal& goal) = 0;
};

}  // namespace sortie::hw
