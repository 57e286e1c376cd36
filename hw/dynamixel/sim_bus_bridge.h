// Serves any hw::Arm and hw::Gripper (in `sortie vehicle`: the simulated arm and gripper of
// hw/sim, over the Bullet world) as the servos of a SimServoBus, so that a DynamixelArm and a
// DynamixelGripper on the pty's other end drive the simulation:
// - joint servo registers written by the driver (Torque Enable, Operating Mode, Goal Position,
//   Goal Velocity) become SetPower / CommandJointPositions / CommandJointVelocities on the arm;
// - the arm's joint angles and rates become Present Position / Present Velocity;
// - the magnet servo's Goal Position (nearer the engaged or the released angle) becomes Grip /
//   Release, and the gripper's contact switch drives the contact servo's external port input
//   (pulled up: low when in contact, as the configured switch reads it).
// The arm's and gripper's own driver status is not mirrored (a faulted SimArm stays answering);
// use SimServoBus's fault hooks for bus-level faults.
//
// Call Step() once per simulation step, after the world step (the caller owns the clock), and
// not SimServoBus::Advance (the arm's physics moves the joints). The bus servos must have been
// added with the configuration's IDs (AddServos() does it).
#pragma once

#include "hw/arm.h"
#include "hw/dynamixel/dynamixel_config.h"
#include "hw/dynamixel/sim_servo_bus.h"
#include "hw/gripper.h"

namespace sortie::hw::dynamixel {

class SimBusBridge {
 public:
  SimBusBridge(SimServoBus& bus, Arm& arm, Gripper* gripper, ArmGripperConfig config);

  // Adds the configured joint, magnet and contact servos to the bus, at the arm's present angles.
  void AddServos();
  // Forwards the drivers' latest commands to the arm and gripper, and their state to the bus.
  void Step();

 private:
  std::int32_t AngleToPulse(int joint, double angle_rad) const;
  double PulseToAngle(int joint, std::int32_t pulse) const;

  SimServoBus& bus_;
  Arm& arm_;
  Gripper* gripper_;
  ArmGripperConfig config_;
  // The last command forwarded, so that an unchanged register is not re-sent every step.
  struct Forwarded {
    bool powered = false;
    int mode = -1;
    std::uint32_t goal_position[kArmJointCount] = {0, 0};
    std::uint32_t goal_velocity[kArmJointCount] = {0, 0};
    int magnet = -1;  // 1 engaged, 0 released
  } forwarded_;
};

}  // namespace sortie::hw::dynamixel
