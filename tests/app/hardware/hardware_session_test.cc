// Connection and arming checks over loopback UDP. Wall time is unavoidable here (the connect
// timeout is the behaviour under test): every wait is bounded by the configuration's
// connect_timeout_s, and the vehicle runs on its own thread for a bounded time.
#include "app/hardware/hardware_session.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/hardware/vehicle_server.h"
#include "hw/mavlink/vehicle_endpoint.h"
#include "hw/sim/sim_hardware.h"
#include "tests/app/hardware/loopback_support.h"
#include "tests/hw/sim/sim_hardware_test_world.h"

namespace sortie::app {
namespace {

HardwareConfig LoopbackConfig(double connect_timeout_s) {
  HardwareConfig config = ParseHardwareConfig(R"(
[autopilot]
driver = "mavlink:udp://127.0.0.1:0"
[geofence]
min = [-3, -3, 0]
max = [3, 3, 2.5]
)",
                                              "test.toml");
  config.connect_timeout_s = connect_timeout_s;
  return config;
}

TEST(HardwareSessionTest, NoHeartbeatWithinTheTimeoutIsAnErrorBeforeAnythingArms) {
  const hw::mavlink::SteadyClock clock;
  const ConnectResult result = ConnectAutopilot(LoopbackConfig(0.3), clock);
  EXPECT_EQ(result.autopilot, nullptr);
  EXPECT_EQ(result.error,
            "autopilot mavlink:udp://127.0.0.1:0: no heartbeat from the vehicle within 0.3 s");
}

TEST(HardwareSessionTest, AnEndpointThatCannotBeOpenedIsAnError) {
  HardwareConfig config = LoopbackConfig(0.3);
  std::string error;
  config.endpoint = *hw::mavlink::ParseEndpoint("serial:///dev/nonexistent-sortie:57600", &error);
  config.autopilot_driver = "mavlink:serial:///dev/nonexistent-sortie:57600";
  const hw::mavlink::SteadyClock clock;
  const ConnectResult result = ConnectAutopilot(config, clock);
  EXPECT_EQ(result.autopilot, nullptr);
  EXPECT_NE(result.error.find("cannot open serial /dev/nonexistent-sortie"), std::string::npos)
      << result.error;
}

TEST(HardwareSessionTest, ConnectsToTheSimulatedVehicleAndRunsTheArmingChecks) {
  // The driver's port is chosen by the OS; the vehicle is told to send there.
  HardwareConfig config = LoopbackConfig(5.0);
  const hw::mavlink::SteadyClock clock;
  // Bind first so that the port is known, then start the vehicle.
  std::string error;
  config.endpoint.port = testing::FreeUdpPort(config.endpoint, &error);
  ASSERT_NE(config.endpoint.port, 0) << error;

  std::atomic<bool> stop{false};
  std::thread vehicle([&] {
    VehicleServer server(hw::sim::testing::TestWorld(), 18,
                         testing::VehicleEndpointTo(config.endpoint.port), clock);
    const double until = clock.Now() + 10.0;  // bounded even if the test fails early
    while (!stop.load() && clock.Now() < until) {
      server.Step();
      server.endpoint().link().WaitReadable(0.002);
    }
  });
  const ConnectResult result = ConnectAutopilot(config, clock);
  ASSERT_NE(result.autopilot, nullptr) << result.error;
  EXPECT_TRUE(ArmingCheckFailures(config, *result.autopilot).empty());

  HardwareConfig strict = config;
  strict.arming.min_battery_percent = 100.5;
  strict.geofence.min = Eigen::Vector3d(1.0, 1.0, 1.0);
  const auto failures = ArmingCheckFailures(strict, *result.autopilot);
  stop = true;
  vehicle.join();
  ASSERT_EQ(failures.size(), 2u);
  EXPECT_NE(failures[0].find("below arming.min_battery_percent 100.5"), std::string::npos);
  EXPECT_NE(failures[1].find("outside the geofence"), std::string::npos);
}

// A vehicle still starting (its heartbeat says MAV_STATE_BOOT, as PX4's and `sortie vehicle`'s do
// until they serve commands) is not connected: ConnectAutopilot waits for a ready heartbeat within
// connect_timeout_s and says what it saw; once the vehicle is ready it connects.
TEST(HardwareSessionTest, AVehicleStillStartingIsConnectedOnlyOnceItsHeartbeatSaysReady) {
  HardwareConfig config = LoopbackConfig(0.5);
  const hw::mavlink::SteadyClock clock;
  std::string error;
  config.endpoint.port = testing::FreeUdpPort(config.endpoint, &error);
  ASSERT_NE(config.endpoint.port, 0) << error;

  std::atomic<bool> stop{false};
  std::atomic<bool> ready{false};
  std::thread vehicle([&] {
    hw::sim::SimHardware hardware(hw::sim::testing::TestWorld(), 18);
    hw::mavlink::VehicleEndpointConfig vehicle_config;
    vehicle_config.start_ready = false;
    auto address =
        hw::mavlink::ParseEndpoint(testing::VehicleEndpointTo(config.endpoint.port), &error);
    hw::mavlink::VehicleEndpoint endpoint(hw::mavlink::OpenTransport(*address, &error), clock,
                                          hardware.autopilot(), vehicle_config);
    const double until = clock.Now() + 15.0;  // bounded even if the test fails early
    while (!stop.load() && clock.Now() < until) {
      if (ready.load() && !endpoint.ready()) endpoint.SetReady();
      endpoint.Poll();
      endpoint.link().WaitReadable(0.002);
    }
  });
  const ConnectResult starting = ConnectAutopilot(config, clock);
  EXPECT_EQ(starting.autopilot, nullptr);
  EXPECT_NE(starting.error.find("the vehicle's heartbeat still says it is starting (MAV_STATE 1) "
                                "within 0.5 s"),
            std::string::npos)
      << starting.error;
  ready = true;
  config.connect_timeout_s = 5.0;
  const ConnectResult connected = ConnectAutopilot(config, clock);
  stop = true;
  vehicle.join();
  ASSERT_NE(connected.autopilot, nullptr) << connected.error;
  EXPECT_TRUE(connected.autopilot->VehicleReady());
  EXPECT_EQ(connected.autopilot->vehicle_system_status(), hw::mavlink::kStateStandby);
}

// `sortie vehicle` as a process: the driver connects to it over loopback and finds a vehicle
// that passes the arming checks; Ctrl-C (SIGINT) ends it with exit 0. Skipped when the sortie
// executable has not been built in this build tree.
TEST(HardwareSessionTest, SortieVehicleCommandServesTheWarehouseWorld) {
  const std::string sortie = std::string(SORTIE_BINARY_DIR) + "/sortie";
  if (!std::filesystem::exists(sortie)) GTEST_SKIP() << "no " << sortie;
  HardwareConfig config = LoopbackConfig(10.0);
  std::string error;
  config.endpoint.port = testing::FreeUdpPort(config.endpoint, &error);
  ASSERT_NE(config.endpoint.port, 0) << error;
  const std::string world = std::string(SORTIE_SOURCE_DIR) + "/missions/worlds/warehouse.toml";
  const std::string endpoint = testing::VehicleEndpointTo(config.endpoint.port);
  std::vector<std::string> args = {sortie,       "vehicle", "--world",    world,
                                   "--endpoint", endpoint,  "--duration", "30"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, sortie.c_str(), nullptr, nullptr, argv.data(), nullptr), 0);

  const hw::mavlink::SteadyClock clock;
  const ConnectResult result = ConnectAutopilot(config, clock);
  std::vector<std::string> failures;
  if (result.autopilot) failures = ArmingCheckFailures(config, *result.autopilot);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_NE(result.autopilot, nullptr) << result.error;
  EXPECT_EQ(result.autopilot->vehicle_system_id(), 1);
  EXPECT_TRUE(failures.empty()) << failures.front();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// Runs the sortie executable with `args`; the exit code and what it wrote to stderr.
struct SortieRun {
  int exit_code = -1;
  std::string err;
};
SortieRun RunSortie(std::vector<std::string> args, const std::string& stderr_path) {
  const std::string sortie = std::string(SORTIE_BINARY_DIR) + "/sortie";
  args.insert(args.begin(), sortie);
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = 0;
  SortieRun run;
  if (posix_spawn(&pid, sortie.c_str(), &actions, nullptr, argv.data(), nullptr) == 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status)) run.exit_code = WEXITSTATUS(status);
  }
  posix_spawn_file_actions_destroy(&actions);
  std::ifstream in(stderr_path);
  std::stringstream text;
  text << in.rdbuf();
  run.err = text.str();
  return run;
}

// The pre-flight refusals of `sortie run --hardware`, each exit 2 before anything arms.
TEST(HardwareSessionTest, RunOnHardwareRefusesBeforeArming) {
  if (!std::filesystem::exists(std::string(SORTIE_BINARY_DIR) + "/sortie")) {
    GTEST_SKIP() << "the sortie executable is not built";
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sortie_hw_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string err = (dir / "stderr.txt").string();
  const std::string mission = std::string(SORTIE_SOURCE_DIR) + "/missions/pick_place.mission";
  {
    std::ofstream(dir / "bad.toml")
        << "[autopilot]\ndriver = \"mavlink:udp://127.0.0.1:0\"\n"
           "setpoint_rate_hz = 5\n[geofence]\nmin=[0,0,0]\nmax=[1,1,1]\n";
    const SortieRun run = RunSortie({"run", mission, "--hardware", (dir / "bad.toml").string(),
                                     "--db", (dir / "t.db").string()},
                                    err);
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_NE(
        run.err.find("bad.toml:3:20: autopilot.setpoint_rate_hz: expected a number in [10, 250]"),
        std::string::npos)
        << run.err;
  }
  {
    std::ofstream(dir / "silent.toml")
        << "[autopilot]\ndriver = \"mavlink:udp://127.0.0.1:0\"\n"
           "connect_timeout_s = 0.5\n[geofence]\nmin=[-9,-9,0]\nmax=[9,9,3]\n";
    const SortieRun run = RunSortie({"run", mission, "--hardware", (dir / "silent.toml").string(),
                                     "--db", (dir / "t.db").string()},
                                    err);
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_NE(run.err.find("no heartbeat from the vehicle within 0.5 s"), std::string::npos)
        << run.err;
  }
  {
    std::ofstream(dir / "w005.mission")
        << "mission w005_demo\nrobot uav\nworld \"" << SORTIE_SOURCE_DIR
        << "/missions/worlds/warehouse.toml\"\ntick 50 Hz\ninitial Landed\n"
           "operator event Takeoff\noperator abort event Abort\nsafe state Landed\nstate Flying\n"
           "airborne group flying = Flying\nLanded --Takeoff--> Flying / takeoff\n"
           "Flying --Abort--> internal\n";
    const SortieRun run = RunSortie(
        {"run", (dir / "w005.mission").string(), "--hardware", (dir / "silent.toml").string()},
        err);
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_NE(run.err.find("w005.mission:9:7: error: W005 is an error on hardware: airborne state "
                           "'Flying' has no path to a safe state under 'Abort'"),
              std::string::npos)
        << run.err;
    EXPECT_EQ(run.err.find("no heartbeat"), std::string::npos);  // refused before connecting
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sortie::app
