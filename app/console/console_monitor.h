// The operator's live console of one running mission: a TraceSink of the engine plus a LiveFeed
// receiver that publish on the Foxglove channels below through a ConsoleServer, and the path by
// which operator events published by a client reach the engine.
//
// Channels (JSON encoding, JSON Schema; latched ones are re-sent to each new subscriber):
//   /sortie/mission     (latched) name, states (groups, final, safe), events and their parameters
//   /sortie/state       (latched) the active state and its composite parents (groups)
//   /sortie/transition  each kFired / kRetryExhausted record: from, event, arguments, to
//   /sortie/rejection   each kRejected / kOperatorRefused record with its reason
//   /sortie/trace       every trace record as dsl/text_trace_sink.h formats it
//   /sortie/health      (latched) battery, controller, gripper, motion capture, tracker, drivers
//   /sortie/pose        pose, reference and command
//   /sortie/scene       (latched) robot, packages and slots as a foxglove.SceneUpdate
// Message timestamps are mission time (ns), so a recording replays on the mission clock.
//
// Operator events: a client advertises a json channel on topic /sortie/operator_event and
// publishes {"event": "PositionGoal", "arguments": {"x": "1 m", ...}, "token": "..."}; argument
// values are literals of the event-script syntax (dsl/event_script.h ParseLiteral: "1.5 m",
// "90 deg", "3", "true") or JSON numbers/booleans. The event must be a declared `operator event`
// and the token the one printed at start. Anything else is refused exactly as a scripted event
// is: Engine::RefuseOperatorEvent records kOperatorRefused with the reason (so it is in the
// trace and the database), and the client gets a status message (level 2) with it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "app/console/console_server.h"
#include "app/console/live_feed.h"
#include "dsl/interpreter.h"
#include "dsl/trace.h"

namespace sortie::console {

inline constexpr std::string_view kOperatorEventTopic = "/sortie/operator_event";

// Channel ids, fixed so that tools may rely on them.
enum ChannelId : std::uint32_t {
  kMissionChannel = 1,
  kStateChannel,
  kTransitionChannel,
  kRejectionChannel,
  kTraceChannel,
  kHealthChannel,
  kPoseChannel,
  kSceneChannel,
};

struct ConsoleOptions {
  ServerOptions server;
  std::string token;          // "" : a random 128-bit token (std::random_device), see token()
  double feed_period = 0.05;  // s of mission time between published feeds (health, pose, scene)
  std::string machine_svg;    // the mission's graph (RenderMachineSvg), served at /machine.svg
};

// A random access token: 32 hex digits from std::random_device. It guards operator events only
// and never enters a result.
std::string RandomAccessToken();

class ConsoleMonitor final : public dsl::TraceSink {
 public:
  // `engine` must outlive the monitor; add the monitor as a sink of it (engine.AddSink) before
  // Start()ing the engine so that the first state is published.
  ConsoleMonitor(dsl::Engine& engine, ConsoleOptions options);
  ~ConsoleMonitor() override;

  // Starts serving; "" or why not (see ConsoleServer::Start).
  std::string Start();
  void Stop();
  const std::string& token() const { return token_; }
  std::uint16_t port() const { return server_->port(); }
  // "http://ADDRESS:PORT/?token=TOKEN": what to print at start.
  std::string Url() const;

  // Engine thread.
  void Record(const dsl::TraceRecord& record) override;
  // Engine thread: publishes health, pose and scene when `feed_period` has passed since the
  // last published feed (mission time), else does nothing.
  void PublishFeed(const LiveFeed& feed);

  // Network thread (public for tests): handles one operator event message from `client`;
  // returns "" when the event was posted to the engine, else the refusal (already recorded).
  std::string HandleOperatorEvent(std::string_view payload);

  ConsoleServer& server() { return *server_; }

 private:
  dsl::Engine& engine_;
  ConsoleOptions options_;
  std::string token_;
  std::unique_ptr<ConsoleServer> server_;
  double next_feed_time_ = -1e300;
};

// The Foxglove channel list the monitor advertises.
std::vector<ChannelSpec> ConsoleChannels();

// JSON payloads, exposed for tests.
std::string MissionJson(const dsl::MissionModel& model);
std::string StateJson(const dsl::MissionModel& model, const std::string& state, double time,
                      std::uint64_t sequence);
std::string HealthJson(const LiveFeed& feed);
std::string PoseJson(const LiveFeed& feed);
std::string SceneUpdateJson(const LiveFeed& feed);

}  // namespace sortie::console
