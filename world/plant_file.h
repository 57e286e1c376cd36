// The reader of a world file's `[plant]` section (world/plant.h), kept apart from world_file.cc.
#pragma once

#include <toml++/toml.h>

#include <filesystem>

#include "world/plant.h"

namespace sortie::world {

// Reads a `[plant]` table. Throws WorldFileError (file, dotted key "plant.<effect>.<key>", line)
// on an unknown effect or key, a wrong type or a value out of range.
PlantDescription ReadPlantSection(const toml::node& node, const std::filesystem::path& file);

}  // namespace sortie::world
