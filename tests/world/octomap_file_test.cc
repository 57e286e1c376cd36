// ParseOctomapBinary (world/octomap_file.h) on the shipped map and on damaged copies of it: every
// defect OctoMap's own reader would accept, crash on or read out of bounds is a clear error.
#include "world/octomap_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <fstream>
#include <sstream>
#include <string>

#include "tests/world/world_test_helpers.h"
#include "world/octree_builder.h"

namespace sortie::world {
namespace {

using ::testing::HasSubstr;

std::string ShippedBytes() {
  std::ifstream in(testing::WorldsDir() / "cluttered.bt", std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string ErrorFor(const std::string& bytes) {
  std::string error;
  EXPECT_EQ(ParseOctomapBinary(bytes, &error), nullptr);
  return error;
}

std::string Header(const std::string& size, const std::string& res = "0.05") {
  return "# Octomap OcTree binary file\n# comment\nid OcTree\nsize " + size + "\nres " + res +
         "\ndata\n";
}

TEST(OctomapFileTest, ShippedMapParsesToTheSameTreeAsOctomapsReader) {
  const std::string bytes = ShippedBytes();
  std::string error;
  const std::unique_ptr<octomap::OcTree> tree = ParseOctomapBinary(bytes, &error);
  ASSERT_NE(tree, nullptr) << error;
  octomap::OcTree reference(0.1);
  std::istringstream in(bytes);
  ASSERT_TRUE(reference.readBinary(in));
  EXPECT_EQ(tree->size(), reference.size());
  EXPECT_EQ(tree->size(), 16490u);
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.05);
  EXPECT_EQ(CountOccupiedCells(*tree), CountOccupiedCells(reference));
}

TEST(OctomapFileTest, WrittenTreeRoundTrips) {
  StaticObject box{"box", Shape::Box({0.3, 0.2, 0.1}), MakePose({0.5, -0.5, 0.2}), 0.8};
  const std::unique_ptr<octomap::OcTree> built = BuildOctree({box}, 0.02);
  std::ostringstream out;
  ASSERT_TRUE(built->writeBinary(out));
  std::string error;
  const std::unique_ptr<octomap::OcTree> read = ParseOctomapBinary(out.str(), &error);
  ASSERT_NE(read, nullptr) << error;
  EXPECT_EQ(read->size(), built->size());
  EXPECT_EQ(CountOccupiedCells(*read), CountOccupiedCells(*built));
}

TEST(OctomapFileTest, TruncatedOrExtendedDataIsRefused) {
  const std::string bytes = ShippedBytes();
  EXPECT_THAT(ErrorFor(bytes.substr(0, bytes.size() - 1)),
              HasSubstr("the node data ends early, at byte"));
  EXPECT_THAT(ErrorFor(bytes + "x"), HasSubstr("1 byte(s) follow the tree data"));
  EXPECT_THAT(ErrorFor(bytes.substr(0, bytes.find("data\n") + 5)),
              HasSubstr("the header announces 16490 nodes, the data holds 0"));
}

TEST(OctomapFileTest, NodeCountDifferentFromTheHeaderIsRefused) {
  std::string bytes = ShippedBytes();
  bytes.replace(bytes.find("size 16490"), 10, "size 16491");
  EXPECT_THAT(ErrorFor(bytes), HasSubstr("announces 16491 nodes, the data holds 16490"));
}

TEST(OctomapFileTest, TreeDeeperThanSixteenLevelsIsRefusedWithoutDeepRecursion) {
  // Every node claims eight inner children: OctoMap would recurse until the data ran out.
  const std::string bomb = Header("1000") + std::string(4096, '\xff');
  EXPECT_THAT(ErrorFor(bomb), HasSubstr("OctoMap trees are at most 16 levels deep"));
  // One inner child per level: a chain 17 levels deep.
  std::string chain = Header("18");
  for (int level = 0; level < 17; ++level) chain += std::string("\x03\x00", 2);
  chain += std::string("\x02\x00", 2);  // an occupied leaf at the bottom
  EXPECT_THAT(ErrorFor(chain), HasSubstr("node at depth 16 has children"));
}

TEST(OctomapFileTest, NodeCountBeyondTheLimitIsRefused) {
  EXPECT_THAT(ErrorFor(Header("99999999")), HasSubstr("the limit is 4194304"));
}

TEST(OctomapFileTest, MalformedHeadersAreRefused) {
  EXPECT_THAT(ErrorFor("PK\x03\x04 a zip file"), HasSubstr("not a binary OctoMap file"));
  EXPECT_THAT(ErrorFor("# Octomap OcTree binary file\nid OcTree\nsize 1\nres 0.05\n"),
              HasSubstr("without a `data` line"));
  EXPECT_THAT(ErrorFor("# Octomap OcTree binary file\nid ColorOcTree\nsize 1\nres 0.05\ndata\n"),
              HasSubstr("found `id ColorOcTree`"));
  EXPECT_THAT(ErrorFor(Header("12x")),
              HasSubstr("header line 4: expected `size` and a node count"));
  EXPECT_THAT(ErrorFor(Header("1", "0.05m")), HasSubstr("expected `res` and a resolution"));
  EXPECT_THAT(ErrorFor(Header("1", "nan")), HasSubstr("resolution in [0.005, 1] m, found nan"));
  EXPECT_THAT(ErrorFor(Header("1", "1e-9")), HasSubstr("expected a resolution in [0.005, 1] m"));
  EXPECT_THAT(ErrorFor("# Octomap OcTree binary file\nid OcTree\nres 0.05\ndata\n"),
              HasSubstr("lacks its `size` line"));
  EXPECT_THAT(ErrorFor("# Octomap OcTree binary file\nid OcTree\nsize 1\nres 0.05\ncolour red\n"
                       "data\n"),
              HasSubstr("expected `id`, `size`, `res` or `data`, found \"colour red\""));
}

TEST(OctomapFileTest, EmptyTreeIsAccepted) {
  std::string error;
  const std::unique_ptr<octomap::OcTree> tree = ParseOctomapBinary(Header("0"), &error);
  ASSERT_NE(tree, nullptr) << error;
  EXPECT_EQ(tree->size(), 0u);
}

}  // namespace
}  // namespace sortie::world
