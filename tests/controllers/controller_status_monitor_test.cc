#include "controllers/controller_status_monitor.h"

#include <gtest/gtest.h>

#include <limits>

namespace sortie::controllers {
namespace {

constexpr double kDt = 0.02;

TEST(ControllerStatusMonitor, InactiveUntilActivated) {
  ControllerStatusMonitor monitor;
  EXPECT_EQ(monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, true, false),
            ControllerStatus::kInactive);
  monitor.Activate();
  EXPECT_EQ(monitor.status(), ControllerStatus::kActive);
}

TEST(ControllerStatusMonitor, AFailureTheControllerReportsIsCriticalAndLatches) {
  ControllerStatusMonitor monitor;
  monitor.ReportCritical(CriticalReason::kDiverging);  // nothing to report on while inactive
  EXPECT_EQ(monitor.status(), ControllerStatus::kInactive);
  monitor.Activate();
  monitor.ReportCritical(CriticalReason::kNone);  // an unnamed failure counts as diverging
  EXPECT_EQ(monitor.status(), ControllerStatus::kCritical);
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kDiverging);
  // Perfect tracking afterwards does not clear it; a new reference does.
  EXPECT_EQ(monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, true, false),
            ControllerStatus::kCritical);
  monitor.Activate();
  EXPECT_EQ(monitor.status(), ControllerStatus::kActive);
  monitor.ReportCritical(CriticalReason::kNonFiniteInput);
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kNonFiniteInput);
}

TEST(ControllerStatusMonitor, ConvergesOnlyAfterTheReferenceEndsAndTheSettleTime) {
  ControllerStatusMonitorConfig config;
  config.settle_time = 0.1;
  ControllerStatusMonitor monitor(config);
  monitor.Activate();
  QuadrotorState state;
  state.position = {0.03, 0.0, 0.0};  // within 5 cm
  EXPECT_EQ(monitor.Update(kDt, state, ReferencePoint{}, false, false), ControllerStatus::kActive);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(monitor.Update(kDt, state, ReferencePoint{}, true, false), ControllerStatus::kActive)
        << i;
  }
  EXPECT_EQ(monitor.Update(kDt, state, ReferencePoint{}, true, false),
            ControllerStatus::kConverged);
  state.velocity = {0.2, 0.0, 0.0};  // leaves the velocity tolerance
  EXPECT_EQ(monitor.Update(kDt, state, ReferencePoint{}, true, false), ControllerStatus::kActive);
}

TEST(ControllerStatusMonitor, YawOutsideToleranceIsNotConverged) {
  ControllerStatusMonitorConfig config;
  config.settle_time = 0.0;
  ControllerStatusMonitor monitor(config);
  monitor.Activate();
  QuadrotorState state;
  state.euler_angles.z() = 0.1;
  EXPECT_EQ(monitor.Update(kDt, state, ReferencePoint{}, true, false), ControllerStatus::kActive);
  EXPECT_NEAR(monitor.yaw_error(), 0.1, 1e-15);
}

TEST(ControllerStatusMonitor, DivergingForHalfASecondIsCriticalAndLatches) {
  ControllerStatusMonitor monitor;
  monitor.Activate();
  QuadrotorState far;
  far.position = {1.5, 0.0, 0.0};
  for (int i = 0; i < 24; ++i) {
    ASSERT_EQ(monitor.Update(kDt, far, ReferencePoint{}, false, false), ControllerStatus::kActive)
        << i;
  }
  EXPECT_EQ(monitor.Update(kDt, far, ReferencePoint{}, false, false), ControllerStatus::kCritical);
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kDiverging);
  EXPECT_EQ(monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, true, false),
            ControllerStatus::kCritical);
  monitor.Activate();
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kNone);
}

TEST(ControllerStatusMonitor, SaturatedContinuouslyTooLongIsCritical) {
  ControllerStatusMonitorConfig config;
  config.max_saturation_time = 0.1;
  ControllerStatusMonitor monitor(config);
  monitor.Activate();
  for (int i = 0; i < 4; ++i) monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, false, true);
  monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, false, false);  // resets the timer
  for (int i = 0; i < 4; ++i) monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, false, true);
  EXPECT_EQ(monitor.status(), ControllerStatus::kActive);
  monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, false, true);
  EXPECT_EQ(monitor.status(), ControllerStatus::kCritical);
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kSaturatedTooLong);
}

TEST(ControllerStatusMonitor, NonFiniteStateOrReferenceIsCriticalAtOnce) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ControllerStatusMonitor monitor;
  monitor.Activate();
  ReferencePoint reference;
  reference.velocity.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(monitor.Update(kDt, QuadrotorState{}, reference, false, false),
            ControllerStatus::kCritical);
  EXPECT_EQ(monitor.critical_reason(), CriticalReason::kNonFiniteInput);
  monitor.Activate();
  QuadrotorState state;
  state.euler_angles.x() = nan;
  EXPECT_EQ(monitor.Update(kDt, state, ReferencePoint{}, false, false),
            ControllerStatus::kCritical);
  monitor.Activate();
  EXPECT_EQ(
      monitor.Update(kDt, QuadrotorState{}, ReferencePoint{}, false, false, /*input_valid=*/false),
      ControllerStatus::kCritical);
  monitor.Deactivate();
  EXPECT_EQ(monitor.status(), ControllerStatus::kInactive);
}

}  // namespace
}  // namespace sortie::controllers
