// Shared Boost.Program_options plumbing for subcommands: parsing with a uniform error message,
// `--help` text and the "not built yet" answer.
#pragma once

#include <boost/program_options.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "app/cli/commands.h"
#include "app/trials/engine_registry.h"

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

// Output files (issue 17). Every file sortie writes (compile -o, graph -o, stats --plots) carries
// kWrittenBySortieMark in its first kMarkWindow bytes, so that sortie can tell its own files.
inline constexpr std::string_view kWrittenBySortieMark = "by `sortie ";
inline constexpr std::size_t kMarkWindow = 4096;

// Writes `text` (which must contain kWrittenBySortieMark) to `path`, replacing an existing file
// only if sortie wrote it (or it is empty), or if `force`. Never writes through a symbolic link
// (`force` replaces the link itself), never into a device, FIFO or directory, and never creates
// directories. The text goes to a temporary file beside `path`, renamed over it, so a failed write
// leaves the old file whole. On refusal or error prints "sortie COMMAND: PATH: reason" to `err`
// and returns false (the command exits 2).
bool WriteOutputFile(const std::filesystem::path& path, std::string_view text, bool force,
                     const char* command, std::ostream& err);

}  // namespace sortie::app
