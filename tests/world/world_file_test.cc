#include "world/world_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <string>

#include "tests/world/world_test_helpers.h"
#include "world/octree_builder.h"

namespace sortie::world {
namespace {

using ::testing::HasSubstr;
using testing::WorldsDir;

const char* kMinimal = R"(
name = "minimal"
[room]
min = [-2.0, -2.0, 0.0]
max = [2.0, 2.0, 2.5]
[start]
position = [0.0, 0.0, 0.15]
[[slots]]
id = 7
position = [1.0, 1.0, 0.5]
[[packages]]
name = "a"
size = [0.1, 0.1, 0.1]
mass = 0.15
position = [0.0, 1.0, 0.05]
marker = { id = 3 }
destination_slot = 7
)";

// Parses kMinimal with `line` replaced by `replacement` and returns the error.
WorldFileError ErrorFor(const std::string& text) {
  try {
    ParseWorldFile(text, "worlds/test.toml");
  } catch (const WorldFileError& error) {
    return error;
  }
  ADD_FAILURE() << "expected a WorldFileError";
  return WorldFileError("", "", "");
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(WorldFileTest, ShippedWarehouseHasFourPackagesAndFourSlotsOnTwoLevels) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "warehouse.toml");
  EXPECT_EQ(world.name, "warehouse");
  ASSERT_EQ(world.packages.size(), 4u);
  ASSERT_EQ(world.slots.size(), 4u);
  EXPECT_DOUBLE_EQ(world.FindSlot(1)->pose.translation().z(), 0.6);
  EXPECT_DOUBLE_EQ(world.FindSlot(3)->pose.translation().z(), 1.2);
  for (const Package& package : world.packages) {
    EXPECT_GE(package.mass, 0.12);
    EXPECT_LE(package.mass, 0.17);
    EXPECT_NE(world.FindSlot(package.destination_slot), nullptr);
    EXPECT_EQ(world.FindPackageByMarker(package.marker_id), &package);
  }
  // Package 1's plate: on the -x face, 2 cm below its centre, normal along -x.
  const Package& first = world.packages[0];
  EXPECT_EQ(first.plate_face, BoxFace::kMinusX);
  EXPECT_TRUE(first.plate_in_package.translation().isApprox(Eigen::Vector3d(-0.075, 0, -0.02)));
  EXPECT_TRUE(first.plate_in_package.linear().col(2).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(first.marker_in_package.translation().isApprox(Eigen::Vector3d(-0.075, 0, 0.03)));
  // Slot markers face the robot (-x).
  EXPECT_TRUE(
      world.FindSlot(2)->marker->pose.linear().col(2).isApprox(-Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_EQ(world.FindSlot(2)->marker->id, 102);
  // Room 6 x 6 x 3 m: explicit objects plus floor, four walls and the ceiling.
  EXPECT_EQ(world.AllStaticObjects().size(), world.statics.size() + 6);
  EXPECT_FALSE(world.octomap.has_value());
}

TEST(WorldFileTest, ShippedClutteredWorldLoadsItsOctomapRelativeToTheWorldFile) {
  const WorldDescription world = LoadWorldFile(WorldsDir() / "cluttered.toml");
  ASSERT_TRUE(world.octomap.has_value());
  ASSERT_TRUE(world.octomap->file.has_value());
  EXPECT_EQ(*world.octomap->file, WorldsDir() / "cluttered.bt");
  const std::shared_ptr<const octomap::OcTree> tree = LoadOctomap(world);
  ASSERT_NE(tree, nullptr);
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.05);
  EXPECT_GT(CountOccupiedCells(*tree), 1000u);
}

TEST(WorldFileTest, MinimalWorldParsesWithDefaults) {
  const WorldDescription world = ParseWorldFile(kMinimal, "worlds/test.toml");
  EXPECT_EQ(world.packages.at(0).plate_face, BoxFace::kMinusX);
  EXPECT_TRUE(world.InPickArea(Eigen::Vector3d(5.0, 5.0, 5.0)));  // no pick_area: everywhere
  EXPECT_DOUBLE_EQ(world.packages.at(0).plate_size, 0.06);
  EXPECT_DOUBLE_EQ(world.slots.at(0).footprint.x(), 0.3);
  EXPECT_TRUE(world.room.walls);
  EXPECT_DOUBLE_EQ(world.robot.body_mass, 2.4);
}

TEST(WorldFileTest, PackageMassOutOfRangeNamesFileKeyLineAndValue) {
  const WorldFileError error = ErrorFor(Replace(kMinimal, "mass = 0.15", "mass = 0.35"));
  EXPECT_EQ(error.file(), "worlds/test.toml");
  EXPECT_EQ(error.key(), "packages[0].mass");
  EXPECT_EQ(error.line(), 14);
  EXPECT_EQ(error.column(), 8);
  EXPECT_THAT(error.message(), HasSubstr("expected a number in [0.01, 0.2] kg, found 0.35"));
  EXPECT_THAT(std::string(error.what()), HasSubstr("worlds/test.toml:14:8: packages[0].mass: "));
}

TEST(WorldFileTest, WrongTypeSaysWhatWasExpectedAndFound) {
  const WorldFileError error =
      ErrorFor(Replace(kMinimal, "size = [0.1, 0.1, 0.1]", "size = \"big\""));
  EXPECT_EQ(error.key(), "packages[0].size");
  EXPECT_THAT(error.message(),
              HasSubstr("expected an array of 3 numbers, found a string (\"big\")"));
}

TEST(WorldFileTest, MissingStartIsReported) {
  const WorldFileError error =
      ErrorFor(Replace(kMinimal, "[start]\nposition = [0.0, 0.0, 0.15]\n", ""));
  EXPECT_EQ(error.key(), "start");
  EXPECT_THAT(error.message(), HasSubstr("missing required key"));
}

TEST(WorldFileTest, UnknownKeyIsReportedWithTheAllowedOnes) {
  const WorldFileError error =
      ErrorFor(Replace(kMinimal, "mass = 0.15", "mass = 0.15\ncolour = 1"));
  EXPECT_EQ(error.key(), "packages[0].colour");
  EXPECT_THAT(error.message(), HasSubstr("unknown key; expected one of: name, size, mass"));
}

TEST(WorldFileTest, DestinationSlotMustExist) {
  const WorldFileError error =
      ErrorFor(Replace(kMinimal, "destination_slot = 7", "destination_slot = 8"));
  EXPECT_EQ(error.key(), "packages[0].destination_slot");
  EXPECT_THAT(error.message(), HasSubstr("found 8 (no such slot)"));
}

TEST(WorldFileTest, PickAreaIsOptionalAndHoldsEveryPackage) {
  EXPECT_FALSE(ParseWorldFile(kMinimal, "worlds/test.toml").pick_area.has_value());
  const std::string with_area = Replace(kMinimal, "[start]",
                                        "[pick_area]\nmin = [-0.5, 0.5, 0.0]\nmax = [0.5, 1.5, "
                                        "0.5]\n[start]");
  const WorldDescription world = ParseWorldFile(with_area, "worlds/test.toml");
  ASSERT_TRUE(world.pick_area.has_value());
  EXPECT_TRUE(world.InPickArea(Eigen::Vector3d(0.0, 1.0, 0.05)));
  EXPECT_FALSE(world.InPickArea(Eigen::Vector3d(0.0, 2.0, 0.05)));

  const WorldFileError outside =
      ErrorFor(Replace(with_area, "position = [0.0, 1.0, 0.05]", "position = [0.0, -1.0, 0.05]"));
  EXPECT_EQ(outside.key(), "packages[0].position");
  EXPECT_THAT(outside.message(), HasSubstr("expected a position inside pick_area"));
  const WorldFileError inverted =
      ErrorFor(Replace(with_area, "max = [0.5, 1.5, 0.5]", "max = [0.5, 0.2, 0.5]"));
  EXPECT_EQ(inverted.key(), "pick_area.max");
  EXPECT_EQ(inverted.line(), 8);
}

TEST(WorldFileTest, DuplicateMarkerIdsAreRejected) {
  const WorldFileError error =
      ErrorFor(std::string(kMinimal) + "[[markers]]\nid = 3\nposition = [0, 0, 1]\n");
  EXPECT_EQ(error.key(), "packages[0].marker.id");  // markers are read first
  EXPECT_THAT(error.message(), HasSubstr("duplicate marker id 3"));
}

TEST(WorldFileTest, PlateLargerThanItsFaceIsRejected) {
  const WorldFileError error = ErrorFor(
      Replace(kMinimal, "marker = { id = 3 }", "marker = { id = 3 }\nplate = { size = 0.2 }"));
  EXPECT_EQ(error.key(), "packages[0].plate.size");
  EXPECT_THAT(error.message(), HasSubstr("to lie on face -x"));
}

TEST(WorldFileTest, TomlSyntaxErrorCarriesLineAndColumn) {
  const WorldFileError error = ErrorFor(Replace(kMinimal, "mass = 0.15", "mass = = 0.15"));
  EXPECT_EQ(error.line(), 14);
  EXPECT_GT(error.column(), 0);
  EXPECT_THAT(error.message(), HasSubstr("TOML syntax error"));
}

TEST(WorldFileTest, MissingFileNamesIt) {
  try {
    LoadWorldFile(WorldsDir() / "no_such_world.toml");
    FAIL() << "expected a WorldFileError";
  } catch (const WorldFileError& error) {
    EXPECT_EQ(error.file(), WorldsDir() / "no_such_world.toml");
    EXPECT_THAT(error.message(), HasSubstr("cannot open"));
  }
}

TEST(WorldFileTest, OctomapBoxesAreVoxelisedAtLoadTime) {
  const WorldDescription world = ParseWorldFile(std::string(kMinimal) + R"(
[octomap]
resolution = 0.1
[[octomap.boxes]]
size = [0.4, 0.4, 0.4]
position = [1.0, -1.0, 0.2]
)",
                                                "worlds/test.toml");
  const std::shared_ptr<const octomap::OcTree> tree = LoadOctomap(world);
  ASSERT_NE(tree, nullptr);
  EXPECT_EQ(CountOccupiedCells(*tree), 64u);  // 4 x 4 x 4 cells of 10 cm
}

TEST(WorldFileTest, MissingOctomapFileNamesTheKey) {
  const WorldDescription world = ParseWorldFile(
      std::string(kMinimal) + "[octomap]\nfile = \"missing.bt\"\n", "worlds/test.toml");
  try {
    LoadOctomap(world);
    FAIL() << "expected a WorldFileError";
  } catch (const WorldFileError& error) {
    EXPECT_EQ(error.key(), "octomap.file");
    EXPECT_THAT(error.message(), HasSubstr("worlds/missing.bt"));
  }
}

}  // namespace
}  // namespace sortie::world
