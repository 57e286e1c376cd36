#include "controllers/arm_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;
using testing::NumericalJacobian;

constexpr double kDt = 0.01;  // s, servo command period

struct ArmRun {
  Eigen::Vector2d q;
  double max_joint_speed = 0.0;
  double final_error = 0.0;
  bool converged = false;
  bool within_limits = true;
};

ArmRun Drive(const ArmController& controller, Eigen::Vector2d q, const Eigen::Vector2d& goal,
             double duration) {
  ArmRun run;
  const ArmGeometry& g = controller.config().geometry;
  for (double t = 0.0; t < duration; t += kDt) {
    const ArmCommand command = controller.Compute(q, goal, kDt);
    run.max_joint_speed =
        std::max(run.max_joint_speed, command.joint_velocities.cwiseAbs().maxCoeff());
    q += command.joint_velocities * kDt;
    run.within_limits &= (q.array() >= g.min_joint_angles.array() - 1e-12).all() &&
                         (q.array() <= g.max_joint_angles.array() + 1e-12).all();
  }
  run.q = q;
  const ArmCommand last = controller.Compute(q, goal, kDt);
  run.final_error = last.position_error;
  run.converged = last.converged;
  return run;
}

TEST(ArmKinematics, StraightForwardAndStraightDown) {
  const ArmGeometry g;
  const double reach = g.link1_length + g.link2_length + g.effector_offset.x();
  EXPECT_TRUE(MatricesNear(ArmForwardKinematics(g, {0.0, 0.0}),
                           g.shoulder_position + Eigen::Vector2d(reach, 0.0), 1e-15));
  EXPECT_TRUE(MatricesNear(ArmForwardKinematics(g, {std::numbers::pi / 2, 0.0}),
                           g.shoulder_position + Eigen::Vector2d(0.0, -reach), 1e-15));
  EXPECT_TRUE(MatricesNear(
      ArmEffectorInBody(g, {std::numbers::pi / 2, 0.0}),
      Eigen::Vector3d(g.shoulder_position.x(), 0.0, g.shoulder_position.y() - reach), 1e-15));
}

TEST(ArmKinematics, JacobianMatchesFiniteDifferences) {
  ArmGeometry g;
  g.effector_offset = {0.04, -0.03};
  for (const Eigen::Vector2d& q :
       {Eigen::Vector2d(0.3, 0.8), Eigen::Vector2d(-0.5, -1.9), Eigen::Vector2d(1.4, 0.01)}) {
    const Eigen::MatrixXd numeric = NumericalJacobian(
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return ArmForwardKinematics(g, x); }, q);
    EXPECT_TRUE(MatricesNear(ArmJacobian(g, q), numeric, 1e-8));
  }
}

TEST(ArmController, ReachesACartesianGoalWithinTwoMillimetresWithoutExceedingJointSpeeds) {
  const ArmController controller;
  const Eigen::Vector2d goal(0.38, -0.30);
  const ArmRun run = Drive(controller, {0.2, 1.2}, goal, 8.0);
  EXPECT_LT(run.final_error, 0.002);
  EXPECT_TRUE(run.converged);
  EXPECT_LE(run.max_joint_speed, 0.7 + 1e-12);
  EXPECT_GT(run.max_joint_speed, 0.5);  // it did move at the limit, not crawl
  EXPECT_TRUE(run.within_limits);
}

TEST(ArmController, StretchedArmSingularityGivesBoundedVelocitiesAndAnUnreachableFlag) {
  const ArmController controller;
  const ArmGeometry& g = controller.config().geometry;
  const Eigen::Vector2d far = g.shoulder_position + Eigen::Vector2d(1.0, 0.0);
  const ArmCommand at_singularity = controller.Compute({0.0, 0.0}, far, kDt);
  EXPECT_FALSE(at_singularity.goal_reachable);
  EXPECT_TRUE(at_singularity.joint_velocities.allFinite());
  const ArmRun run = Drive(controller, {0.3, 0.4}, far, 5.0);
  EXPECT_LE(run.max_joint_speed, 0.7 + 1e-12);
  // Ends stretched towards the goal, as close as the links allow.
  const double reach =
      g.link1_length + (Eigen::Vector2d(g.link2_length, 0) + g.effector_offset).norm();
  EXPECT_NEAR(run.final_error, 1.0 - reach, 0.01);
}

TEST(ArmController, JointLimitsAreNeverCrossed) {
  ArmControllerConfig config;
  config.geometry.max_joint_angles = {0.6, 2.6};
  const ArmController controller(config);
  // Straight down needs q_1 ≈ π/2, beyond the 0.6 rad limit.
  const ArmRun run = Drive(controller, {0.2, 0.3},
                           config.geometry.shoulder_position + Eigen::Vector2d(0.0, -0.45), 6.0);
  EXPECT_TRUE(run.within_limits);
  EXPECT_LE(run.q.x(), 0.6 + 1e-12);
  EXPECT_TRUE(
      controller
          .Compute(run.q, config.geometry.shoulder_position + Eigen::Vector2d(0.0, -0.45), kDt)
          .at_joint_limit);
}

TEST(ArmController, NonFiniteInputCommandsZeroVelocities) {
  const ArmController controller;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ArmCommand command = controller.Compute({nan, 0.0}, {0.3, -0.2}, kDt);
  EXPECT_FALSE(command.input_valid);
  EXPECT_TRUE(MatricesNear(command.joint_velocities, Eigen::Vector2d::Zero(), 0.0));
  EXPECT_FALSE(controller.Compute({0.1, 0.2}, {std::numeric_limits<double>::infinity(), 0.0}, kDt)
                   .input_valid);
}

TEST(ArmKinematics, InverseKinematicsInvertsTheForwardMapOnTheHintedBranch) {
  ArmGeometry g;
  g.effector_offset = {0.04, -0.02};
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.5, -0.5), Eigen::Vector2d(-0.6, -0.97),
                                   Eigen::Vector2d(1.2, 1.1), Eigen::Vector2d(0.3, 2.0)}) {
    const Eigen::Vector2d goal = ArmForwardKinematics(g, q);
    const auto same = ArmInverseKinematics(g, goal, q);
    ASSERT_TRUE(same.has_value());
    EXPECT_TRUE(MatricesNear(*same, q, 1e-9)) << same->transpose() << " vs " << q.transpose();
    // The other branch reaches the same point with another elbow angle.
    const Eigen::Vector2d mirrored_hint(q.x(), 2.0 * std::atan2(-0.02, 0.24) - q.y());
    const auto other = ArmInverseKinematics(g, goal, mirrored_hint);
    ASSERT_TRUE(other.has_value());
    EXPECT_TRUE(MatricesNear(ArmForwardKinematics(g, *other), goal, 1e-9));
    EXPECT_GT((*other - q).norm(), 0.1);
  }
  EXPECT_FALSE(ArmInverseKinematics(g, g.shoulder_position + Eigen::Vector2d(1.0, 0.0),
                                    Eigen::Vector2d(0.5, -0.5))
                   .has_value());  // beyond L1 + |l|
}

// The Cartesian controller converges to the inverse kinematics' solution on the branch it
// starts on: it does not cross the stretched-arm singularity.
TEST(ArmController, ConvergesToTheSolutionOnItsOwnElbowBranch) {
  const ArmController controller;
  const ArmGeometry& g = controller.config().geometry;
  const Eigen::Vector2d goal = ArmForwardKinematics(g, {0.5, -0.5});
  const Eigen::Vector2d start(-0.6, -0.97);
  const ArmRun run = Drive(controller, start, goal, 8.0);
  EXPECT_TRUE(run.converged);
  const auto solution = ArmInverseKinematics(g, goal, start);
  ASSERT_TRUE(solution.has_value());
  EXPECT_TRUE(MatricesNear(run.q, *solution, 0.02));
  EXPECT_TRUE(MatricesNear(*solution, Eigen::Vector2d(0.5, -0.5), 1e-9));
}

}  // namespace
}  // namespace sortie::controllers
