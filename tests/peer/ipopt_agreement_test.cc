// Cross-check of the DDP MPC against an independent solver (issue 10): Ipopt on the direct
// multiple-shooting transcription of the same problem (tests/peer/ipopt_multiple_shooting.h) must
// find the optimum DDP converges to, with the dynamics satisfied. Ipopt's exact-Hessian path
// exercises the models' Linearize and SecondOrderTerms and the cost's derivatives independently of
// the DDP backward pass.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "controllers/ddp_solver.h"
#include "controllers/mpc_aerial_manipulator_model.h"
#include "controllers/mpc_quadrotor_model.h"
#include "controllers/mpc_tracking_cost.h"
#include "tests/peer/ipopt_multiple_shooting.h"
#include "tests/peer/mpc_peer_problems.h"

namespace sortie::peer {
namespace {

using controllers::DdpStatus;

double RelativeDifference(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

// Every control inside the box, to Ipopt's bound relaxation (1e-8 relative).
::testing::AssertionResult WithinBox(const std::vector<Eigen::VectorXd>& controls,
                                     const controllers::DdpConfig& config) {
  for (size_t k = 0; k < controls.size(); ++k) {
    const Eigen::VectorXd& u = controls[k];
    if ((u - config.control_upper).maxCoeff() > 1e-6 ||
        (config.control_lower - u).maxCoeff() > 1e-6) {
      return ::testing::AssertionFailure()
             << "u_" << k << " = " << u.transpose() << " leaves the box";
    }
  }
  return ::testing::AssertionSuccess();
}

// Converged DDP (Stagewise Newton) and converged Ipopt (exact Hessian) on the same problem: the
// same cost within 1%, Ipopt's trajectory dynamically feasible and inside the box.
void ExpectAgreement(const MpcPeerProblem& problem) {
  const DdpRun ddp = SolveWithDdp(problem, /*stagewise_newton=*/true, 300, 1e-12);
  ASSERT_EQ(ddp.result.status, DdpStatus::kConverged) << ToString(ddp.result.status);

  const IpoptMultipleShootingResult ipopt =
      SolveMultipleShooting(*problem.dynamics, *problem.cost, problem.solver.control_lower,
                            problem.solver.control_upper, problem.x0, problem.warm_start);
  ASSERT_TRUE(ipopt.succeeded) << "Ipopt status " << ipopt.ipopt_status;
  EXPECT_TRUE(ipopt.exact_hessian);
  EXPECT_EQ(ipopt.dropped_derivative, 0.0) << "a derivative fell outside the probed sparsity";
  EXPECT_LE(ipopt.dynamics_violation, 1e-6);
  EXPECT_LE(ipopt.constraint_violation, 1e-6);
  EXPECT_TRUE(WithinBox(ipopt.controls, problem.solver));
  EXPECT_LE(RelativeDifference(ipopt.cost, ddp.result.cost), 0.01)
      << "Ipopt J = " << ipopt.cost << ", DDP J = " << ddp.result.cost;
}

TEST(IpoptAgreementTest, QuadrotorOptimumMatchesConvergedDdpAndSatisfiesTheDynamics) {
  ExpectAgreement(MakeQuadrotorProblem());
}

// With the joint-rate clamp (5.7) out of reach the manipulator's NLP is smooth. (At the default
// 0.7 rad/s the clamp is active at the optimum and Ipopt cycles without converging; see
// tests/bench/controllers_ipopt_bench.cc.)
TEST(IpoptAgreementTest, AerialManipulatorWithoutRateClampMatchesConvergedDdp) {
  controllers::MpcAerialManipulatorParameters parameters;
  parameters.joint_rate_max.setConstant(100.0);
  ExpectAgreement(MakeAerialManipulatorProblem(parameters));
}

// The first `horizon` stages of `problem`, from controls displaced by 0.3 so that the rollout is
// a generic point (tilted, turning) rather than the reference.
struct ShortProblem {
  std::unique_ptr<controllers::MpcTrackingCost> cost;
  std::vector<Eigen::VectorXd> controls;
};
ShortProblem Shorten(const MpcPeerProblem& problem, int horizon,
                     const std::vector<int>& angle_indices) {
  ShortProblem short_problem;
  short_problem.cost = std::make_unique<controllers::MpcTrackingCost>(
      problem.dynamics->StateDim(), problem.dynamics->ControlDim(), horizon,
      problem.cost->weights(), angle_indices);
  for (int k = 0; k < horizon; ++k) {
    short_problem.cost->SetStageReference(k, problem.cost->desired_states()[k],
                                          problem.cost->desired_controls()[k]);
    short_problem.controls.push_back(problem.warm_start[k].array() + 0.3);
  }
  short_problem.cost->SetTerminalReference(problem.cost->desired_states()[horizon]);
  return short_problem;
}

// Ipopt's own finite-difference checker on the transcription: the Jacobian blocks from
// Linearize and the constraint Hessians from SecondOrderTerms (with the multiplier sign of
// x_{k+1} - f = 0) match forward differences of Step. Five stages keep the check fast.
TEST(IpoptAgreementTest, TranscriptionDerivativesPassIpoptsDerivativeChecker) {
  for (const bool manipulator : {false, true}) {
    SCOPED_TRACE(manipulator ? "aerial manipulator" : "quadrotor");
    const MpcPeerProblem problem =
        manipulator ? MakeAerialManipulatorProblem() : MakeQuadrotorProblem();
    const int yaw = controllers::MpcQuadrotorModel::kEuler + 2;
    const int commanded_yaw = controllers::MpcQuadrotorModel::kEulerCommand + 2;
    const ShortProblem short_problem = Shorten(problem, 5, {yaw, commanded_yaw});
    const std::vector<std::string> flagged =
        CheckDerivatives(*problem.dynamics, *short_problem.cost, problem.solver.control_lower,
                         problem.solver.control_upper, problem.x0, short_problem.controls);
    EXPECT_TRUE(flagged.empty()) << flagged.size() << " entries, first: " << flagged.front();
  }
}

// x' = A x + B u: a 3-D double integrator (p, v) driven by acceleration, h = 0.1 s. Linear, so
// the curvature is zero; `has_curvature` false makes Ipopt fall back to quasi-Newton.
class DoubleIntegrator : public controllers::DdpDynamics {
 public:
  explicit DoubleIntegrator(bool has_curvature) : has_curvature_(has_curvature) {
    constexpr double h = 0.1;
    a_.setIdentity(6, 6);
    a_.topRightCorner<3, 3>() = h * Eigen::Matrix3d::Identity();
    b_.setZero(6, 3);
    b_.topRows<3>() = 0.5 * h * h * Eigen::Matrix3d::Identity();
    b_.bottomRows<3>() = h * Eigen::Matrix3d::Identity();
  }
  int StateDim() const override { return 6; }
  int ControlDim() const override { return 3; }
  void Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
            Eigen::VectorXd* next) const override {
    *next = a_ * x + b_ * u;
  }
  void Linearize(const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*u*/, Eigen::MatrixXd* a,
                 Eigen::MatrixXd* b) const override {
    *a = a_;
    *b = b_;
  }
  bool SecondOrderTerms(const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*u*/,
                        const Eigen::VectorXd& /*lambda*/, Eigen::MatrixXd* fxx,
                        Eigen::MatrixXd* fux, Eigen::MatrixXd* fuu) const override {
    fxx->setZero();
    fux->setZero();
    fuu->setZero();
    return has_curvature_;
  }

 private:
  bool has_curvature_;
  Eigen::MatrixXd a_, b_;
};

// Unconstrained LQR from rest at the origin to p = (1, -2, 0.5): DDP solves it exactly in its
// first iteration; Ipopt with the exact (here constant) Hessian and with its quasi-Newton
// approximation must reach the same cost.
TEST(IpoptAgreementTest, LinearQuadraticProblemMatchesDdpWithExactAndQuasiNewtonHessians) {
  constexpr int kHorizon = 40;
  controllers::MpcTrackingWeights weights;
  weights.state = (Eigen::VectorXd(6) << 1.0, 1.0, 1.0, 0.1, 0.1, 0.1).finished();
  weights.control = Eigen::VectorXd::Constant(3, 0.1);
  weights.terminal = 10.0 * weights.state;
  controllers::MpcTrackingCost cost(6, 3, kHorizon, weights);
  Eigen::VectorXd target = Eigen::VectorXd::Zero(6);
  target.head<3>() = Eigen::Vector3d(1.0, -2.0, 0.5);
  for (int k = 0; k < kHorizon; ++k) cost.SetStageReference(k, target, Eigen::VectorXd::Zero(3));
  cost.SetTerminalReference(target);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  const std::vector<Eigen::VectorXd> warm_start(kHorizon, Eigen::VectorXd::Zero(3));

  for (const bool has_curvature : {true, false}) {
    SCOPED_TRACE(has_curvature ? "exact Hessian" : "quasi-Newton");
    const DoubleIntegrator dynamics(has_curvature);
    controllers::DdpConfig config;
    config.max_iterations = 50;
    config.relative_tolerance = 1e-12;
    controllers::DdpSolver ddp(6, 3, kHorizon, config);
    ddp.SetControls(warm_start);
    const controllers::DdpResult ddp_result = ddp.Solve(dynamics, cost, x0);
    ASSERT_EQ(ddp_result.status, DdpStatus::kConverged);

    const IpoptMultipleShootingResult ipopt =
        SolveMultipleShooting(dynamics, cost, {}, {}, x0, warm_start);
    ASSERT_TRUE(ipopt.succeeded) << "Ipopt status " << ipopt.ipopt_status;
    EXPECT_EQ(ipopt.exact_hessian, has_curvature);
    EXPECT_LE(ipopt.dynamics_violation, 1e-6);
    EXPECT_LE(RelativeDifference(ipopt.cost, ddp_result.cost), 1e-6)
        << "Ipopt J = " << ipopt.cost << ", DDP J = " << ddp_result.cost;
    // The optimum is unique (strictly convex): the controls agree as well.
    double control_difference = 0.0;
    for (int k = 0; k < kHorizon; ++k) {
      control_difference = std::max(control_difference,
                                    (ipopt.controls[k] - ddp.controls()[k]).cwiseAbs().maxCoeff());
    }
    EXPECT_LE(control_difference, 1e-3);
  }
}

}  // namespace
}  // namespace sortie::peer
