// The console's load program: N Foxglove clients on loopback watch the console fixture mission
// (console_fixture.h) for S s of mission time, paced at FACTOR x the wall clock, with operator
// events from an event script. Reports the message rate the clients received, the latency from a
// transition's publication (on the engine thread) to each client's receipt, the drops, and
// whether the trace equals that of the same run with no console at all (exit 1 if not).
//
//   console_load [--clients N=20] [--seconds S=60] [--factor F=10]
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "app/console/console_monitor.h"
#include "dsl/event_script.h"
#include "dsl/vector_trace_sink.h"
#include "tests/console/console_fixture.h"
#include "tests/console/ws_test_client.h"

namespace {

using namespace sortie;
using Clock = std::chrono::steady_clock;

const char* kScript = R"(at 1 s Takeoff
at 4 s PositionGoal(x: 1 m, z: 1.5 m)
on enter Hovering after 1 s PositionGoal(x: 0.5 m, z: 1 m)
at 20 s ManualOverride
at 22 s Abort
at 25 s Takeoff
at 40 s Abort
at 45 s Takeoff
)";

// Records when each transition record left the engine thread (after the monitor published it).
class PublicationClock final : public dsl::TraceSink {
 public:
  void Record(const dsl::TraceRecord& record) override {
    if (record.kind == dsl::TraceRecord::Kind::kFired) published[record.sequence] = Clock::now();
  }
  std::map<std::uint64_t, Clock::time_point> published;
};

// Runs the mission; with `clients` > 0, behind a console watched by that many clients.
std::vector<dsl::TraceRecord> Run(int clients, double seconds, double factor, bool report) {
  const dsl::MissionModel model = console::testing::ConsoleMissionModel();
  dsl::ScriptedHost host;
  dsl::ManualClock clock;
  dsl::Interpreter engine(model, host, clock);
  std::string error;
  auto script = dsl::ParseEventScript(kScript, "load.events", &error);
  if (!script) {
    std::cerr << error << "\n";
    std::exit(2);
  }
  dsl::EventScriptRunner runner(*script, engine);
  dsl::VectorTraceSink trace;
  std::unique_ptr<console::ConsoleMonitor> monitor;
  PublicationClock publication;
  std::vector<std::unique_ptr<console::testing::TestClient>> viewers;
  if (clients > 0) {
    monitor = std::make_unique<console::ConsoleMonitor>(engine, console::ConsoleOptions{});
    engine.AddSink(*monitor);
    if (const std::string failure = monitor->Start(); !failure.empty()) {
      std::cerr << failure << "\n";
      std::exit(2);
    }
    for (int i = 0; i < clients; ++i) {
      viewers.push_back(std::make_unique<console::testing::TestClient>(monitor->port()));
      nlohmann::json subscribe = {{"op", "subscribe"}, {"subscriptions", nlohmann::json::array()}};
      for (const console::ChannelSpec& channel : console::ConsoleChannels()) {
        subscribe["subscriptions"].push_back({{"id", channel.id}, {"channelId", channel.id}});
      }
      viewers.back()->SendText(subscribe.dump());
    }
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < deadline) {
      const auto stats = monitor->server().clients();
      if (static_cast<int>(stats.size()) == clients &&
          std::all_of(stats.begin(), stats.end(), [](const console::ClientStats& s) {
            return s.subscriptions == console::ConsoleChannels().size();
          })) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  engine.AddSink(runner);
  engine.AddSink(trace);
  engine.AddSink(publication);

  const double period = 1.0 / model.tick_hz;
  const auto start = Clock::now();
  engine.Start();
  for (long tick = 1; tick * period <= seconds + 1e-9; ++tick) {
    const double t = tick * period;
    if (clients > 0) {
      std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::duration<double>(t / factor)));
    }
    clock.Set(t);
    runner.Poll(t);
    engine.Tick();
    if (monitor) monitor->PublishFeed(console::testing::FixtureFeed(t, engine.state_name()));
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (clients == 0 || !report) return trace.records();

  // Let the clients drain (bounded), then read what each received.
  const auto drain_deadline = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < drain_deadline) {
    const auto stats = monitor->server().clients();
    if (std::all_of(stats.begin(), stats.end(),
                    [](const console::ClientStats& s) { return s.queued == 0; })) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::uint64_t messages = 0;
  std::vector<double> latencies_ms;
  for (auto& viewer : viewers) {
    while (const auto frame = viewer->Next(std::chrono::milliseconds(200))) {
      if (!frame->binary) continue;
      std::string decode_error;
      const auto data = console::DecodeMessageData(frame->data, &decode_error);
      if (!data) continue;
      ++messages;
      if (data->subscription_id != console::kTransitionChannel) continue;
      const auto sequence = nlohmann::json::parse(data->payload)["sequence"].get<std::uint64_t>();
      const auto it = publication.published.find(sequence);
      if (it == publication.published.end()) continue;
      latencies_ms.push_back(
          std::chrono::duration<double, std::milli>(frame->received - it->second).count());
    }
  }
  std::sort(latencies_ms.begin(), latencies_ms.end());
  const auto percentile = [&](double p) {
    if (latencies_ms.empty()) return 0.0;
    return latencies_ms[std::min(latencies_ms.size() - 1,
                                 static_cast<std::size_t>(p * latencies_ms.size()))];
  };
  std::cout << "clients: " << clients << ", mission time: " << seconds << " s at " << factor
            << "x (wall " << wall << " s)\n"
            << "messages received: " << messages << " (" << messages / wall
            << " msg/s over all clients, " << messages / wall / clients << " msg/s per client)\n"
            << "transitions: " << publication.published.size() << " published, "
            << latencies_ms.size() << " receipts; latency transition -> client: median "
            << percentile(0.5) << " ms, p95 " << percentile(0.95) << " ms, max "
            << (latencies_ms.empty() ? 0.0 : latencies_ms.back()) << " ms\n"
            << "dropped: " << monitor->server().total_dropped() << "\n";
  monitor->Stop();
  return trace.records();
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 20;
  double seconds = 60.0, factor = 10.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--clients") {
      clients = std::atoi(argv[i + 1]);
    } else if (flag == "--seconds") {
      seconds = std::atof(argv[i + 1]);
    } else if (flag == "--factor") {
      factor = std::atof(argv[i + 1]);
    } else {
      std::cerr << "console_load: unknown option " << flag << "\n";
      return 2;
    }
  }
  if (clients < 1 || seconds <= 0.0 || factor <= 0.0) {
    std::cerr << "console_load: --clients, --seconds and --factor must be positive\n";
    return 2;
  }
  const std::vector<dsl::TraceRecord> alone = Run(0, seconds, factor, false);
  const std::vector<dsl::TraceRecord> watched = Run(clients, seconds, factor, true);
  const bool identical = alone == watched;
  std::cout << "trace records: " << alone.size() << " alone, " << watched.size()
            << " watched; identical: " << (identical ? "yes" : "NO") << "\n";
  return identical ? 0 : 1;
}
