// The acceleration controller (6.1)-(6.6) flying the closed-loop model (4.1) along references.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "controllers/acceleration_controller.h"
#include "controllers/closed_loop_quadrotor_model.h"
#include "controllers/controller_status_monitor.h"
#include "controllers/poke_reference.h"
#include "controllers/polynomial_reference.h"
#include "controllers/waypoint_sequence.h"

namespace sortie::controllers {
namespace {

constexpr double kControlPeriod = 0.01;  // s, 100 Hz

struct FlightResult {
  double rms_position_error = 0.0;
  double max_position_error = 0.0;
  double converged_time = -1.0;
  ControllerStatus final_status = ControllerStatus::kInactive;
  QuadrotorState final_state;
};

FlightResult Fly(ClosedLoopQuadrotorModel& model, AccelerationController& controller,
                 const ReferenceTrajectory& reference, double extra_time) {
  ControllerStatusMonitor monitor;
  monitor.Activate();
  FlightResult result;
  double squared_error_sum = 0.0;
  int samples = 0;
  const double end = reference.Duration() + extra_time;
  for (double t = 0.0; t < end; t += kControlPeriod) {
    const QuadrotorState state = model.state();
    const ReferencePoint point = reference.Evaluate(t);
    const AccelerationControllerOutput out = controller.Compute(state, point);
    const ControllerStatus status = monitor.Update(
        kControlPeriod, state, point, reference.Finished(t), out.saturation.any(), out.input_valid);
    if (status == ControllerStatus::kConverged && result.converged_time < 0.0) {
      result.converged_time = t;
    }
    const double error = (point.position - state.position).norm();
    squared_error_sum += error * error;
    ++samples;
    result.max_position_error = std::max(result.max_position_error, error);
    model.Step(out.command, kControlPeriod);
  }
  result.rms_position_error = std::sqrt(squared_error_sum / samples);
  result.final_status = monitor.status();
  result.final_state = model.state();
  return result;
}

TEST(ClosedLoopTracking, TwoMetrePolynomialMoveTracksBelowTwoCentimetresRmsAndConverges) {
  ClosedLoopQuadrotorModel model;
  QuadrotorState start;
  start.position = {0.0, 0.0, 1.0};
  model.Reset(start);
  AccelerationController controller;
  ASSERT_TRUE(controller.set_thrust_gain(model.config().thrust_gain));
  const Eigen::Vector3d goal(2.0 / std::sqrt(2.0), 2.0 / std::sqrt(2.0), 1.0);
  const PolynomialReference reference =
      PolynomialReference::RestToRest(start.position, 0.0, goal, 0.5);
  const FlightResult result = Fly(model, controller, reference, 2.0);
  EXPECT_LT(result.rms_position_error, 0.02);
  EXPECT_EQ(result.final_status, ControllerStatus::kConverged);
  EXPECT_GT(result.converged_time, reference.Duration());
  EXPECT_LT(result.converged_time, reference.Duration() + 1.0);
  EXPECT_LT((result.final_state.position - goal).norm(), 0.01);
  EXPECT_LT(result.final_state.velocity.norm(), 0.02);
  EXPECT_NEAR(result.final_state.yaw(), 0.5, 0.01);
}

TEST(ClosedLoopTracking, WrongThrustGainLeavesASteadyAltitudeErrorWithoutTheEstimator) {
  // Documents why (6.7)-(6.9) exist: with k_t 10 % high the PD loop sits below the reference,
  // where K_p,z e_z = 0.1 g makes up for the missing thrust.
  ClosedLoopQuadrotorModel model;
  QuadrotorState start;
  start.position = {0.0, 0.0, 1.0};
  model.Reset(start);
  AccelerationController controller;
  ASSERT_TRUE(controller.set_thrust_gain(1.1 * model.config().thrust_gain));
  const PolynomialReference reference =
      PolynomialReference::RestToRest(start.position, 0.0, start.position, 0.0);
  const FlightResult result = Fly(model, controller, reference, 5.0);
  const double expected_offset = -kGravity * (1.1 - 1.0) / controller.config().position_gain_z;
  EXPECT_NEAR(result.final_state.position.z() - 1.0, expected_offset, 1e-3);
}

// The attitude loop of (4.1) lags by about k_d / k_p; asking for the reference acceleration that
// much ahead (jerk feed-forward) removes most of the tracking error that lag causes.
AccelerationControllerConfig WithJerkFeedForward(const ClosedLoopQuadrotorModel& model) {
  AccelerationControllerConfig config;
  config.jerk_feedforward_time =
      model.config().attitude_damping.x() / model.config().attitude_stiffness.x();
  config.thrust_gain = model.config().thrust_gain;
  return config;
}

TEST(ClosedLoopTracking, JerkFeedForwardCutsThePolynomialTrackingErrorToMillimetres) {
  ClosedLoopQuadrotorModel model;
  QuadrotorState start;
  start.position = {0.0, 0.0, 1.0};
  model.Reset(start);
  AccelerationController controller(WithJerkFeedForward(model));
  const PolynomialReference reference = PolynomialReference::RestToRest(
      start.position, 0.0, Eigen::Vector3d(std::sqrt(2.0), std::sqrt(2.0), 1.0), 0.5);
  const FlightResult result = Fly(model, controller, reference, 2.0);
  EXPECT_LT(result.rms_position_error, 0.003);
  EXPECT_LT(result.max_position_error, 0.005);
}

TEST(ClosedLoopTracking, PokingReferenceIsTrackedWithinAFewMillimetres) {
  ClosedLoopQuadrotorModel model;
  QuadrotorState start;
  start.position = {1.0, 0.0, 1.2};
  model.Reset(start);
  AccelerationController controller(WithJerkFeedForward(model));
  const PokeReference poke(start.position, Eigen::Vector3d::UnitX(), 0.0,
                           PokeReferenceConfig{0.05, 2.0, 3});
  const FlightResult result = Fly(model, controller, poke, 1.0);
  // The largest error follows the step in acceleration (0 to A ω²) at the start of the poke.
  EXPECT_LT(result.rms_position_error, 0.008);
  EXPECT_LT(result.max_position_error, 0.02);
}

TEST(ClosedLoopTracking, WaypointSequenceEndsConvergedAtTheLastWaypoint) {
  ClosedLoopQuadrotorModel model;
  QuadrotorState start;
  start.position = {0.0, 0.0, 1.0};
  model.Reset(start);
  AccelerationController controller;
  ASSERT_TRUE(controller.set_thrust_gain(model.config().thrust_gain));
  const WaypointSequence sequence(start.position, 0.0,
                                  {{Eigen::Vector3d(1.0, 0.0, 1.5), 0.5, 0.5},
                                   {Eigen::Vector3d(1.0, 1.0, 1.5), 1.0, 0.0},
                                   {Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, 0.0}});
  const FlightResult result = Fly(model, controller, sequence, 1.5);
  EXPECT_LT(result.rms_position_error, 0.02);
  EXPECT_EQ(result.final_status, ControllerStatus::kConverged);
  EXPECT_LT((result.final_state.position - start.position).norm(), 0.01);
}

TEST(ClosedLoopTracking, WindGustAboveTheDivergenceBoundMakesTheStatusCritical) {
  ClosedLoopQuadrotorModel model;
  model.Reset(QuadrotorState{});
  model.set_external_acceleration({8.0, 0.0, 0.0});  // beyond the tilt limit's authority
  AccelerationController controller;
  ASSERT_TRUE(controller.set_thrust_gain(model.config().thrust_gain));
  ControllerStatusMonitor monitor;
  monitor.Activate();
  const PolynomialReference reference =
      PolynomialReference::RestToRest(Eigen::Vector3d::Zero(), 0.0, Eigen::Vector3d::Zero(), 0.0);
  for (double t = 0.0; t < 10.0 && monitor.status() != ControllerStatus::kCritical;
       t += kControlPeriod) {
    const QuadrotorState state = model.state();
    const ReferencePoint point = reference.Evaluate(t);
    const AccelerationControllerOutput out = controller.Compute(state, point);
    monitor.Update(kControlPeriod, state, point, reference.Finished(t), out.saturation.any());
    model.Step(out.command, kControlPeriod);
  }
  EXPECT_EQ(monitor.status(), ControllerStatus::kCritical);
  EXPECT_NE(monitor.critical_reason(), CriticalReason::kNone);
}

TEST(ClosedLoopTracking, NanInTheStateGivesCriticalStatusAndAFiniteHoverCommand) {
  AccelerationController controller;
  ControllerStatusMonitor monitor;
  monitor.Activate();
  QuadrotorState state;
  state.velocity.x() = std::numeric_limits<double>::quiet_NaN();
  const ReferencePoint point;
  const AccelerationControllerOutput out = controller.Compute(state, point);
  EXPECT_EQ(
      monitor.Update(kControlPeriod, state, point, false, out.saturation.any(), out.input_valid),
      ControllerStatus::kCritical);
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kNonFiniteInput);
  EXPECT_TRUE(AllFinite(out.command));
}

}  // namespace
}  // namespace sortie::controllers
