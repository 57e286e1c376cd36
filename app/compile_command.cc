#include "app/command_options.h"

namespace sortie::app {

int CompileCommand(const CommandContext& context) {
  const auto parsed = ParseCommandOptions(context, "compile", "[OPTIONS]",
                                          boost::program_options::options_description("options"));
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  return NotBuiltYet(context, "compile", "issue 4");
}

}  // namespace sortie::app
