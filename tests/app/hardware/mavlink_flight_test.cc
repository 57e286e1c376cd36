// The thesis's RPYT interface over the network: app/robot's robot system flies a degree-9
// polynomial (§6.3.3) with the acceleration controller (6.1)-(6.6) and the thrust-gain estimator
// (6.7)-(6.9), its autopilot and pose source being the MAVLink driver, which talks over loopback
// UDP to the VehicleEndpoint in front of hw/sim's Bullet-simulated autopilot. The arm, gripper
// and camera have no network drivers yet: the robot system gets the simulator's directly.
// Time: one ManualClock kept equal to the simulation's, 10 ms per step (the 100 Hz control
// period); waits are bounded in simulated seconds.
#include <gtest/gtest.h>

#include <functional>

#include "app/robot/robot_system.h"
#include "hw/mavlink/mavlink_autopilot.h"
#include "hw/mavlink/vehicle_endpoint.h"
#include "hw/sim/sim_hardware.h"
#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::app {
namespace {

namespace mavlink = hw::mavlink;

std::unique_ptr<mavlink::Transport> Open(const std::string& endpoint) {
  std::string error;
  auto transport = mavlink::OpenTransport(*mavlink::ParseEndpoint(endpoint, &error), &error);
  EXPECT_NE(transport, nullptr) << error;
  return transport;
}

hw::sim::SimHardwareConfig QuietConfig() {
  hw::sim::SimHardwareConfig config;
  config.motion_capture.dropout_start_probability = 0.0;
  return config;
}

TEST(MavlinkFlightTest, RobotSystemFliesAPolynomialThroughMavlinkRpytToTheSimulatedVehicle) {
  const world::WorldDescription world = hw::sim::testing::TestWorld();
  hw::sim::SimHardware hardware(world, 18, QuietConfig());
  mavlink::ManualClock clock(hardware.time());
  mavlink::MavlinkAutopilot driver(Open("udp://127.0.0.1:0"), clock, {});
  mavlink::VehicleEndpoint vehicle(
      Open("udpout://127.0.0.1:" + std::to_string(driver.link().transport().LocalPort())), clock,
      hardware.autopilot(), {});
  RobotSystem robot(driver, hardware.arm(), hardware.gripper(), driver, hardware.tracker(),
                    world.robot);

  constexpr double kStep = 0.01;
  auto step = [&] {
    hardware.Advance(kStep);
    clock.Advance(hardware.time() - clock.Now());
    vehicle.Poll();
    driver.Poll();
    robot.Update(clock.Now());
  };
  auto run_until = [&](const std::function<bool()>& done, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kStep); ++i) {
      step();
      if (done()) return true;
    }
    return false;
  };

  ASSERT_TRUE(run_until([&] { return driver.Status().ok(); }, 2.0));
  ASSERT_EQ(driver.EnableComputerControl(), hw::CommandResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.State().computer_control; }, 3.0));
  ASSERT_EQ(driver.Takeoff(), hw::CommandResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.State().mode == hw::FlightMode::kHovering; }, 8.0));
  run_until([] { return false; }, 1.0);  // settle

  const Eigen::Vector3d start = hardware.autopilot().State().vehicle.position;
  const Eigen::Vector3d goal = start + Eigen::Vector3d(0.8, 0.4, 0.3);
  ASSERT_TRUE(robot.FlyTo(goal, 0.2, clock.Now()));
  ASSERT_TRUE(run_until(
      [&] { return robot.uav_status() == controllers::ControllerStatus::kConverged; }, 20.0))
      << "status " << controllers::ToString(robot.uav_status()) << " at "
      << hardware.autopilot().State().vehicle.position.transpose();
  // The truth, not the estimate: the simulated vehicle is at the goal, flown by RPYT commands.
  EXPECT_EQ(hardware.sim_autopilot().mode(), hw::FlightMode::kRpyt);
  EXPECT_LT((hardware.autopilot().State().vehicle.position - goal).norm(), 0.1);
  EXPECT_NEAR(hardware.autopilot().State().vehicle.yaw(), 0.2, 0.05);
  EXPECT_EQ(driver.override_count(), 0u);
}

}  // namespace
}  // namespace sortie::app
