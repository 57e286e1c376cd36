// The MAVLink path against hw/sim's Bullet-simulated autopilot: VehicleEndpoint serves
// SimHardware's autopilot over loopback UDP, and the driver flies it. Time: one ManualClock kept
// equal to the simulation's time, 10 ms per loop step; waits are bounded in simulated seconds.
#include <gtest/gtest.h>

#include <functional>

#include "hw/mavlink/mavlink_autopilot.h"
#include "hw/mavlink/vehicle_endpoint.h"
#include "hw/sim/sim_hardware.h"
#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::hw::mavlink {
namespace {

std::unique_ptr<Transport> Open(const std::string& endpoint) {
  std::string error;
  auto transport = OpenTransport(*ParseEndpoint(endpoint, &error), &error);
  EXPECT_NE(transport, nullptr) << error;
  return transport;
}

sim::SimHardwareConfig QuietConfig() {
  sim::SimHardwareConfig config;
  config.motion_capture.dropout_start_probability = 0.0;
  return config;
}

class SimVehicleTest : public ::testing::Test {
 protected:
  static constexpr double kStep = 0.01;

  SimVehicleTest() : hardware_(sim::testing::TestWorld(), 18, QuietConfig()) {
    clock_.Advance(hardware_.time());
    driver_ = std::make_unique<MavlinkAutopilot>(Open("udp://127.0.0.1:0"), clock_,
                                                 MavlinkAutopilotConfig{});
    vehicle_ = std::make_unique<VehicleEndpoint>(
        Open("udpout://127.0.0.1:" + std::to_string(driver_->link().transport().LocalPort())),
        clock_, hardware_.autopilot(), VehicleEndpointConfig{});
  }

  void Step() {
    hardware_.Advance(kStep);
    clock_.Advance(hardware_.time() - clock_.Now());
    vehicle_->Poll();
    driver_->Poll();
  }
  bool RunUntil(const std::function<bool()>& done, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kStep); ++i) {
      Step();
      if (done()) return true;
    }
    return false;
  }
  Eigen::Vector3d TruePosition() { return hardware_.autopilot().State().vehicle.position; }

  void TakeOff() {
    ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
    ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
    ASSERT_TRUE(RunUntil([&] { return driver_->State().computer_control; }, 3.0));
    ASSERT_EQ(driver_->Takeoff(), CommandResult::kAccepted);
    ASSERT_TRUE(RunUntil([&] { return driver_->State().mode == FlightMode::kHovering; }, 8.0))
        << ToString(driver_->State().mode);
  }

  ManualClock clock_;
  sim::SimHardware hardware_;
  std::unique_ptr<MavlinkAutopilot> driver_;
  std::unique_ptr<VehicleEndpoint> vehicle_;
};

TEST_F(SimVehicleTest, TakesOffAndFliesAPositionGoalInTheBulletSimulation) {
  const Eigen::Vector3d start = TruePosition();
  TakeOff();
  EXPECT_NEAR(TruePosition().z(), start.z() + 1.0, 0.15);
  const Eigen::Vector3d goal = start + Eigen::Vector3d(0.5, -0.4, 1.2);
  ASSERT_EQ(driver_->CommandPositionYaw({goal, 0.3}), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return (TruePosition() - goal).norm() < 0.05; }, 10.0))
      << TruePosition().transpose();
  EXPECT_NEAR(hardware_.autopilot().State().vehicle.yaw(), 0.3, 0.05);
  // What the driver reports is the simulation's state, through NED and back.
  EXPECT_LT((driver_->State().vehicle.position - TruePosition()).norm(), 0.05);
  EXPECT_NEAR(driver_->State().vehicle.yaw(), hardware_.autopilot().State().vehicle.yaw(), 0.02);
}

TEST_F(SimVehicleTest, RpytThrustReachesTheSimulatedRotorsThroughTheThrustMapping) {
  TakeOff();
  controllers::RpytCommand command;
  command.thrust = 47.0;
  ASSERT_TRUE(RunUntil(
      [&] {
        driver_->CommandRpyt(command);
        return hardware_.sim_autopilot().mode() == FlightMode::kRpyt;
      },
      1.0));
  ASSERT_TRUE(RunUntil(
      [&] {
        driver_->CommandRpyt(command);
        return std::abs(hardware_.sim_autopilot().applied_thrust() - 47.0) < 1e-3;
      },
      1.0))
      << hardware_.sim_autopilot().applied_thrust();
}

TEST_F(SimVehicleTest, LinkLossLeavesTheSimulatedVehicleHoveringWhereItWas) {
  TakeOff();
  vehicle_->misbehaviour().drop_link = true;
  ASSERT_TRUE(
      RunUntil([&] { return driver_->Status().health == DriverHealth::kNotResponding; }, 3.0));
  EXPECT_EQ(hardware_.autopilot().State().mode, FlightMode::kHovering);
  const Eigen::Vector3d held = TruePosition();
  RunUntil([] { return false; }, 2.0);
  EXPECT_LT((TruePosition() - held).norm(), 0.1);
}

}  // namespace
}  // namespace sortie::hw::mavlink
