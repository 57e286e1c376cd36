#include "controllers/thrust_gain_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <random>

#include "controllers/acceleration_controller.h"
#include "controllers/closed_loop_quadrotor_model.h"
#include "controllers/types.h"

namespace sortie::controllers {
namespace {

constexpr double kDt = 0.01;  // s, 100 Hz IMU and control

// Flies the closed-loop model at a hover point with the controller using the estimator's gain,
// feeding the estimator IMU samples with Gaussian noise. `true_gain(t)` sets the plant's k_t.
class HoverFlight {
 public:
  HoverFlight(ThrustGainEstimatorConfig config, double noise_std, unsigned seed)
      : estimator_(config), noise_(0.0, noise_std), rng_(seed) {
    QuadrotorState start;
    start.position = {0.0, 0.0, 1.5};
    model_.Reset(start);
    reference_.position = start.position;
  }

  template <typename GainOfTime>
  void Fly(double duration, GainOfTime true_gain) {
    for (double end = time_ + duration; time_ < end - 1e-9; time_ += kDt) {
      model_.set_thrust_gain(true_gain(time_));
      controller_.set_thrust_gain(estimator_.thrust_gain());
      const RpytCommand command = controller_.Compute(model_.state(), reference_).command;
      model_.Step(command, kDt);
      const Eigen::Vector3d noise(noise_(rng_), noise_(rng_), noise_(rng_));
      estimator_.Update(kDt, command.thrust, model_.state().euler_angles,
                        model_.body_acceleration() + noise);
    }
  }

  ThrustGainEstimator& estimator() { return estimator_; }
  const ClosedLoopQuadrotorModel& model() const { return model_; }

 private:
  ClosedLoopQuadrotorModel model_;
  AccelerationController controller_;
  ThrustGainEstimator estimator_;
  ReferencePoint reference_;
  std::normal_distribution<double> noise_;
  std::mt19937 rng_;
  double time_ = 0.0;
};

TEST(ThrustGainEstimator, SingleSampleRecoversTheGainThrough68) {
  ThrustGainEstimatorConfig config;
  config.mixing_gain = 1.0;
  ThrustGainEstimator estimator(config);
  const Eigen::Vector3d euler(0.1, -0.2, 0.7);
  const double k_t = 0.21, u = 55.0;
  // (6.7): p̈ = k_t R e_3 u + g, a_b = Rᵀ p̈.
  const Eigen::Matrix3d r = RotationFromEuler(euler);
  const Eigen::Vector3d a_b =
      r.transpose() * (k_t * r * Eigen::Vector3d::UnitZ() * u + kGravityVector);
  ASSERT_TRUE(estimator.Update(kDt, u, euler, a_b));
  EXPECT_NEAR(estimator.thrust_gain(), k_t, 1e-12);
}

TEST(ThrustGainEstimator, ConvergesToTheTrueGainFromNoisyImuData) {
  ThrustGainEstimatorConfig config;
  config.initial_thrust_gain = 0.24;
  HoverFlight flight(config, 0.3, 42);
  flight.Fly(10.0, [](double) { return 0.19; });
  EXPECT_NEAR(flight.estimator().thrust_gain(), 0.19, 0.19 * 0.01);
  EXPECT_NEAR(flight.model().state().position.z(), 1.5, 0.01);
}

TEST(ThrustGainEstimator, FollowsTheStepOfAPickupWithinASecondWhenSignalled) {
  ThrustGainEstimatorConfig config;
  config.initial_thrust_gain = 0.2;
  HoverFlight flight(config, 0.3, 3);
  // A 150 g package on a 2.4 kg vehicle: k_t ∝ 1/m falls by 2.4 / 2.55.
  const double before = 0.2, after = 0.2 * 2.4 / 2.55;
  const auto gain = [&](double t) { return t < 5.0 ? before : after; };
  flight.Fly(5.0, gain);
  EXPECT_NEAR(flight.estimator().thrust_gain(), before, before * 0.01);
  flight.estimator().SignalPayloadChange();
  EXPECT_TRUE(flight.estimator().in_fast_mixing());
  flight.Fly(1.0, gain);
  EXPECT_FALSE(flight.estimator().in_fast_mixing());
  // The 6 % step is caught; what is left is the noise of the fast filter (σ ≈ 0.7 %).
  EXPECT_NEAR(flight.estimator().thrust_gain(), after, after * 0.02);
  flight.Fly(5.0, gain);
  EXPECT_NEAR(flight.estimator().thrust_gain(), after, after * 0.01);
}

TEST(ThrustGainEstimator, WithoutThePickupSignalTheSameStepIsFollowedSlowly) {
  // λ = 0.02 at 100 Hz: after 0.5 s, (1 − λ)^50 = 36 % of the step is still missing.
  HoverFlight flight(ThrustGainEstimatorConfig{}, 0.3, 3);
  const double after = 0.2 * 2.4 / 2.55;
  flight.Fly(5.0, [](double) { return 0.2; });
  flight.Fly(0.5, [&](double) { return after; });
  EXPECT_GT(flight.estimator().thrust_gain() - after, 0.2 * (0.2 - after));
}

TEST(ThrustGainEstimator, TracksABatterySagRamp) {
  // k_t falls 8 % over 30 s as the battery drains; the lag of (6.9) with λ = 0.02 at 100 Hz is
  // 1/(λ·100 Hz) = 0.5 s, so the estimate trails the ramp by about 0.5 s of slope.
  HoverFlight flight(ThrustGainEstimatorConfig{}, 0.3, 11);
  const double slope = -0.2 * 0.08 / 30.0;
  const auto gain = [&](double t) { return 0.2 + slope * t; };
  flight.Fly(30.0, gain);
  const double expected = gain(30.0) - slope * (1.0 / (0.02 * 100.0));
  EXPECT_NEAR(flight.estimator().thrust_gain(), expected, 0.2 * 0.01);
}

TEST(ThrustGainEstimator, CommandDelayBufferPairsEachSampleWithTheCommandThatCausedIt) {
  // The plant acts on the command sent 3 steps earlier while the thrust is swept: with the
  // matching delay the estimate is exact, without it it is off.
  const double k_t = 0.2;
  const auto run = [&](int delay_steps) {
    ThrustGainEstimatorConfig config;
    config.command_delay_steps = delay_steps;
    config.mixing_gain = 0.1;
    ThrustGainEstimator estimator(config);
    std::deque<double> in_flight(3, 50.0);
    for (int i = 0; i < 500; ++i) {
      const double command = 50.0 + 20.0 * std::sin(0.2 * i);
      in_flight.push_back(command);
      const double applied = in_flight.front();
      in_flight.pop_front();
      const Eigen::Vector3d a_b = Eigen::Vector3d::UnitZ() * k_t * applied + kGravityVector;
      estimator.Update(kDt, command, Eigen::Vector3d::Zero(), a_b);
    }
    return estimator.thrust_gain();
  };
  EXPECT_NEAR(run(3), k_t, 1e-9);
  EXPECT_GT(std::abs(run(0) - k_t), 1e-3);
}

TEST(ThrustGainEstimator, ClampsTheEstimateAndSkipsUnusableSamples) {
  ThrustGainEstimatorConfig config;
  config.mixing_gain = 1.0;
  config.max_thrust_gain = 0.3;
  ThrustGainEstimator estimator(config);
  EXPECT_TRUE(estimator.Update(kDt, 10.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 50.0)));
  EXPECT_DOUBLE_EQ(estimator.thrust_gain(), 0.3);
  EXPECT_FALSE(estimator.Update(kDt, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(estimator.Update(kDt, 50.0, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(estimator.Update(kDt, nan, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  EXPECT_DOUBLE_EQ(estimator.thrust_gain(), 0.3);
}

}  // namespace
}  // namespace sortie::controllers
