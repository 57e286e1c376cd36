#include "world/toml_support.h"

#include "base/toml_type_name.h"

namespace sortie::world {

std::string TomlTypeName(const toml::node& node) { return sortie::TomlTypeName(node); }

}  // namespace sortie::world
