#include "controllers/mpc_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "controllers/closed_loop_quadrotor_model.h"
#include "controllers/mpc_aerial_manipulator_model.h"
#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/polynomial_reference.h"
#include "controllers/types.h"

namespace sortie::controllers {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The quadrotor MPC's own period (100 Hz, §6.3.2).
const double kPeriod = MpcQuadrotorControllerConfig{}.time_step;

QuadrotorState HoverAt(const Eigen::Vector3d& position, double yaw) {
  QuadrotorState state;
  state.position = position;
  state.euler_angles.z() = yaw;
  return state;
}

struct TrackingErrors {
  double max_position_error = 0.0;
  double final_position_error = 0.0;
  double final_velocity = 0.0;
  double final_yaw_error = 0.0;
  bool all_commands_finite = true;
  bool any_critical = false;
};

// Flies `reference` on the RK4 closed-loop model (4.1) with the MPC at 100 Hz, then holds the end
// for `settle` seconds.
TrackingErrors FlyOnClosedLoopModel(MpcQuadrotorController& controller,
                                    const ReferenceTrajectory& reference, double settle) {
  ClosedLoopQuadrotorModel plant;
  const ReferencePoint start = reference.Evaluate(0.0);
  plant.Reset(HoverAt(start.position, start.yaw));
  TrackingErrors errors;
  const int ticks = static_cast<int>(std::lround((reference.Duration() + settle) / kPeriod));
  for (int i = 0; i < ticks; ++i) {
    const double t = i * kPeriod;
    const MpcQuadrotorControllerOutput output = controller.Compute(plant.state(), reference, t);
    errors.all_commands_finite = errors.all_commands_finite && AllFinite(output.command);
    errors.any_critical = errors.any_critical || output.status == ControllerStatus::kCritical;
    plant.Step(output.command, kPeriod);
    const ReferencePoint point = reference.Evaluate(t + kPeriod);
    errors.max_position_error =
        std::max(errors.max_position_error, (plant.state().position - point.position).norm());
  }
  const ReferencePoint end = reference.Evaluate(reference.Duration());
  const QuadrotorState state = plant.state();
  errors.final_position_error = (state.position - end.position).norm();
  errors.final_velocity = state.velocity.norm();
  errors.final_yaw_error = std::abs(WrapAngle(state.yaw() - end.yaw));
  ::testing::Test::RecordProperty("max_position_error_mm",
                                  static_cast<int>(1e3 * errors.max_position_error));
  ::testing::Test::RecordProperty("final_position_error_mm",
                                  static_cast<int>(1e3 * errors.final_position_error));
  return errors;
}

TEST(MpcQuadrotorControllerTest, TracksATwoMetrePolynomialMoveOnTheClosedLoopModel) {
  MpcQuadrotorController controller;
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.0, 1.0), 0.5);
  const TrackingErrors errors = FlyOnClosedLoopModel(controller, reference, 2.0);
  EXPECT_TRUE(errors.all_commands_finite);
  EXPECT_FALSE(errors.any_critical);
  EXPECT_LT(errors.max_position_error, 0.02);
  EXPECT_LT(errors.final_position_error, 0.01);
  EXPECT_LT(errors.final_velocity, 0.1);
  EXPECT_LT(errors.final_yaw_error, 0.05);
}

TEST(MpcQuadrotorControllerTest, StagewiseNewtonTracksTheSameMove) {
  MpcQuadrotorControllerConfig config;
  config.stagewise_newton = true;
  MpcQuadrotorController controller(config);
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(1.2, -1.2, 2.0), -0.3);
  const TrackingErrors errors = FlyOnClosedLoopModel(controller, reference, 2.0);
  EXPECT_FALSE(errors.any_critical);
  EXPECT_LT(errors.max_position_error, 0.02);
  EXPECT_LT(errors.final_position_error, 0.01);
  EXPECT_LT(errors.final_velocity, 0.1);
}

TEST(MpcQuadrotorControllerTest, CompensatesAThrustGainChangeWhenTold) {
  MpcQuadrotorController controller;
  ClosedLoopQuadrotorModelConfig plant_config;
  plant_config.thrust_gain = 0.17;  // heavier vehicle / drained battery
  ClosedLoopQuadrotorModel plant(plant_config);
  plant.Reset(HoverAt(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0));
  ASSERT_TRUE(controller.set_thrust_gain(0.17));
  EXPECT_FALSE(controller.set_thrust_gain(kNaN));
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  for (int i = 0; i < 100; ++i) {
    plant.Step(controller.Compute(plant.state(), reference, i * kPeriod).command, kPeriod);
  }
  EXPECT_LT((plant.state().position - Eigen::Vector3d(0.0, 0.0, 1.0)).norm(), 0.02);
}

TEST(MpcQuadrotorControllerTest, NonFiniteStateGivesCriticalAndAFiniteSafeCommand) {
  MpcQuadrotorController controller;
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.0, 1.0), 0.0);
  QuadrotorState bad = HoverAt(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  bad.velocity.x() = kNaN;

  // No plan yet: hover.
  MpcQuadrotorControllerOutput output = controller.Compute(bad, reference, 0.0);
  EXPECT_EQ(output.status, ControllerStatus::kCritical);
  EXPECT_EQ(output.reason, CriticalReason::kNonFiniteInput);
  EXPECT_FALSE(output.input_valid);
  EXPECT_TRUE(AllFinite(output.command));
  EXPECT_DOUBLE_EQ(output.command.thrust, controller.HoverCommand().thrust);
  EXPECT_EQ(output.command.roll, 0.0);

  // After some good ticks the last feasible plan is replayed, then hover after hold_time.
  ClosedLoopQuadrotorModel plant;
  plant.Reset(HoverAt(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0));
  controller.Reset();
  int i = 0;
  for (; i < 50; ++i) {
    output = controller.Compute(plant.state(), reference, i * kPeriod);
    ASSERT_EQ(output.status, ControllerStatus::kActive);
    plant.Step(output.command, kPeriod);
  }
  output = controller.Compute(bad, reference, i * kPeriod);
  EXPECT_EQ(output.status, ControllerStatus::kCritical);
  EXPECT_TRUE(output.held_plan);
  EXPECT_TRUE(AllFinite(output.command));
  EXPECT_GT(std::abs(output.command.pitch), 1e-3);  // the plan is still accelerating towards x
  const double later = i * kPeriod + controller.config().hold_time + 0.1;
  output = controller.Compute(bad, reference, later);
  EXPECT_FALSE(output.held_plan);
  EXPECT_DOUBLE_EQ(output.command.thrust, controller.HoverCommand().thrust);

  // Valid input again: back to active tracking.
  output = controller.Compute(plant.state(), reference, later + kPeriod);
  EXPECT_EQ(output.status, ControllerStatus::kActive);
  EXPECT_TRUE(output.input_valid);
}

class NonFiniteReference : public ReferenceTrajectory {
 public:
  ReferencePoint Evaluate(double t) const override {
    ReferencePoint point;
    point.position = Eigen::Vector3d(t, 0.0, 1.0);
    if (t > 0.5) point.yaw = kNaN;
    return point;
  }
  double Duration() const override { return 2.0; }
};

TEST(MpcQuadrotorControllerTest, NonFiniteReferenceInTheHorizonGivesCritical) {
  MpcQuadrotorController controller;
  const MpcQuadrotorControllerOutput output =
      controller.Compute(HoverAt(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0), NonFiniteReference(), 0.0);
  EXPECT_EQ(output.status, ControllerStatus::kCritical);
  EXPECT_EQ(output.reason, CriticalReason::kNonFiniteInput);
  EXPECT_TRUE(AllFinite(output.command));
}

// A model that blows up: the solver cannot produce a finite plan.
class ExplodingModel : public DdpDynamics {
 public:
  int StateDim() const override { return 2; }
  int ControlDim() const override { return 1; }
  void Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
            Eigen::VectorXd* next) const override {
    *next = Eigen::Vector2d(x(0) * 1e3 + u(0), std::exp(x(1) * 1e3));
  }
  void Linearize(const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::MatrixXd* a,
                 Eigen::MatrixXd* b) const override {
    a->setIdentity();
    b->setOnes();
  }
};

TEST(MpcControllerTest, DivergingModelGivesCriticalAndTheHoverControl) {
  const ExplodingModel model;
  MpcControllerConfig config;
  config.horizon = 20;
  config.weights.state = Eigen::Vector2d::Ones();
  config.weights.control = Eigen::VectorXd::Ones(1);
  config.weights.terminal = Eigen::Vector2d::Ones();
  MpcController mpc(model, config, Eigen::VectorXd::Constant(1, 0.5));
  const MpcSolution solution = mpc.Compute(0.0, Eigen::Vector2d(1.0, 1.0),
                                           [](double, Eigen::VectorXd* x, Eigen::VectorXd* u) {
                                             x->setZero();
                                             u->setZero();
                                           });
  EXPECT_TRUE(solution.critical);
  EXPECT_EQ(solution.reason, CriticalReason::kDiverging);
  EXPECT_TRUE(solution.hover);
  EXPECT_EQ(solution.control(0), 0.5);
}

TEST(MpcControllerTest, AerialManipulatorTracksAMoveAndAnArmTargetOnItsOwnModel) {
  constexpr int kHorizon = 75;
  MpcAerialManipulatorParameters parameters;
  parameters.quadrotor.command_rate_feedforward = Eigen::Vector3d(1.0, 1.0, 1.0);
  constexpr double kStep = 0.02;  // this model's 50 Hz step (§5.2.2.6)
  const MpcAerialManipulatorModel model(parameters, kStep);
  using M = MpcAerialManipulatorModel;
  MpcControllerConfig config;
  config.horizon = kHorizon;
  config.solver.max_iterations = 2;
  Eigen::VectorXd lower(6), upper(6);
  lower << 5.0, -3.0, -3.0, -1.5, -0.7, -0.7;
  upper << 95.0, 3.0, 3.0, 1.5, 0.7, 0.7;
  config.solver.control_lower = lower;
  config.solver.control_upper = upper;
  Eigen::VectorXd state_weights = Eigen::VectorXd::Zero(M::kStateDim);
  state_weights.segment<3>(M::kPosition).setConstant(20.0);
  state_weights.segment<2>(M::kEuler).setConstant(1.0);
  state_weights(M::kEuler + 2) = 10.0;
  state_weights.segment<3>(M::kVelocity).setConstant(2.0);
  state_weights.segment<3>(M::kEulerRate).setConstant(0.1);
  state_weights.segment<2>(M::kJoint).setConstant(10.0);
  state_weights.segment<2>(M::kJointRate).setConstant(0.5);
  config.weights.state = state_weights;
  config.weights.terminal = 10.0 * state_weights;
  Eigen::VectorXd control_weights(6);
  control_weights << 0.005, 0.5, 0.5, 0.5, 0.5, 0.5;
  config.weights.control = control_weights;
  config.angle_indices = {M::kEuler + 2, M::kEulerCommand + 2};
  Eigen::VectorXd hover = Eigen::VectorXd::Zero(6);
  hover(0) = kGravity / 0.2;
  MpcController mpc(model, config, hover);

  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.0, 1.0), 0.0);
  const Eigen::Vector2d joint_target(0.8, -0.5);
  const MpcStageReference stage_reference = [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
    model.DesiredState(reference.Evaluate(t), joint_target, 0.2, x, u);
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(M::kStateDim), next(M::kStateDim);
  x(M::kPosition + 2) = 1.0;
  x(M::kThrustGain) = 0.2;
  double max_error = 0.0;
  const int ticks = static_cast<int>(std::lround((reference.Duration() + 2.0) / kStep));
  for (int i = 0; i < ticks; ++i) {
    const double t = i * kStep;
    const MpcSolution solution = mpc.Compute(t, x, stage_reference);
    ASSERT_FALSE(solution.critical) << "tick " << i;
    model.Step(x, solution.control, &next);
    x = next;
    max_error = std::max(
        max_error, (x.segment<3>(M::kPosition) - reference.Evaluate(t + kStep).position).norm());
  }
  RecordProperty("max_position_error_mm", static_cast<int>(1e3 * max_error));
  EXPECT_LT(max_error, 0.02);
  EXPECT_LT((x.segment<3>(M::kPosition) - Eigen::Vector3d(2.0, 0.0, 1.0)).norm(), 0.05);
  EXPECT_LT((x.segment<2>(M::kJoint) - joint_target).norm(), 0.02);
}

}  // namespace
}  // namespace sortie::controllers
