#include "app/cli/command_options.h"

#include <iostream>

namespace sortie::app {

namespace po = boost::program_options;

namespace {

void PrintUsage(std::ostream& stream, const char* name, const char* usage,
                const po::options_description& options) {
  stream << "usage: sortie " << name << " " << usage << "\n\n" << options;
}

}  // namespace

std::optional<ParsedOptions> ParseCommandOptions(
    const CommandContext& context, const char* name, const char* usage,
    po::options_description options, const po::positional_options_description& positional) {
  options.add_options()("help,h", "show this help");
  ParsedOptions parsed;
  try {
    po::store(po::command_line_parser(context.args).options(options).positional(positional).run(),
              parsed.values);
    if (parsed.values.count("help") > 0) {
      parsed.help = true;
      PrintUsage(context.out, name, usage, options);
      return parsed;
    }
    po::notify(parsed.values);
  } catch (const po::error& error) {
    context.err << "sortie " << name << ": " << error.what() << "\n";
    PrintUsage(context.err, name, usage, options);
    return std::nullopt;
  }
  return parsed;
}

int NotBuiltYet(const CommandContext& context, const char* name, const char* issue) {
  context.err << "sortie " << name << ": not built yet (" << issue << ")\n";
  return kExitUsage;
}

void AddEngineOptions(boost::program_options::options_description& options) {
  options.add_options()("engine",
                        boost::program_options::value<std::string>()->default_value("interp"),
                        "state-machine engine: interp (any mission) or msm (the Boost.MSM "
                        "machine compiled in for a shipped mission)")(
      "events", boost::program_options::value<std::string>(),
      "operator event script: lines like `at 3.5 s Takeoff` or `on enter Hovering "
      "PositionGoal(x: 1 m, y: 0 m, z: 1 m, yaw: 0 rad)` (docs/engine.md)");
}

std::optional<EngineKind> EngineFromOptions(const boost::program_options::variables_map& values,
                                            std::ostream& err, const char* command) {
  const std::string name = values.count("engine") ? values["engine"].as<std::string>() : "interp";
  const auto kind = ParseEngineKind(name);
  if (!kind) {
    err << "sortie " << command << ": unknown engine '" << name << "' (expected interp or msm)\n";
  }
  return kind;
}

void AddSetOption(boost::program_options::options_description& options) {
  options.add_options()(
      "set", po::value<std::vector<std::string>>()->composing(),
      "NAME=VALUE: run with this value of the mission's `param NAME` (repeatable; "
      "e.g. --set approach_height=1.9m)");
}

dsl::CheckOptions CheckOptionsFromSet(const boost::program_options::variables_map& values) {
  dsl::CheckOptions options;
  if (values.count("set") > 0) options.overrides = values["set"].as<std::vector<std::string>>();
  return options;
}

bool HasOverrideErrors(const dsl::CheckResult& result) {
  for (const dsl::Diagnostic& diagnostic : result.diagnostics) {
    if (diagnostic.severity == dsl::Severity::kError && diagnostic.location.file == "--set")
      return true;
  }
  return false;
}

}  // namespace sortie::app
