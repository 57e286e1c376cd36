// Building OctoMaps from primitives: for generated world maps, test fixtures and benchmarks.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

// The most cells BuildOctree visits for one call: the sum over the objects of the cells in each
// object's bounding box. 4194304 cells take about a second and a few hundred MB at most; a world
// file's [[octomap.boxes]] are checked against it at load time (LoadWorldFile).
inline constexpr std::uint64_t kMaxGeneratedOctreeCells = std::uint64_t{1} << 22;

// Cells of edge `resolution` (m) in the bounding box of `object`: what BuildOctree visits for it.
// Saturates at UINT64_MAX for absurd sizes instead of overflowing.
std::uint64_t CountCandidateCells(const StaticObject& object, double resolution);

// True when the bounding box of `object` lies inside the range an OctoMap of this resolution can
// address (|coordinate| < 32768 * resolution on every axis).
bool FitsOctreeRange(const StaticObject& object, double resolution);

// Marks as occupied every cell (of edge `resolution`, m) whose centre lies inside one of the
// objects' shapes, and prunes the tree. Deterministic. Throws std::invalid_argument when the
// resolution is not positive, an object lies outside the octree's range (FitsOctreeRange) or the
// objects' cells exceed kMaxGeneratedOctreeCells, before allocating anything.
std::unique_ptr<octomap::OcTree> BuildOctree(const std::vector<StaticObject>& objects,
                                             double resolution);

// Number of occupied leaves, counting a pruned leaf at depth d as 8^(16-d) cells.
std::size_t CountOccupiedCells(const octomap::OcTree& tree);

}  // namespace sortie::world
