#include "app/command_options.h"

namespace sortie::app {

int CheckCommand(const CommandContext& context) {
  const auto parsed = ParseCommandOptions(context, "check", "[OPTIONS]",
                                          boost::program_options::options_description("options"));
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  return NotBuiltYet(context, "check", "issue 3");
}

}  // namespace sortie::app
