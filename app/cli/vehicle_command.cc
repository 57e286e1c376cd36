// `sortie vehicle --world W [--endpoint udpout://127.0.0.1:14540]`: sortie's simulation of a
// world served as a PX4-like MAVLink vehicle on the wall clock (app/hardware/vehicle_server.h),
// until Ctrl-C or --duration. This is what `sortie run M --hardware sim_vehicle.toml` flies.
#include <atomic>
#include <csignal>
#include <iostream>

#include "app/cli/command_options.h"
#include "app/hardware/vehicle_server.h"
#include "world/world_file.h"

namespace sortie::app {

namespace po = boost::program_options;

namespace {
std::atomic<bool> g_stop{false};
extern "C" void StopVehicle(int) { g_stop.store(true); }
}  // namespace

int VehicleCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("world", po::value<std::string>(), "world file to simulate")(
      "endpoint", po::value<std::string>()->default_value("udpout://127.0.0.1:14540"),
      "where the vehicle sends (udpout://HOST:PORT) or listens (udp://HOST:PORT)")(
      "dialect", po::value<std::string>()->default_value("px4"), "px4 or ardupilot")(
      "seed", po::value<std::uint64_t>()->default_value(1), "simulation seed")(
      "duration", po::value<double>()->default_value(0.0),
      "stop after this many seconds (0: until Ctrl-C)");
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
  const double duration = parsed->values["duration"].as<double>();
  const std::string endpoint = parsed->values["endpoint"].as<std::string>();
  try {
    const world::WorldDescription world =
        world::LoadWorldFile(parsed->values["world"].as<std::string>());
    const hw::mavlink::SteadyClock clock;
    VehicleServer server(world, parsed->values["seed"].as<std::uint64_t>(), endpoint, clock,
                         config);
    g_stop = false;
    std::signal(SIGINT, StopVehicle);
    std::signal(SIGTERM, StopVehicle);
    context.out << "sortie vehicle: serving " << world.name << " as a " << dialect
                << " vehicle (system 1) on " << server.endpoint().link().transport().Describe()
                << "; Ctrl-C stops\n"
                << std::flush;
    while (!g_stop.load() && (duration <= 0.0 || clock.Now() < duration)) {
      server.Step();
      server.endpoint().link().WaitReadable(0.002);
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    context.out << "sortie vehicle: stopped after " << clock.Now() << " s\n";
    return kExitOk;
  } catch (const std::exception& error) {
    context.err << "sortie vehicle: " << error.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace sortie::app
