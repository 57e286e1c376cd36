// Small helpers shared by the TOML readers (world files here, fault scenarios in hw/sim/), so
// that their error messages name value types the same way.
#pragma once

#include <toml++/toml.h>

#include <string>

namespace sortie::world {

// "a table", "an array", "a string", "an integer", "a float", "a boolean", "a date", "a time",
// "a date-time"; "nothing" for an empty node.
std::string TomlTypeName(const toml::node& node);

}  // namespace sortie::world
