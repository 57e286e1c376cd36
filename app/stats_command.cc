#include "app/command_options.h"

namespace sortie::app {

int StatsCommand(const CommandContext& context) {
  const auto parsed = ParseCommandOptions(context, "stats", "[OPTIONS]",
                                          boost::program_options::options_description("options"));
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  return NotBuiltYet(context, "stats", "issue 9");
}

}  // namespace sortie::app
