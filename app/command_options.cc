#include "app/command_options.h"

#include <iostream>

namespace sortie::app {

namespace po = boost::program_options;

namespace {

void PrintUsage(std::ostream& stream, const char* name, const char* usage,
                const po::options_description& options) {
  stream << "usage: sortie " << name << " " << usage << "\n\n" << options;
}

}  // namespace

std::optional<ParsedOptions> ParseCommandOptions(const CommandContext& context, const char* name,
                                                 const char* usage,
                                                 po::options_description options,
                                                 const po::positional_options_description& positional) {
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

}  // namespace sortie::app
