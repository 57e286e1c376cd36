// The MPC as §6.3.2 flies it: Stagewise Newton iterated to the convergence test of DdpConfig
// within a bounded budget, at 100 Hz, warm-started from the shifted previous plan.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "controllers/closed_loop_quadrotor_model.h"
#include "controllers/ddp_solver.h"
#include "controllers/mpc_aerial_manipulator_controller.h"
#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/mpc_tracking_cost.h"
#include "controllers/polynomial_reference.h"

namespace sortie::controllers {
namespace {

// The MPC's own tracking problem, 1 s into a 2 m move, from a state 12 cm off the reference.
struct TrackingProblem {
  MpcQuadrotorControllerConfig config;
  MpcControllerConfig mpc = MpcQuadrotorController::MakeMpcConfig(config);
  MpcQuadrotorModel model{config.model, config.time_step};
  MpcTrackingCost cost{MpcQuadrotorModel::kStateDim, MpcQuadrotorModel::kControlDim, mpc.horizon,
                       mpc.weights, mpc.angle_indices};
  Eigen::VectorXd x0;

  TrackingProblem() {
    const PolynomialReference reference = PolynomialReference::RestToRest(
        Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(2.0, 0.0, 1.0), 0.5);
    cost.SampleReference(
        [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
          model.DesiredState(reference.Evaluate(t), x, u);
        },
        1.0, config.time_step);
    x0 = cost.desired_states()[0];
    x0.head<3>() += Eigen::Vector3d(-0.1, 0.05, 0.05);
  }

  DdpSolver MakeSolver(DdpConfig solver) const {
    DdpSolver made(MpcQuadrotorModel::kStateDim, MpcQuadrotorModel::kControlDim, mpc.horizon,
                   solver);
    made.SetControls(
        {cost.desired_controls().begin(), cost.desired_controls().begin() + mpc.horizon});
    return made;
  }
};

TEST(MpcConvergence, StagewiseNewtonMeetsTheConvergenceTestWithinFourIterations) {
  const TrackingProblem problem;
  DdpConfig config = problem.mpc.solver;
  ASSERT_TRUE(config.use_second_order_dynamics);  // the default is the thesis's solver
  config.max_iterations = 4;  // three Newton steps and the backward pass that checks
  DdpSolver solver = problem.MakeSolver(config);
  const DdpResult result = solver.Solve(problem.model, problem.cost, problem.x0);
  ASSERT_EQ(result.status, DdpStatus::kConverged) << "iterations " << result.iterations;
  EXPECT_LE(result.iterations, 3);
  EXPECT_GE(result.iterations, 1);  // the warm start was 12 cm off: it had to move
  // What it converged to is the minimum: a long, tight solve finds no lower cost.
  DdpConfig tight = config;
  tight.max_iterations = 100;
  tight.relative_tolerance = 0.0;
  tight.control_step_tolerance = 0.0;
  DdpSolver reference_solver = problem.MakeSolver(tight);
  const DdpResult best = reference_solver.Solve(problem.model, problem.cost, problem.x0);
  EXPECT_NEAR(result.cost, best.cost, 1e-6 * (1.0 + best.cost));
  // The cost went down at every accepted step.
  for (std::size_t i = 1; i < result.cost_history.size(); ++i) {
    EXPECT_LT(result.cost_history[i], result.cost_history[i - 1]);
  }
}

TEST(MpcConvergence, FirstOrderDdpAlsoConvergesButASingleIterationBudgetCannotShowIt) {
  const TrackingProblem problem;
  DdpConfig config = problem.mpc.solver;
  config.use_second_order_dynamics = false;
  config.max_iterations = 10;
  DdpSolver solver = problem.MakeSolver(config);
  const DdpResult result = solver.Solve(problem.model, problem.cost, problem.x0);
  EXPECT_EQ(result.status, DdpStatus::kConverged);
  EXPECT_LE(result.iterations, 5);
  // The old loop's budget of one iteration: the step is taken, but the backward pass that would
  // show convergence never runs, so every solve reported "budget spent" (0 of 10,451).
  config.max_iterations = 1;
  DdpSolver one = problem.MakeSolver(config);
  EXPECT_EQ(one.Solve(problem.model, problem.cost, problem.x0).status, DdpStatus::kBudgetSpent);
}

TEST(MpcConvergence, TheStepNormTestAloneStopsASolveAtItsOptimum) {
  const TrackingProblem problem;
  DdpConfig config = problem.mpc.solver;
  config.relative_tolerance = 0.0;  // only test (b)
  config.control_step_tolerance = 1e-5;
  config.max_iterations = 10;
  DdpSolver solver = problem.MakeSolver(config);
  const DdpResult result = solver.Solve(problem.model, problem.cost, problem.x0);
  EXPECT_EQ(result.status, DdpStatus::kConverged);
  EXPECT_LE(result.step_norm, 1e-5);
  EXPECT_LT(result.iterations, 10);
}

// The controller at its own 100 Hz on the RK4 closed-loop plant (4.1): the fraction of solves
// that converge within the budget, and that no solve used more than the budget.
TEST(MpcConvergence, AtLeast99PercentOfTheTicksOfAFlightConvergeWithinTheBudget) {
  MpcQuadrotorController controller;
  const double h = controller.config().time_step;
  ASSERT_DOUBLE_EQ(h, 0.01);  // 100 Hz, §6.3.2
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(1.5, -0.8, 1.6), -0.4);
  ClosedLoopQuadrotorModel plant;
  QuadrotorState start;
  start.position = Eigen::Vector3d(0.0, 0.0, 1.0);
  plant.Reset(start);
  const int ticks = static_cast<int>(std::lround((reference.Duration() + 1.0) / h));
  std::int64_t converged = 0;
  int most_iterations = 0;
  double max_error = 0.0;
  for (int i = 0; i < ticks; ++i) {
    const MpcQuadrotorControllerOutput output = controller.Compute(plant.state(), reference, i * h);
    ASSERT_EQ(output.status, ControllerStatus::kActive) << "tick " << i;
    if (output.solver.status == DdpStatus::kConverged) ++converged;
    most_iterations = std::max(most_iterations, output.solver.iterations);
    plant.Step(output.command, h);
    max_error = std::max(
        max_error, (plant.state().position - reference.Evaluate((i + 1) * h).position).norm());
  }
  const double fraction = static_cast<double>(converged) / ticks;
  RecordProperty("converged_per_mille", static_cast<int>(1000 * fraction));
  EXPECT_GE(fraction, 0.99) << converged << " of " << ticks;
  EXPECT_LE(most_iterations, controller.config().iterations_per_tick);
  EXPECT_LT(max_error, 0.02);
}

TEST(MpcConvergence, ConsecutiveFlightsAreBitIdentical) {
  auto fly = [] {
    MpcQuadrotorController controller;
    const PolynomialReference reference = PolynomialReference::RestToRest(
        Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(1.0, 0.5, 1.2), 0.3);
    ClosedLoopQuadrotorModel plant;
    QuadrotorState start;
    start.position = Eigen::Vector3d(0.0, 0.0, 1.0);
    plant.Reset(start);
    for (int i = 0; i < 150; ++i) {
      plant.Step(controller.Compute(plant.state(), reference, i * 0.01).command, 0.01);
    }
    return plant.state();
  };
  const QuadrotorState a = fly(), b = fly();
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.euler_angles, b.euler_angles);
}

// The aerial-manipulator model (5.2)-(5.8) as the tracker's model, at the same 100 Hz, on the
// RK4 plant with an arm that moves on its own towards a goal (as the arm group drives it).
TEST(MpcConvergence, TheAerialManipulatorMpcFliesAMoveWhileTheArmMovesAndConverges) {
  MpcAerialManipulatorController controller;
  const double h = controller.config().quadrotor.time_step;
  ASSERT_DOUBLE_EQ(h, 0.01);
  const PolynomialReference reference = PolynomialReference::RestToRest(
      Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, Eigen::Vector3d(1.5, 0.6, 1.3), 0.4);
  ClosedLoopQuadrotorModel plant;
  QuadrotorState start;
  start.position = Eigen::Vector3d(0.0, 0.0, 1.0);
  plant.Reset(start);
  Eigen::Vector2d joints(-0.6, -0.97);
  const Eigen::Vector2d goal(0.5, -0.5);
  const int ticks = static_cast<int>(std::lround((reference.Duration() + 1.0) / h));
  std::int64_t converged = 0, settled = 0, settled_converged = 0;
  double max_error = 0.0;
  Eigen::Vector2d first_rate_command = Eigen::Vector2d::Zero();
  for (int i = 0; i < ticks; ++i) {
    const Eigen::Vector2d to_goal = goal - joints;
    const Eigen::Vector2d rates =
        to_goal.norm() > 1e-9 ? Eigen::Vector2d(0.5 * to_goal.normalized()) : Eigen::Vector2d(0, 0);
    const MpcAerialManipulatorControllerOutput output =
        controller.Compute(plant.state(), joints, rates, goal, reference, i * h);
    ASSERT_EQ(output.vehicle.status, ControllerStatus::kActive) << "tick " << i;
    ASSERT_TRUE(AllFinite(output.vehicle.command));
    if (i == 0) first_rate_command = output.joint_rate_command;
    const bool ok = output.vehicle.solver.status == DdpStatus::kConverged;
    converged += ok;
    if (to_goal.norm() < 1e-9) {
      ++settled;
      settled_converged += ok;
    }
    plant.Step(output.vehicle.command, h);
    joints += (to_goal.norm() < 0.005 ? to_goal : Eigen::Vector2d(rates * h));
    max_error = std::max(
        max_error, (plant.state().position - reference.Evaluate((i + 1) * h).position).norm());
  }
  // While the arm moves, the plan drives the joints at the rate clamp (5.7), whose derivative is
  // zero when active (the problem is non-smooth there): those solves improve the plan by small
  // steps and mostly spend the budget. Once the arm has settled every solve converges.
  const double fraction = static_cast<double>(converged) / ticks;
  RecordProperty("converged_per_mille", static_cast<int>(1000 * fraction));
  ASSERT_GT(settled, ticks / 2);
  EXPECT_GE(static_cast<double>(settled_converged), 0.99 * static_cast<double>(settled))
      << settled_converged << " of " << settled;
  EXPECT_GE(fraction, 0.6) << converged << " of " << ticks;
  EXPECT_LT(max_error, 0.03);
  EXPECT_LT((plant.state().position - Eigen::Vector3d(1.5, 0.6, 1.3)).norm(), 0.02);
  // The plan moves the joints towards their goal (both joints' commands point there).
  EXPECT_GT(first_rate_command.x(), 0.0);
  EXPECT_GT(first_rate_command.y(), 0.0);
}

}  // namespace
}  // namespace sortie::controllers
