// `sortie run MISSION --hardware robot.toml`: the pre-flight half (issue 18). Everything that must
// refuse before anything arms, in order: the configuration (file:line:col errors), the mission's
// W005 lint as an error (an airborne state with no path to a safe state under abort), the
// autopilot's endpoint and heartbeat within connect_timeout_s, and the arming checks. Each is
// exit 2 with its reason. Flying the mission on hardware (wall-clock mission time, the hardware
// trial in the database, Ctrl-C to a safe state) is not built yet: sortie says so and exits 2
// without arming.
#include <iostream>

#include "app/cli/run_support.h"
#include "app/hardware/hardware_config.h"
#include "app/hardware/hardware_session.h"

namespace sortie::app {

int RunOnHardware(const std::string& hardware_path, const LoadedRun& loaded,
                  const CommandContext& context) {
  HardwareConfig config;
  try {
    config = LoadHardwareConfig(hardware_path);
  } catch (const HardwareConfigError& error) {
    context.err << "sortie run: " << error.what() << "\n";
    return kExitUsage;
  }
  int refusals = 0;
  for (const dsl::Diagnostic& diagnostic : loaded.check.result.diagnostics) {
    if (diagnostic.code != "W005") continue;
    context.err << diagnostic.location.file << ":" << diagnostic.location.line << ":"
                << diagnostic.location.column
                << ": error: W005 is an error on hardware: " << diagnostic.message << "\n";
    ++refusals;
  }
  if (refusals > 0) {
    context.err << "sortie run: refusing to fly on hardware: " << refusals
                << " airborne state(s) without a path to a safe state under abort\n";
    return kExitUsage;
  }
  const hw::mavlink::SteadyClock clock;
  const ConnectResult connected = ConnectAutopilot(config, clock);
  if (!connected.autopilot) {
    context.err << "sortie run: " << connected.error << "\n";
    return kExitUsage;
  }
  const auto failures = ArmingCheckFailures(config, *connected.autopilot);
  for (const std::string& failure : failures) {
    context.err << "sortie run: arming check failed: " << failure << "\n";
  }
  if (!failures.empty()) return kExitUsage;
  const auto& autopilot = *connected.autopilot;
  context.out << "sortie run: pre-flight checks passed: vehicle system "
              << int{autopilot.vehicle_system_id()} << " ("
              << hw::mavlink::ToString(config.autopilot.dialect) << "), mode "
              << hw::mavlink::ToString(autopilot.vehicle_mode()) << ", battery "
              << autopilot.battery().remaining_percent << " %\n";
  context.err << "sortie run: flying a mission on hardware is not built yet (issue 18); "
                 "nothing was armed\n";
  return kExitUsage;
}

}  // namespace sortie::app
