// The Node peers' fixture server: runs the console fixture mission (console_fixture.h) on the
// interpreter, paced against the wall clock at FACTOR x, with a ConsoleMonitor on loopback.
//
//   console_peer_server [--seconds S=60] [--factor F=1] [--port P=0] [--token T]
//
// Prints `console: URL` and `token: T` on stdout once serving; exits after S s of mission time,
// printing `trace: LINE` for every trace record.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include "app/console/console_monitor.h"
#include "app/console/machine_graph.h"
#include "dsl/text_trace_sink.h"
#include "dsl/vector_trace_sink.h"
#include "tests/console/console_fixture.h"

int main(int argc, char** argv) {
  using namespace sortie;
  double seconds = 60.0, factor = 1.0;
  int port = 0;
  std::string token;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--seconds") {
      seconds = std::atof(argv[i + 1]);
    } else if (flag == "--factor") {
      factor = std::atof(argv[i + 1]);
    } else if (flag == "--port") {
      port = std::atoi(argv[i + 1]);
    } else if (flag == "--token") {
      token = argv[i + 1];
    } else {
      std::cerr << "console_peer_server: unknown option " << flag << "\n";
      return 2;
    }
  }
  if (factor <= 0.0 || seconds <= 0.0) {
    std::cerr << "console_peer_server: --seconds and --factor must be positive\n";
    return 2;
  }
  const dsl::MissionModel model = console::testing::ConsoleMissionModel();
  dsl::ScriptedHost host;
  dsl::ManualClock clock;
  dsl::Interpreter engine(model, host, clock);
  console::ConsoleOptions options;
  options.server.port = static_cast<std::uint16_t>(port);
  options.token = token;
  std::string error;
  options.machine_svg = console::RenderDotToSvg(console::testing::ConsoleMissionDot(model), &error);
  if (options.machine_svg.empty()) std::cerr << "console_peer_server: " << error << "\n";
  console::ConsoleMonitor monitor(engine, options);
  dsl::VectorTraceSink trace;
  engine.AddSink(monitor);
  engine.AddSink(trace);
  if (const std::string failure = monitor.Start(); !failure.empty()) {
    std::cerr << "console_peer_server: " << failure << "\n";
    return 2;
  }
  std::cout << "console: " << monitor.Url() << "\ntoken: " << monitor.token() << std::endl;

  const double period = 1.0 / model.tick_hz;
  const auto start = std::chrono::steady_clock::now();
  engine.Start();
  for (long tick = 1; tick * period <= seconds + 1e-9 && !engine.finished(); ++tick) {
    const double t = tick * period;
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              std::chrono::duration<double>(t / factor)));
    clock.Set(t);
    engine.Tick();
    monitor.PublishFeed(console::testing::FixtureFeed(t, engine.state_name()));
  }
  monitor.Stop();
  for (const dsl::TraceRecord& record : trace.records()) {
    std::cout << "trace: " << dsl::FormatTraceRecord(record) << "\n";
  }
  return 0;
}
