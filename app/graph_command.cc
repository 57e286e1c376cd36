#include "app/command_options.h"

namespace sortie::app {

int GraphCommand(const CommandContext& context) {
  const auto parsed = ParseCommandOptions(context, "graph", "[OPTIONS]",
                                          boost::program_options::options_description("options"));
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  return NotBuiltYet(context, "graph", "issue 3");
}

}  // namespace sortie::app
