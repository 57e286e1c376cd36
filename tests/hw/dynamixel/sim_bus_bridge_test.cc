// SimBusBridge: a DynamixelArm and DynamixelGripper on the pty drive an hw::Arm and hw::Gripper
// served as bus servos (the `sortie vehicle` wiring). The arm and gripper here are small test
// doubles with first-order joints, standing in for hw/sim's SimArm and SimGripper.
#include "hw/dynamixel/sim_bus_bridge.h"

#include <gtest/gtest.h>

#include <optional>

#include "hw/dynamixel/dynamixel_arm.h"
#include "hw/dynamixel/dynamixel_gripper.h"

namespace sortie::hw::dynamixel {
namespace {

// Joints move toward the position target at 0.5 rad/s, or at the commanded rate.
class TestArm final : public Arm {
 public:
  ArmJointState State() const override { return state_; }
  DriverStatus Status() const override { return {}; }
  CommandResult SetPower(bool on) override {
    state_.powered = on;
    ++power_commands;
    return CommandResult::kAccepted;
  }
  CommandResult CommandJointVelocities(const JointVector& rates) override {
    velocity_mode_ = true;
    rates_ = rates;
    return CommandResult::kAccepted;
  }
  CommandResult CommandJointPositions(const JointVector& angles) override {
    velocity_mode_ = false;
    target_ = angles;
    ++position_commands;
    return CommandResult::kAccepted;
  }
  CommandResult Fold(ArmFoldPose) override { return CommandResult::kAccepted; }
  JointVector FoldPoseAngles(ArmFoldPose) const override { return JointVector::Zero(); }

  void Step(double dt) {
    if (!state_.powered) return;
    for (int j = 0; j < kArmJointCount; ++j) {
      const double rate =
          velocity_mode_ ? rates_[j] : std::clamp((target_[j] - state_.angles[j]) / dt, -0.5, 0.5);
      state_.rates[j] = rate;
      state_.angles[j] += rate * dt;
    }
  }

  int power_commands = 0;
  int position_commands = 0;

 private:
  ArmJointState state_;
  bool velocity_mode_ = false;
  JointVector target_ = JointVector::Zero();
  JointVector rates_ = JointVector::Zero();
};

class TestGripper final : public Gripper {
 public:
  GripperReading State() const override { return reading; }
  DriverStatus Status() const override { return {}; }
  CommandResult Grip() override {
    reading.engaged = true;
    return CommandResult::kAccepted;
  }
  CommandResult Release() override {
    reading.engaged = false;
    return CommandResult::kAccepted;
  }
  GripperReading reading;
};

TEST(SimBusBridgeTest, TheDriversOnThePtyDriveTheServedArmAndGripper) {
  ArmGripperConfig config;
  config.arm.response_timeout = std::chrono::milliseconds(200);
  SimServoBus bus;
  TestArm arm;
  TestGripper gripper;
  SimBusBridge bridge(bus, arm, &gripper, config);
  bridge.AddServos();
  bus.Start();
  ServoBus serial({bus.slave_path(), 1000000, config.arm.response_timeout});
  DynamixelArm driver(serial, config.arm);
  DynamixelGripper gripper_driver(&serial, config.gripper);
  ASSERT_TRUE(driver.Connect(0.0).ok()) << driver.Status().reason;
  ASSERT_TRUE(gripper_driver.Connect(0.0).ok()) << gripper_driver.Status().reason;

  ASSERT_EQ(driver.CommandJointPositions(JointVector(0.3, -0.4)), CommandResult::kAccepted);
  double t = 0.0;
  int cycles = 0;
  for (; cycles < 200 && !driver.State().at_target; ++cycles) {
    t += 0.02;
    bridge.Step();
    arm.Step(0.02);
    bridge.Step();
    driver.Poll(t);
  }
  ASSERT_TRUE(driver.State().at_target) << "after " << cycles << " cycles";
  EXPECT_TRUE(arm.State().powered);
  EXPECT_NEAR(arm.State().angles[0], 0.3, 1e-3);
  EXPECT_NEAR(driver.State().angles[1], -0.4, config.arm.position_tolerance_rad);
  // One position command forwarded per goal change, not one per step.
  EXPECT_LE(arm.position_commands, 3);

  ASSERT_EQ(gripper_driver.Grip(), CommandResult::kAccepted);
  bridge.Step();
  EXPECT_TRUE(gripper.reading.engaged);
  gripper.reading.contact = true;
  bridge.Step();
  gripper_driver.Poll(t);
  EXPECT_TRUE(gripper_driver.State().contact);
  ASSERT_EQ(gripper_driver.Release(), CommandResult::kAccepted);
  bridge.Step();
  EXPECT_FALSE(gripper.reading.engaged);

  ASSERT_EQ(driver.SetPower(false), CommandResult::kAccepted);
  bridge.Step();
  EXPECT_FALSE(arm.State().powered);
}

}  // namespace
}  // namespace sortie::hw::dynamixel
