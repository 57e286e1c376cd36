// The DYNAMIXEL arm and gripper drivers end to end against the simulated servo bus on a real
// pseudo-terminal: every exchange goes through ServoBus's serial port, the pty, and the
// simulated servos' packet handling. Motion is on the simulated clock (SimServoBus::Advance);
// the only wall-clock waits are the bus's bounded response timeouts.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "hw/dynamixel/control_table.h"
#include "hw/dynamixel/dynamixel_arm.h"
#include "hw/dynamixel/dynamixel_gripper.h"
#include "hw/dynamixel/servo_bus.h"
#include "hw/dynamixel/sim_servo_bus.h"

namespace sortie::hw::dynamixel {
namespace {

constexpr double kDt = 0.02;  // s of simulated time per control cycle

class DynamixelDriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_.AddServo({1, xseries::kXm430W350ModelNumber, 2048});
    sim_.AddServo({2, xseries::kXm430W350ModelNumber, 2048});
    sim_.AddServo({3, xseries::kXm430W350ModelNumber, 2048});  // the magnet wheel + switch port
    sim_.Start();
    // Generous for a loaded machine: a healthy exchange takes well under a millisecond.
    bus_.emplace(ServoBusConfig{sim_.slave_path(), 1000000, std::chrono::milliseconds(200)});
    config_.missed_polls_for_not_responding = 3;
    arm_.emplace(*bus_, config_);
  }

  // Advances the servos and polls the arm until `done` or `max_cycles` control cycles.
  template <typename Done>
  int RunUntil(Done done, int max_cycles) {
    for (int cycle = 1; cycle <= max_cycles; ++cycle) {
      sim_.Advance(kDt);
      time_s_ += kDt;
      arm_->Poll(time_s_);
      if (done()) return cycle;
    }
    return -1;
  }

  // A SYNC_WRITE has no status packet: the driver returns once the bytes are written. The
  // simulated bus handles packets in order, so once the next poll's SYNC_READ is answered the
  // write has been applied.
  void PollOnce() { arm_->Poll(time_s_); }

  SimServoBus sim_;
  std::optional<ServoBus> bus_;
  ArmConfig config_;
  std::optional<DynamixelArm> arm_;
  double time_s_ = 0.0;
};

TEST_F(DynamixelDriverTest, ConnectWritesTheConfiguredLimitsAndPowersTheArmInPositionMode) {
  const DriverStatus status = arm_->Connect(0.0);
  ASSERT_EQ(status.health, DriverHealth::kOk) << status.reason;
  // Shoulder limits +-1.6 rad: 2048 -+ round(1.6 / (2 pi / 4096)) = 2048 -+ 1043.
  EXPECT_EQ(sim_.Register(1, xseries::kMinPositionLimit.address, 4), 2048u - 1043u);
  EXPECT_EQ(sim_.Register(1, xseries::kMaxPositionLimit.address, 4), 2048u + 1043u);
  // Elbow limits +-2.6 rad: 1695 pulses either side.
  EXPECT_EQ(sim_.Register(2, xseries::kMinPositionLimit.address, 4), 2048u - 1695u);
  // 0.7 rad/s in units of 0.229 rev/min: round(0.7 / 0.02398) = 29.
  EXPECT_EQ(sim_.Register(1, xseries::kVelocityLimit.address, 4), 29u);
  EXPECT_EQ(sim_.Register(2, xseries::kOperatingMode.address, 1), xseries::kPositionControlMode);
  EXPECT_TRUE(sim_.TorqueEnabled(1));
  EXPECT_TRUE(sim_.TorqueEnabled(2));
  EXPECT_TRUE(arm_->State().powered);
  EXPECT_GE(sim_.InstructionCount(Instruction::kPing), 2u);
}

TEST_F(DynamixelDriverTest, JointMoveReachesTheTargetAtTheSpeedLimitThroughSyncWriteAndSyncRead) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  const std::uint64_t sync_reads = sim_.InstructionCount(Instruction::kSyncRead);
  const JointVector target(0.35, -0.7);
  ASSERT_EQ(arm_->CommandJointPositions(target), CommandResult::kAccepted);
  PollOnce();
  EXPECT_EQ(sim_.Register(1, xseries::kGoalPosition.address, 4),
            static_cast<std::uint32_t>(arm_->AngleToPulse(0, 0.35)));
  EXPECT_EQ(sim_.Register(2, xseries::kGoalPosition.address, 4),
            static_cast<std::uint32_t>(arm_->AngleToPulse(1, -0.7)));
  EXPECT_EQ(sim_.Register(1, xseries::kProfileVelocity.address, 4), 29u);
  EXPECT_GE(sim_.InstructionCount(Instruction::kSyncWrite), 1u);

  const int cycles = RunUntil([&] { return arm_->State().at_target; }, 400);
  ASSERT_GT(cycles, 0) << "never reached the target";
  // The elbow's 0.7 rad at 29 * 0.0240 rad/s = 0.695 rad/s takes just over 1 s.
  EXPECT_GE(cycles * kDt, 0.7 / 0.70 - kDt);
  EXPECT_LE(cycles * kDt, 0.7 / 0.69 + 3 * kDt);
  const ArmJointState state = arm_->State();
  EXPECT_NEAR(state.angles[0], 0.35, config_.position_tolerance_rad);
  EXPECT_NEAR(state.angles[1], -0.7, config_.position_tolerance_rad);
  EXPECT_EQ(sim_.InstructionCount(Instruction::kSyncRead) - sync_reads,
            static_cast<std::uint64_t>(cycles) + 1);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kOk);
}

TEST_F(DynamixelDriverTest, TargetsBeyondTheJointLimitsAreClampedToThem) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  ASSERT_EQ(arm_->CommandJointPositions(JointVector(5.0, -5.0)), CommandResult::kAccepted);
  PollOnce();
  EXPECT_EQ(sim_.Register(1, xseries::kGoalPosition.address, 4), 2048u + 1043u);
  EXPECT_EQ(sim_.Register(2, xseries::kGoalPosition.address, 4), 2048u - 1695u);
  EXPECT_EQ(arm_->CommandJointPositions(JointVector(NAN, 0.0)), CommandResult::kRejectedInvalid);
}

TEST_F(DynamixelDriverTest, VelocityCommandsSwitchToVelocityModeAndStopAtTheJointLimit) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  ASSERT_EQ(arm_->CommandJointVelocities(JointVector(0.5, 0.0)), CommandResult::kAccepted);
  EXPECT_EQ(sim_.Register(1, xseries::kOperatingMode.address, 1), xseries::kVelocityControlMode);
  EXPECT_TRUE(sim_.TorqueEnabled(1));
  ASSERT_GT(RunUntil([&] { return arm_->State().angles[0] > 0.2; }, 100), 0);
  // 0.5 rad/s is 21 units of 0.229 rev/min = 0.5036 rad/s.
  EXPECT_NEAR(arm_->State().rates[0], 0.5036, 1e-3);
  EXPECT_FALSE(arm_->State().at_target);
  // Rates beyond the speed limit are clamped to it (29 units).
  ASSERT_EQ(arm_->CommandJointVelocities(JointVector(9.0, 0.0)), CommandResult::kAccepted);
  PollOnce();
  EXPECT_EQ(static_cast<std::int32_t>(sim_.Register(1, xseries::kGoalVelocity.address, 4)), 29);
  // Driving into the 1.6 rad limit: the driver stops the joint there.
  ASSERT_GT(RunUntil([&] { return arm_->State().angles[0] >= 1.6; }, 200), 0);
  RunUntil([] { return false; }, 3);
  EXPECT_EQ(sim_.Register(1, xseries::kGoalVelocity.address, 4), 0u);
  EXPECT_LT(arm_->State().angles[0], 1.6 + 0.03);
  // Back to a position command: Position Control Mode again.
  ASSERT_EQ(arm_->Fold(ArmFoldPose::kExtended), CommandResult::kAccepted);
  EXPECT_EQ(sim_.Register(1, xseries::kOperatingMode.address, 1), xseries::kPositionControlMode);
  ASSERT_GT(RunUntil([&] { return arm_->State().at_target; }, 400), 0);
  EXPECT_NEAR(arm_->State().angles[0], config_.extended[0], config_.position_tolerance_rad);
}

TEST_F(DynamixelDriverTest, AServoThatStopsAnsweringMakesTheArmNotRespondingAndNamesIt) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  sim_.SetAnswering(2, false);
  arm_->Poll(0.1);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kDegraded);
  EXPECT_EQ(arm_->Status().reason, "elbow servo (ID 2): bad replies (timeouts or CRC errors)");
  arm_->Poll(0.2);
  arm_->Poll(0.3);
  const DriverStatus status = arm_->Status();
  EXPECT_EQ(status.health, DriverHealth::kNotResponding);
  EXPECT_EQ(status.reason, "elbow servo (ID 2): not answering");
  EXPECT_EQ(status.last_update_s, 0.0);  // the elbow's last good reading was at Connect
  EXPECT_EQ(arm_->CommandJointPositions(JointVector(0.1, 0.1)),
            CommandResult::kRejectedNotResponding);
  EXPECT_GE(bus_->counters().timeouts, 3u);
  // It answers again: the next poll is healthy.
  sim_.SetAnswering(2, true);
  arm_->Poll(0.4);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kOk);
  EXPECT_EQ(arm_->Status().last_update_s, 0.4);
}

TEST_F(DynamixelDriverTest, AnOverloadBitIsALatchedFaultNamingTheServo) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  ASSERT_EQ(arm_->CommandJointPositions(JointVector(0.5, 0.0)), CommandResult::kAccepted);
  RunUntil([] { return false; }, 5);
  sim_.InjectHardwareError(1, xseries::kOverloadErrorBit);
  EXPECT_FALSE(sim_.TorqueEnabled(1));  // the servo's own shutdown
  arm_->Poll(1.0);
  const DriverStatus status = arm_->Status();
  EXPECT_EQ(status.health, DriverHealth::kFault);
  EXPECT_EQ(status.reason, "shoulder servo (ID 1): overload");
  EXPECT_EQ(arm_->hardware_error(0), xseries::kOverloadErrorBit);
  EXPECT_FALSE(arm_->State().powered);
  EXPECT_EQ(arm_->CommandJointPositions(JointVector(0.1, 0.1)), CommandResult::kRejectedNotPowered);
  EXPECT_EQ(arm_->SetPower(true), CommandResult::kRejectedNotPowered);
  // The shoulder no longer moves; the fault stays latched over further polls.
  const double angle = arm_->State().angles[0];
  RunUntil([] { return false; }, 10);
  EXPECT_EQ(arm_->State().angles[0], angle);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kFault);
}

TEST_F(DynamixelDriverTest, OverheatingIsAFaultNamingTheServo) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  sim_.InjectHardwareError(2, xseries::kOverheatingErrorBit);
  arm_->Poll(0.5);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kFault);
  EXPECT_EQ(arm_->Status().reason, "elbow servo (ID 2): overheating");
}

TEST_F(DynamixelDriverTest, ACorruptedCrcDegradesOnePollAndPersistentCorruptionIsNotResponding) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  sim_.CorruptNextReplies(1, 1);
  arm_->Poll(0.1);
  EXPECT_EQ(bus_->counters().crc_mismatches, 1u);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kDegraded);
  EXPECT_EQ(arm_->Status().reason, "shoulder servo (ID 1): bad replies (timeouts or CRC errors)");
  arm_->Poll(0.2);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kOk);
  sim_.CorruptNextReplies(1, 1000);
  for (int i = 0; i < 3; ++i) arm_->Poll(0.3 + 0.1 * i);
  EXPECT_EQ(arm_->Status().health, DriverHealth::kNotResponding);
  EXPECT_EQ(arm_->Status().reason, "shoulder servo (ID 1): not answering");
}

TEST_F(DynamixelDriverTest, TheServosRefuseEepromWritesWithTorqueOnAndGoalsOutsideTheLimits) {
  ASSERT_TRUE(arm_->Connect(0.0).ok());
  const Reply eeprom = bus_->Write(1, xseries::kOperatingMode.address, LittleEndian(1, 1));
  EXPECT_EQ(eeprom.result, ExchangeResult::kStatusError);
  EXPECT_EQ(eeprom.status_error, StatusError::kAccessError);
  const Reply goal = bus_->Write(1, xseries::kGoalPosition.address, LittleEndian(4000, 4));
  EXPECT_EQ(goal.status_error, StatusError::kDataLimitError);
  const Reply ping = bus_->Ping(7);  // no such servo
  EXPECT_EQ(ping.result, ExchangeResult::kTimeout);
}

TEST_F(DynamixelDriverTest, AnArmWhoseServoIsMissingDoesNotConnect) {
  sim_.SetAnswering(1, false);
  const DriverStatus status = arm_->Connect(0.0);
  EXPECT_EQ(status.health, DriverHealth::kNotResponding);
  EXPECT_EQ(status.reason, "shoulder servo (ID 1): not answering");
}

TEST_F(DynamixelDriverTest, GripperTurnsTheMagnetServoAndReadsTheContactSwitchPort) {
  GripperConfig gripper_config;
  DynamixelGripper gripper(&*bus_, gripper_config);
  sim_.SetExternalPortInput(3, 1, true);  // pulled up: open switch
  ASSERT_EQ(gripper.Connect(0.0).health, DriverHealth::kOk) << gripper.Status().reason;
  EXPECT_EQ(sim_.Register(3, xseries::kExternalPortMode1.address, 1),
            xseries::kExternalPortDigitalInputPullUp);
  EXPECT_TRUE(sim_.TorqueEnabled(3));
  EXPECT_FALSE(gripper.State().engaged);
  EXPECT_FALSE(gripper.State().contact);
  ASSERT_EQ(gripper.Grip(), CommandResult::kAccepted);
  EXPECT_TRUE(gripper.State().engaged);
  EXPECT_EQ(sim_.Register(3, xseries::kGoalPosition.address, 4), 2048u);  // engaged at 0 rad
  sim_.SetExternalPortInput(3, 1, false);  // the plate closes the switch to ground
  gripper.Poll(0.1);
  EXPECT_TRUE(gripper.State().contact);
  EXPECT_EQ(gripper.Status().last_update_s, 0.1);
  ASSERT_EQ(gripper.Release(), CommandResult::kAccepted);
  EXPECT_EQ(sim_.Register(3, xseries::kGoalPosition.address, 4), 2048u + 1024u);  // pi/2 rad
  // A wheel angle beyond the servo's position limits is refused by the servo (Data Limit).
  GripperConfig too_far = gripper_config;
  too_far.engaged_angle_rad = 3.2;
  DynamixelGripper refused(&*bus_, too_far);
  ASSERT_TRUE(refused.Connect(0.0).ok());
  EXPECT_EQ(refused.Grip(), CommandResult::kRejectedInvalid);
  // The magnet servo overheats: a fault naming it.
  sim_.InjectHardwareError(3, xseries::kOverheatingErrorBit);
  gripper.Poll(0.2);
  EXPECT_EQ(gripper.Status().health, DriverHealth::kFault);
  EXPECT_EQ(gripper.Status().reason, "gripper magnet servo (ID 3): hardware error (shutdown)");
  EXPECT_EQ(gripper.Grip(), CommandResult::kRejectedNotPowered);
}

TEST_F(DynamixelDriverTest, GripperOnTheAutopilotUsesTheMagnetAndContactSeams) {
  GripperConfig gripper_config;
  gripper_config.magnet = MagnetOutput::kAutopilotRelay;
  gripper_config.contact = ContactInput::kAutopilot;
  std::vector<bool> commands;
  std::optional<bool> switch_state = false;
  DynamixelGripper gripper(
      nullptr, gripper_config, 3,
      [&](bool engage) {
        commands.push_back(engage);
        return CommandResult::kAccepted;
      },
      [&] { return switch_state; });
  ASSERT_TRUE(gripper.Connect(0.0).ok());
  ASSERT_EQ(gripper.Grip(), CommandResult::kAccepted);
  switch_state = true;
  gripper.Poll(0.5);
  EXPECT_TRUE(gripper.State().contact);
  EXPECT_EQ(commands, (std::vector<bool>{false, true}));  // released at Connect, then engaged

  DynamixelGripper unwired(nullptr, gripper_config);
  EXPECT_EQ(unwired.Grip(), CommandResult::kRejectedNotResponding);
  EXPECT_EQ(unwired.Status().health, DriverHealth::kFault);
}

}  // namespace
}  // namespace sortie::hw::dynamixel
