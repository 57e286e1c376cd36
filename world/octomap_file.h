// Binary OctoMap files (.bt, as written by octomap::OcTree::writeBinary), read defensively: the
// header and the whole node stream are checked before OctoMap sees them, because OctoMap's own
// reader trusts its input (it recurses once per node pair without a depth limit, reads past the
// end of a truncated file into uninitialised bytes, and takes any resolution).
//
// The format: the line "# Octomap OcTree binary file", further "#" comment lines, the header
// lines `id OcTree`, `size N` (number of nodes), `res R` (leaf edge, m) and `data`, then the
// nodes in depth-first order, two bytes per inner node holding two bits per child (00 absent,
// 01 occupied leaf, 10 free leaf, 11 inner node). Leaves are at most 16 levels below the root.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace octomap {
class OcTree;
}

namespace sortie::world {

inline constexpr std::size_t kMaxOctomapFileBytes = std::size_t{16} << 20;  // 16 MiB
inline constexpr std::size_t kMaxOctomapNodes = std::size_t{1} << 22;       // 4194304 nodes
inline constexpr double kMinOctomapResolution = 0.005;                      // m
inline constexpr double kMaxOctomapResolution = 1.0;                        // m

// The tree in `bytes` (the whole content of a .bt file), or nullptr with `*error` saying what is
// wrong: not an OctoMap binary file, a missing or malformed header line, an id other than OcTree,
// a resolution outside [kMinOctomapResolution, kMaxOctomapResolution], more than
// kMaxOctomapNodes nodes, a node deeper than 16 levels, node data that ends early (a truncated
// file) or continues after the tree, or a node count that differs from the header's `size`.
std::unique_ptr<octomap::OcTree> ParseOctomapBinary(std::string_view bytes, std::string* error);

}  // namespace sortie::world
