// World files: the geometry and objects of a simulated (or mapped) workspace, in TOML.
// Everything is in the world frame (z up, metres, radians, kilograms) unless stated otherwise.
// The format is documented in missions/worlds/README.md; missions/worlds/warehouse.toml is the
// thesis's packaging-table-and-shelf setup (Figure 6.8).
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "world/geometry.h"
#include "world/plant.h"
#include "world/robot_model.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

// Bad world file: names the file, the key (e.g. "packages[2].mass"), what was expected and what
// was found, and the line and column when known (0 when not).
class WorldFileError : public std::runtime_error {
 public:
  WorldFileError(std::filesystem::path file, std::string key, std::string message, int line = 0,
                 int column = 0);

  const std::filesystem::path& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }  // without file and key
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  std::filesystem::path file_;
  std::string key_;
  std::string message_;
  int line_;
  int column_;
};

// The room: an axis-aligned box. The floor (z = min.z) is always solid; with `walls` the four
// side walls and the ceiling are too (as thin static boxes just outside the bounds).
struct Room {
  Eigen::Vector3d min{-3.0, -3.0, 0.0};
  Eigen::Vector3d max{3.0, 3.0, 3.0};
  bool walls = true;
  double wall_thickness = 0.1;  // m
};

// Where packages are picked from (`[pick_area]`): an axis-aligned box, e.g. the packaging table
// and the space just above it. The robot looks for packages to pick only inside it, so a package
// knocked or moved out of it is "out of the workspace" (Table 6.4). Absent: the whole room.
struct PickArea {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool Contains(const Eigen::Vector3d& point) const {
    return (point.array() >= min.array()).all() && (point.array() <= max.array()).all();
  }
};

// A static piece of the environment (table, shelf board, wall, pillar, obstacle).
struct StaticObject {
  std::string name;
  Shape shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // shape frame in world frame
  double friction = 0.8;
};

// An AR marker: a square of side `size`, its z axis out of the marker face.
struct Marker {
  int id = 0;
  double size = 0.08;                                      // m, edge length
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world frame (static markers)
};

// A storage place on the shelf. `pose` is the centre of the surface a package rests on, z up; the
// package belongs in the slot when its centre projects inside the footprint.
struct Slot {
  int id = 0;
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector2d footprint{0.3, 0.3};  // m, full size along the slot's x and y
  std::optional<Marker> marker;         // the slot's marker (world pose)

  // True when `point` lies above the footprint, within `height` above the resting surface.
  bool Contains(const Eigen::Vector3d& point, double height) const;
};

// A package to sort: a box with an AR marker and a magnetic mating plate on its faces (§6.6.1).
struct Package {
  std::string name;
  Eigen::Vector3d size{0.15, 0.15, 0.10};  // m, full edge lengths
  double mass = 0.15;                      // kg, 0.12-0.17 in the thesis
  int marker_id = 0;
  double marker_size = 0.06;                                            // m
  Eigen::Isometry3d marker_in_package = Eigen::Isometry3d::Identity();  // package frame
  int destination_slot = 0;                                             // Slot::id
  BoxFace plate_face = BoxFace::kMinusX;
  double plate_size = 0.06;                                            // m, square plate edge
  Eigen::Isometry3d plate_in_package = Eigen::Isometry3d::Identity();  // FaceFrame(plate_face)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // initial pose of its centre, world
  double friction = 0.8;

  Eigen::Vector3d HalfExtents() const { return 0.5 * size; }
};

// Where the OctoMap comes from: a .bt file (path resolved relative to the world file), or boxes
// voxelised at load time with the given resolution.
struct OctomapSource {
  std::optional<std::filesystem::path> file;
  double resolution = 0.05;  // m, for generated maps; a .bt file must match it when it is given
  bool resolution_given = false;             // octomap.resolution was in the world file
  int resolution_line = 0;                   // its line there (0: unknown), for messages
  int file_line = 0;                         // the line of octomap.file (0: unknown)
  std::vector<StaticObject> generated_from;  // boxes voxelised when no file is given
};

struct WorldDescription {
  std::filesystem::path source;  // the world file; empty for worlds built in code
  std::string name;
  Room room;
  std::optional<PickArea> pick_area;
  std::vector<StaticObject> statics;  // explicit objects; see AllStaticObjects()
  std::vector<Slot> slots;
  std::vector<Package> packages;
  std::vector<Marker> markers;  // static markers not attached to a slot
  Eigen::Isometry3d start_pose = Eigen::Isometry3d::Identity();  // robot body, world frame
  RobotDescription robot;
  std::optional<OctomapSource> octomap;
  double gravity = 9.81;   // m/s^2, along -z
  PlantDescription plant;  // `[plant]`: the plant's imperfections, all off when absent

  // `statics` plus the floor and, with room.walls, walls and ceiling (named "floor", "wall_+x",
  // "wall_-x", "wall_+y", "wall_-y", "ceiling").
  std::vector<StaticObject> AllStaticObjects() const;
  const Slot* FindSlot(int id) const;  // nullptr when absent
  const Package* FindPackageByMarker(int marker_id) const;
  // Inside pick_area (true everywhere when the world has none).
  bool InPickArea(const Eigen::Vector3d& point) const {
    return !pick_area || pick_area->Contains(point);
  }
};

// Parses a world file. Throws WorldFileError on a missing or unreadable file, a TOML syntax error,
// an unknown key, a value of the wrong type or out of range (e.g. a package mass outside
// 0.01-0.5 kg), duplicate IDs, a destination slot that does not exist, a start pose where the
// robot's body overlaps an object or package, or a file beyond the limits of world/world_limits.h
// (1 MiB of text, at most 1000 objects, generated OctoMaps of at most 2^22 cells). Reads at most
// 1 MiB + 1 byte, so /dev/zero or an endless FIFO is refused, not read.
WorldDescription LoadWorldFile(const std::filesystem::path& file);

// The same from text; `file` is used for messages and to resolve relative paths.
WorldDescription ParseWorldFile(std::string_view text, const std::filesystem::path& file);

// Loads or generates the world's OctoMap; nullptr when the world has none. Throws WorldFileError
// (key "octomap.file") when the .bt file cannot be read, is larger than 16 MiB, is malformed or
// truncated (world/octomap_file.h), (key "octomap.resolution") when its resolution differs from
// the world file's octomap.resolution, and (key "start.position") when the robot's body at the
// start pose overlaps an occupied cell.
std::shared_ptr<const octomap::OcTree> LoadOctomap(const WorldDescription& world);

}  // namespace sortie::world
