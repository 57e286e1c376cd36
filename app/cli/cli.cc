#include <algorithm>
#include <iomanip>
#include <ostream>
#include <string_view>

#include "app/cli/command_options.h"
#include "app/cli/commands.h"
#include "base/check.h"

#ifndef SORTIE_VERSION
#error "SORTIE_VERSION is set by app/CMakeLists.txt"
#endif

namespace sortie::app {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"run", "fly a mission (one trial or a campaign) and log it to the trial database",
       &RunCommand},
      {"check", "parse and check mission files; report diagnostics", &CheckCommand},
      {"graph", "draw a mission's state machine as Graphviz DOT or SVG", &GraphCommand},
      {"compile", "generate the Boost.MSM state machine of a mission", &CompileCommand},
      {"test", "run mission unit tests (scenario files) on both engines", &TestCommand},
      {"stats", "success statistics and failure modes from a trial database", &StatsCommand},
      {"merge", "join the shard databases of one campaign (run --shard K/N)", &MergeCommand},
      {"vehicle", "serve a world's simulation as a PX4-like MAVLink vehicle (UDP, wall clock)",
       &VehicleCommand},
      {"replay", "run a stored trial again from the database and compare it bit for bit",
       &ReplayCommand},                                                                 // issue 21
      {"export", "write a stored trial as an MCAP file for Foxglove", &ExportCommand},  // issue 21
      {"plot", "draw a stored trial's time series as SVG figures", &PlotCommand},       // issue 21
  };
  return commands;
}

namespace {

void PrintUsage(std::ostream& stream) {
  stream << "usage: sortie [--help] [--version] COMMAND [ARGS...]\n\n"
            "sortie writes, checks and flies fault-tolerant aerial-manipulation missions.\n\n"
            "commands:\n";
  for (const Command& command : Commands()) {
    stream << "  " << std::left << std::setw(9) << command.name << command.summary << "\n";
  }
  stream << "\n'sortie COMMAND --help' describes a command's options.\n"
            "exit codes: 0 ok, 1 mission or trial failure, 2 usage or input error, 3 internal\n"
            "error (a bug in sortie), 128+N stopped by signal N (130 SIGINT, 143 SIGTERM)\n";
}

}  // namespace

int Main(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  if (argc < 2) {
    err << "sortie: missing command\n";
    PrintUsage(err);
    return kExitUsage;
  }
  const std::string_view first = argv[1];
  if (first == "--help" || first == "-h" || first == "help") {
    PrintUsage(out);
    return kExitOk;
  }
  if (first == "--version") {
    out << "sortie " << SORTIE_VERSION << "\n";
    return kExitOk;
  }
  const auto& commands = Commands();
  const auto it = std::find_if(commands.begin(), commands.end(),
                               [&](const Command& c) { return first == c.name; });
  if (it == commands.end()) {
    err << "sortie: unknown " << (first.starts_with("-") ? "option" : "command") << " '" << first
        << "'\n";
    std::vector<std::string> names = {"--help", "--version"};
    for (const Command& command : commands) names.emplace_back(command.name);
    const std::string closest = ClosestName(first, names);
    if (!closest.empty()) err << "did you mean '" << closest << "'?\n";
    PrintUsage(err);
    return kExitUsage;
  }
  CommandContext context{std::vector<std::string>(argv + 2, argv + argc), out, err};
  try {
    return it->run(context);
  } catch (const InputError& error) {
    // Bad input a command did not report itself (SORTIE_CHECK_INPUT): the message says where.
    err << "sortie " << it->name << ": " << error.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace sortie::app
