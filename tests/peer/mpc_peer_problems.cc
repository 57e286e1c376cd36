#include "tests/peer/mpc_peer_problems.h"

#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/polynomial_reference.h"

namespace sortie::peer {
namespace {

using controllers::MpcAerialManipulatorModel;
using controllers::MpcQuadrotorModel;
using controllers::PolynomialReference;

constexpr double kStep = 0.02;
constexpr double kStartTime = 1.0;  // s into the move

PolynomialReference Move() {
  return PolynomialReference::RestToRest(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0,
                                         Eigen::Vector3d(2.0, 0.0, 1.0), 0.5);
}

}  // namespace

MpcPeerProblem MakeQuadrotorProblem() {
  const controllers::MpcQuadrotorControllerConfig config;
  const controllers::MpcControllerConfig mpc =
      controllers::MpcQuadrotorController::MakeMpcConfig(config);
  MpcPeerProblem problem;
  problem.name = "quadrotor";
  problem.horizon = mpc.horizon;
  problem.solver = mpc.solver;
  auto model = std::make_unique<MpcQuadrotorModel>(config.model, kStep);
  auto cost = std::make_unique<controllers::MpcTrackingCost>(
      MpcQuadrotorModel::kStateDim, MpcQuadrotorModel::kControlDim, mpc.horizon, mpc.weights,
      mpc.angle_indices);
  const PolynomialReference reference = Move();
  cost->SampleReference(
      [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
        model->DesiredState(reference.Evaluate(t), x, u);
      },
      kStartTime, kStep);
  problem.warm_start.assign(cost->desired_controls().begin(),
                            cost->desired_controls().begin() + mpc.horizon);
  problem.x0 = cost->desired_states()[0];
  problem.x0.head<3>() += Eigen::Vector3d(-0.1, 0.05, 0.05);
  problem.dynamics = std::move(model);
  problem.cost = std::move(cost);
  return problem;
}

MpcPeerProblem MakeAerialManipulatorProblem(
    const controllers::MpcAerialManipulatorParameters& parameters) {
  using M = MpcAerialManipulatorModel;
  constexpr int kHorizon = 75;
  MpcPeerProblem problem;
  problem.name = "aerial_manipulator";
  problem.horizon = kHorizon;
  auto model = std::make_unique<M>(parameters, kStep);
  controllers::MpcTrackingWeights weights;
  weights.state = Eigen::VectorXd::Constant(M::kStateDim, 0.1);
  weights.state.head<3>().setConstant(20.0);
  weights.state.segment<2>(M::kJoint).setConstant(10.0);
  weights.state(M::kThrustGain) = 0.0;
  weights.terminal = 10.0 * weights.state;
  weights.control = Eigen::VectorXd::Constant(M::kControlDim, 0.5);
  weights.control(0) = 0.005;
  auto cost = std::make_unique<controllers::MpcTrackingCost>(
      M::kStateDim, M::kControlDim, kHorizon, weights,
      std::vector<int>{M::kEuler + 2, M::kEulerCommand + 2});
  const PolynomialReference reference = Move();
  cost->SampleReference(
      [&](double t, Eigen::VectorXd* x, Eigen::VectorXd* u) {
        model->DesiredState(reference.Evaluate(t), Eigen::Vector2d(0.5, -0.3), 0.2, x, u);
      },
      kStartTime, kStep);
  Eigen::VectorXd lower(M::kControlDim), upper(M::kControlDim);
  lower << 5.0, -3.0, -3.0, -1.5, -0.7, -0.7;
  upper << 95.0, 3.0, 3.0, 1.5, 0.7, 0.7;
  problem.solver.control_lower = lower;
  problem.solver.control_upper = upper;
  problem.warm_start.assign(cost->desired_controls().begin(),
                            cost->desired_controls().begin() + kHorizon);
  problem.x0 = cost->desired_states()[0];
  problem.x0.head<3>() += Eigen::Vector3d(-0.1, 0.05, 0.05);
  problem.x0.segment<2>(M::kJoint).setZero();
  problem.dynamics = std::move(model);
  problem.cost = std::move(cost);
  return problem;
}

DdpRun SolveWithDdp(const MpcPeerProblem& problem, bool stagewise_newton, int max_iterations,
                    double relative_tolerance) {
  controllers::DdpConfig config = problem.solver;
  config.max_iterations = max_iterations;
  config.relative_tolerance = relative_tolerance;
  config.use_second_order_dynamics = stagewise_newton;
  controllers::DdpSolver solver(problem.dynamics->StateDim(), problem.dynamics->ControlDim(),
                                problem.horizon, config);
  solver.SetControls(problem.warm_start);
  DdpRun run;
  run.result = solver.Solve(*problem.dynamics, *problem.cost, problem.x0);
  run.states = solver.states();
  run.controls = solver.controls();
  return run;
}

int DdpIterationsToReach(const MpcPeerProblem& problem, bool stagewise_newton, double target,
                         int max_iterations) {
  for (int budget = 0; budget <= max_iterations; ++budget) {
    const DdpRun run = SolveWithDdp(problem, stagewise_newton, budget);
    if (run.result.cost <= target) return budget;
    if (run.result.iterations < budget) return -1;  // converged or diverged above the target
  }
  return -1;
}

}  // namespace sortie::peer
