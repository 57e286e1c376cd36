// Building OctoMaps from primitives: for generated world maps, test fixtures and benchmarks.
#pragma once

#include <memory>
#include <vector>

#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

// Marks as occupied every cell (of edge `resolution`, m) whose centre lies inside one of the
// objects' shapes, and prunes the tree. Deterministic.
std::unique_ptr<octomap::OcTree> BuildOctree(const std::vector<StaticObject>& objects,
                                             double resolution);

// Number of occupied leaves, counting a pruned leaf at depth d as 8^(16-d) cells.
std::size_t CountOccupiedCells(const octomap::OcTree& tree);

}  // namespace sortie::world
