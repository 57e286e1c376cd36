#include "world/collision_world.h"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "base/check.h"

namespace sortie::world {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::shared_ptr<fcl::CollisionGeometryd> MakeGeometry(const Shape& shape) {
  switch (shape.kind) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(2.0 * shape.half_extents);
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case ShapeKind::kSphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
    case ShapeKind::kCapsule:
      return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
  }
  SORTIE_CHECK(false, "unknown shape kind");
}

// One FCL shape with its pose and bounding box.
struct Placed {
  Shape shape;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Aabb box;

  void SetPose(const Eigen::Isometry3d& new_pose) {
    pose = new_pose;
    box = ComputeAabb(shape, pose);
  }
};

Placed MakePlaced(const Shape& shape, const Eigen::Isometry3d& pose) {
  Placed placed;
  placed.shape = shape;
  placed.geometry = MakeGeometry(shape);
  placed.SetPose(pose);
  return placed;
}

// Signed distance between two FCL geometries: GJK distance when apart, minus the penetration
// depth of the deepest contact when overlapping.
ShapeDistanceResult GeometryDistance(const fcl::CollisionGeometryd& a,
                                     const Eigen::Isometry3d& pose_a,
                                     const fcl::CollisionGeometryd& b,
                                     const Eigen::Isometry3d& pose_b) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = fcl::GST_INDEP;
  fcl::DistanceResultd result;
  const double distance = fcl::distance(&a, pose_a, &b, pose_b, request, result);
  ShapeDistanceResult answer;
  if (distance > 0.0) {
    answer.distance = distance;
    answer.point_a = result.nearest_points[0];
    answer.point_b = result.nearest_points[1];
    return answer;
  }
  fcl::CollisionRequestd collision_request;
  collision_request.enable_contact = true;
  collision_request.num_max_contacts = 8;
  collision_request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd collision_result;
  fcl::collide(&a, pose_a, &b, pose_b, collision_request, collision_result);
  double depth = 0.0;
  for (std::size_t i = 0; i < collision_result.numContacts(); ++i) {
    const fcl::Contactd& contact = collision_result.getContact(i);
    if (contact.penetration_depth >= depth) {
      depth = contact.penetration_depth;
      answer.point_a = contact.pos;
      answer.point_b = contact.pos;
    }
  }
  answer.distance = -depth;
  return answer;
}

// A static bounding-volume hierarchy over the occupied OctoMap leaves (axis-aligned cubes).
// fcl::OcTree is not used: its distance queries are wrong in FCL 0.7 (fcl issues #639, #640).
class CellTree {
 public:
  void Build(const octomap::OcTree& tree) {
    cells_.clear();
    nodes_.clear();
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const octomap::point3d centre = it.getCoordinate();
      cells_.push_back({Eigen::Vector3d(centre.x(), centre.y(), centre.z()), 0.5 * it.getSize()});
    }
    // Keep the order independent of octomap's traversal: sort by centre.
    std::sort(cells_.begin(), cells_.end(), [](const Cell& a, const Cell& b) {
      return std::tie(a.centre.x(), a.centre.y(), a.centre.z()) <
             std::tie(b.centre.x(), b.centre.y(), b.centre.z());
    });
    if (cells_.empty()) return;
    nodes_.reserve(2 * cells_.size() / kLeafSize + 8);
    nodes_.push_back({});
    FillNode(0, 0, static_cast<int>(cells_.size()));
  }

  bool empty() const { return cells_.empty(); }
  std::size_t size() const { return cells_.size(); }

  // Calls visit(cell_box_centre, half_size) for every cell whose box passes `accept_box`, in
  // near-first order; visit returns false to stop. accept_box(aabb) returns a lower bound of the
  // distance (or +inf to prune) and is re-checked against `*bound` as it shrinks.
  template <typename LowerBound, typename Visit>
  void Traverse(const LowerBound& lower_bound, const Visit& visit, const double* bound) const {
    if (cells_.empty()) return;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
      if (lower_bound(node.box) > *bound) continue;
      if (node.count > 0) {
        for (int i = node.first; i < node.first + node.count; ++i) {
          const Cell& cell = cells_[static_cast<std::size_t>(i)];
          const Aabb box{cell.centre - Eigen::Vector3d::Constant(cell.half_size),
                         cell.centre + Eigen::Vector3d::Constant(cell.half_size)};
          if (lower_bound(box) > *bound) continue;
          if (!visit(cell.centre, cell.half_size)) return;
        }
        continue;
      }
      const double left = lower_bound(nodes_[static_cast<std::size_t>(node.first)].box);
      const double right = lower_bound(nodes_[static_cast<std::size_t>(node.first + 1)].box);
      SORTIE_CHECK(top + 2 <= 128, "cell tree too deep");
      // Push the farther child first so that the nearer one is visited first.
      if (left <= right) {
        stack[top++] = node.first + 1;
        stack[top++] = node.first;
      } else {
        stack[top++] = node.first;
        stack[top++] = node.first + 1;
      }
    }
  }

 private:
  struct Cell {
    Eigen::Vector3d centre;
    double half_size;
  };
  struct Node {
    Aabb box;
    int first = 0;  // leaf: first cell; inner: index of the left child (right = first + 1)
    int count = 0;  // cells in a leaf, 0 for inner nodes
  };
  static constexpr int kLeafSize = 4;

  void FillNode(int index, int begin, int end) {
    Aabb box{Eigen::Vector3d::Constant(kInfinity), Eigen::Vector3d::Constant(-kInfinity)};
    for (int i = begin; i < end; ++i) {
      const Cell& cell = cells_[static_cast<std::size_t>(i)];
      box.min = box.min.cwiseMin(cell.centre - Eigen::Vector3d::Constant(cell.half_size));
      box.max = box.max.cwiseMax(cell.centre + Eigen::Vector3d::Constant(cell.half_size));
    }
    nodes_[static_cast<std::size_t>(index)].box = box;
    if (end - begin <= kLeafSize) {
      nodes_[static_cast<std::size_t>(index)].first = begin;
      nodes_[static_cast<std::size_t>(index)].count = end - begin;
      return;
    }
    int axis = 0;
    (box.max - box.min).maxCoeff(&axis);
    const int middle = begin + (end - begin) / 2;
    std::nth_element(cells_.begin() + begin, cells_.begin() + middle, cells_.begin() + end,
                     [axis](const Cell& a, const Cell& b) {
                       return a.centre[axis] < b.centre[axis] ||
                              (a.centre[axis] == b.centre[axis] &&
                               std::tie(a.centre.x(), a.centre.y(), a.centre.z()) <
                                   std::tie(b.centre.x(), b.centre.y(), b.centre.z()));
                     });
    const int left = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    nodes_.push_back({});
    FillNode(left, begin, middle);
    FillNode(left + 1, middle, end);
    nodes_[static_cast<std::size_t>(index)].first = left;
  }

  std::vector<Cell> cells_;
  std::vector<Node> nodes_;
};

}  // namespace

struct CollisionWorld::Impl {
  RobotDescription robot;
  std::array<Shape, kRobotPartCount> part_shapes;
  std::array<std::shared_ptr<fcl::CollisionGeometryd>, kRobotPartCount> part_geometries;
  std::vector<StaticObject> statics;
  std::vector<Placed> static_placed;
  int floor_index = -1;
  std::vector<std::string> package_names;
  std::vector<Placed> packages;
  std::optional<int> carried;
  Eigen::Isometry3d carried_in_gripper = Eigen::Isometry3d::Identity();
  std::shared_ptr<const octomap::OcTree> octree;
  CellTree cells;
  std::shared_ptr<fcl::CollisionGeometryd> cell_geometry;  // unit cube, scaled per query
  double cell_half_size = 0.0;

  // The robot's placed parts for a configuration: four parts plus the carried package.
  struct RobotParts {
    std::array<Placed, kRobotPartCount + 1> parts;
    int count = kRobotPartCount;
  };

  RobotParts Place(const RobotConfiguration& config) const {
    RobotParts result;
    const std::array<Eigen::Isometry3d, kRobotPartCount> poses = RobotPartPoses(robot, config);
    for (int i = 0; i < kRobotPartCount; ++i) {
      Placed& part = result.parts[static_cast<std::size_t>(i)];
      part.shape = part_shapes[static_cast<std::size_t>(i)];
      part.geometry = part_geometries[static_cast<std::size_t>(i)];
      part.SetPose(poses[static_cast<std::size_t>(i)]);
    }
    if (carried) {
      // The gripper frame is the forearm end: the gripper cylinder's pose moved to its base.
      Eigen::Isometry3d gripper = poses[static_cast<std::size_t>(RobotPart::kGripper)];
      gripper.translation() -= gripper.linear().col(2) * (0.5 * robot.gripper_length);
      Placed& payload = result.parts[kRobotPartCount];
      const Placed& package = packages[static_cast<std::size_t>(*carried)];
      payload.shape = package.shape;
      payload.geometry = package.geometry;
      payload.SetPose(gripper * carried_in_gripper);
      result.count = kRobotPartCount + 1;
    }
    return result;
  }

  // Cube geometry for octree cells of the given half size (pruned leaves are larger).
  std::shared_ptr<fcl::CollisionGeometryd> CellGeometry(double half_size) const {
    if (std::abs(half_size - cell_half_size) < 1e-12) return cell_geometry;
    return std::make_shared<fcl::Boxd>(2 * half_size, 2 * half_size, 2 * half_size);
  }

  // Nearest obstacle to one placed shape, skipping pairs whose bounding boxes are farther than
  // `best`. `part` and `payload` label the result. `skip_package` is the carried one.
  void NearestTo(const Placed& shape, const QueryOptions& options, std::optional<RobotPart> part,
                 bool payload, DistanceResult& best) const {
    for (std::size_t i = 0; i < static_placed.size(); ++i) {
      if (!options.include_floor && static_cast<int>(i) == floor_index) continue;
      const Placed& object = static_placed[i];
      if (shape.box.DistanceTo(object.box) > best.distance) continue;
      const ShapeDistanceResult d =
          GeometryDistance(*shape.geometry, shape.pose, *object.geometry, object.pose);
      if (d.distance < best.distance) {
        best = {d.distance,
                ObstacleKind::kStatic,
                static_cast<int>(i),
                statics[i].name,
                part,
                payload,
                d.point_a,
                d.point_b};
      }
    }
    if (options.include_packages) {
      for (std::size_t i = 0; i < packages.size(); ++i) {
        if (carried && static_cast<int>(i) == *carried) continue;
        const Placed& object = packages[i];
        if (shape.box.DistanceTo(object.box) > best.distance) continue;
        const ShapeDistanceResult d =
            GeometryDistance(*shape.geometry, shape.pose, *object.geometry, object.pose);
        if (d.distance < best.distance) {
          best = {d.distance,
                  ObstacleKind::kPackage,
                  static_cast<int>(i),
                  package_names[i],
                  part,
                  payload,
                  d.point_a,
                  d.point_b};
        }
      }
    }
    if (options.include_octomap && !cells.empty()) {
      const Aabb& box = shape.box;
      double bound = best.distance;
      cells.Traverse([&box](const Aabb& node) { return box.DistanceTo(node); },
                     [&](const Eigen::Vector3d& centre, double half_size) {
                       Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
                       pose.translation() = centre;
                       const ShapeDistanceResult d = GeometryDistance(
                           *shape.geometry, shape.pose, *CellGeometry(half_size), pose);
                       if (d.distance < best.distance) {
                         best = {d.distance, ObstacleKind::kOctomapCell,
                                 -1,         "octomap",
                                 part,       payload,
                                 d.point_a,  d.point_b};
                         bound = best.distance;
                       }
                       return true;
                     },
                     &bound);
    }
  }

  // True when some obstacle is within `margin` of the shape.
  bool Near(const Placed& shape, double margin, const QueryOptions& options,
            bool skip_packages) const {
    const Aabb inflated = shape.box.Inflated(margin);
    for (std::size_t i = 0; i < static_placed.size(); ++i) {
      if (!options.include_floor && static_cast<int>(i) == floor_index) continue;
      const Placed& object = static_placed[i];
      if (!inflated.Overlaps(object.box)) continue;
      if (GeometryDistance(*shape.geometry, shape.pose, *object.geometry, object.pose).distance <=
          margin) {
        return true;
      }
    }
    if (options.include_packages && !skip_packages) {
      for (std::size_t i = 0; i < packages.size(); ++i) {
        if (carried && static_cast<int>(i) == *carried) continue;
        const Placed& object = packages[i];
        if (!inflated.Overlaps(object.box)) continue;
        if (GeometryDistance(*shape.geometry, shape.pose, *object.geometry, object.pose).distance <=
            margin) {
          return true;
        }
      }
    }
    if (options.include_octomap && !cells.empty()) {
      bool hit = false;
      const double bound = std::max(margin, 0.0);
      cells.Traverse(
          [&shape](const Aabb& node) { return shape.box.DistanceTo(node); },
          [&](const Eigen::Vector3d& centre, double half_size) {
            Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
            pose.translation() = centre;
            if (GeometryDistance(*shape.geometry, shape.pose, *CellGeometry(half_size), pose)
                    .distance <= margin) {
              hit = true;
              return false;
            }
            return true;
          },
          &bound);
      if (hit) return true;
    }
    return false;
  }

  void SetOctree(std::shared_ptr<const octomap::OcTree> tree) {
    octree = std::move(tree);
    cells = CellTree();
    if (octree) {
      cells.Build(*octree);
      cell_half_size = 0.5 * octree->getResolution();
      cell_geometry =
          std::make_shared<fcl::Boxd>(2 * cell_half_size, 2 * cell_half_size, 2 * cell_half_size);
    }
  }
};

CollisionWorld::CollisionWorld(const WorldDescription& world,
                               std::shared_ptr<const octomap::OcTree> octree)
    : impl_(std::make_unique<Impl>()) {
  impl_->robot = world.robot;
  impl_->part_shapes = RobotPartShapes(world.robot);
  for (int i = 0; i < kRobotPartCount; ++i) {
    impl_->part_geometries[static_cast<std::size_t>(i)] =
        MakeGeometry(impl_->part_shapes[static_cast<std::size_t>(i)]);
  }
  impl_->statics = world.AllStaticObjects();
  for (std::size_t i = 0; i < impl_->statics.size(); ++i) {
    const StaticObject& object = impl_->statics[i];
    impl_->static_placed.push_back(MakePlaced(object.shape, object.pose));
    if (object.name == "floor") impl_->floor_index = static_cast<int>(i);
  }
  for (const Package& package : world.packages) {
    impl_->package_names.push_back(package.name);
    impl_->packages.push_back(MakePlaced(Shape::Box(package.size), package.pose));
  }
  impl_->SetOctree(std::move(octree));
}

CollisionWorld::CollisionWorld(const WorldDescription& world)
    : CollisionWorld(world, LoadOctomap(world)) {}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

void CollisionWorld::SetPackagePose(int package_index, const Eigen::Isometry3d& pose) {
  SORTIE_CHECK(package_index >= 0 && package_index < static_cast<int>(impl_->packages.size()),
               "package index out of range");
  impl_->packages[static_cast<std::size_t>(package_index)].SetPose(pose);
}

void CollisionWorld::SetCarriedPackage(std::optional<int> package_index,
                                       const Eigen::Isometry3d& package_in_gripper) {
  if (package_index) {
    SORTIE_CHECK(*package_index >= 0 && *package_index < static_cast<int>(impl_->packages.size()),
                 "package index out of range");
  }
  impl_->carried = package_index;
  impl_->carried_in_gripper = package_in_gripper;
}

void CollisionWorld::SetOctree(std::shared_ptr<const octomap::OcTree> octree) {
  impl_->SetOctree(std::move(octree));
}

DistanceResult CollisionWorld::Distance(const RobotConfiguration& config,
                                        const QueryOptions& options) const {
  const Impl::RobotParts robot = impl_->Place(config);
  DistanceResult best;
  best.distance = kInfinity;
  // Parts ordered by their nearest bounding-box gap would prune more; the parts are few.
  for (int i = 0; i < robot.count; ++i) {
    const bool payload = i == kRobotPartCount;
    impl_->NearestTo(robot.parts[static_cast<std::size_t>(i)], options,
                     payload ? std::nullopt : std::optional<RobotPart>(static_cast<RobotPart>(i)),
                     payload, best);
  }
  return best;
}

bool CollisionWorld::InCollision(const RobotConfiguration& config, double margin,
                                 const QueryOptions& options) const {
  const Impl::RobotParts robot = impl_->Place(config);
  for (int i = 0; i < robot.count; ++i) {
    if (impl_->Near(robot.parts[static_cast<std::size_t>(i)], margin, options, false)) return true;
  }
  return false;
}

ClearanceResult CollisionWorld::Clearance(std::span<const RobotConfiguration> samples,
                                          double margin, const QueryOptions& options) const {
  ClearanceResult result;
  result.minimum_distance = kInfinity;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ++result.samples_checked;
    if (InCollision(samples[i], margin, options)) {
      result.clear = false;
      result.first_colliding_sample = static_cast<int>(i);
      result.first_collision = Distance(samples[i], options);
      result.minimum_distance = std::min(result.minimum_distance, result.first_collision.distance);
      return result;
    }
  }
  // Clear: every sample is farther than the margin; report the smallest distance only when
  // asked for it through Distance() (computing it costs far more than the boolean test).
  result.minimum_distance = samples.empty() ? kInfinity : margin;
  return result;
}

bool CollisionWorld::Crashed(const RobotConfiguration& config, double tolerance) const {
  const Impl::RobotParts robot = impl_->Place(config);
  QueryOptions options;
  for (int i = 0; i < robot.count; ++i) {
    // The gripper and what it carries touch things by design (plates, the table's edge, the
    // slot): as in Simulation, only the body and the arm links can crash.
    if (i == static_cast<int>(RobotPart::kGripper) || i == kRobotPartCount) continue;
    if (impl_->Near(robot.parts[static_cast<std::size_t>(i)], -tolerance, options, false)) {
      return true;
    }
  }
  return false;
}

DistanceResult CollisionWorld::ShapeDistance(const Shape& shape, const Eigen::Isometry3d& pose,
                                             const QueryOptions& options) const {
  DistanceResult best;
  best.distance = kInfinity;
  impl_->NearestTo(MakePlaced(shape, pose), options, std::nullopt, false, best);
  return best;
}

const std::vector<StaticObject>& CollisionWorld::StaticObjects() const { return impl_->statics; }
const RobotDescription& CollisionWorld::robot() const { return impl_->robot; }
const octomap::OcTree* CollisionWorld::octree() const { return impl_->octree.get(); }

ShapeDistanceResult SignedDistance(const Shape& a, const Eigen::Isometry3d& pose_a, const Shape& b,
                                   const Eigen::Isometry3d& pose_b) {
  return GeometryDistance(*MakeGeometry(a), pose_a, *MakeGeometry(b), pose_b);
}

}  // namespace sortie::world
