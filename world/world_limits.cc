#include "world/world_limits.h"

#include <octomap/OcTree.h>

#include <sstream>
#include <string>

#include "world/collision_world.h"
#include "world/octree_builder.h"

namespace sortie::world {
namespace {

[[noreturn]] void Fail(const WorldDescription& world, const toml::table& root,
                       const std::string& key, const std::string& message) {
  int line = 0;
  int column = 0;
  if (const toml::node* node = toml::at_path(root, key).node()) {
    line = static_cast<int>(node->source().begin.line);
    column = static_cast<int>(node->source().begin.column);
  }
  throw WorldFileError(world.source, key, message, line, column);
}

void CheckCount(const WorldDescription& world, const toml::table& root, const std::string& key,
                std::size_t count, std::size_t limit) {
  if (count > limit) {
    Fail(world, root, key + "[" + std::to_string(limit) + "]",
         "expected at most " + std::to_string(limit) + " [[" + key + "]] entries, found " +
             std::to_string(count));
  }
}

std::string Metres(double value) {
  std::ostringstream out;
  out << value << " m";
  return out.str();
}

// The body box at the start pose against statics, packages and (when given) the octree.
DistanceResult StartPoseDistance(const WorldDescription& world,
                                 std::shared_ptr<const octomap::OcTree> tree, bool octree_only) {
  const CollisionWorld collision(world, std::move(tree));
  QueryOptions options;
  options.include_floor = !octree_only;
  options.include_packages = !octree_only;
  options.include_octomap = octree_only;
  return collision.ShapeDistance(Shape::Box(2.0 * world.robot.body_half_extents), world.start_pose,
                                 options);
}

std::string OverlapMessage(const WorldDescription& world, const DistanceResult& result) {
  const Eigen::Vector3d size = 2.0 * world.robot.body_half_extents;
  std::ostringstream out;
  out << "the robot's body (" << size.x() << " x " << size.y() << " x " << size.z()
      << " m) at the start pose overlaps ";
  if (result.obstacle_kind == ObstacleKind::kOctomapCell) {
    out << "an occupied OctoMap cell";
  } else {
    out << (result.obstacle_kind == ObstacleKind::kPackage ? "package \"" : "\"")
        << result.obstacle_name << "\"";
  }
  out << " by " << Metres(-result.distance) << "; expected a free start pose";
  return out.str();
}

}  // namespace

void CheckWorldLimits(const WorldDescription& world, const toml::table& root) {
  for (const auto& [key, corner] :
       {std::pair{"room.min", world.room.min}, std::pair{"room.max", world.room.max}}) {
    if ((corner.array().abs() > kMaxRoomCoordinate).any()) {
      Fail(world, root, key,
           "expected coordinates within +-" + Metres(kMaxRoomCoordinate) + " of the origin");
    }
  }
  // Everything else within the same +-1 km (of the origin, not of the room), so that no later
  // computation (OctoMap keys, camera pixels, FCL) meets coordinates of 1e300.
  auto check_point = [&](const std::string& key, const Eigen::Vector3d& point) {
    if (!((point.array().abs() <= kMaxRoomCoordinate).all())) {
      Fail(world, root, key,
           "expected a position within +-" + Metres(kMaxRoomCoordinate) + " of the origin");
    }
  };
  auto check_object = [&](const std::string& key, const StaticObject& object) {
    const Aabb box = ComputeAabb(object.shape, object.pose);
    check_point(key, box.min);
    check_point(key, box.max);
  };
  for (std::size_t i = 0; i < world.statics.size() && i < kMaxWorldObjects; ++i) {
    check_object("objects[" + std::to_string(i) + "]", world.statics[i]);
  }
  for (std::size_t i = 0; i < world.slots.size() && i < kMaxWorldSlots; ++i) {
    const std::string key = "slots[" + std::to_string(i) + "]";
    check_point(key + ".position", world.slots[i].pose.translation());
    if (world.slots[i].marker) {
      check_point(key + ".marker.position", world.slots[i].marker->pose.translation());
    }
  }
  for (std::size_t i = 0; i < world.markers.size() && i < kMaxWorldMarkers; ++i) {
    check_point("markers[" + std::to_string(i) + "].position", world.markers[i].pose.translation());
  }
  if (world.octomap && !world.octomap->file) {
    for (std::size_t i = 0; i < world.octomap->generated_from.size() && i < kMaxWorldObjects; ++i) {
      check_object("octomap.boxes[" + std::to_string(i) + "]", world.octomap->generated_from[i]);
    }
  }
  CheckCount(world, root, "objects", world.statics.size(), kMaxWorldObjects);
  CheckCount(world, root, "slots", world.slots.size(), kMaxWorldSlots);
  CheckCount(world, root, "packages", world.packages.size(), kMaxWorldPackages);
  CheckCount(world, root, "markers", world.markers.size(), kMaxWorldMarkers);

  if (world.octomap && !world.octomap->file) {
    const OctomapSource& source = *world.octomap;
    CheckCount(world, root, "octomap.boxes", source.generated_from.size(), kMaxWorldObjects);
    std::uint64_t cells = 0;
    for (std::size_t i = 0; i < source.generated_from.size(); ++i) {
      const StaticObject& box = source.generated_from[i];
      const std::string key = "octomap.boxes[" + std::to_string(i) + "]";
      if (!FitsOctreeRange(box, source.resolution)) {
        Fail(world, root, key,
             "expected a box within the OctoMap's range, +-" + Metres(32767.0 * source.resolution) +
                 " of the origin at resolution " + Metres(source.resolution));
      }
      const std::uint64_t box_cells = CountCandidateCells(box, source.resolution);
      cells += std::min(box_cells, kMaxGeneratedOctreeCells + 1);
      if (cells > kMaxGeneratedOctreeCells) {
        std::ostringstream out;
        out << "the boxes up to this one span more than " << kMaxGeneratedOctreeCells
            << " cells of " << Metres(source.resolution)
            << " (the limit of generated OctoMaps); use a coarser octomap.resolution or smaller "
               "boxes";
        Fail(world, root, key, out.str());
      }
    }
  }

  const DistanceResult start = StartPoseDistance(world, nullptr, false);
  if (start.distance < -kStartPoseTolerance) {
    Fail(world, root, "start.position", OverlapMessage(world, start));
  }
}

void CheckStartPoseClearOfOctomap(const WorldDescription& world,
                                  std::shared_ptr<const octomap::OcTree> tree) {
  if (tree == nullptr) return;
  const DistanceResult start = StartPoseDistance(world, std::move(tree), true);
  if (start.distance < -kStartPoseTolerance) {
    throw WorldFileError(world.source, "start.position", OverlapMessage(world, start));
  }
}

}  // namespace sortie::world
