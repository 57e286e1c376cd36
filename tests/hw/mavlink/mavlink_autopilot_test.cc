// The driver against the vehicle endpoint over real loopback UDP sockets, both on one manual
// clock that the test advances: each step moves time by 10 ms, lets the in-test autopilot fly,
// and polls both sides. Every wait is bounded by a number of steps (simulated seconds), never by
// a sleep. The clock is atomic so that the driver's setpoint sender thread may read it too; the
// sender's tests wait (bounded) for its counters to move, never for wall time to pass.
#include "hw/mavlink/mavlink_autopilot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <thread>

#include "hw/mavlink/marker_targets.h"
#include "hw/mavlink/vehicle_endpoint.h"

namespace sortie::hw::mavlink {
namespace {

// A kinematic flight controller: take-off and landing at 1 m/s, position goals at 1 m/s,
// velocity goals integrated, RPYT recorded (and held in place). Enough to see what arrives.
class KinematicAutopilot final : public Autopilot {
 public:
  AutopilotState State() const override { return state_; }
  DriverStatus Status() const override { return {DriverHealth::kOk, state_.time_s, ""}; }
  CommandResult EnableComputerControl() override {
    state_.computer_control = true;
    return CommandResult::kAccepted;
  }
  CommandResult DisableComputerControl() override {
    state_.computer_control = false;
    if (Airborne()) state_.mode = FlightMode::kHovering;
    return CommandResult::kAccepted;
  }
  CommandResult Takeoff() override {
    if (!state_.computer_control) return CommandResult::kRejectedNoComputerControl;
    if (state_.mode != FlightMode::kLanded) return CommandResult::kRejectedWrongMode;
    state_.mode = FlightMode::kTakingOff;
    goal_ = state_.vehicle.position + Eigen::Vector3d(0, 0, 1.0);
    ++takeoffs;
    return CommandResult::kAccepted;
  }
  CommandResult Land() override {
    if (!state_.computer_control) return CommandResult::kRejectedNoComputerControl;
    if (!Airborne()) return CommandResult::kRejectedWrongMode;
    state_.mode = FlightMode::kLanding;
    return CommandResult::kAccepted;
  }
  CommandResult Hover() override {
    if (!state_.computer_control) return CommandResult::kRejectedNoComputerControl;
    if (!Airborne()) return CommandResult::kRejectedWrongMode;
    state_.mode = FlightMode::kHovering;
    goal_ = state_.vehicle.position;
    ++hovers;
    return CommandResult::kAccepted;
  }
  CommandResult CommandRpyt(const controllers::RpytCommand& command) override {
    if (!state_.computer_control) return CommandResult::kRejectedNoComputerControl;
    if (!Airborne()) return CommandResult::kRejectedWrongMode;
    state_.mode = FlightMode::kRpyt;
    last_rpyt = command;
    ++rpyt_commands;
    return CommandResult::kAccepted;
  }
  CommandResult CommandPositionYaw(const PositionYawGoal& goal) override {
    if (!state_.computer_control) return CommandResult::kRejectedNoComputerControl;
    if (!Airborne()) return CommandResult::kRejectedWrongMode;
    state_.mode = FlightMode::kPositionGoal;
    goal_ = goal.position;
    state_.vehicle.euler_angles.z() = goal.yaw;
    return CommandResult::kAccepted;
  }
  CommandResult CommandVelocityYawRate(const VelocityYawRateGoal& goal) override {
    if (!state_.computer_control) return CommandResult::kRejectedNoComputerControl;
    if (!Airborne()) return CommandResult::kRejectedWrongMode;
    state_.mode = FlightMode::kVelocityGoal;
    velocity_ = goal.velocity;
    return CommandResult::kAccepted;
  }

  void Advance(double dt) {
    state_.time_s += dt;
    Eigen::Vector3d& p = state_.vehicle.position;
    auto approach = [&](const Eigen::Vector3d& target) {
      const Eigen::Vector3d d = target - p;
      p += d.norm() <= dt ? d : d.normalized() * dt;
      return d.norm() <= dt;
    };
    switch (state_.mode) {
      case FlightMode::kTakingOff:
        if (approach(goal_)) state_.mode = FlightMode::kHovering;
        break;
      case FlightMode::kLanding:
        if (approach(Eigen::Vector3d(p.x(), p.y(), 0.0))) state_.mode = FlightMode::kLanded;
        break;
      case FlightMode::kPositionGoal:
      case FlightMode::kHovering:
        approach(goal_);
        break;
      case FlightMode::kVelocityGoal:
        p += velocity_ * dt;
        break;
      default:
        break;
    }
    state_.vehicle.velocity.setZero();
  }
  void Place(const Eigen::Vector3d& position, const Eigen::Vector3d& euler) {
    state_.vehicle.position = position;
    state_.vehicle.euler_angles = euler;
  }
  void set_battery(double percent) { state_.battery_percent = percent; }
  void set_body_acceleration(const Eigen::Vector3d& a) { state_.body_acceleration = a; }

  int takeoffs = 0;
  int hovers = 0;
  int rpyt_commands = 0;
  controllers::RpytCommand last_rpyt;

 private:
  bool Airborne() const { return state_.mode != FlightMode::kLanded; }
  AutopilotState state_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
};

// ManualClock's semantics, readable from any thread.
class AtomicManualClock final : public Clock {
 public:
  double Now() const override { return now_s_.load(); }
  void Advance(double seconds) {
    if (seconds > 0.0) now_s_.store(now_s_.load() + seconds);
  }

 private:
  std::atomic<double> now_s_{0.0};
};

std::unique_ptr<Transport> Open(const std::string& endpoint) {
  std::string error;
  const auto address = ParseEndpoint(endpoint, &error);
  EXPECT_TRUE(address.has_value()) << error;
  auto transport = OpenTransport(*address, &error);
  EXPECT_NE(transport, nullptr) << error;
  return transport;
}

class MavlinkLoopbackTest : public ::testing::Test {
 protected:
  static constexpr double kStep = 0.01;

  void SetUp() override { Connect({}, {}); }

  void Connect(std::optional<SecretKey> driver_key, std::optional<SecretKey> vehicle_key,
               Dialect dialect = Dialect::kPx4, bool vehicle_ready = true) {
    driver_.reset();
    vehicle_.reset();
    LinkConfig driver_link;
    driver_link.signing_key = driver_key;
    // sortie listens (as on PX4 SITL's offboard port); the vehicle sends to it.
    MavlinkAutopilotConfig driver_config;
    driver_config.dialect = dialect;
    driver_ = std::make_unique<MavlinkAutopilot>(Open("mavlink:udp://127.0.0.1:0"), clock_,
                                                 driver_config, driver_link);
    const std::uint16_t port = driver_->link().transport().LocalPort();
    ASSERT_NE(port, 0);
    VehicleEndpointConfig vehicle_config;
    vehicle_config.dialect = dialect;
    vehicle_config.start_ready = vehicle_ready;
    LinkConfig vehicle_link = VehicleEndpoint::DefaultLinkConfig();
    vehicle_link.signing_key = vehicle_key;
    vehicle_ = std::make_unique<VehicleEndpoint>(Open("udpout://127.0.0.1:" + std::to_string(port)),
                                                 clock_, autopilot_, vehicle_config, vehicle_link);
  }

  void Step() {
    clock_.Advance(kStep);
    autopilot_.Advance(kStep);
    vehicle_->Poll();
    driver_->Poll();
  }
  // Steps until `done` holds, at most `seconds` of simulated time.
  bool RunUntil(const std::function<bool()>& done, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kStep); ++i) {
      Step();
      if (done()) return true;
    }
    return false;
  }
  void RunFor(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kStep); ++i) Step();
  }
  bool HasRecord(LinkRecord::Kind kind, bool refusal, const std::string& text) const {
    return std::any_of(
        driver_->records().begin(), driver_->records().end(), [&](const LinkRecord& r) {
          return r.kind == kind && r.refusal == refusal && r.text.find(text) != std::string::npos;
        });
  }
  std::string AllRecords() const {
    std::string text;
    for (const LinkRecord& r : driver_->records()) {
      text += std::string(ToString(r.kind)) + (r.refusal ? " REFUSAL " : " ") + r.text + "\n";
    }
    return text;
  }
  // The driver's owner silent (no Poll): only the vehicle runs, `seconds` of simulated time.
  void VehicleOnlyFor(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kStep + 0.5); ++i) {
      clock_.Advance(kStep);
      autopilot_.Advance(kStep);
      vehicle_->Poll();
    }
  }
  // Polls the vehicle until `done`, at most 5 s of wall time (the sender thread runs on its own).
  bool WaitPollingVehicle(const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      vehicle_->Poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // polling, not an assertion
    }
    return done();
  }
  // One setpoint period and a little (60 ms) of the owner's silence, then waits for the sender's
  // setpoint of that period to reach the vehicle.
  bool SilentPeriodStreamedBySender() {
    const std::uint64_t sent = driver_->stream_statistics().sent_by_sender;
    const std::uint64_t received = vehicle_->setpoints_received();
    VehicleOnlyFor(0.06);
    return WaitPollingVehicle([&] {
      return driver_->stream_statistics().sent_by_sender > sent &&
             vehicle_->setpoints_received() > received;
    });
  }
  void GrantControl() {
    ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
    ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
    ASSERT_TRUE(RunUntil([&] { return driver_->State().computer_control; }, 3.0)) << AllRecords();
  }
  void TakeOff() {
    GrantControl();
    ASSERT_EQ(driver_->Takeoff(), CommandResult::kAccepted);
    // Climbed: hovering, or already holding the streamed setpoint as a position goal.
    ASSERT_TRUE(RunUntil(
        [&] {
          const FlightMode mode = autopilot_.State().mode;
          return mode == FlightMode::kHovering || mode == FlightMode::kPositionGoal;
        },
        3.0))
        << AllRecords();
    ASSERT_TRUE(RunUntil([&] { return driver_->State().mode == FlightMode::kHovering; }, 1.0))
        << ToString(driver_->State().mode);
  }

  AtomicManualClock clock_;
  KinematicAutopilot autopilot_;
  std::unique_ptr<MavlinkAutopilot> driver_;
  std::unique_ptr<VehicleEndpoint> vehicle_;
};

TEST_F(MavlinkLoopbackTest, NoHeartbeatIsNotRespondingAndCommandsAreRejected) {
  EXPECT_EQ(driver_->Status().health, DriverHealth::kNotResponding);
  EXPECT_EQ(driver_->EnableComputerControl(), CommandResult::kRejectedNotResponding);
  EXPECT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  EXPECT_TRUE(driver_->HeartbeatSeen());
  EXPECT_EQ(driver_->vehicle_system_id(), 1);
}

TEST_F(MavlinkLoopbackTest, TelemetryArrivesInSortieFrames) {
  autopilot_.Place({1.0, 2.0, 0.5}, {0.05, -0.1, 0.7});
  autopilot_.set_battery(63.0);
  autopilot_.set_body_acceleration({0.2, -0.1, 0.3});
  ASSERT_TRUE(RunUntil([&] { return driver_->battery().time_s >= 0.0 && driver_->Latest(); }, 2.0));
  RunFor(0.1);
  const AutopilotState state = driver_->State();
  EXPECT_NEAR(state.vehicle.position.x(), 1.0, 1e-6);
  EXPECT_NEAR(state.vehicle.position.y(), 2.0, 1e-6);
  EXPECT_NEAR(state.vehicle.position.z(), 0.5, 1e-6);
  EXPECT_NEAR(state.vehicle.roll(), 0.05, 1e-6);
  EXPECT_NEAR(state.vehicle.pitch(), -0.1, 1e-6);
  EXPECT_NEAR(state.vehicle.yaw(), 0.7, 1e-6);
  EXPECT_NEAR(state.body_acceleration.x(), 0.2, 1e-5);
  EXPECT_NEAR(state.body_acceleration.y(), -0.1, 1e-5);
  EXPECT_NEAR(state.body_acceleration.z(), 0.3, 1e-5);
  EXPECT_DOUBLE_EQ(state.battery_percent, 63.0);
  EXPECT_EQ(state.mode, FlightMode::kLanded);
  EXPECT_FALSE(state.computer_control);
  const auto pose = driver_->Latest();
  ASSERT_TRUE(pose.has_value());
  EXPECT_GT(pose->sequence, 1u);
  EXPECT_NEAR(pose->pose.translation().y(), 2.0, 1e-6);
}

TEST_F(MavlinkLoopbackTest, ControlNeedsASetpointStreamThenArmingThenOffboard) {
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  // While arming is requested the stream has run for stream_before_mode_s at 20 Hz.
  ASSERT_TRUE(RunUntil([&] { return vehicle_->armed(); }, 2.0));
  EXPECT_GE(vehicle_->setpoints_received(), 10u);
  EXPECT_FALSE(driver_->State().computer_control);
  ASSERT_TRUE(RunUntil([&] { return driver_->State().computer_control; }, 3.0)) << AllRecords();
  EXPECT_EQ(vehicle_->mode(), VehicleMode::kOffboard);
  EXPECT_EQ(driver_->control_state(), ControlState::kGranted);
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kCommandAck, false,
                        "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_ACCEPTED"));
  EXPECT_TRUE(
      HasRecord(LinkRecord::Kind::kCommandAck, false, "MAV_CMD_DO_SET_MODE: MAV_RESULT_ACCEPTED"));
  // The stream keeps ≥ 10 Hz in offboard.
  const std::uint64_t before = vehicle_->setpoints_received();
  RunFor(1.0);
  EXPECT_GE(vehicle_->setpoints_received() - before, 10u);
}

// The vehicle's start-up (PX4's MAV_STATE_BOOT): its heartbeat says it is starting and it answers
// commands MAV_RESULT_TEMPORARILY_REJECTED; the driver retries the arming (the command protocol's
// retransmission, with backoff) and is granted control once the vehicle is ready, within the
// stated command_ack_timeout_s.
TEST_F(MavlinkLoopbackTest, AStartingVehicleIsNotReadyAndArmingIsRetriedUntilItIs) {
  Connect({}, {}, Dialect::kPx4, /*vehicle_ready=*/false);
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  EXPECT_FALSE(driver_->VehicleReady());
  EXPECT_EQ(driver_->vehicle_system_status(), kStateBoot);
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil(
      [&] {
        return HasRecord(LinkRecord::Kind::kCommandAck, false,
                         "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_TEMPORARILY_REJECTED");
      },
      2.0))
      << AllRecords();
  RunFor(1.5);  // still starting: retried, not refused
  EXPECT_EQ(driver_->control_state(), ControlState::kArming) << AllRecords();
  EXPECT_FALSE(vehicle_->armed());
  vehicle_->SetReady();
  ASSERT_TRUE(RunUntil([&] { return driver_->VehicleReady(); }, 1.5));
  ASSERT_TRUE(RunUntil([&] { return driver_->State().computer_control; }, 3.0)) << AllRecords();
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kCommandAck, false,
                        "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_ACCEPTED"));
  EXPECT_FALSE(HasRecord(LinkRecord::Kind::kControl, true, "arming refused")) << AllRecords();
}

// A vehicle that never finishes starting: the arming is sent at 0, 0.3, 0.9, 2.1, 3.3 and 4.5 s
// (the wait doubling from command_retry_s to command_retry_max_s) and refused at the stated
// bound, command_ack_timeout_s = 5 s after the first transmission (simulated time).
TEST_F(MavlinkLoopbackTest, ACommandIsRetriedWithBackoffAndRefusedAtItsStatedTimeout) {
  Connect({}, {}, Dialect::kPx4, /*vehicle_ready=*/false);
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return driver_->control_state() == ControlState::kArming; }, 2.0));
  const double first_sent = clock_.Now();
  ASSERT_TRUE(RunUntil([&] { return driver_->control_state() == ControlState::kRefused; }, 8.0))
      << AllRecords();
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kControl, true,
                        "arming refused: MAV_CMD_COMPONENT_ARM_DISARM: still "
                        "MAV_RESULT_TEMPORARILY_REJECTED within 5 s (6 attempts)"))
      << AllRecords();
  EXPECT_NEAR(clock_.Now() - first_sent, 5.0, 2 * kStep);
  int rejections = 0;
  for (const LinkRecord& r : driver_->records()) {
    rejections += r.text.find("MAV_RESULT_TEMPORARILY_REJECTED") != std::string::npos &&
                  r.kind == LinkRecord::Kind::kCommandAck;
  }
  EXPECT_EQ(rejections, 6) << AllRecords();
  EXPECT_FALSE(vehicle_->armed());
}

// The setpoint stream on its own schedule: with the sender running, the owner's loop may stop
// polling (a slow servo-bus transaction) and the vehicle still receives setpoints every period and
// stays in OFFBOARD. Past stream_keepalive_s of silence the sender stops too (a hung computer), and
// the vehicle's own offboard failsafe holds. Without the sender the same silence makes it hold
// after its offboard timeout.
TEST_F(MavlinkLoopbackTest, TheSetpointSenderKeepsTheStreamWhileTheOwnersLoopIsSilent) {
  GrantControl();
  ASSERT_EQ(vehicle_->mode(), VehicleMode::kOffboard);
  driver_->StartSetpointSender();
  ASSERT_TRUE(driver_->setpoint_sender_running());
  // Only the vehicle runs now; each period the test waits, bounded, for the sender's setpoint.
  const std::uint64_t by_poll = driver_->stream_statistics().sent_by_poll;
  for (int period = 0; period < 25; ++period) {  // 1.5 s of silence, three offboard timeouts
    ASSERT_TRUE(SilentPeriodStreamedBySender()) << "period " << period;
    ASSERT_EQ(vehicle_->mode(), VehicleMode::kOffboard) << "period " << period;
  }
  EXPECT_EQ(driver_->stream_statistics().sent_by_poll, by_poll);  // the owner sent none of them
  // Silent past stream_keepalive_s (2 s): the sender lets the stream lapse, the vehicle holds.
  VehicleOnlyFor(0.6);
  const std::uint64_t wakeups = driver_->stream_statistics().stale_wakeups;
  ASSERT_TRUE(
      WaitPollingVehicle([&] { return driver_->stream_statistics().stale_wakeups > wakeups; }));
  const std::uint64_t last = driver_->stream_statistics().sent_by_sender;
  VehicleOnlyFor(0.6);
  ASSERT_TRUE(
      WaitPollingVehicle([&] { return driver_->stream_statistics().stale_wakeups > wakeups + 1; }));
  EXPECT_EQ(driver_->stream_statistics().sent_by_sender, last);
  EXPECT_EQ(vehicle_->mode(), VehicleMode::kHold);

  // Without the sender: control again (the vehicle's hold was an override to the driver), then
  // the same silence loses offboard within the vehicle's timeout.
  driver_->StopSetpointSender();
  EXPECT_FALSE(driver_->setpoint_sender_running());
  RunFor(0.5);
  GrantControl();
  ASSERT_EQ(vehicle_->mode(), VehicleMode::kOffboard);
  VehicleOnlyFor(0.6);
  EXPECT_EQ(vehicle_->mode(), VehicleMode::kHold);
}

// An RPYT command repeated by the sender is not repeated forever: past command_timeout_s without a
// refresh the sender sends a position hold (where the vehicle was when it was last published), as
// Poll's own fallback does.
TEST_F(MavlinkLoopbackTest, TheSenderTurnsAStaleRpytCommandIntoAHold) {
  TakeOff();
  driver_->StartSetpointSender();
  controllers::RpytCommand rpyt;
  rpyt.roll = 0.1;
  rpyt.thrust = 50.0;
  ASSERT_EQ(driver_->CommandRpyt(rpyt), CommandResult::kAccepted);
  RunFor(0.1);
  ASSERT_EQ(autopilot_.State().mode, FlightMode::kRpyt);
  const std::uint64_t holds = driver_->stream_statistics().fallback_holds;
  // The owner's loop silent for 0.6 s (> command_timeout_s = 0.5 s); the sender streams.
  for (int period = 0; period < 10; ++period) {
    ASSERT_TRUE(SilentPeriodStreamedBySender()) << "period " << period;
  }
  EXPECT_GT(driver_->stream_statistics().fallback_holds, holds);
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kPositionGoal);
  EXPECT_EQ(vehicle_->mode(), VehicleMode::kOffboard);
}

TEST_F(MavlinkLoopbackTest, TakesOffAndFliesAPositionGoalGivenInSortieFrames) {
  TakeOff();
  EXPECT_NEAR(autopilot_.State().vehicle.position.z(), 1.0, 1e-6);
  ASSERT_EQ(driver_->CommandPositionYaw({{1.0, 2.0, 1.5}, 0.4}), CommandResult::kAccepted);
  EXPECT_EQ(driver_->State().mode, FlightMode::kPositionGoal);
  ASSERT_TRUE(RunUntil(
      [&] {
        return (autopilot_.State().vehicle.position - Eigen::Vector3d(1, 2, 1.5)).norm() < 1e-3;
      },
      5.0));
  EXPECT_NEAR(autopilot_.State().vehicle.yaw(), 0.4, 1e-6);
  RunFor(0.1);
  EXPECT_NEAR(driver_->State().vehicle.position.y(), 2.0, 1e-3);
  EXPECT_NEAR(driver_->State().vehicle.yaw(), 0.4, 1e-6);
}

// A mission's take-off action asks for control and takes off in the same tick: the take-off is
// accepted during the hand-over and flown once the vehicle grants OFFBOARD.
TEST_F(MavlinkLoopbackTest, TakeoffAskedDuringTheHandOverIsFlownOnceControlIsGranted) {
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_EQ(driver_->Takeoff(), CommandResult::kAccepted);
  EXPECT_FALSE(driver_->State().computer_control);
  EXPECT_EQ(driver_->State().mode, FlightMode::kTakingOff);
  ASSERT_TRUE(RunUntil([&] { return driver_->State().computer_control; }, 3.0)) << AllRecords();
  ASSERT_TRUE(RunUntil([&] { return autopilot_.State().vehicle.position.z() > 0.99; }, 5.0))
      << AllRecords();
}

TEST_F(MavlinkLoopbackTest, ArduPilotTakeoffAskedDuringTheHandOverSendsNavTakeoffAfterGuided) {
  Connect({}, {}, Dialect::kArduPilot);
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_EQ(driver_->Takeoff(), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return autopilot_.takeoffs == 1; }, 5.0)) << AllRecords();
  EXPECT_EQ(driver_->vehicle_mode(), VehicleMode::kOffboard);  // GUIDED before NAV_TAKEOFF
}

TEST_F(MavlinkLoopbackTest, RpytArrivesAsAttitudeTargetWithTheDocumentedThrustMapping) {
  TakeOff();
  controllers::RpytCommand command;
  command.roll = 0.1;
  command.pitch = -0.05;
  command.yaw_rate = 0.2;
  command.thrust = 55.0;
  ASSERT_EQ(driver_->CommandRpyt(command), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return autopilot_.rpyt_commands > 0; }, 0.5));
  EXPECT_NEAR(autopilot_.last_rpyt.roll, 0.1, 1e-6);
  EXPECT_NEAR(autopilot_.last_rpyt.pitch, -0.05, 1e-6);
  EXPECT_NEAR(autopilot_.last_rpyt.yaw_rate, 0.2, 1e-6);
  EXPECT_NEAR(autopilot_.last_rpyt.thrust, 55.0, 1e-4);  // 0.55 on the wire, back to 55
  EXPECT_EQ(driver_->State().mode, FlightMode::kRpyt);
  EXPECT_EQ(driver_->CommandRpyt({0.0, 2.0, 0.0, 50.0}), CommandResult::kRejectedInvalid);
  // Not refreshed: the driver falls back to holding its position.
  RunFor(0.7);
  EXPECT_EQ(driver_->State().mode, FlightMode::kHovering);
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kFailsafe, false, "holding position"));
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kPositionGoal);  // the hold setpoint
}

TEST_F(MavlinkLoopbackTest, LinkLossIsCriticalWithinTheTimeoutAndTheVehicleHolds) {
  TakeOff();
  ASSERT_EQ(driver_->CommandVelocityYawRate({{0.2, 0.0, 0.0}, 0.0}), CommandResult::kAccepted);
  RunFor(0.2);
  vehicle_->misbehaviour().drop_link = true;
  const double cut = clock_.Now();
  ASSERT_TRUE(
      RunUntil([&] { return driver_->Status().health == DriverHealth::kNotResponding; }, 3.0));
  // Heartbeats are 1 s apart and the timeout is 1.5 s: detected within 2.5 s of the cut.
  EXPECT_LE(clock_.Now() - cut, 2.5 + 1e-9);
  EXPECT_STREQ(std::string(driver_->Status().reason).c_str(), "vehicle heartbeat lost");
  EXPECT_EQ(driver_->CommandVelocityYawRate({{0.2, 0.0, 0.0}, 0.0}),
            CommandResult::kRejectedNotResponding);
  EXPECT_FALSE(driver_->State().computer_control);
  EXPECT_EQ(driver_->control_state(), ControlState::kLinkLost);
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kLink, true, "heartbeat lost"));
  // The vehicle side: no setpoints through the cut radio, so offboard is lost and it holds.
  EXPECT_EQ(vehicle_->mode(), VehicleMode::kHold);
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kHovering);
  const Eigen::Vector3d held = autopilot_.State().vehicle.position;
  RunFor(1.0);
  EXPECT_LT((autopilot_.State().vehicle.position - held).norm(), 1e-9);
  // The link returns: the driver sees the vehicle again, in hold, without control.
  vehicle_->misbehaviour().drop_link = false;
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().usable(); }, 2.0));
  EXPECT_EQ(driver_->vehicle_mode(), VehicleMode::kHold);
  EXPECT_FALSE(driver_->State().computer_control);
}

TEST_F(MavlinkLoopbackTest, RefusedArmingIsRecordedWithItsReasonAndNothingFlies) {
  vehicle_->misbehaviour().refuse_arming = true;
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return driver_->control_state() == ControlState::kRefused; }, 3.0));
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kControl, true,
                        "arming refused: MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_DENIED"))
      << AllRecords();
  EXPECT_TRUE(
      HasRecord(LinkRecord::Kind::kStatusText, true, "Arming denied: preflight checks failed"));
  EXPECT_FALSE(driver_->State().computer_control);
  EXPECT_EQ(driver_->Takeoff(), CommandResult::kRejectedNoComputerControl);
  const std::uint64_t setpoints = vehicle_->setpoints_received();
  RunFor(1.0);
  EXPECT_EQ(vehicle_->setpoints_received(), setpoints);  // the stream stopped
  EXPECT_FALSE(vehicle_->armed());
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kLanded);
}

TEST_F(MavlinkLoopbackTest, RefusedModeIsRecordedAndTheVehicleIsDisarmedAgain) {
  vehicle_->misbehaviour().refuse_mode = true;
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  ASSERT_EQ(driver_->EnableComputerControl(), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return driver_->control_state() == ControlState::kRefused; }, 3.0));
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kControl, true,
                        "offboard mode refused: MAV_CMD_DO_SET_MODE: MAV_RESULT_DENIED"))
      << AllRecords();
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kCommandAck, true, "Offboard denied (simulated)"));
  ASSERT_TRUE(RunUntil([&] { return !vehicle_->armed(); }, 2.0));
  ASSERT_TRUE(RunUntil([&] { return !driver_->armed(); }, 2.0));
  EXPECT_FALSE(driver_->State().computer_control);
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kLanded);
}

TEST_F(MavlinkLoopbackTest, PilotModeChangeIsAnOverrideSignalledOnceAndTheVehicleHovers) {
  TakeOff();
  ASSERT_EQ(driver_->CommandVelocityYawRate({{0.0, 0.3, 0.0}, 0.0}), CommandResult::kAccepted);
  RunFor(0.3);
  EXPECT_FALSE(driver_->TakeOverride());
  vehicle_->SimulatePilotModeChange();
  ASSERT_TRUE(RunUntil([&] { return driver_->override_count() > 0; }, 2.0));
  EXPECT_TRUE(driver_->TakeOverride());
  EXPECT_FALSE(driver_->TakeOverride());  // once per override
  EXPECT_EQ(driver_->control_state(), ControlState::kOverridden);
  EXPECT_TRUE(HasRecord(LinkRecord::Kind::kOverride, false, "switched to manual"));
  EXPECT_FALSE(driver_->State().computer_control);
  EXPECT_EQ(driver_->CommandVelocityYawRate({{0.0, 0.3, 0.0}, 0.0}),
            CommandResult::kRejectedNoComputerControl);
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kHovering);
  EXPECT_FALSE(autopilot_.State().computer_control);
  const std::uint64_t setpoints = vehicle_->setpoints_received();
  RunFor(0.5);
  EXPECT_EQ(vehicle_->setpoints_received(), setpoints);  // sortie stopped commanding
}

TEST_F(MavlinkLoopbackTest, LandingEndsOnTheGroundDisarmedWithoutAnOverride) {
  TakeOff();
  ASSERT_EQ(driver_->Land(), CommandResult::kAccepted);
  ASSERT_TRUE(RunUntil([&] { return driver_->control_state() == ControlState::kIdle; }, 5.0))
      << AllRecords();
  EXPECT_EQ(autopilot_.State().mode, FlightMode::kLanded);
  EXPECT_EQ(driver_->override_count(), 0u);
  ASSERT_TRUE(RunUntil([&] { return !driver_->armed(); }, 2.0));
  EXPECT_EQ(driver_->State().mode, FlightMode::kLanded);
}

TEST_F(MavlinkLoopbackTest, SignedLinkWorksAndAWrongKeyHearsNothing) {
  SecretKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(0xA0 + i);
  Connect(key, key);
  GrantControl();
  EXPECT_GT(driver_->link().statistics().parser.frames, 0u);

  SecretKey other = key;
  other[5] ^= 0x5A;
  Connect(other, key);
  RunFor(2.0);
  EXPECT_EQ(driver_->Status().health, DriverHealth::kNotResponding);
  EXPECT_GT(driver_->link().statistics().parser.signature_errors, 0u);
}

TEST_F(MavlinkLoopbackTest, ArduPilotDialectUsesGuidedAndTakesOffWithNavTakeoff) {
  Connect({}, {}, Dialect::kArduPilot);
  TakeOff();
  EXPECT_EQ(driver_->vehicle_mode(), VehicleMode::kOffboard);  // GUIDED
  EXPECT_TRUE(
      HasRecord(LinkRecord::Kind::kCommandAck, false, "MAV_CMD_NAV_TAKEOFF: MAV_RESULT_ACCEPTED"))
      << AllRecords();
  EXPECT_EQ(autopilot_.takeoffs, 1);
  EXPECT_NEAR(autopilot_.State().vehicle.position.z(), 1.0, 1e-6);
}

// The camera path: the vehicle's LANDING_TARGET frames reach the driver's handler and a
// LandingTargetTracker over the real socket; a cut link stops them and the tracker turns blind.
TEST_F(MavlinkLoopbackTest, LandingTargetsReachTheTrackerAndStopWithTheLink) {
  LandingTargetTracker tracker({});
  driver_->set_landing_target_handler(
      [&](const LandingTarget& target, double now) { tracker.OnLandingTarget(target, now); });
  ASSERT_TRUE(RunUntil([&] { return driver_->Status().ok(); }, 2.0));
  Eigen::Isometry3d in_camera = Eigen::Isometry3d::Identity();
  in_camera.translation() = Eigen::Vector3d(0.05, -0.02, 0.7);
  for (int frame = 0; frame < 10; ++frame) {
    vehicle_->SendLandingTarget(
        *LandingTargetFromMarker(4, in_camera, Eigen::Isometry3d::Identity(), 0.05, clock_.Now()));
    RunFor(0.03);
  }
  tracker.SetTime(clock_.Now());
  EXPECT_EQ(tracker.messages(), 10u);
  const TrackerOutput output = tracker.Output();  // Find points into it
  const TrackedMarker* marker = output.Find(4);
  ASSERT_NE(marker, nullptr);
  EXPECT_LT((marker->pose_in_camera.translation() - in_camera.translation()).norm(), 1e-6);
  EXPECT_TRUE(tracker.Output().healthy);

  vehicle_->misbehaviour().drop_link = true;
  for (int frame = 0; frame < 30; ++frame) {
    vehicle_->SendLandingTarget(EmptyFrameLandingTarget(clock_.Now()));
    RunFor(0.03);
  }
  tracker.SetTime(clock_.Now());
  EXPECT_EQ(tracker.messages(), 10u);
  EXPECT_FALSE(tracker.Output().healthy);
  EXPECT_EQ(tracker.Status().health, DriverHealth::kNotResponding);
}

TEST(MavlinkEndpointTest, MalformedEndpointsSayWhatWasExpected) {
  std::string error;
  EXPECT_FALSE(ParseEndpoint("mavlink:tcp://1.2.3.4:5", &error));
  EXPECT_NE(error.find("unknown scheme"), std::string::npos);
  EXPECT_FALSE(ParseEndpoint("udp://0.0.0.0", &error));
  EXPECT_NE(error.find("missing ':PORT'"), std::string::npos);
  EXPECT_FALSE(ParseEndpoint("udp://0.0.0.0:99999", &error));
  EXPECT_FALSE(ParseEndpoint("udp://localhostx:14540", &error));
  EXPECT_NE(error.find("not an IP address"), std::string::npos);
  EXPECT_FALSE(ParseEndpoint("serial:///dev/ttyACM0:fast", &error));
  const auto serial = ParseEndpoint("mavlink:serial:///dev/ttyACM0:921600", &error);
  ASSERT_TRUE(serial.has_value());
  EXPECT_EQ(serial->device, "/dev/ttyACM0");
  EXPECT_EQ(serial->baud, 921600u);
  const auto udp = ParseEndpoint("mavlink:udp://0.0.0.0:14540", &error);
  ASSERT_TRUE(udp.has_value());
  EXPECT_EQ(udp->port, 14540);
  EXPECT_EQ(udp->kind, EndpointAddress::Kind::kUdpListen);
  EXPECT_EQ(OpenTransport(*ParseEndpoint("serial:///dev/nonexistent-sortie:57600", &error), &error),
            nullptr);
  EXPECT_NE(error.find("/dev/nonexistent-sortie"), std::string::npos);
}

}  // namespace
}  // namespace sortie::hw::mavlink
