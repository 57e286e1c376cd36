// The shipped OctoMap missions/worlds/cluttered.bt is generated from the primitives below. This
// test checks that the file matches them cell for cell; run it with SORTIE_WRITE_WORLD_ASSETS=1
// to regenerate the file after changing them.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <tuple>

#include "tests/world/world_test_helpers.h"
#include "world/octree_builder.h"
#include "world/world_file.h"

namespace sortie::world {
namespace {

std::vector<StaticObject> ClutterPrimitives() {
  std::vector<StaticObject> objects;
  auto add = [&objects](const std::string& name, const Shape& shape,
                        const Eigen::Isometry3d& pose) {
    objects.push_back({name, shape, pose, 0.8});
  };
  // A wall across the room at x = 0.5 with a 1.2 m wide, 2 m high doorway centred at y = 0.
  add("wall_south", Shape::Box({0.1, 2.4, 2.5}), MakePose({0.5, -1.8, 1.25}));
  add("wall_north", Shape::Box({0.1, 2.4, 2.5}), MakePose({0.5, 1.8, 1.25}));
  add("lintel", Shape::Box({0.1, 1.2, 0.5}), MakePose({0.5, 0.0, 2.25}));
  // Pillars and crates on both sides.
  add("pillar_1", Shape::Cylinder(0.15, 2.5), MakePose({-1.0, 0.8, 1.25}));
  add("pillar_2", Shape::Cylinder(0.15, 2.5), MakePose({1.5, -1.0, 1.25}));
  add("crate_1", Shape::Box({0.5, 0.5, 0.5}), MakePose({-1.8, 1.5, 0.25}, 0.0, 0.0, 0.4));
  add("crate_2", Shape::Box({0.6, 0.4, 0.8}), MakePose({1.4, 0.9, 0.4}));
  add("ball", Shape::Sphere(0.3), MakePose({-0.5, -0.6, 1.6}));
  return objects;
}

std::set<std::tuple<double, double, double, double>> Cells(const octomap::OcTree& tree) {
  std::set<std::tuple<double, double, double, double>> cells;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) {
      cells.insert({it.getX(), it.getY(), it.getZ(), it.getSize()});
    }
  }
  return cells;
}

TEST(WorldAssetsTest, ShippedClutteredOctomapMatchesItsPrimitives) {
  const std::filesystem::path path = testing::WorldsDir() / "cluttered.bt";
  std::unique_ptr<octomap::OcTree> generated = BuildOctree(ClutterPrimitives(), 0.05);
  if (std::getenv("SORTIE_WRITE_WORLD_ASSETS") != nullptr) {
    std::ofstream out(path, std::ios::binary);
    ASSERT_TRUE(generated->writeBinary(out));
  }
  const WorldDescription world = LoadWorldFile(testing::WorldsDir() / "cluttered.toml");
  const std::shared_ptr<const octomap::OcTree> shipped = LoadOctomap(world);
  ASSERT_NE(shipped, nullptr);
  EXPECT_EQ(Cells(*shipped), Cells(*generated));
  EXPECT_LT(std::filesystem::file_size(path), 1u << 20);
}

}  // namespace
}  // namespace sortie::world
