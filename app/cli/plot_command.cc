#include "app/cli/command_options.h"

namespace sortie::app {

int PlotCommand(const CommandContext& context) { return NotBuiltYet(context, "plot", "issue 21"); }

}  // namespace sortie::app
