#include "app/command_options.h"

namespace sortie::app {

int RunCommand(const CommandContext& context) {
  const auto parsed = ParseCommandOptions(context, "run", "[OPTIONS]",
                                          boost::program_options::options_description("options"));
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  return NotBuiltYet(context, "run", "issue 8");
}

}  // namespace sortie::app
