// libFuzzer harness over world files: any bytes must parse to a world or give a WorldFileError
// that names the file, without crashing, hanging, exhausting memory or tripping ASan/UBSan. A
// world with a small generated OctoMap is voxelised too (large ones are valid but slow to build,
// and their limit is checked in tests/world/world_limits_test.cc).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "world/octree_builder.h"
#include "world/world_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sortie::world;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const WorldDescription world = ParseWorldFile(text, "fuzz/world.toml");
    if (world.octomap && !world.octomap->file) {
      std::uint64_t cells = 0;
      for (const StaticObject& box : world.octomap->generated_from) {
        cells += CountCandidateCells(box, world.octomap->resolution);
      }
      if (cells <= 20000 && LoadOctomap(world) == nullptr) std::abort();
    }
  } catch (const WorldFileError& error) {
    if (error.file() != "fuzz/world.toml" || error.message().empty()) std::abort();
  }
  return 0;
}
