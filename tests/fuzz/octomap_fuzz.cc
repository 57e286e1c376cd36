// libFuzzer harness over binary OctoMap files: any bytes must give a tree whose node count is
// within the limit, or an error message, without crashing, deep recursion or reading past the
// input (OctoMap's own reader does all three on crafted files).
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "world/octomap_file.h"
#include "world/octree_builder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sortie::world;
  std::string error;
  const std::unique_ptr<octomap::OcTree> tree =
      ParseOctomapBinary(std::string_view(reinterpret_cast<const char*>(data), size), &error);
  if (tree == nullptr) {
    if (error.empty()) std::abort();
    return 0;
  }
  if (tree->size() > kMaxOctomapNodes) std::abort();
  if (tree->getResolution() < kMinOctomapResolution) std::abort();
  CountOccupiedCells(*tree);
  return 0;
}
