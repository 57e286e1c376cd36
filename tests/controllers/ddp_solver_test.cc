#include "controllers/ddp_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "controllers/mpc_quadrotor_model.h"
#include "controllers/mpc_tracking_cost.h"
#include "tests/controllers/finite_difference.h"

namespace sortie::controllers {
namespace {

using testing::MatricesNear;

// x' = A x + B u.
class LinearDynamics : public DdpDynamics {
 public:
  LinearDynamics(Eigen::MatrixXd a, Eigen::MatrixXd b) : a_(std::move(a)), b_(std::move(b)) {}
  int StateDim() const override { return static_cast<int>(a_.rows()); }
  int ControlDim() const override { return static_cast<int>(b_.cols()); }
  void Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
            Eigen::VectorXd* next) const override {
    *next = a_ * x + b_ * u;
  }
  void Linearize(const Eigen::VectorXd&, const Eigen::VectorXd&, Eigen::MatrixXd* a,
                 Eigen::MatrixXd* b) const override {
    *a = a_;
    *b = b_;
  }
  const Eigen::MatrixXd& a() const { return a_; }
  const Eigen::MatrixXd& b() const { return b_; }

 private:
  Eigen::MatrixXd a_, b_;
};

// 1/2 x'Qx + 1/2 u'Ru + u'Sx per stage, 1/2 x'Qf x at the end (full matrices, cross term).
class QuadraticCost : public DdpCost {
 public:
  QuadraticCost(Eigen::MatrixXd q, Eigen::MatrixXd r, Eigen::MatrixXd s, Eigen::MatrixXd qf)
      : q_(std::move(q)), r_(std::move(r)), s_(std::move(s)), qf_(std::move(qf)) {}
  double StageCost(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const override {
    return 0.5 * x.dot(q_ * x) + 0.5 * u.dot(r_ * u) + u.dot(s_ * x);
  }
  double TerminalCost(const Eigen::VectorXd& x) const override { return 0.5 * x.dot(qf_ * x); }
  void StageDerivatives(int, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                        Eigen::VectorXd* lx, Eigen::VectorXd* lu, Eigen::MatrixXd* lxx,
                        Eigen::MatrixXd* luu, Eigen::MatrixXd* lux) const override {
    *lx = q_ * x + s_.transpose() * u;
    *lu = r_ * u + s_ * x;
    *lxx = q_;
    *luu = r_;
    *lux = s_;
  }
  void TerminalDerivatives(const Eigen::VectorXd& x, Eigen::VectorXd* lx,
                           Eigen::MatrixXd* lxx) const override {
    *lx = qf_ * x;
    *lxx = qf_;
  }
  const Eigen::MatrixXd& q() const { return q_; }
  const Eigen::MatrixXd& r() const { return r_; }
  const Eigen::MatrixXd& s() const { return s_; }
  const Eigen::MatrixXd& qf() const { return qf_; }

 private:
  Eigen::MatrixXd q_, r_, s_, qf_;
};

// A lightly coupled, slightly unstable 4-state 2-input system (two double integrators, h = 0.1).
LinearDynamics MakeLinearSystem() {
  Eigen::MatrixXd a(4, 4);
  a << 1.0, 0.1, 0.02, 0.0,   //
      0.01, 1.01, 0.0, 0.03,  //
      0.0, 0.0, 1.0, 0.1,     //
      -0.02, 0.0, 0.01, 1.0;
  Eigen::MatrixXd b(4, 2);
  b << 0.005, 0.0,  //
      0.1, 0.01,    //
      0.0, 0.005,   //
      0.02, 0.1;
  return LinearDynamics(a, b);
}

QuadraticCost MakeQuadraticCost() {
  Eigen::MatrixXd q = Eigen::Vector4d(2.0, 0.5, 1.0, 0.3).asDiagonal();
  q(0, 2) = q(2, 0) = 0.2;
  Eigen::MatrixXd r(2, 2);
  r << 0.4, 0.05,  //
      0.05, 0.3;
  Eigen::MatrixXd s(2, 4);
  s << 0.01, 0.0, -0.02, 0.0,  //
      0.0, 0.03, 0.0, 0.01;
  Eigen::MatrixXd qf = 10.0 * Eigen::Matrix4d::Identity();
  return QuadraticCost(q, r, s, qf);
}

TEST(DdpSolverTest, LqrProblemIsSolvedInOneIterationToTheRiccatiSolution) {
  const LinearDynamics dynamics = MakeLinearSystem();
  const QuadraticCost cost = MakeQuadraticCost();
  constexpr int kHorizon = 40;
  DdpConfig config;
  config.max_iterations = 1;
  DdpSolver solver(4, 2, kHorizon, config);
  const Eigen::Vector4d x0(1.0, -0.5, 2.0, 0.3);
  solver.FillControls(Eigen::Vector2d(0.3, -0.2));  // any initial guess
  const DdpResult result = solver.Solve(dynamics, cost, x0);
  EXPECT_EQ(result.iterations, 1);

  // Discrete Riccati recursion with cross term: u_k = K_k x_k.
  const Eigen::MatrixXd& a = dynamics.a();
  const Eigen::MatrixXd& b = dynamics.b();
  std::vector<Eigen::MatrixXd> gains(kHorizon);
  Eigen::MatrixXd p = cost.qf();
  for (int k = kHorizon - 1; k >= 0; --k) {
    const Eigen::MatrixXd quu = cost.r() + b.transpose() * p * b;
    const Eigen::MatrixXd qux = cost.s() + b.transpose() * p * a;
    gains[k] = -quu.llt().solve(qux);
    p = cost.q() + a.transpose() * p * a + qux.transpose() * gains[k];
    p = 0.5 * (p + p.transpose()).eval();
  }
  Eigen::VectorXd x = x0;
  double optimal_cost = 0.0;
  for (int k = 0; k < kHorizon; ++k) {
    const Eigen::VectorXd u = gains[k] * x;
    EXPECT_TRUE(MatricesNear(solver.feedback_gains()[k], gains[k], 1e-8)) << "stage " << k;
    EXPECT_TRUE(MatricesNear(solver.controls()[k], u, 1e-8)) << "stage " << k;
    EXPECT_TRUE(MatricesNear(solver.states()[k], x, 1e-8)) << "stage " << k;
    optimal_cost += cost.StageCost(k, x, u);
    x = a * x + b * u;
  }
  EXPECT_TRUE(MatricesNear(solver.states()[kHorizon], x, 1e-8));
  optimal_cost += cost.TerminalCost(x);
  EXPECT_NEAR(result.cost, optimal_cost, 1e-8 * optimal_cost);
  EXPECT_NEAR(0.5 * x0.dot(p * x0), optimal_cost, 1e-8 * optimal_cost);
}

TEST(DdpSolverTest, LqrProblemReportsConvergedAfterTheSingleNeededIteration) {
  const LinearDynamics dynamics = MakeLinearSystem();
  const QuadraticCost cost = MakeQuadraticCost();
  DdpSolver solver(4, 2, 30);
  const DdpResult result = solver.Solve(dynamics, cost, Eigen::Vector4d(1.0, 0.0, -1.0, 0.5));
  EXPECT_EQ(result.status, DdpStatus::kConverged);
  EXPECT_EQ(result.iterations, 1);
  ASSERT_EQ(result.cost_history.size(), 2u);
  EXPECT_LT(result.cost_history[1], result.cost_history[0]);
}

// Cost of a control sequence by rollout, for finite-difference optimality checks.
double TrajectoryCost(const DdpDynamics& dynamics, const DdpCost& cost, const Eigen::VectorXd& x0,
                      const std::vector<Eigen::VectorXd>& controls) {
  Eigen::VectorXd x = x0, next = x0;
  double total = 0.0;
  for (int k = 0; k < static_cast<int>(controls.size()); ++k) {
    total += cost.StageCost(k, x, controls[k]);
    dynamics.Step(x, controls[k], &next);
    x = next;
  }
  return total + cost.TerminalCost(x);
}

TEST(DdpSolverTest, BoxLimitedSolutionSatisfiesTheProjectedOptimalityConditions) {
  const LinearDynamics dynamics = MakeLinearSystem();
  const QuadraticCost cost = MakeQuadraticCost();
  constexpr int kHorizon = 25;
  DdpConfig config;
  config.max_iterations = 50;
  config.control_lower = Eigen::Vector2d(-0.8, -0.5);
  config.control_upper = Eigen::Vector2d(0.8, 0.4);
  DdpSolver solver(4, 2, kHorizon, config);
  const Eigen::Vector4d x0(3.0, -1.0, 4.0, 1.0);
  const DdpResult result = solver.Solve(dynamics, cost, x0);
  EXPECT_EQ(result.status, DdpStatus::kConverged);

  // Unconstrained LQR saturates here, so the limits are active somewhere.
  int active = 0;
  std::vector<Eigen::VectorXd> controls = solver.controls();
  for (int k = 0; k < kHorizon; ++k) {
    for (int i = 0; i < 2; ++i) {
      const double u = controls[k](i);
      ASSERT_GE(u, config.control_lower(i));
      ASSERT_LE(u, config.control_upper(i));
      const double lower = config.control_lower(i), upper = config.control_upper(i);
      const double step = 1e-6;
      std::vector<Eigen::VectorXd> plus = controls, minus = controls;
      plus[k](i) += step;
      minus[k](i) -= step;
      const double gradient =
          (TrajectoryCost(dynamics, cost, x0, plus) - TrajectoryCost(dynamics, cost, x0, minus)) /
          (2.0 * step);
      if (u <= lower + 1e-9) {
        ++active;
        EXPECT_GE(gradient, -1e-5) << "stage " << k << " control " << i << " at lower bound";
      } else if (u >= upper - 1e-9) {
        ++active;
        EXPECT_LE(gradient, 1e-5) << "stage " << k << " control " << i << " at upper bound";
      } else {
        EXPECT_NEAR(gradient, 0.0, 1e-5) << "stage " << k << " control " << i;
      }
    }
  }
  EXPECT_GT(active, 0);
}

// A quadrotor displaced 2 m from a hover target: a nonlinear problem with a known minimum.
struct QuadrotorHoverProblem {
  MpcQuadrotorModel model{MpcQuadrotorParameters{}, 0.02};
  MpcTrackingCost cost;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(MpcQuadrotorModel::kStateDim);
  Eigen::VectorXd hover = Eigen::VectorXd::Zero(MpcQuadrotorModel::kControlDim);

  explicit QuadrotorHoverProblem(int horizon)
      : cost(MpcQuadrotorModel::kStateDim, MpcQuadrotorModel::kControlDim, horizon, Weights()) {
    Eigen::VectorXd state(MpcQuadrotorModel::kStateDim), control(MpcQuadrotorModel::kControlDim);
    ReferencePoint target;
    target.position = Eigen::Vector3d(2.0, -1.0, 1.5);
    target.yaw = 0.5;
    model.DesiredState(target, &state, &control);
    for (int k = 0; k < horizon; ++k) cost.SetStageReference(k, state, control);
    cost.SetTerminalReference(state);
    hover = control;
    x0.segment<3>(MpcQuadrotorModel::kPosition) = Eigen::Vector3d(0.0, 0.0, 1.0);
  }

  static MpcTrackingWeights Weights() {
    MpcTrackingWeights weights;
    weights.state = Eigen::VectorXd::Constant(MpcQuadrotorModel::kStateDim, 0.1);
    weights.state.head<3>().setConstant(10.0);
    weights.control = Eigen::Vector4d(0.01, 0.5, 0.5, 0.5);
    weights.terminal = 100.0 * weights.state;
    return weights;
  }
};

void ExpectMonotoneDecrease(const DdpResult& result) {
  ASSERT_GE(result.cost_history.size(), 3u);
  for (size_t i = 1; i < result.cost_history.size(); ++i) {
    EXPECT_LE(result.cost_history[i], result.cost_history[i - 1]) << "iteration " << i;
  }
  EXPECT_LT(result.cost_history.back(), 0.2 * result.cost_history.front());
}

TEST(DdpSolverTest, CostDecreasesMonotonicallyOnTheQuadrotorHoverProblem) {
  QuadrotorHoverProblem problem(60);
  DdpConfig config;
  config.max_iterations = 30;
  config.control_lower = Eigen::Vector4d(5.0, -3.0, -3.0, -1.5);
  config.control_upper = Eigen::Vector4d(95.0, 3.0, 3.0, 1.5);
  DdpSolver solver(15, 4, 60, config);
  solver.FillControls(problem.hover);
  const DdpResult result = solver.Solve(problem.model, problem.cost, problem.x0);
  EXPECT_NE(result.status, DdpStatus::kDiverged);
  ExpectMonotoneDecrease(result);
}

TEST(DdpSolverTest, StagewiseNewtonDecreasesMonotonicallyToTheSameMinimum) {
  QuadrotorHoverProblem problem(60);
  DdpConfig config;
  config.max_iterations = 30;
  DdpSolver ddp(15, 4, 60, config);
  config.use_second_order_dynamics = true;
  DdpSolver newton(15, 4, 60, config);
  ddp.FillControls(problem.hover);
  newton.FillControls(problem.hover);
  const DdpResult ddp_result = ddp.Solve(problem.model, problem.cost, problem.x0);
  const DdpResult newton_result = newton.Solve(problem.model, problem.cost, problem.x0);
  ExpectMonotoneDecrease(newton_result);
  EXPECT_EQ(newton_result.status, DdpStatus::kConverged);
  EXPECT_NEAR(newton_result.cost, ddp_result.cost, 1e-4 * ddp_result.cost);
}

TEST(DdpSolverTest, ShiftControlsMovesThePlanForwardAndFillsTheTail) {
  DdpSolver solver(1, 1, 4);
  std::vector<Eigen::VectorXd> controls;
  for (int k = 0; k < 4; ++k) controls.push_back(Eigen::VectorXd::Constant(1, k));
  solver.SetControls(controls);
  solver.ShiftControls(1, Eigen::VectorXd::Constant(1, 9.0));
  EXPECT_EQ(solver.controls()[0](0), 1.0);
  EXPECT_EQ(solver.controls()[2](0), 3.0);
  EXPECT_EQ(solver.controls()[3](0), 9.0);
  solver.ShiftControls(10, Eigen::VectorXd::Constant(1, 7.0));
  for (const Eigen::VectorXd& u : solver.controls()) EXPECT_EQ(u(0), 7.0);
}

TEST(DdpSolverTest, NonFiniteInitialStateIsInvalidInput) {
  const LinearDynamics dynamics = MakeLinearSystem();
  const QuadraticCost cost = MakeQuadraticCost();
  DdpSolver solver(4, 2, 10);
  Eigen::Vector4d x0(1.0, 0.0, 0.0, 0.0);
  x0(2) = std::numeric_limits<double>::quiet_NaN();
  const DdpResult result = solver.Solve(dynamics, cost, x0);
  EXPECT_EQ(result.status, DdpStatus::kInvalidInput);
  EXPECT_EQ(result.iterations, 0);
}

// x' = 10 x + u: the rollout explodes past the divergence bound.
TEST(DdpSolverTest, ExplodingRolloutIsReportedAsDiverged) {
  const LinearDynamics dynamics(Eigen::MatrixXd::Constant(1, 1, 10.0),
                                Eigen::MatrixXd::Constant(1, 1, 1.0));
  const QuadraticCost cost(Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1),
                           Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Identity(1, 1));
  DdpSolver solver(1, 1, 50);
  const DdpResult result = solver.Solve(dynamics, cost, Eigen::VectorXd::Ones(1));
  EXPECT_EQ(result.status, DdpStatus::kDiverged);
}

TEST(DdpSolverTest, IterationBudgetIsRespected) {
  QuadrotorHoverProblem problem(60);
  DdpConfig config;
  config.max_iterations = 2;
  DdpSolver solver(15, 4, 60, config);
  solver.FillControls(problem.hover);
  const DdpResult result = solver.Solve(problem.model, problem.cost, problem.x0);
  EXPECT_EQ(result.status, DdpStatus::kBudgetSpent);
  EXPECT_EQ(result.iterations, 2);
}

}  // namespace
}  // namespace sortie::controllers

namespace sortie::controllers {
namespace {

// Regression (issue 17): the constructor assigned `Eigen::LLT(m)`, whose status member is left
// uninitialised, so constructing (and copying) a solver loaded an indeterminate enum: undefined
// behaviour that made every `--controller mpc` trial abort under the ASan/UBSan build of
// scripts/sanitize.sh (GCC -O2: "load of value ... not a valid value for type
// 'ComputationInfo'"). A fresh stack is often zero, which hides it; DirtyStack() fills the stack
// the constructor then uses with a pattern that is no valid ComputationInfo, so that under that
// build this test fails on the old constructor. In every build, the copies must solve alike.
[[gnu::noinline]] void DirtyStack() {
  volatile unsigned char junk[64 * 1024];
  for (std::size_t i = 0; i < sizeof(junk); ++i) junk[i] = 0xab;
}

[[gnu::noinline]] DdpSolver MakeBoxLimitedSolver(const DdpConfig& config) {
  return DdpSolver(4, 2, 20, config);
}

TEST(DdpSolverTest, FreshSolverIsFullyInitialisedSoThatItsCopiesSolveAlike) {
  const LinearDynamics dynamics = MakeLinearSystem();
  const QuadraticCost cost = MakeQuadraticCost();
  DdpConfig config;
  config.max_iterations = 30;
  config.control_lower = Eigen::Vector2d(-0.8, -0.5);
  config.control_upper = Eigen::Vector2d(0.8, 0.4);
  DirtyStack();
  const DdpSolver fresh = MakeBoxLimitedSolver(config);
  DdpSolver copy = fresh;
  DirtyStack();
  DdpSolver assigned = MakeBoxLimitedSolver(config);
  assigned = fresh;
  const Eigen::Vector4d x0(3.0, -1.0, 4.0, 1.0);
  const DdpResult from_copy = copy.Solve(dynamics, cost, x0);
  const DdpResult from_assigned = assigned.Solve(dynamics, cost, x0);
  EXPECT_EQ(from_copy.status, DdpStatus::kConverged);
  EXPECT_EQ(from_copy.cost, from_assigned.cost);
  EXPECT_EQ(from_copy.iterations, from_assigned.iterations);
  for (const Eigen::VectorXd& u : copy.controls()) {
    EXPECT_TRUE((u.array() >= config.control_lower.array() - 1e-12).all());
    EXPECT_TRUE((u.array() <= config.control_upper.array() + 1e-12).all());
  }
}

}  // namespace
}  // namespace sortie::controllers
