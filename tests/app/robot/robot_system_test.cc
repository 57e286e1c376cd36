// The robot system (§6.2.2) on the simulated drivers: the state estimate, flying a reference with
// either tracker, aborting to the autopilot, the arm poses, and the metrics it keeps.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/app/behaviours/behaviour_harness.h"

namespace sortie::app {
namespace {

using testing::BehaviourHarness;

void TakeOffOnTheAutopilot(BehaviourHarness& harness) {
  harness.hardware().autopilot().EnableComputerControl();
  ASSERT_EQ(harness.hardware().autopilot().Takeoff(), hw::CommandResult::kAccepted);
  harness.RunFor(8.0);
}

TEST(RobotSystem, EstimatesThePoseFromMotionCaptureAndTheAutopilot) {
  BehaviourHarness harness;
  harness.RunFor(0.5);
  EXPECT_TRUE(harness.robot().vehicle_valid());
  EXPECT_LT(harness.robot().MotionCaptureAge(harness.now()), 0.1);
  const Eigen::Vector3d start = harness.world().start_pose.translation();
  EXPECT_LT((harness.robot().vehicle().position - start).head<2>().norm(), 0.05);
  EXPECT_GT(harness.robot().battery_fraction(), 0.9);
}

TEST(RobotSystem, FliesToAGoalWithTheAccelerationTrackerAndMeasuresTracking) {
  BehaviourHarness harness;
  TakeOffOnTheAutopilot(harness);
  EXPECT_FALSE(harness.robot().tracking_metrics().has_value());  // nothing tracked yet
  const Eigen::Vector3d goal = harness.robot().vehicle().position + Eigen::Vector3d(0.4, 0.3, 0.2);
  ASSERT_TRUE(harness.robot().FlyTo(goal, 0.0, harness.now()));
  EXPECT_EQ(harness.robot().uav_mode(), UavMode::kTrajectory);
  harness.RunFor(10.0);
  EXPECT_LT((harness.robot().vehicle().position - goal).norm(), 0.05);
  EXPECT_EQ(harness.robot().uav_status(), controllers::ControllerStatus::kConverged);
  const auto metrics = harness.robot().tracking_metrics();
  ASSERT_TRUE(metrics.has_value());
  EXPECT_GT(metrics->samples, 100);
  EXPECT_LT(metrics->rms_position, 0.1);
  EXPECT_GT(harness.robot().tracker_usage().acceleration_periods, 0);
  EXPECT_EQ(harness.robot().tracker_usage().mpc_periods, 0);
}

TEST(RobotSystem, TheMpcTrackerFliesTheNextReferenceNotTheCurrentOne) {
  BehaviourHarness harness;
  TakeOffOnTheAutopilot(harness);
  const Eigen::Vector3d goal = harness.robot().vehicle().position + Eigen::Vector3d(0.3, 0.0, 0.0);
  ASSERT_TRUE(harness.robot().FlyTo(goal, 0.0, harness.now()));
  harness.robot().set_tracking_controller(TrackingController::kMpc);
  harness.RunFor(1.0);
  EXPECT_EQ(harness.robot().tracker_usage().mpc_periods, 0);  // the change waits for a reference
  ASSERT_TRUE(harness.robot().FlyTo(goal + Eigen::Vector3d(0.0, 0.3, 0.0), 0.0, harness.now()));
  harness.RunFor(6.0);
  EXPECT_GT(harness.robot().tracker_usage().mpc_periods, 0);
  EXPECT_GT(harness.robot().tracker_usage().mpc_solves, 0);
  EXPECT_LT((harness.robot().vehicle().position - goal - Eigen::Vector3d(0.0, 0.3, 0.0)).norm(),
            0.1);
}

TEST(RobotSystem, AbortHandsTheVehicleBackToTheAutopilotHover) {
  BehaviourHarness harness;
  TakeOffOnTheAutopilot(harness);
  ASSERT_TRUE(harness.robot().FlyTo(harness.robot().vehicle().position + Eigen::Vector3d(1, 0, 0),
                                    0.0, harness.now()));
  harness.RunFor(1.0);
  harness.robot().AbortUav();
  EXPECT_EQ(harness.robot().uav_mode(), UavMode::kAutopilot);
  const Eigen::Vector3d held = harness.robot().vehicle().position;
  harness.RunFor(3.0);
  EXPECT_LT((harness.robot().vehicle().position - held).norm(), 0.3);
  EXPECT_NE(harness.hardware().autopilot().State().mode, hw::FlightMode::kLanded);
}

TEST(RobotSystem, ExtendingTheArmPutsTheEffectorAheadOfTheBody) {
  BehaviourHarness harness;
  harness.robot().arm().SetPower(true);
  const hw::JointVector folded = harness.robot().ExtendArm(0.1);
  const double near = harness.robot().TargetEffectorInBody().x();
  const hw::JointVector extended = harness.robot().ExtendArm(0.3);
  const double far = harness.robot().TargetEffectorInBody().x();
  EXPECT_NEAR(far - near, 0.2, 1e-6);
  EXPECT_NE(folded, extended);
}

}  // namespace
}  // namespace sortie::app
