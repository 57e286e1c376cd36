// The limits and whole-world checks of world/world_limits.h, through the real readers
// (ParseWorldFile, LoadWorldFile, LoadOctomap) and real files, FIFOs and /dev/zero.
#include "world/world_limits.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tests/world/world_test_helpers.h"
#include "world/octomap_file.h"
#include "world/octree_builder.h"
#include "world/world_file.h"

namespace sortie::world {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* kMinimal = R"(name = "minimal"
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

WorldFileError ParseError(const std::string& text) {
  try {
    ParseWorldFile(text, "worlds/test.toml");
  } catch (const WorldFileError& error) {
    return error;
  }
  ADD_FAILURE() << "expected a WorldFileError";
  return WorldFileError("", "", "");
}

WorldFileError LoadOctomapError(const WorldDescription& world) {
  try {
    LoadOctomap(world);
  } catch (const WorldFileError& error) {
    return error;
  }
  ADD_FAILURE() << "expected a WorldFileError";
  return WorldFileError("", "", "");
}

// A fresh directory per test, removed afterwards.
class WorldLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sortie_world_limits_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::string& bytes) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  static std::string ShippedOctomapBytes() {
    std::ifstream in(testing::WorldsDir() / "cluttered.bt", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // A world (kMinimal) whose [octomap] is `octomap_section`, written next to the .bt files.
  WorldDescription WorldWithOctomap(const std::string& octomap_section) const {
    return LoadWorldFile(Write("world.toml", std::string(kMinimal) + octomap_section));
  }

  fs::path dir_;
};

TEST_F(WorldLimitsTest, OctomapBoxOutsideTheOctreeRangeIsAnErrorWithItsKeyAndLine) {
  // At 5 mm the octree reaches +-163.8 m; the old code aborted (exit 134) on this box.
  const WorldFileError error = ParseError(std::string(kMinimal) + R"([octomap]
resolution = 0.005
[[octomap.boxes]]
size = [0.1, 0.1, 0.1]
position = [1.0, 1.0, 0.2]
[[octomap.boxes]]
size = [0.2, 0.2, 0.2]
position = [200.0, 0.0, 0.5]
)");
  EXPECT_EQ(error.key(), "octomap.boxes[1]");
  EXPECT_EQ(error.line(), 22);  // its [[octomap.boxes]] header
  EXPECT_THAT(error.message(), HasSubstr("within the OctoMap's range, +-163.835 m"));
  EXPECT_THAT(std::string(error.what()), HasSubstr("worlds/test.toml:22:1: octomap.boxes[1]: "));
}

TEST_F(WorldLimitsTest, BuildOctreeThrowsInsteadOfAbortingOnAnObjectOutOfRange) {
  StaticObject far{"far", Shape::Box({1.0, 1.0, 1.0}), MakePose({2000.0, 0.0, 0.0}), 0.8};
  EXPECT_THROW(BuildOctree({far}, 0.05), std::invalid_argument);
  // A box reaching the last key (65535) on +x is inside the range and terminates.
  StaticObject edge{"edge", Shape::Box({0.2, 0.2, 0.2}), MakePose({32767.0 * 0.01 - 0.15, 0, 0}),
                    0.8};
  EXPECT_TRUE(FitsOctreeRange(edge, 0.01));
  EXPECT_GT(CountOccupiedCells(*BuildOctree({edge}, 0.01)), 0u);
}

TEST_F(WorldLimitsTest, HugeGeneratedOctomapIsRefusedAtLoadBeforeAnyAllocation) {
  // One 100 m box at 5 mm is 8e12 cells: the old code ran into bad_alloc after 50 s.
  const WorldFileError error = ParseError(std::string(kMinimal) + R"([octomap]
resolution = 0.005
[[octomap.boxes]]
size = [100.0, 100.0, 100.0]
position = [0.0, 0.0, 60.0]
)");
  EXPECT_EQ(error.key(), "octomap.boxes[0]");
  EXPECT_EQ(error.line(), 19);
  EXPECT_THAT(error.message(), HasSubstr("more than 4194304 cells of 0.005 m"));
  StaticObject huge{"huge", Shape::Box({100.0, 100.0, 100.0}), MakePose({0, 0, 60}), 0.8};
  EXPECT_EQ(CountCandidateCells(huge, 0.005), 20001ull * 20001ull * 20001ull);
  EXPECT_THROW(BuildOctree({huge}, 0.005), std::invalid_argument);
}

TEST_F(WorldLimitsTest, GeneratedOctomapWithinTheCellBudgetLoads) {
  // 0.5 m cube at 1 cm: 51^3 candidate cells, under the limit; 50^3 cell centres inside.
  const WorldDescription world = ParseWorldFile(std::string(kMinimal) + R"([octomap]
resolution = 0.01
[[octomap.boxes]]
size = [0.5, 0.5, 0.5]
position = [1.0, -1.0, 1.0]
)",
                                                "worlds/test.toml");
  EXPECT_EQ(CountOccupiedCells(*LoadOctomap(world)), 125000u);
}

TEST_F(WorldLimitsTest, WorldFileOfDevZeroIsRefusedAtTheSizeLimit) {
  try {
    LoadWorldFile("/dev/zero");
    FAIL() << "expected a WorldFileError";
  } catch (const WorldFileError& error) {
    EXPECT_EQ(error.file(), "/dev/zero");
    EXPECT_THAT(error.message(), HasSubstr("larger than the limit of 1 MiB"));
  }
}

TEST_F(WorldLimitsTest, OctomapFileOfDevZeroIsRefusedAtTheSizeLimit) {
  const WorldFileError error =
      LoadOctomapError(WorldWithOctomap("[octomap]\nfile = \"/dev/zero\"\n"));
  EXPECT_EQ(error.key(), "octomap.file");
  EXPECT_EQ(error.line(), 18);
  EXPECT_THAT(error.message(), HasSubstr("/dev/zero: it is larger than the limit of 16 MiB"));
}

TEST_F(WorldLimitsTest, EndlessFifoIsReadOnlyUpToTheLimit) {
  const fs::path fifo = dir_ / "endless.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::signal(SIGPIPE, SIG_IGN);  // the writer sees EPIPE once the reader has given up
  std::size_t written = 0;
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    const std::string block(4096, '#');
    // Bounded: 8 MiB at most, far past the 1 MiB limit; stops early when the reader closes.
    while (written < (std::size_t{8} << 20)) {
      const ssize_t n = ::write(fd, block.data(), block.size());
      if (n <= 0) break;
      written += static_cast<std::size_t>(n);
    }
    ::close(fd);
  });
  try {
    LoadWorldFile(fifo);
    ADD_FAILURE() << "expected a WorldFileError";
  } catch (const WorldFileError& error) {
    EXPECT_THAT(error.message(), HasSubstr("larger than the limit of 1 MiB"));
  }
  writer.join();
  EXPECT_LT(written, std::size_t{8} << 20);  // the reader stopped, not the writer
}

TEST_F(WorldLimitsTest, DirectoryAsWorldFileIsRefused) {
  try {
    LoadWorldFile(dir_);
    FAIL() << "expected a WorldFileError";
  } catch (const WorldFileError& error) {
    EXPECT_THAT(error.message(), HasSubstr("it is a directory"));
  }
}

TEST_F(WorldLimitsTest, StartPoseInsideAnObjectIsRefusedNamingTheObject) {
  const WorldFileError error = ParseError(std::string(kMinimal) + R"([[objects]]
name = "crate"
size = [0.5, 0.5, 0.5]
position = [0.2, 0.0, 0.25]
)");
  EXPECT_EQ(error.key(), "start.position");
  EXPECT_EQ(error.line(), 6);
  EXPECT_THAT(error.message(), HasSubstr("overlaps \"crate\" by 0.3 m"));
}

TEST_F(WorldLimitsTest, StartPoseInsideAPackageOrBelowTheFloorIsRefused) {
  std::string text = kMinimal;
  text.replace(text.find("position = [0.0, 1.0, 0.05]"), 27, "position = [0.1, 0.1, 0.05]");
  EXPECT_THAT(ParseError(text).message(), HasSubstr("overlaps package \"a\""));
  text = kMinimal;
  text.replace(text.find("position = [0.0, 0.0, 0.15]"), 27, "position = [0.0, 0.0, 0.05]");
  EXPECT_THAT(ParseError(text).message(), HasSubstr("overlaps \"floor\" by 0.1 m"));
}

TEST_F(WorldLimitsTest, StartPoseRestingOnTheFloorIsAccepted) {
  const WorldDescription world = ParseWorldFile(kMinimal, "worlds/test.toml");
  EXPECT_DOUBLE_EQ(world.start_pose.translation().z(), 0.15);  // body bottom touches z = 0
}

TEST_F(WorldLimitsTest, StartPoseInsideAnOccupiedOctomapCellIsRefusedAtOctomapLoad) {
  const WorldDescription world = ParseWorldFile(std::string(kMinimal) + R"([octomap]
resolution = 0.1
[[octomap.boxes]]
size = [0.4, 0.4, 0.4]
position = [0.0, 0.3, 0.2]
)",
                                                "worlds/test.toml");
  const WorldFileError error = LoadOctomapError(world);
  EXPECT_EQ(error.key(), "start.position");
  EXPECT_THAT(error.message(), HasSubstr("overlaps an occupied OctoMap cell"));
}

TEST_F(WorldLimitsTest, OctomapResolutionDifferentFromTheFileIsRefusedWithItsLine) {
  Write("map.bt", ShippedOctomapBytes());
  const WorldFileError error =
      LoadOctomapError(WorldWithOctomap("[octomap]\nfile = \"map.bt\"\nresolution = 0.1\n"));
  EXPECT_EQ(error.key(), "octomap.resolution");
  EXPECT_EQ(error.line(), 19);
  EXPECT_THAT(error.message(), HasSubstr("expected the resolution of map.bt (0.05 m), found 0.1"));
  // Without octomap.resolution the file's own is taken; the matching one is accepted.
  EXPECT_DOUBLE_EQ(LoadOctomap(WorldWithOctomap("[octomap]\nfile = \"map.bt\"\n"))->getResolution(),
                   0.05);
  EXPECT_DOUBLE_EQ(
      LoadOctomap(WorldWithOctomap("[octomap]\nfile = \"map.bt\"\nresolution = 0.05\n"))
          ->getResolution(),
      0.05);
}

TEST_F(WorldLimitsTest, OctomapFileTruncatedByOneByteIsRefused) {
  const std::string bytes = ShippedOctomapBytes();
  Write("map.bt", bytes.substr(0, bytes.size() - 1));
  const WorldFileError error = LoadOctomapError(WorldWithOctomap("[octomap]\nfile = \"map.bt\"\n"));
  EXPECT_EQ(error.key(), "octomap.file");
  EXPECT_THAT(error.message(), HasSubstr("map.bt: the node data ends early"));
  EXPECT_THAT(error.message(), HasSubstr("(a truncated file?)"));
}

TEST_F(WorldLimitsTest, TooManyObjectsAreRefusedAtTheFirstOneOverTheLimit) {
  std::string text = kMinimal;
  for (std::size_t i = 0; i <= kMaxWorldObjects; ++i) {
    text += "[[objects]]\nname = \"o" + std::to_string(i) + "\"\nsize = [0.1, 0.1, 0.1]\n" +
            "position = [1.5, 1.5, " + std::to_string(0.1 + 0.001 * i) + "]\n";
  }
  const WorldFileError error = ParseError(text);
  EXPECT_EQ(error.key(), "objects[1000]");
  EXPECT_THAT(error.message(), HasSubstr("at most 1000 [[objects]] entries, found 1001"));
  EXPECT_GT(error.line(), 0);
}

TEST_F(WorldLimitsTest, ObjectsSlotsAndMarkersBeyondAKilometreAreRefused) {
  const WorldFileError object = ParseError(std::string(kMinimal) +
                                           "[[objects]]\nname = \"far\"\nsize = [1, 1, 1]\n"
                                           "position = [0.0, 1e300, 0.5]\n");
  EXPECT_EQ(object.key(), "objects[0]");
  EXPECT_EQ(object.line(), 17);
  EXPECT_THAT(object.message(), HasSubstr("within +-1000 m of the origin"));
  std::string text = kMinimal;
  text.replace(text.find("position = [1.0, 1.0, 0.5]"), 26, "position = [1.0, 1.0, -5e3]");
  EXPECT_EQ(ParseError(text).key(), "slots[0].position");
  EXPECT_EQ(
      ParseError(std::string(kMinimal) + "[[markers]]\nid = 9\nposition = [0, 0, 1e9]\n").key(),
      "markers[0].position");
}

TEST_F(WorldLimitsTest, RoomBeyondAKilometreIsRefused) {
  std::string text = kMinimal;
  text.replace(text.find("max = [2.0, 2.0, 2.5]"), 21, "max = [2.0, 2.0e6, 2.5]");
  const WorldFileError error = ParseError(text);
  EXPECT_EQ(error.key(), "room.max");
  EXPECT_EQ(error.line(), 4);
}

}  // namespace
}  // namespace sortie::world
