// Shared Boost.Program_options plumbing for subcommands: parsing with a uniform error message,
// `--help` text and the "not built yet" answer.
#pragma once

#include <boost/program_options.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// One option as the help, the man page and the shell completion show it (issue 17): value names
// instead of "arg", defaults in words, positionals left out (the usage line names them).
struct OptionHelp {
  std::string long_name;      // "jobs"
  std::string short_name;     // "-j", or ""
  std::string value_name;     // "N"; "" for a switch
  std::string default_value;  // "0", or "" for none
  std::string description;
  bool takes_value = false;
  bool value_optional = false;  // `--resume [ID]`
};
std::vector<OptionHelp> DescribeOptions(
    const boost::program_options::options_description& options,
    const boost::program_options::positional_options_description& positional);
// "options:" and one aligned, word-wrapped entry per option (100 columns).
std::string FormatOptionsHelp(const std::vector<OptionHelp>& options);

// Edit distance (adjacent transpositions count one), and the name of `names` closest to `given` (a
// near miss or a prefix of at least 3 characters), or "" if none is close: the "did you mean" of
// unknown commands/options.
std::size_t EditDistance(std::string_view a, std::string_view b);
std::string ClosestName(std::string_view given, const std::vector<std::string>& names);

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
