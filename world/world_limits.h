// Limits and whole-world checks applied when a world file is loaded (LoadWorldFile, LoadOctomap),
// so that no world file can crash sortie, exhaust its memory or start a trial in a state that
// makes no sense. The limits are documented in missions/worlds/README.md.
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <memory>

#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

inline constexpr std::size_t kMaxWorldFileBytes = std::size_t{1} << 20;  // 1 MiB of TOML
inline constexpr std::size_t kMaxWorldObjects = 1000;  // [[objects]], and [[octomap.boxes]]
inline constexpr std::size_t kMaxWorldSlots = 100;     // [[slots]]
inline constexpr std::size_t kMaxWorldPackages = 100;  // [[packages]]
inline constexpr std::size_t kMaxWorldMarkers = 1000;  // [[markers]]
inline constexpr double kMaxRoomCoordinate = 1000.0;   // m: the room lies within +-1 km
// The robot's body may overlap an obstacle at its start pose by at most this much (m): resting
// on the floor or on a landing pad is contact, not a crash (as CollisionWorld::Crashed).
inline constexpr double kStartPoseTolerance = 0.005;

// Checks a parsed world against the limits above, its [[octomap.boxes]] against the octree's
// addressable range and kMaxGeneratedOctreeCells (world/octree_builder.h), and its start pose
// against the static objects (floor and walls included) and the packages. `root` is the parsed
// document, for the line and column of the offending key. Throws WorldFileError.
void CheckWorldLimits(const WorldDescription& world, const toml::table& root);

// Throws WorldFileError (key "start.position") when the robot's body at the world's start pose
// overlaps an occupied cell of `tree` by more than kStartPoseTolerance.
void CheckStartPoseClearOfOctomap(const WorldDescription& world,
                                  std::shared_ptr<const octomap::OcTree> tree);

}  // namespace sortie::world
