// `sortie run --hardware` flying against `sortie vehicle`, both as real processes over real UDP on
// 127.0.0.1, on the wall clock (issue 18). Most tests fly the short tests/app/hardware/data/
// hop.mission (take off, one position goal, hover, land: about 20 s of flight); one flies the
// pick-and-place mission in a one-package world with the camera over MAVLink (about 70 s).
//
// Wall time is the behaviour under test here. Every wait is bounded and waits on a condition (a
// process exiting, a line in its output); the vehicle runs with --duration so that it ends even
// if the test fails, and every process started is ended before the test returns.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/trials/trial_database.h"
#include "hw/mavlink/transport.h"
#include "tests/app/hardware/loopback_support.h"
#include "tests/console/ws_test_client.h"

namespace sortie::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kSortie = std::string(SORTIE_BINARY_DIR) + "/sortie";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A child process with its output in files; ended (SIGINT, then SIGKILL) when destroyed.
class Process {
 public:
  Process(std::vector<std::string> args, const fs::path& out, const fs::path& err)
      : out_(out), err_(err) {
    args.insert(args.begin(), kSortie);
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, kSortie.c_str(), &actions, nullptr, argv.data(), nullptr) != 0) pid_ = 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Process() {
    if (pid_ == 0 || exit_code_) return;
    kill(pid_, SIGINT);
    if (!WaitExit(std::chrono::seconds(70))) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  bool started() const { return pid_ != 0; }
  void Signal(int signal) const { kill(pid_, signal); }
  // Waits at most `limit` for the process to exit; its exit code (128 + signal if killed).
  std::optional<int> WaitExit(Clock::duration limit) {
    const auto deadline = Clock::now() + limit;
    while (!exit_code_) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      } else if (Clock::now() >= deadline) {
        return std::nullopt;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // polling, not an assertion
      }
    }
    return exit_code_;
  }
  // Waits at most `limit` for `text` in the standard output; false if it never came (or the
  // process exited without it).
  bool WaitOutput(const std::string& text, Clock::duration limit) {
    const auto deadline = Clock::now() + limit;
    while (Clock::now() < deadline) {
      if (out().find(text) != std::string::npos) return true;
      int status = 0;
      if (!exit_code_ && waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (exit_code_) return out().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  std::string out() const { return ReadFile(out_); }
  std::string err() const { return ReadFile(err_); }

 private:
  fs::path out_, err_;
  pid_t pid_ = 0;
  std::optional<int> exit_code_;
};

class HardwareRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kSortie)) GTEST_SKIP() << "the sortie executable is not built";
    dir_ = fs::temp_directory_path() /
           ("sortie_hwrun_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A port the OS says is free; the vehicle is told to send there.
    std::string error;
    port_ = testing::FreeUdpPort(*hw::mavlink::ParseEndpoint("udp://127.0.0.1:0", &error), &error);
    ASSERT_NE(port_, 0) << error;
    std::ofstream(dir_ / "robot.toml")
        << "[autopilot]\ndriver = \"mavlink:udp://127.0.0.1:" << port_
        << "\"\nconnect_timeout_s = 30\noverride_event = \"ManualOverride\"\n"
           "[geofence]\nmin = [-3.0, -3.0, 0.0]\nmax = [3.0, 3.0, 2.5]\n";
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }

  // One flight's set-up, the part every test repeats: the world the vehicle serves, the mission
  // the run flies, the devices robot.toml adds, and each process's own options. The defaults fly
  // the hop in the warehouse with the autopilot alone.
  struct Flight {
    std::string mission = "tests/app/hardware/data/hop.mission";  // under the source tree
    std::string world{};  // under the source tree; "" the warehouse (the run reads the mission's)
    bool servo_bus = false;  // [arm] and [gripper] on the pty the vehicle serves (--servo-bus)
    bool camera = false;     // [camera] source = "mavlink": the vehicle's LANDING_TARGET frames
    std::string max_time_s = "90";
    std::string vehicle_duration_s = "120";
    std::vector<std::string> vehicle_args{};
    std::vector<std::string> run_args{};
  };
  struct Started {
    std::unique_ptr<Process> vehicle;
    std::unique_ptr<Process> run;
  };
  static std::string Source(const std::string& path) {
    return std::string(SORTIE_SOURCE_DIR) + "/" + path;
  }
  fs::path ServoLink() const { return dir_ / "servo"; }

  // The vehicle, then the run. The run is started at once: `sortie run` waits (bounded by
  // connect_timeout_s) for the vehicle's heartbeat to say it is ready; only a servo bus is waited
  // for here, since the run opens its pty before it flies.
  Started Fly(const Flight& flight) {
    Started started;
    started.vehicle = StartVehicle(flight);
    if (flight.servo_bus) {
      EXPECT_TRUE(started.vehicle->WaitOutput("servo bus on /dev/", std::chrono::seconds(30)))
          << started.vehicle->out() << started.vehicle->err();
    }
    started.run = StartRun(flight);
    EXPECT_TRUE(started.vehicle->started() && started.run->started());
    return started;
  }
  std::unique_ptr<Process> StartVehicle(const Flight& flight) {
    std::vector<std::string> args = {
        "vehicle",
        "--world",
        Source(flight.world.empty() ? "missions/worlds/warehouse.toml" : flight.world),
        "--endpoint",
        testing::VehicleEndpointTo(port_),
        "--duration",
        flight.vehicle_duration_s};
    if (flight.servo_bus || flight.camera) {
      std::ofstream robot(dir_ / "robot.toml", std::ios::app);
      if (flight.servo_bus) {
        robot << "[arm]\nport = \"" << ServoLink().string()
              << "\"\nbaud_rate = 1000000\nresponse_timeout_ms = 200\n[gripper]\n";
      }
      if (flight.camera) robot << "[camera]\nsource = \"mavlink\"\n";
    }
    if (flight.servo_bus) {
      for (const std::string& arg : {std::string("--servo-bus"), ServoLink().string(),
                                     std::string("--arm-config"), (dir_ / "robot.toml").string()}) {
        args.push_back(arg);
      }
    }
    args.insert(args.end(), flight.vehicle_args.begin(), flight.vehicle_args.end());
    return std::make_unique<Process>(args, dir_ / "vehicle.out", dir_ / "vehicle.err");
  }
  std::unique_ptr<Process> StartRun(const Flight& flight) {
    std::vector<std::string> args = {"run", Source(flight.mission)};
    if (!flight.world.empty()) {
      args.push_back("--world");
      args.push_back(Source(flight.world));
    }
    for (const std::string& arg :
         {std::string("--hardware"), (dir_ / "robot.toml").string(), std::string("--db"),
          (dir_ / "trials.db").string(), std::string("--max-time"), flight.max_time_s}) {
      args.push_back(arg);
    }
    args.insert(args.end(), flight.run_args.begin(), flight.run_args.end());
    return std::make_unique<Process>(args, dir_ / "run.out", dir_ / "run.err");
  }
  StoredTrial ReadTrial() const {
    const TrialDatabase database(dir_ / "trials.db");
    const auto trial = database.ReadTrial(1, 0);
    EXPECT_TRUE(trial.has_value());
    return trial.value_or(StoredTrial{});
  }
  std::optional<HardwareTrialMark> ReadMark() const {
    const TrialDatabase database(dir_ / "trials.db");
    return database.ReadHardwareTrial(1, 0);
  }
  static bool HasRecord(const TrialResult& result, dsl::TraceRecord::Kind kind,
                        const std::string& text) {
    return FindRecord(result, kind, text) != nullptr;
  }
  // The first record of `kind` whose "FROM --EVENT--> TO DETAIL" holds `text`, at or after
  // `after` (an index into the trace); nullptr if none.
  static const dsl::TraceRecord* FindRecord(const TrialResult& result, dsl::TraceRecord::Kind kind,
                                            const std::string& text, std::size_t after = 0) {
    for (std::size_t i = after; i < result.trace.size(); ++i) {
      const dsl::TraceRecord& r = result.trace[i];
      if (r.kind != kind) continue;
      const std::string line = r.from + " --" + r.event + "--> " + r.to + " " + r.detail;
      if (line.find(text) != std::string::npos) return &r;
    }
    return nullptr;
  }
  // The run's own "on the ground and disarmed" note (not its "not on the ground and disarmed ...").
  static bool ConfirmedLanded(const TrialResult& result) {
    for (const dsl::TraceRecord& r : result.trace) {
      if (r.kind == dsl::TraceRecord::Kind::kNote && r.event == "hardware_safe_state" &&
          r.detail == "on the ground and disarmed") {
        return true;
      }
    }
    return false;
  }
  static std::size_t IndexOf(const TrialResult& result, const dsl::TraceRecord* record) {
    return record == nullptr ? result.trace.size()
                             : static_cast<std::size_t>(record - result.trace.data());
  }

  fs::path dir_;
  std::uint16_t port_ = 0;
};

TEST_F(HardwareRunTest, FliesTheMissionThroughTheMavlinkDriverAndRecordsAHardwareTrial) {
  auto [vehicle, run] = Fly({});
  const auto code = run->WaitExit(std::chrono::seconds(100));
  ASSERT_TRUE(code.has_value()) << "run did not end\n" << run->out() << run->err();
  EXPECT_EQ(*code, 0) << run->out() << run->err();
  EXPECT_NE(run->out().find("hardware trial: success"), std::string::npos) << run->out();

  const StoredTrial trial = ReadTrial();
  EXPECT_EQ(trial.result.outcome, TrialOutcome::kSuccess) << trial.result.failure_detail;
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "computer control granted (PX4 OFFBOARD)"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Hovering --PositionGoal--> ReachingGoal"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "ReachingGoal --Completed--> Hovering"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "MAV_CMD_NAV_LAND: MAV_RESULT_ACCEPTED"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Landing --Completed--> Down"));
  EXPECT_TRUE(ConfirmedLanded(trial.result));
  const auto mark = ReadMark();
  ASSERT_TRUE(mark.has_value()) << "not marked as a hardware trial";
  EXPECT_EQ(mark->hardware_path, (dir_ / "robot.toml").string());
  EXPECT_EQ(mark->hardware_text, ReadFile(dir_ / "robot.toml"));
  EXPECT_NE(mark->drivers.find("autopilot mavlink:udp://127.0.0.1:"), std::string::npos);
}

TEST_F(HardwareRunTest, CtrlCInFlightAbortsThenLandsAndDisarmsAndTheTrialIsRecorded) {
  auto [vehicle, run] = Fly({});
  ASSERT_TRUE(run->WaitOutput("--> ReachingGoal", std::chrono::seconds(60)))
      << run->out() << run->err();
  run->Signal(SIGINT);
  const auto code = run->WaitExit(std::chrono::seconds(80));
  ASSERT_TRUE(code.has_value()) << run->out();
  EXPECT_EQ(*code, 128 + SIGINT) << run->out() << run->err();

  const StoredTrial trial = ReadTrial();
  EXPECT_EQ(trial.result.failure_mode, "interrupted");
  EXPECT_NE(trial.result.failure_detail.find("landed and disarmed"), std::string::npos)
      << trial.result.failure_detail;
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "ReachingGoal --Abort--> Hovering"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "vehicle mode offboard -> land"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "Landing detected, disarmed"));
  EXPECT_TRUE(ConfirmedLanded(trial.result));
  EXPECT_TRUE(ReadMark().has_value());
}

TEST_F(HardwareRunTest, APilotsModeSwitchBecomesTheMissionsOverrideEventAndSortieLetsGo) {
  auto [vehicle, run] = Fly({.vehicle_args = {"--pilot-override-after", "1.5"}});
  ASSERT_TRUE(run->WaitOutput("--ManualOverride--> ManualControl", std::chrono::seconds(60)))
      << run->out() << run->err();
  run->Signal(SIGINT);
  const auto code = run->WaitExit(std::chrono::seconds(30));
  ASSERT_TRUE(code.has_value()) << run->out();
  EXPECT_EQ(*code, 128 + SIGINT);
  const StoredTrial trial = ReadTrial();
  EXPECT_EQ(trial.result.failure_mode, "manual");
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "pilot override"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "--ManualOverride--> ManualControl"));
  // The pilot has the vehicle: sortie commanded no landing.
  EXPECT_FALSE(HasRecord(trial.result, Kind::kNote, "MAV_CMD_NAV_LAND"));
  EXPECT_NE(run->out().find("vehicle          with the pilot"), std::string::npos) << run->out();
}

// A fault of the vehicle's fault file acts on the simulated plant and reaches the mission only
// through telemetry: a battery sag read from BATTERY_STATUS trips the mission's own
// battery_below(20 %) check, and the mission lands.
TEST_F(HardwareRunTest, AVehicleFaultReachesTheMissionThroughTelemetry) {
  std::ofstream(dir_ / "sag.toml") << "[scenario]\nname = \"sag\"\n[faults.battery_sag]\n"
                                      "window = [3.0, inf]\ndrop_percent = 85.0\n";
  auto [vehicle, run] = Fly({.vehicle_args = {"--faults", (dir_ / "sag.toml").string()}});
  const auto code = run->WaitExit(std::chrono::seconds(100));
  ASSERT_TRUE(code.has_value()) << run->out();
  const StoredTrial trial = ReadTrial();
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kInternalAction, "battery_below")) << run->out();
  EXPECT_TRUE(ConfirmedLanded(trial.result)) << run->out();
}

TEST_F(HardwareRunTest, AnOverrideEventTheMissionDoesNotDeclareIsRefusedBeforeConnecting) {
  std::string text = ReadFile(dir_ / "robot.toml");
  text.replace(text.find("ManualOverride"), 14, "PilotHasIt");
  std::ofstream(dir_ / "robot.toml") << text;
  auto run = StartRun({});
  const auto code = run->WaitExit(std::chrono::seconds(30));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  EXPECT_NE(run->err().find("autopilot.override_event: mission hop declares no event 'PilotHasIt'"),
            std::string::npos)
      << run->err();
}

// Issue 18: the vehicle misbehaving, as `sortie vehicle --refuse-arming`, `--refuse-mode` and
// `--drop-link-after S` make it, and what docs/hardware.md ("Failsafes — what happens when")
// says sortie then does.
//
// Arming refused: the vehicle stays disarmed; the refusal is recorded with the ACK result and the
// vehicle's STATUSTEXT and printed as it happens; sortie never holds control; the take-off times
// out on the ground and the mission ends in its declared failure; the trial is recorded as a
// hardware trial.
TEST_F(HardwareRunTest, ARefusedArmingIsRecordedWithItsReasonAndNothingFlies) {
  auto [vehicle, run] = Fly({.vehicle_args = {"--refuse-arming"}});
  const auto code = run->WaitExit(std::chrono::seconds(100));
  ASSERT_TRUE(code.has_value()) << "run did not end\n" << run->out() << run->err();
  const std::string refusal =
      "arming refused: MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_DENIED (\"Arming denied: "
      "preflight checks failed (simulated)\")";
  EXPECT_NE(run->out().find("autopilot_control = refused: " + refusal), std::string::npos)
      << run->out();

  const StoredTrial trial = ReadTrial();
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, refusal)) << run->out();
  // The vehicle stayed disarmed: no arming was accepted.
  EXPECT_FALSE(
      HasRecord(trial.result, Kind::kNote, "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_ACCEPTED"));
  EXPECT_FALSE(HasRecord(trial.result, Kind::kNote, "computer control granted"));
  EXPECT_TRUE(ConfirmedLanded(trial.result)) << run->out();
  EXPECT_NE(run->out().find("vehicle          on the ground, disarmed"), std::string::npos);
  EXPECT_TRUE(ReadMark().has_value());
  // The verdict: the take-off timed out on the ground, so the mission took its declared failure
  // (NotFlown, takeoff_refused), the detail names the vehicle's refusal, and the run exits 1.
  EXPECT_EQ(*code, 1) << run->out();
  EXPECT_EQ(trial.result.outcome, TrialOutcome::kFailure);
  EXPECT_NE(run->out().find("ended            final in NotFlown"), std::string::npos) << run->out();
  EXPECT_EQ(trial.result.failure_mode, "takeoff_refused");
  EXPECT_NE(trial.result.failure_detail.find("the vehicle: " + refusal), std::string::npos)
      << trial.result.failure_detail;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "TakingOff --NoTakeoff--> NotFlown"));
  EXPECT_FALSE(HasRecord(trial.result, Kind::kFired, "--> Down"));
  EXPECT_NE(run->out().find("hardware trial: failure (takeoff_refused)"), std::string::npos)
      << run->out();
}

// Mode refused: sortie disarms the vehicle it armed on the ground; the refusal is recorded.
TEST_F(HardwareRunTest, ARefusedOffboardModeIsRecordedAndSortieDisarmsWhatItArmed) {
  auto [vehicle, run] = Fly({.vehicle_args = {"--refuse-mode"}});
  const auto code = run->WaitExit(std::chrono::seconds(100));
  ASSERT_TRUE(code.has_value()) << "run did not end\n" << run->out() << run->err();
  const std::string refusal =
      "offboard mode refused: MAV_CMD_DO_SET_MODE: MAV_RESULT_DENIED (\"Offboard denied "
      "(simulated)\")";
  EXPECT_NE(run->out().find("autopilot_control = refused: " + refusal), std::string::npos)
      << run->out();

  const StoredTrial trial = ReadTrial();
  using Kind = dsl::TraceRecord::Kind;
  const auto* armed =
      FindRecord(trial.result, Kind::kNote, "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_ACCEPTED");
  ASSERT_NE(armed, nullptr) << run->out();
  const auto* refused =
      FindRecord(trial.result, Kind::kNote, refusal, IndexOf(trial.result, armed));
  ASSERT_NE(refused, nullptr) << run->out();
  // The second accepted ARM_DISARM, after the refusal: the disarm.
  EXPECT_NE(
      FindRecord(trial.result, Kind::kNote, "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_ACCEPTED",
                 IndexOf(trial.result, refused) + 1),
      nullptr)
      << run->out();
  EXPECT_FALSE(HasRecord(trial.result, Kind::kNote, "computer control granted"));
  EXPECT_TRUE(ConfirmedLanded(trial.result)) << run->out();
  EXPECT_NE(run->out().find("vehicle          on the ground, disarmed"), std::string::npos);
  EXPECT_TRUE(ReadMark().has_value());
  // The verdict, as for a refused arming: failure takeoff_refused naming the mode refusal, exit 1.
  EXPECT_EQ(*code, 1) << run->out();
  EXPECT_EQ(trial.result.outcome, TrialOutcome::kFailure);
  EXPECT_NE(run->out().find("ended            final in NotFlown"), std::string::npos) << run->out();
  EXPECT_EQ(trial.result.failure_mode, "takeoff_refused");
  EXPECT_NE(trial.result.failure_detail.find("the vehicle: " + refusal), std::string::npos)
      << trial.result.failure_detail;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "TakingOff --NoTakeoff--> NotFlown"));
  EXPECT_FALSE(HasRecord(trial.result, Kind::kFired, "--> Down"));
}

// The radio link cut for good in flight: the driver reports the vehicle not responding within
// 2.5 s of the cut (a `link` record), commands are rejected_not_responding, nothing believes the
// stale estimate (the mission never reaches Down: `landed` needs fresh telemetry), and after 5 s
// without a heartbeat the trial ends, failure mode link_lost, the vehicle left to its own
// data-link-loss failsafe and recorded as not confirmed landed; exit 1.
TEST_F(HardwareRunTest, ALinkLostInFlightIsRecordedAndTheVehicleIsLeftToItsFailsafe) {
  constexpr double kCutAfter = 2.0;  // s after the first OFFBOARD
  auto [vehicle, run] = Fly({.max_time_s = "60", .vehicle_args = {"--drop-link-after", "2"}});
  const auto code = run->WaitExit(std::chrono::seconds(100));
  ASSERT_TRUE(code.has_value()) << "run did not end\n" << run->out() << run->err();
  EXPECT_EQ(*code, 1) << run->out() << run->err();
  EXPECT_NE(run->out().find("vehicle          NOT confirmed landed and disarmed"),
            std::string::npos)
      << run->out();

  const StoredTrial trial = ReadTrial();
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_EQ(trial.result.outcome, TrialOutcome::kFailure);
  const auto* granted = FindRecord(trial.result, Kind::kNote, "computer control granted");
  ASSERT_NE(granted, nullptr) << run->out();
  const auto* lost = FindRecord(trial.result, Kind::kNote, "vehicle heartbeat lost",
                                IndexOf(trial.result, granted));
  ASSERT_NE(lost, nullptr) << run->out();
  EXPECT_EQ(lost->event, "autopilot_link");
  // Documented: within 2.5 s of the cut; 1 s more for a loaded machine's scheduling.
  EXPECT_LE(lost->time - granted->time, kCutAfter + 2.5 + 1.0) << run->out();
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "rejected_not_responding")) << run->out();
  EXPECT_FALSE(ConfirmedLanded(trial.result)) << run->out();
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "not on the ground and disarmed")) << run->out();
  EXPECT_TRUE(ReadMark().has_value());
  EXPECT_EQ(trial.result.failure_mode, "link_lost") << trial.result.failure_detail;
  EXPECT_NE(trial.result.failure_detail.find("NOT confirmed landed"), std::string::npos)
      << trial.result.failure_detail;
  const auto* ended = FindRecord(trial.result, Kind::kNote, "ending the trial");
  ASSERT_NE(ended, nullptr) << run->out();
  EXPECT_EQ(ended->event, "hardware_link_lost");
  EXPECT_GE(ended->time - lost->time, 5.0 - 0.1) << run->out();  // link_loss_limit_s after the loss
  EXPECT_LT(trial.result.sim_time, 60.0) << "ended by the link loss, not by --max-time";
  EXPECT_FALSE(HasRecord(trial.result, Kind::kFired, "--> Down")) << run->out();
  EXPECT_NE(run->out().find("hardware trial: failure (link_lost)"), std::string::npos)
      << run->out();
}

// --monitor on a hardware run (issue 20): the console serves the live mission, and the operator's
// Takeoff comes from a console client (the run has no operator script) with the printed token.
TEST_F(HardwareRunTest, TheConsoleOfAHardwareRunTakesTheOperatorsEventsWithTheToken) {
  std::ofstream(dir_ / "none.events") << "# the operator is the console\n";
  auto [vehicle, run] =
      Fly({.run_args = {"--monitor", "127.0.0.1:0", "--events", (dir_ / "none.events").string()}});
  ASSERT_TRUE(run->WaitOutput("token: ", std::chrono::seconds(40))) << run->out() << run->err();
  ASSERT_TRUE(run->WaitOutput("initial state Landed", std::chrono::seconds(10))) << run->out();
  const std::string out = run->out();
  const std::size_t url = out.find("console: http://127.0.0.1:");
  ASSERT_NE(url, std::string::npos) << out;
  const auto port = static_cast<std::uint16_t>(std::stoi(out.substr(url + 26)));
  const std::size_t token_at = out.find("token: ") + 7;
  const std::string token = out.substr(token_at, out.find('\n', token_at) - token_at);

  console::testing::TestClient client(port);
  client.SendText(
      R"({"op":"advertise","channels":[{"id":1,"topic":"/sortie/operator_event","encoding":"json","schemaName":"sortie.OperatorEvent"}]})");
  client.SendBinary(console::EncodeClientMessageData(1, R"({"event":"Takeoff"})"));  // no token
  client.SendBinary(
      console::EncodeClientMessageData(1, R"({"event":"Takeoff","token":")" + token + "\"}"));
  ASSERT_TRUE(run->WaitOutput("Landed --Takeoff--> TakingOff", std::chrono::seconds(20)))
      << run->out();
  ASSERT_TRUE(run->WaitOutput("--Completed--> Hovering", std::chrono::seconds(30))) << run->out();
  run->Signal(SIGINT);
  const auto code = run->WaitExit(std::chrono::seconds(80));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 128 + SIGINT);
  const StoredTrial trial = ReadTrial();
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kOperatorRefused, "Takeoff"));  // the token-less one
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Landed --Takeoff--> TakingOff"));
  EXPECT_TRUE(ConfirmedLanded(trial.result));
}

// Issue 19 end to end: the autopilot over MAVLink and the arm and gripper over DYNAMIXEL
// Protocol 2.0 on the pty `sortie vehicle --servo-bus` serves (SimServoBus in front of the
// simulated arm and gripper). The mission powers and folds the arm, extends it and engages the
// magnet in flight, releases and folds, lands.
TEST_F(HardwareRunTest, FliesWithTheArmAndGripperOverDynamixelOnTheVehiclesServoBus) {
  const fs::path servo = ServoLink();
  auto [vehicle, run] =
      Fly({.mission = "tests/app/hardware/data/arm_hop.mission", .servo_bus = true});
  const auto code = run->WaitExit(std::chrono::seconds(100));
  ASSERT_TRUE(code.has_value()) << run->out();
  EXPECT_EQ(*code, 0) << run->out() << run->err();
  vehicle->Signal(SIGINT);
  ASSERT_TRUE(vehicle->WaitExit(std::chrono::seconds(30)).has_value());

  const StoredTrial trial = ReadTrial();
  EXPECT_EQ(trial.result.outcome, TrialOutcome::kSuccess) << trial.result.failure_detail;
  using Kind = dsl::TraceRecord::Kind;
  for (const char* accepted : {"arm_power_on", "arm_fold", "gripper_grip", "gripper_release"}) {
    bool found = false;
    for (const dsl::TraceRecord& r : trial.result.trace) {
      found = found || (r.kind == Kind::kNote && r.event == accepted && r.detail == "accepted");
    }
    EXPECT_TRUE(found) << accepted << " was not accepted by the DYNAMIXEL driver\n" << run->out();
  }
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Reaching --Completed--> Hovering"));
  const auto mark = ReadMark();
  ASSERT_TRUE(mark.has_value());
  EXPECT_NE(mark->drivers.find("arm dynamixel " + servo.string() + " (IDs 1, 2), gripper servo 3"),
            std::string::npos)
      << mark->drivers;
  // The bytes went over the bus: the vehicle's servos were pinged, written and read.
  const std::string out = vehicle->out();
  const std::size_t summary = out.find("servo bus served PING ");
  ASSERT_NE(summary, std::string::npos) << out;
  EXPECT_EQ(out.find("SYNC_READ 0,", summary), std::string::npos) << out;
  EXPECT_EQ(out.find("SYNC_WRITE 0\n", summary), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(fs::symlink_status(servo))) << "the vehicle removes its link";
}

// Issue 18's must-show: the pick-and-place mission itself (missions/pick_place.mission, unchanged)
// flown through `sortie vehicle` and the MAVLink driver over loopback UDP on the wall clock, in
// the one-package warehouse (tests/app/hardware/data/one_package.toml: about 70 s of flight).
// The autopilot over MAVLink, the arm and gripper over DYNAMIXEL on the vehicle's pty, and the
// camera over MAVLink: the vehicle's simulated camera (projected, noisy markers, occlusion) sends
// each frame as LANDING_TARGET and sortie's LandingTargetTracker reads them ([camera] source =
// "mavlink"). The package is placed twice over: sortie's verdict (`success when all_placed`, from
// what the robot observed releasing it in its slot) and the vehicle's own physics, which the
// vehicle prints at exit and which sortie never sees.
TEST_F(HardwareRunTest, FliesPickAndPlaceWithTheCameraOverMavlinkAndPlacesThePackage) {
  const fs::path servo = ServoLink();
  auto [vehicle, run] = Fly({.mission = "missions/pick_place.mission",
                             .world = "tests/app/hardware/data/one_package.toml",
                             .servo_bus = true,
                             .camera = true,
                             .max_time_s = "150",
                             .vehicle_duration_s = "200"});
  const auto code = run->WaitExit(std::chrono::seconds(170));
  ASSERT_TRUE(code.has_value()) << "run did not end\n" << run->out() << run->err();
  EXPECT_EQ(*code, 0) << run->out() << run->err();
  EXPECT_NE(run->out().find("hardware trial: success"), std::string::npos) << run->out();
  vehicle->Signal(SIGINT);
  ASSERT_TRUE(vehicle->WaitExit(std::chrono::seconds(30)).has_value());

  // The verdict and the trace.
  const StoredTrial trial = ReadTrial();
  EXPECT_EQ(trial.result.outcome, TrialOutcome::kSuccess) << trial.result.failure_detail;
  EXPECT_NE(run->out().find("ended            final in Sorted"), std::string::npos) << run->out();
  using Kind = dsl::TraceRecord::Kind;
  EXPECT_TRUE(HasRecord(trial.result, Kind::kNote, "computer control granted (PX4 OFFBOARD)"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "WaitingForPackage --PackageFound--> PrePick"))
      << run->out();
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Pick --Picked--> PostPickWaypoint"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Place --Completed--> PostPlaceWaypoint"));
  EXPECT_TRUE(HasRecord(trial.result, Kind::kFired, "Landing --Completed--> Sorted"));
  EXPECT_TRUE(ConfirmedLanded(trial.result)) << run->out();
  ASSERT_EQ(trial.result.picks.size(), 1u);
  EXPECT_EQ(trial.result.picks[0].object_marker, 1);
  EXPECT_TRUE(trial.result.picks[0].place_time.has_value());

  // The hardware trial's row: the file, its text, and the drivers, the camera among them.
  const auto mark = ReadMark();
  ASSERT_TRUE(mark.has_value()) << "not marked as a hardware trial";
  EXPECT_EQ(mark->hardware_text, ReadFile(dir_ / "robot.toml"));
  EXPECT_NE(mark->drivers.find("autopilot mavlink:udp://127.0.0.1:"), std::string::npos);
  EXPECT_NE(mark->drivers.find("arm dynamixel " + servo.string()), std::string::npos);
  EXPECT_NE(mark->drivers.find("camera mavlink LANDING_TARGET"), std::string::npos)
      << mark->drivers;

  // The vehicle's side: its camera frames went out with marker sightings, and its physics has
  // the package resting in its destination slot.
  const std::string out = vehicle->out();
  const std::size_t camera = out.find("sortie vehicle: camera sent ");
  ASSERT_NE(camera, std::string::npos) << out;
  EXPECT_GT(std::stoll(out.substr(camera + 28)), 1000) << out;  // ~30 Hz for a minute
  EXPECT_EQ(out.find(" 0 marker sightings", camera), std::string::npos) << out;
  EXPECT_NE(out.find("sortie vehicle: package package_1 (marker 1): placed in its slot 1"),
            std::string::npos)
      << out;
}

// `sortie vehicle --monitor` (issue 20): the vehicle's own live health, pose and scene on the
// console's Foxglove channels, watch only.
TEST_F(HardwareRunTest, TheVehiclesConsoleServesItsPoseAndRefusesEvents) {
  auto vehicle = StartVehicle({.vehicle_args = {"--monitor", "127.0.0.1:0"}});
  ASSERT_TRUE(vehicle->WaitOutput("console: ws://127.0.0.1:", std::chrono::seconds(30)))
      << vehicle->out() << vehicle->err();
  const std::string out = vehicle->out();
  const auto port =
      static_cast<std::uint16_t>(std::stoi(out.substr(out.find("console: ws://127.0.0.1:") + 24)));
  console::testing::TestClient client(port);
  client.SendText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":7}]})");
  const auto frame = client.NextWhere(
      [](const console::testing::ReceivedFrame& f) {
        std::string error;
        const auto data = console::DecodeMessageData(f.data, &error);
        return f.binary && data && data->subscription_id == 1;
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(frame.has_value());
  std::string error;
  const std::string payload = console::DecodeMessageData(frame->data, &error)->payload;
  // The warehouse world's start: (-1, 0, 0.15), yaw -0.5.
  const nlohmann::json pose = nlohmann::json::parse(payload)["pose"];
  EXPECT_NEAR(pose["x"].get<double>(), -1.0, 0.01) << payload;
  EXPECT_NEAR(pose["z"].get<double>(), 0.15, 0.01) << payload;
  EXPECT_NEAR(pose["yaw"].get<double>(), -0.5, 0.01) << payload;
  client.SendText(
      R"({"op":"advertise","channels":[{"id":1,"topic":"/sortie/operator_event","encoding":"json","schemaName":"sortie.OperatorEvent"}]})");
  client.SendBinary(console::EncodeClientMessageData(1, R"({"event":"Takeoff"})"));
  const auto status = client.NextWhere(
      [](const console::testing::ReceivedFrame& f) {
        return !f.binary && f.data.find("\"op\":\"status\"") != std::string::npos;
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(status.has_value());
  EXPECT_NE(status->data.find("sortie vehicle takes no events"), std::string::npos) << status->data;
}

}  // namespace
}  // namespace sortie::app
