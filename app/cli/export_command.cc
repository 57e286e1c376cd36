#include "app/cli/command_options.h"

namespace sortie::app {

int ExportCommand(const CommandContext& context) {
  return NotBuiltYet(context, "export", "issue 21");
}

}  // namespace sortie::app
