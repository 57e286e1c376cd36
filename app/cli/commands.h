// The subcommands of the `sortie` executable. Each one parses its own options
// (Boost.Program_options) from the arguments after its name and returns a process exit code.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace sortie::app {

// Exit codes shared by every subcommand (DESIGN.md, "The command line").
enum ExitCode : int {
  kExitOk = 0,             // success
  kExitFailure = 1,        // the mission has errors, or a trial / test failed
  kExitUsage = 2,          // bad usage or unreadable input
  kExitInternalError = 3,  // an exception nothing expected: a bug in sortie (main.cc)
  // A campaign stopped by a signal exits 128 + the signal (130 SIGINT, 143 SIGTERM).
  kExitSignalBase = 128,
};

struct CommandContext {
  std::vector<std::string> args;  // arguments after the subcommand's name
  std::ostream& out;              // results
  std::ostream& err;              // diagnostics
};

using CommandFunction = int (*)(const CommandContext&);

struct Command {
  const char* name;
  const char* summary;
  CommandFunction run;
};

// Every subcommand, in the order `sortie --help` lists them.
const std::vector<Command>& Commands();

int RunCommand(const CommandContext& context);
int CheckCommand(const CommandContext& context);
int GraphCommand(const CommandContext& context);
int CompileCommand(const CommandContext& context);
int StatsCommand(const CommandContext& context);
int TestCommand(const CommandContext& context);
int VehicleCommand(const CommandContext& context);  // issue 18: the simulator as a MAVLink vehicle

// The whole command line: `sortie [--help|--version] SUBCOMMAND [ARGS...]`.
int Main(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace sortie::app
