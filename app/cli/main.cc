#include <exception>
#include <iostream>

#include "app/cli/commands.h"

int main(int argc, char** argv) {
  try {
    return sortie::app::Main(argc, argv, std::cout, std::cerr);
  } catch (const std::exception& error) {
    // Every user-input error is reported by the subcommands themselves; reaching this is a bug,
    // but the user still gets a message and exit 3 (README: exit codes) rather than an abort.
    std::cerr << "sortie: internal error: " << error.what() << "\n";
    return sortie::app::kExitInternalError;
  }
}
