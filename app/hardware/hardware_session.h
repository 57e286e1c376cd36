// Bringing up the hardware of `sortie run --hardware` before anything arms: open the autopilot's
// endpoint, wait for its heartbeat and local position, and run the configuration's arming
// checks. Each failure is a message for the user (the CLI exits 2 with it); nothing here arms.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/hardware/hardware_config.h"
#include "hw/mavlink/clock.h"
#include "hw/mavlink/mavlink_autopilot.h"

namespace sortie::app {

struct ConnectResult {
  std::unique_ptr<hw::mavlink::MavlinkAutopilot> autopilot;  // null on failure
  std::string error;  // "cannot bind udp 0.0.0.0:14540: ..." or "no heartbeat ... within 10 s"
};

// Opens config.endpoint and polls until the vehicle's heartbeat says it is ready (system_status
// past MAV_STATE_BOOT: MavlinkAutopilot::VehicleReady) and, when the arming checks require it, a
// local position arrives, for at most config.connect_timeout_s on `clock`. Between
// polls it waits on the transport (≤ 50 ms), so the wall time is bounded even if `clock` stalls.
ConnectResult ConnectAutopilot(const HardwareConfig& config, const hw::mavlink::Clock& clock);

// The arming checks of config.arming and the geofence, against what the autopilot reports now.
// Empty when all pass; each failure names the check, the value and the limit.
std::vector<std::string> ArmingCheckFailures(const HardwareConfig& config,
                                             const hw::mavlink::MavlinkAutopilot& autopilot);

}  // namespace sortie::app
