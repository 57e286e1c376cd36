// `sortie vehicle --world W [--endpoint udpout://127.0.0.1:14540]`: sortie's simulation of a
// world served as a PX4-like MAVLink vehicle on the wall clock (app/hardware/vehicle_server.h),
// until Ctrl-C or --duration. This is what `sortie run M --hardware sim_vehicle.toml` flies.
// --faults acts on the simulated vehicle; --pilot-override-after, --drop-link-after,
// --refuse-arming and --refuse-mode make it misbehave as a real one can (docs/hardware.md).
// Its simulated camera's frames go out as LANDING_TARGET (hw/mavlink/marker_targets.h); at exit
// it prints the frames sent and where each package rests by its physics.
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "app/cli/command_options.h"
#include "app/cli/console_watcher.h"
#include "app/console/console_monitor.h"
#include "app/console/console_server.h"
#include "app/hardware/vehicle_server.h"
#include "hw/dynamixel/dynamixel_config.h"
#include "world/simulation.h"
#include "world/world_file.h"

namespace sortie::app {

namespace po = boost::program_options;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void StopVehicle(int) { g_stop.store(true); }

console::Pose PoseOf(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d r = pose.rotation();
  return {pose.translation().x(), pose.translation().y(), pose.translation().z(),
          std::atan2(r(1, 0), r(0, 0))};
}

console::ComponentHealth HealthOf(const char* name, const hw::DriverStatus& status) {
  return {name, status.ok(), status.ok() ? std::string("ok") : std::string(status.reason)};
}

// What the vehicle's console shows: the simulated truth (pose, battery, drivers, the scene with
// the packages where the world has them), not any mission's view.
console::LiveFeed VehicleFeed(double time, hw::sim::SimHardware& hardware,
                              const world::WorldDescription& world) {
  console::LiveFeed feed;
  feed.time = time;
  const hw::AutopilotState state = hardware.autopilot().State();
  feed.pose = {state.vehicle.position.x(), state.vehicle.position.y(), state.vehicle.position.z(),
               state.vehicle.yaw()};
  feed.reference = feed.pose;
  feed.health.battery_ratio = state.battery_percent / 100.0;
  feed.health.controller = std::string(hw::ToString(state.mode));
  feed.health.gripper = hardware.gripper().State().contact ? "holding" : "open";
  feed.health.gripper_ok = hardware.gripper().Status().ok();
  feed.health.tracker_ok = hardware.tracker().Status().ok();
  feed.health.motion_capture_ok = hardware.motion_capture().Status().ok();
  feed.health.drivers = {HealthOf("driver:autopilot", hardware.autopilot().Status()),
                         HealthOf("driver:arm", hardware.arm().Status()),
                         HealthOf("driver:gripper", hardware.gripper().Status()),
                         HealthOf("driver:motion_capture", hardware.motion_capture().Status()),
                         HealthOf("driver:tracker", hardware.tracker().Status())};
  feed.scene.push_back({console::SceneObject::Kind::kRobot, "robot", feed.pose, 0.6, 0.6, 0.15,
                        std::string(hw::ToString(state.mode))});
  const world::Simulation& simulation = hardware.simulation();
  for (int i = 0; i < simulation.package_count() && i < static_cast<int>(world.packages.size());
       ++i) {
    const world::Package& package = world.packages[i];
    feed.scene.push_back({console::SceneObject::Kind::kPackage, package.name,
                          PoseOf(simulation.PackageState(i).pose), package.size.x(),
                          package.size.y(), package.size.z(), ""});
  }
  for (const world::Slot& slot : world.slots) {
    feed.scene.push_back({console::SceneObject::Kind::kSlot, slot.name, PoseOf(slot.pose),
                          slot.footprint.x(), slot.footprint.y(), 0.02, ""});
  }
  return feed;
}
}  // namespace

int VehicleCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("world", po::value<std::string>(), "world file to simulate")(
      "endpoint", po::value<std::string>()->default_value("udpout://127.0.0.1:14540"),
      "where the vehicle sends (udpout://HOST:PORT) or listens (udp://HOST:PORT)")(
      "dialect", po::value<std::string>()->default_value("px4"), "px4 or ardupilot")(
      "seed", po::value<std::uint64_t>()->default_value(1), "simulation seed")(
      "duration", po::value<double>()->default_value(0.0),
      "stop after this many seconds (0: until Ctrl-C)")(
      "faults", po::value<std::string>(),
      "fault scenario file (hw/sim/fault_scenario.h): faults act on the simulated vehicle")(
      "pilot-override-after", po::value<double>(),
      "the pilot flips the mode switch this many seconds after the first OFFBOARD")(
      "drop-link-after", po::value<double>(),
      "cut the radio link for good this many seconds after the first OFFBOARD")(
      "refuse-arming", "deny every arming request (\"preflight checks failed\")")(
      "refuse-mode", "deny every OFFBOARD / GUIDED request")(
      "servo-bus", po::value<std::string>(),
      "serve the arm and gripper as DYNAMIXEL servos on a pty, linked at this path (a symlink "
      "sortie creates and removes)")(
      "monitor", po::value<std::string>(),
      "serve the vehicle's live health, pose and scene on [ADDR:]PORT (the console's Foxglove "
      "channels; watch only, no operator events)")(
      "arm-config", po::value<std::string>(),
      "hardware file whose [arm] and [gripper] give the served servos' IDs (default: defaults)");
  const auto parsed =
      ParseCommandOptions(context, "vehicle", "--world FILE [OPTIONS]", options, {});
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  if (parsed->values.count("world") == 0) {
    context.err
        << "sortie vehicle: no --world given\nusage: sortie vehicle --world FILE [OPTIONS]\n";
    return kExitUsage;
  }
  const std::string dialect = parsed->values["dialect"].as<std::string>();
  hw::mavlink::VehicleEndpointConfig config;
  if (dialect == "ardupilot") {
    config.dialect = hw::mavlink::Dialect::kArduPilot;
  } else if (dialect != "px4") {
    context.err << "sortie vehicle: --dialect must be px4 or ardupilot, not '" << dialect << "'\n";
    return kExitUsage;
  }
  VehicleBehaviour behaviour;
  for (const auto& [option, field] :
       {std::pair{"pilot-override-after", &behaviour.pilot_override_after_s},
        std::pair{"drop-link-after", &behaviour.drop_link_after_s}}) {
    if (parsed->values.count(option) == 0) continue;
    *field = parsed->values[option].as<double>();
    if (!std::isfinite(*field) || *field < 0.0) {
      context.err << "sortie vehicle: --" << option << " must be a number of seconds >= 0\n";
      return kExitUsage;
    }
  }
  behaviour.refuse_arming = parsed->values.count("refuse-arming") > 0;
  behaviour.refuse_mode = parsed->values.count("refuse-mode") > 0;
  const double duration = parsed->values["duration"].as<double>();
  const std::string endpoint = parsed->values["endpoint"].as<std::string>();
  try {
    const world::WorldDescription world =
        world::LoadWorldFile(parsed->values["world"].as<std::string>());
    hw::sim::FaultScenario faults;
    if (parsed->values.count("faults")) {
      faults = hw::sim::LoadFaultScenario(parsed->values["faults"].as<std::string>());
    }
    hw::dynamixel::ArmGripperConfig servos;
    if (parsed->values.count("arm-config")) {
      const std::string path = parsed->values["arm-config"].as<std::string>();
      std::ifstream in(path, std::ios::binary);
      if (!in) {
        context.err << "sortie vehicle: " << path << ": cannot read the hardware file\n";
        return kExitUsage;
      }
      std::ostringstream text;
      text << in.rdbuf();
      std::vector<hw::dynamixel::ConfigProblem> problems;
      servos = hw::dynamixel::ParseArmGripperConfig(text.str(), problems);
      for (const auto& problem : problems) {
        context.err << path << ":" << problem.line << ":" << problem.column << ": "
                    << problem.message << "\n";
      }
      if (!problems.empty()) return kExitUsage;
    }
    std::string link;
    if (parsed->values.count("servo-bus")) {
      link = parsed->values["servo-bus"].as<std::string>();
      std::error_code error;
      // Never replace a file sortie did not make: only a stale symlink may be there.
      const auto status = std::filesystem::symlink_status(link, error);
      if (std::filesystem::exists(status) && !std::filesystem::is_symlink(status)) {
        context.err << "sortie vehicle: --servo-bus " << link
                    << ": exists and is not a symlink; refusing to replace it\n";
        return kExitUsage;
      }
    }
    const hw::mavlink::SteadyClock clock;
    VehicleServer server(world, parsed->values["seed"].as<std::uint64_t>(), endpoint, clock, config,
                         {}, faults, behaviour);
    if (!link.empty()) {
      const std::string pty = server.ServeServoBus(servos);
      std::error_code error;
      std::filesystem::remove(link, error);
      std::filesystem::create_symlink(pty, link, error);
      if (error) {
        context.err << "sortie vehicle: --servo-bus " << link << ": " << error.message() << "\n";
        return kExitUsage;
      }
      context.out << "sortie vehicle: servo bus on " << pty << " (linked at " << link << ")\n";
    }
    std::unique_ptr<console::ConsoleServer> monitor;
    if (parsed->values.count("monitor")) {
      std::string error;
      const auto address = ParseMonitorAddress(parsed->values["monitor"].as<std::string>(), &error);
      if (!address) {
        context.err << "sortie vehicle: " << error << "\n";
        return kExitUsage;
      }
      console::ServerOptions server_options;
      server_options.address = address->address;
      server_options.port = address->port;
      server_options.name = "sortie vehicle";
      std::vector<console::ChannelSpec> channels;
      for (const console::ChannelSpec& channel : console::ConsoleChannels()) {
        if (channel.id == console::kHealthChannel || channel.id == console::kPoseChannel ||
            channel.id == console::kSceneChannel) {
          channels.push_back(channel);
        }
      }
      // The handler runs on the server's thread, which Start() begins after `monitor` is set;
      // `monitor` outlives the server's thread (a pointer local to this block would not).
      monitor = std::make_unique<console::ConsoleServer>(
          server_options, channels,
          [&monitor](std::uint64_t client, const console::ClientChannel&, const std::string&) {
            if (monitor) monitor->SendStatus(client, 2, "refused: sortie vehicle takes no events");
          });
      if (const std::string why = monitor->Start(); !why.empty()) {
        context.err << "sortie vehicle: --monitor: " << why << "\n";
        return kExitUsage;
      }
      context.out << "console: ws://" << address->address << ":" << monitor->port()
                  << " (foxglove.websocket.v1: health, pose, scene)\n";
    }
    double next_feed = 0.0;
    g_stop = false;
    std::signal(SIGINT, StopVehicle);
    std::signal(SIGTERM, StopVehicle);
    context.out << "sortie vehicle: serving " << world.name << " as a " << dialect
                << " vehicle (system 1) on " << server.endpoint().link().transport().Describe()
                << "; Ctrl-C stops\n"
                << std::flush;
    while (!g_stop.load() && (duration <= 0.0 || clock.Now() < duration)) {
      server.Step();
      if (monitor && clock.Now() >= next_feed) {
        next_feed = clock.Now() + 0.05;
        const console::LiveFeed feed = VehicleFeed(clock.Now(), server.hardware(), world);
        const auto stamp = static_cast<std::uint64_t>(clock.Now() * 1e9);
        monitor->Publish(console::kHealthChannel, stamp, console::HealthJson(feed));
        monitor->Publish(console::kPoseChannel, stamp, console::PoseJson(feed));
        monitor->Publish(console::kSceneChannel, stamp, console::SceneUpdateJson(feed));
      }
      server.endpoint().link().WaitReadable(0.002);
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    context.out << "sortie vehicle: stopped after " << clock.Now() << " s";
    if (server.lag_skipped_s() > 0.0) {
      context.out << " (the simulation fell behind the wall clock: " << server.lag_skipped_s()
                  << " s skipped)";
    }
    context.out << "\n";
    context.out << "sortie vehicle: camera sent " << server.camera_frames_sent()
                << " frames as LANDING_TARGET, " << server.marker_sightings_sent()
                << " marker sightings\n";
    // Where the packages rest, as the vehicle's physics has it (the simulated truth, which the
    // flying sortie cannot see).
    const world::Simulation& simulation = server.hardware().simulation();
    for (int i = 0; i < simulation.package_count(); ++i) {
      const world::Package& package = world.packages[static_cast<std::size_t>(i)];
      const auto slot = simulation.PackageSlot(i);
      context.out << "sortie vehicle: package " << package.name << " (marker " << package.marker_id
                  << "): "
                  << (!slot ? std::string("in no slot")
                      : *slot == package.destination_slot
                          ? "placed in its slot " + std::to_string(*slot)
                          : "in slot " + std::to_string(*slot) + ", not its destination")
                  << "\n";
    }
    if (!link.empty()) {
      context.out << "sortie vehicle: servo bus served " << server.ServoBusSummary() << "\n";
      std::error_code error;
      std::filesystem::remove(link, error);
    }
    return kExitOk;
  } catch (const std::exception& error) {
    context.err << "sortie vehicle: " << error.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace sortie::app
