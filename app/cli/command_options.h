// Shared Boost.Program_options plumbing for subcommands: parsing with a uniform error message,
// `--help` text and the "not built yet" answer.
#pragma once

#include <boost/program_options.hpp>
#include <optional>
#include <string>

#include "app/cli/commands.h"
#include "app/trials/engine_registry.h"
#include "dsl/checker.h"

namespace sortie::app {

struct ParsedOptions {
  boost::program_options::variables_map values;
  bool help = false;
};

// Parses `context.args` against `options` (plus `positional`). On a usage error prints
// "sortie NAME: REASON" and the usage to `context.err` and returns nullopt: the caller exits 2.
// `--help` is added to `options` and, when given, the usage goes to `context.out`.
std::optional<ParsedOptions> ParseCommandOptions(
    const CommandContext& context, const char* name, const char* usage,
    boost::program_options::options_description options,
    const boost::program_options::positional_options_description& positional = {});

// For a subcommand whose implementation has not landed yet: says so and returns kExitUsage.
int NotBuiltYet(const CommandContext& context, const char* name, const char* issue);

// Adds `--engine interp|msm` (default interp) and `--events FILE` to a command's options.
void AddEngineOptions(boost::program_options::options_description& options);

// The engine named by `--engine`; nullopt (and a message on `err`) for an unknown name.
std::optional<EngineKind> EngineFromOptions(const boost::program_options::variables_map& values,
                                            std::ostream& err, const char* command);

// Adds `--set NAME=VALUE` (repeatable): per-run values of the mission's `param`s.
void AddSetOption(boost::program_options::options_description& options);

// The `--set` texts given, as dsl::CheckOptions::overrides.
dsl::CheckOptions CheckOptionsFromSet(const boost::program_options::variables_map& values);

// True if a check found an error in a `--set` override (E051-E053 located at "--set"): bad
// command-line input, so the command exits 2 rather than 1.
bool HasOverrideErrors(const dsl::CheckResult& result);

}  // namespace sortie::app
