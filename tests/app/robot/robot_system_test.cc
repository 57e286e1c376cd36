// The robot system (§6.2.2) on the simulated drivers: the state estimate, flying a reference with
// either tracker, aborting to the autopilot, the arm poses, and the metrics it keeps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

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

// A reference that runs away: 1e20 m off after 2 s (seeds 37 and 57 of the default campaign
// diverged to 1e222 m in the servo; the campaign's MAE then read 1e62 cm).
class RunawayReference : public controllers::ReferenceTrajectory {
 public:
  explicit RunawayReference(const Eigen::Vector3d& hold) : hold_(hold) {}
  controllers::ReferencePoint Evaluate(double t) const override {
    controllers::ReferencePoint point;
    point.position = t < 2.0 ? hold_ : Eigen::Vector3d(1e20, -1e20, hold_.z());
    return point;
  }
  double Duration() const override { return 1e9; }

 private:
  Eigen::Vector3d hold_;
};

TEST(RobotSystem, ADivergedReferenceNeverEntersTheTrackingErrors) {
  BehaviourHarness harness;
  TakeOffOnTheAutopilot(harness);
  const Eigen::Vector3d hold = harness.robot().vehicle().position;
  ASSERT_TRUE(harness.robot().Track(std::make_unique<RunawayReference>(hold), harness.now()));
  harness.RunFor(4.0);
  // The monitor declares the divergence (1 m for 0.5 s): critical, latched.
  EXPECT_EQ(harness.robot().uav_status(), controllers::ControllerStatus::kCritical);
  const auto metrics = harness.robot().tracking_metrics();
  ASSERT_TRUE(metrics.has_value());
  // Only the 2 s of holding count: the diverging periods and those after critical do not.
  EXPECT_NEAR(static_cast<double>(metrics->samples), 200.0, 2.0);
  EXPECT_LT(metrics->mae_x, 0.05);
  EXPECT_LT(metrics->rms_position, 0.1);
  EXPECT_NEAR(static_cast<double>(harness.robot().tracker_usage().excluded_tracking_periods), 200.0,
              2.0);
}

TEST(RobotSystem, TrackingErrorsDuringIntervalsCountOnlyThePeriodsInside) {
  BehaviourHarness harness;
  TakeOffOnTheAutopilot(harness);
  const double start = harness.now();
  ASSERT_TRUE(harness.robot().FlyTo(harness.robot().vehicle().position + Eigen::Vector3d(0.5, 0, 0),
                                    0.0, harness.now()));
  harness.RunFor(6.0);
  const auto all = harness.robot().tracking_metrics();
  const auto first_second = harness.robot().TrackingMetricsDuring({{start, start + 1.0}});
  const auto two_spans =
      harness.robot().TrackingMetricsDuring({{start, start + 1.0}, {start + 3.0, start + 4.0}});
  ASSERT_TRUE(all && first_second && two_spans);
  EXPECT_NEAR(static_cast<double>(first_second->samples), 100.0, 2.0);  // 100 Hz
  EXPECT_NEAR(static_cast<double>(two_spans->samples), 200.0, 2.0);
  EXPECT_GT(all->samples, two_spans->samples);
  EXPECT_FALSE(harness.robot().TrackingMetricsDuring({}).has_value());
  EXPECT_FALSE(harness.robot().TrackingMetricsDuring({{0.0, start}}).has_value());  // landed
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

// §6.5.3.1 on the simulated arm (Bullet joints, servo models): the Cartesian controller steers
// the measured effector to the goal by joint velocities, on the arm's elbow branch.
TEST(RobotSystem, TheCartesianControllerDrivesTheSimulatedEffectorToItsGoal) {
  BehaviourHarness harness;
  RobotSystem& robot = harness.robot();
  robot.arm().SetPower(true);
  ASSERT_EQ(robot.FoldArm(hw::ArmFoldPose::kFolded), hw::CommandResult::kAccepted);
  TakeOffOnTheAutopilot(harness);  // in the air: an extended arm would touch the floor
  EXPECT_FALSE(robot.arm_command().has_value());  // a fold pose is a joint-space command
  const hw::JointVector goal_joints = robot.ExtendArm(0.25);
  const Eigen::Vector3d goal = robot.TargetEffectorInBody();
  EXPECT_NEAR(goal_joints.x() + goal_joints.y(), 0.0, 1e-9);  // the goal has the forearm level
  double fastest = 0.0;
  for (int i = 0; i < 600; ++i) {  // 6 s
    harness.RunFor(0.01);
    ASSERT_TRUE(robot.arm_command().has_value());
    fastest = std::max(fastest, robot.arm_command()->joint_velocities.cwiseAbs().maxCoeff());
  }
  const hw::JointVector measured = robot.arm().State().angles;
  const Eigen::Vector3d effector = controllers::ArmEffectorInBody(robot.arm_geometry(), measured);
  EXPECT_LT((effector - goal).norm(), 0.003) << effector.transpose() << " vs " << goal.transpose();
  ASSERT_TRUE(robot.arm_command().has_value());
  EXPECT_LT(robot.arm_command()->position_error, 0.003);
  EXPECT_LT((measured - goal_joints).norm(), 0.01);  // the solution on the arm's branch
  EXPECT_LE(fastest, 0.7 + 1e-12);                   // commanded within the servos' limit
  EXPECT_GT(fastest, 0.3);                           // it moved, not crept

  // A new goal 5 cm lower and 3 cm nearer is tracked from there.
  const Eigen::Vector2d second(goal.x() - 0.03, goal.z() - 0.05);
  ASSERT_TRUE(robot.SetArmGoal(second));
  harness.RunFor(4.0);
  const Eigen::Vector2d reached =
      controllers::ArmForwardKinematics(robot.arm_geometry(), robot.arm().State().angles);
  EXPECT_LT((reached - second).norm(), 0.003);
  EXPECT_FALSE(robot.SetArmGoal(Eigen::Vector2d(3.0, 0.0)));  // out of reach: not taken
  EXPECT_LT((robot.TargetEffectorInBody() - Eigen::Vector3d(second.x(), 0.0, second.y())).norm(),
            1e-12);
}

}  // namespace
}  // namespace sortie::app
