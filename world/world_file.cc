#include "world/world_file.h"

#include <octomap/OcTree.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <set>
#include <sstream>

#include "world/bounded_file.h"
#include "world/octomap_file.h"
#include "world/octree_builder.h"
#include "world/plant_file.h"
#include "world/toml_support.h"
#include "world/world_limits.h"

namespace sortie::world {
namespace {

std::string FormatWhat(const std::filesystem::path& file, const std::string& key,
                       const std::string& message, int line, int column) {
  std::ostringstream out;
  out << file.string();
  if (line > 0) out << ":" << line;
  if (line > 0 && column > 0) out << ":" << column;
  out << ": ";
  if (!key.empty()) out << key << ": ";
  out << message;
  return out.str();
}

std::string Describe(const toml::node& node) {
  std::ostringstream out;
  out << TomlTypeName(node);
  if (node.is_value()) {
    out << " (";
    if (node.is_string()) {
      out << '"' << node.as_string()->get() << '"';
    } else if (node.is_integer()) {
      out << node.as_integer()->get();
    } else if (node.is_floating_point()) {
      out << node.as_floating_point()->get();
    } else if (node.is_boolean()) {
      out << (node.as_boolean()->get() ? "true" : "false");
    } else {
      out << "...";
    }
    out << ")";
  }
  return out.str();
}

std::string Join(const std::string& parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  return parent + "." + std::string(key);
}

std::string Index(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

// Reads typed values out of the parsed document and turns every mismatch into a WorldFileError
// carrying the dotted key and the node's line:column.
class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message,
                         const toml::node* node) const {
    int line = 0;
    int column = 0;
    if (node != nullptr && node->source().begin) {
      line = static_cast<int>(node->source().begin.line);
      column = static_cast<int>(node->source().begin.column);
    }
    throw WorldFileError(file_, key, message, line, column);
  }

  void CheckKeys(const toml::table& table, const std::string& path,
                 std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end()) {
        std::string list;
        for (std::string_view name : allowed) {
          if (!list.empty()) list += ", ";
          list += name;
        }
        Fail(Join(path, key.str()), "unknown key; expected one of: " + list, &node);
      }
    }
  }

  const toml::node* Find(const toml::table& table, std::string_view key) const {
    return table.get(key);
  }

  const toml::node& Require(const toml::table& table, const std::string& path,
                            std::string_view key) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) Fail(Join(path, key), "missing required key", &table);
    return *node;
  }

  double Number(const toml::node& node, const std::string& key) const {
    if (node.is_floating_point()) return node.as_floating_point()->get();
    if (node.is_integer()) return static_cast<double>(node.as_integer()->get());
    Fail(key, "expected a number, found " + Describe(node), &node);
  }

  double Double(const toml::table& table, const std::string& path, std::string_view key,
                std::optional<double> fallback, double min, double max,
                std::string_view unit = "") const {
    const toml::node* node = table.get(key);
    const std::string full = Join(path, key);
    if (node == nullptr) {
      if (!fallback) Fail(full, "missing required key", &table);
      return *fallback;
    }
    const double value = Number(*node, full);
    if (!std::isfinite(value) || value < min || value > max) {
      std::ostringstream out;
      out << "expected a number in [" << min << ", " << max << "]";
      if (!unit.empty()) out << " " << unit;
      out << ", found " << value;
      Fail(full, out.str(), node);
    }
    return value;
  }

  double PositiveDouble(const toml::table& table, const std::string& path, std::string_view key,
                        std::optional<double> fallback, std::string_view unit = "m") const {
    const toml::node* node = table.get(key);
    const double value = Double(table, path, key, fallback, -1e9, 1e9, unit);
    if (!(value > 0.0)) {
      std::ostringstream out;
      out << "expected a positive number";
      if (!unit.empty()) out << " (" << unit << ")";
      out << ", found " << value;
      Fail(Join(path, key), out.str(), node != nullptr ? node : &table);
    }
    return value;
  }

  int Int(const toml::table& table, const std::string& path, std::string_view key,
          std::optional<int> fallback) const {
    const toml::node* node = table.get(key);
    const std::string full = Join(path, key);
    if (node == nullptr) {
      if (!fallback) Fail(full, "missing required key", &table);
      return *fallback;
    }
    if (!node->is_integer()) Fail(full, "expected an integer, found " + Describe(*node), node);
    const std::int64_t value = node->as_integer()->get();
    if (value < 0 || value > 1'000'000) {
      Fail(full, "expected an integer in [0, 1000000], found " + std::to_string(value), node);
    }
    return static_cast<int>(value);
  }

  bool Bool(const toml::table& table, const std::string& path, std::string_view key,
            bool fallback) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) {
      Fail(Join(path, key), "expected a boolean, found " + Describe(*node), node);
    }
    return node->as_boolean()->get();
  }

  std::string String(const toml::table& table, const std::string& path, std::string_view key,
                     std::optional<std::string> fallback) const {
    const toml::node* node = table.get(key);
    const std::string full = Join(path, key);
    if (node == nullptr) {
      if (!fallback) Fail(full, "missing required key", &table);
      return *fallback;
    }
    if (!node->is_string()) Fail(full, "expected a string, found " + Describe(*node), node);
    return node->as_string()->get();
  }

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const toml::table& table, const std::string& path,
                                     std::string_view key,
                                     std::optional<Eigen::Matrix<double, N, 1>> fallback) const {
    const toml::node* node = table.get(key);
    const std::string full = Join(path, key);
    if (node == nullptr) {
      if (!fallback) Fail(full, "missing required key", &table);
      return *fallback;
    }
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != static_cast<std::size_t>(N)) {
      Fail(
          full,
          "expected an array of " + std::to_string(N) + " numbers, found " +
              (array == nullptr ? Describe(*node) : "an array of " + std::to_string(array->size())),
          node);
    }
    Eigen::Matrix<double, N, 1> value;
    for (int i = 0; i < N; ++i) {
      const toml::node& element = *array->get(static_cast<std::size_t>(i));
      value[i] = Number(element, Index(full, static_cast<std::size_t>(i)));
      if (!std::isfinite(value[i])) Fail(Index(full, i), "expected a finite number", &element);
    }
    return value;
  }

  const toml::table& Table(const toml::node& node, const std::string& key) const {
    const toml::table* table = node.as_table();
    if (table == nullptr) Fail(key, "expected a table, found " + Describe(node), &node);
    return *table;
  }

  // An array of tables (possibly absent).
  std::vector<const toml::table*> Tables(const toml::table& table, const std::string& path,
                                         std::string_view key) const {
    std::vector<const toml::table*> result;
    const toml::node* node = table.get(key);
    if (node == nullptr) return result;
    const toml::array* array = node->as_array();
    const std::string full = Join(path, key);
    if (array == nullptr) {
      Fail(full, "expected an array of tables ([[" + full + "]]), found " + Describe(*node), node);
    }
    for (std::size_t i = 0; i < array->size(); ++i) {
      result.push_back(&Table(*array->get(i), Index(full, i)));
    }
    return result;
  }

  // position = [x, y, z] and either rpy = [roll, pitch, yaw] or yaw = psi (radians).
  Eigen::Isometry3d Pose(const toml::table& table, const std::string& path,
                         std::optional<Eigen::Vector3d> default_position = std::nullopt) const {
    const Eigen::Vector3d position = Vector<3>(table, path, "position", default_position);
    if (table.contains("rpy") && table.contains("yaw")) {
      Fail(Join(path, "yaw"), "give either rpy or yaw, not both", table.get("yaw"));
    }
    Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
    if (table.contains("rpy")) {
      rpy = Vector<3>(table, path, "rpy", std::nullopt);
    } else {
      rpy.z() = Double(table, path, "yaw", 0.0, -10.0, 10.0, "rad");
    }
    return MakePose(position, rpy.x(), rpy.y(), rpy.z());
  }

  BoxFace Face(const toml::table& table, const std::string& path, std::string_view key,
               BoxFace fallback) const {
    if (!table.contains(key)) return fallback;
    const std::string name = String(table, path, key, std::nullopt);
    for (BoxFace face : {BoxFace::kPlusX, BoxFace::kMinusX, BoxFace::kPlusY, BoxFace::kMinusY,
                         BoxFace::kPlusZ, BoxFace::kMinusZ}) {
      if (BoxFaceName(face) == name) return face;
    }
    Fail(Join(path, key),
         "expected one of \"+x\", \"-x\", \"+y\", \"-y\", \"+z\", \"-z\", found \"" + name + "\"",
         table.get(key));
  }

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

int LineOf(const toml::node* node) {
  return node != nullptr && node->source().begin ? static_cast<int>(node->source().begin.line) : 0;
}

StaticObject ReadObject(const Reader& reader, const toml::table& table, const std::string& path,
                        bool allow_friction = true) {
  reader.CheckKeys(
      table, path,
      {"name", "shape", "size", "radius", "length", "position", "rpy", "yaw", "friction"});
  StaticObject object;
  object.name = reader.String(table, path, "name", path);
  const std::string shape = reader.String(table, path, "shape", "box");
  if (shape == "box") {
    const Eigen::Vector3d size = reader.Vector<3>(table, path, "size", std::nullopt);
    if ((size.array() <= 0.0).any()) {
      reader.Fail(Join(path, "size"), "expected three positive edge lengths (m)",
                  table.get("size"));
    }
    object.shape = Shape::Box(size);
  } else if (shape == "cylinder") {
    object.shape = Shape::Cylinder(reader.PositiveDouble(table, path, "radius", std::nullopt),
                                   reader.PositiveDouble(table, path, "length", std::nullopt));
  } else if (shape == "sphere") {
    object.shape = Shape::Sphere(reader.PositiveDouble(table, path, "radius", std::nullopt));
  } else {
    reader.Fail(Join(path, "shape"),
                "expected \"box\", \"cylinder\" or \"sphere\", found \"" + shape + "\"",
                table.get("shape"));
  }
  object.pose = reader.Pose(table, path);
  if (allow_friction) object.friction = reader.Double(table, path, "friction", 0.8, 0.0, 2.0);
  return object;
}

Marker ReadMarker(const Reader& reader, const toml::table& table, const std::string& path) {
  reader.CheckKeys(table, path, {"id", "size", "position", "rpy", "yaw"});
  Marker marker;
  marker.id = reader.Int(table, path, "id", std::nullopt);
  marker.size = reader.Double(table, path, "size", 0.08, 0.005, 1.0, "m");
  marker.pose = reader.Pose(table, path);
  return marker;
}

// A marker or plate on a face of a package: face, size and an offset [x, y] in the face frame.
Eigen::Isometry3d ReadFaceItem(const Reader& reader, const toml::table& table,
                               const std::string& path, const Eigen::Vector3d& half_extents,
                               BoxFace default_face, double size, BoxFace* face_out) {
  const BoxFace face = reader.Face(table, path, "face", default_face);
  const Eigen::Vector2d offset = reader.Vector<2>(table, path, "offset", Eigen::Vector2d::Zero());
  Eigen::Isometry3d frame = FaceFrame(half_extents, face);
  // The item must lie on the face: its half size plus offset within the face's half extents.
  const Eigen::Vector3d face_x = frame.linear().col(0).cwiseAbs();
  const Eigen::Vector3d face_y = frame.linear().col(1).cwiseAbs();
  const double half_width = face_x.dot(half_extents);
  const double half_height = face_y.dot(half_extents);
  if (std::abs(offset.x()) + 0.5 * size > half_width + 1e-9 ||
      std::abs(offset.y()) + 0.5 * size > half_height + 1e-9) {
    std::ostringstream out;
    out << "expected the " << size << " m square to lie on face " << BoxFaceName(face) << " ("
        << 2 * half_width << " x " << 2 * half_height << " m) at offset [" << offset.x() << ", "
        << offset.y() << "]";
    reader.Fail(Join(path, table.contains("offset") ? "offset" : "size"), out.str(), &table);
  }
  frame.translation() += frame.linear().col(0) * offset.x() + frame.linear().col(1) * offset.y();
  if (face_out != nullptr) *face_out = face;
  return frame;
}

Package ReadPackage(const Reader& reader, const toml::table& table, const std::string& path) {
  reader.CheckKeys(table, path,
                   {"name", "size", "mass", "position", "rpy", "yaw", "marker", "plate",
                    "destination_slot", "friction"});
  Package package;
  package.name = reader.String(table, path, "name", path);
  package.size = reader.Vector<3>(table, path, "size", std::nullopt);
  if ((package.size.array() <= 0.0).any() || (package.size.array() > 1.0).any()) {
    reader.Fail(Join(path, "size"), "expected three edge lengths in (0, 1] m", table.get("size"));
  }
  // The arm lifts at most 200 g (§6.6.1).
  package.mass = reader.Double(table, path, "mass", std::nullopt, 0.01, 0.2, "kg");
  package.pose = reader.Pose(table, path);
  package.destination_slot = reader.Int(table, path, "destination_slot", std::nullopt);
  package.friction = reader.Double(table, path, "friction", 0.8, 0.0, 2.0);

  const toml::table& marker =
      reader.Table(reader.Require(table, path, "marker"), Join(path, "marker"));
  const std::string marker_path = Join(path, "marker");
  reader.CheckKeys(marker, marker_path, {"id", "size", "face", "offset"});
  package.marker_id = reader.Int(marker, marker_path, "id", std::nullopt);
  package.marker_size = reader.Double(marker, marker_path, "size", 0.06, 0.005, 1.0, "m");

  const std::string plate_path = Join(path, "plate");
  const toml::node* plate_node = table.get("plate");
  static const toml::table kEmpty;
  const toml::table& plate = plate_node != nullptr ? reader.Table(*plate_node, plate_path) : kEmpty;
  reader.CheckKeys(plate, plate_path, {"face", "size", "offset"});
  package.plate_size = reader.Double(plate, plate_path, "size", 0.06, 0.01, 1.0, "m");
  package.plate_in_package =
      ReadFaceItem(reader, plate, plate_path, package.HalfExtents(), BoxFace::kMinusX,
                   package.plate_size, &package.plate_face);
  package.marker_in_package = ReadFaceItem(reader, marker, marker_path, package.HalfExtents(),
                                           package.plate_face, package.marker_size, nullptr);
  return package;
}

Slot ReadSlot(const Reader& reader, const toml::table& table, const std::string& path) {
  reader.CheckKeys(table, path, {"id", "name", "position", "rpy", "yaw", "footprint", "marker"});
  Slot slot;
  slot.id = reader.Int(table, path, "id", std::nullopt);
  slot.name = reader.String(table, path, "name", "slot_" + std::to_string(slot.id));
  slot.pose = reader.Pose(table, path);
  slot.footprint = reader.Vector<2>(table, path, "footprint", Eigen::Vector2d(0.3, 0.3));
  if ((slot.footprint.array() <= 0.0).any()) {
    reader.Fail(Join(path, "footprint"), "expected two positive lengths (m)",
                table.get("footprint"));
  }
  if (const toml::node* marker = table.get("marker")) {
    slot.marker =
        ReadMarker(reader, reader.Table(*marker, Join(path, "marker")), Join(path, "marker"));
  }
  return slot;
}

void ReadRobot(const Reader& reader, const toml::table& table, RobotDescription& robot) {
  const std::string path = "robot";
  reader.CheckKeys(
      table, path,
      {"body_mass", "body_size", "upper_arm_length", "forearm_length", "joint_speed_limit",
       "attach_parallel_tolerance", "attach_perpendicular_tolerance", "camera_range"});
  robot.body_mass = reader.Double(table, path, "body_mass", robot.body_mass, 0.1, 50.0, "kg");
  robot.body_half_extents = 0.5 * reader.Vector<3>(table, path, "body_size",
                                                   Eigen::Vector3d(2 * robot.body_half_extents));
  if ((robot.body_half_extents.array() <= 0.0).any()) {
    reader.Fail("robot.body_size", "expected three positive edge lengths (m)",
                table.get("body_size"));
  }
  robot.upper_arm_length =
      reader.Double(table, path, "upper_arm_length", robot.upper_arm_length, 0.05, 2.0, "m");
  robot.forearm_length =
      reader.Double(table, path, "forearm_length", robot.forearm_length, 0.05, 2.0, "m");
  robot.joint_speed_limit =
      reader.Double(table, path, "joint_speed_limit", robot.joint_speed_limit, 0.01, 20.0, "rad/s");
  robot.attach_parallel_tolerance = reader.Double(table, path, "attach_parallel_tolerance",
                                                  robot.attach_parallel_tolerance, 0.0, 0.5, "m");
  robot.attach_perpendicular_tolerance =
      reader.Double(table, path, "attach_perpendicular_tolerance",
                    robot.attach_perpendicular_tolerance, 0.0, 0.5, "m");
  robot.camera_range =
      reader.Double(table, path, "camera_range", robot.camera_range, 0.1, 100.0, "m");
}

bool InsideRoom(const Room& room, const Eigen::Vector3d& point) {
  return (point.array() >= room.min.array()).all() && (point.array() <= room.max.array()).all();
}

WorldDescription ReadWorld(const Reader& reader, const toml::table& root) {
  reader.CheckKeys(root, "",
                   {"name", "gravity", "room", "pick_area", "start", "robot", "objects", "slots",
                    "packages", "markers", "octomap", "plant"});
  WorldDescription world;
  world.source = reader.file();
  world.name = reader.String(root, "", "name", reader.file().stem().string());
  world.gravity = reader.Double(root, "", "gravity", 9.81, 0.0, 100.0, "m/s^2");

  if (const toml::node* node = root.get("room")) {
    const toml::table& room = reader.Table(*node, "room");
    reader.CheckKeys(room, "room", {"min", "max", "walls", "wall_thickness"});
    world.room.min = reader.Vector<3>(room, "room", "min", world.room.min);
    world.room.max = reader.Vector<3>(room, "room", "max", world.room.max);
    if ((world.room.max.array() <= world.room.min.array()).any()) {
      reader.Fail("room.max", "expected room.max > room.min on every axis", room.get("max"));
    }
    world.room.walls = reader.Bool(room, "room", "walls", true);
    world.room.wall_thickness = reader.Double(room, "room", "wall_thickness", 0.1, 0.01, 1.0, "m");
  }
  if (const toml::node* node = root.get("pick_area")) {
    const toml::table& area = reader.Table(*node, "pick_area");
    reader.CheckKeys(area, "pick_area", {"min", "max"});
    PickArea pick_area;
    pick_area.min = reader.Vector<3>(area, "pick_area", "min", world.room.min);
    pick_area.max = reader.Vector<3>(area, "pick_area", "max", world.room.max);
    if ((pick_area.max.array() <= pick_area.min.array()).any()) {
      reader.Fail("pick_area.max", "expected pick_area.max > pick_area.min on every axis",
                  area.get("max"));
    }
    world.pick_area = pick_area;
  }
  if (const toml::node* node = root.get("robot")) {
    ReadRobot(reader, reader.Table(*node, "robot"), world.robot);
  }
  {
    const toml::table& start = reader.Table(reader.Require(root, "", "start"), "start");
    reader.CheckKeys(start, "start", {"position", "rpy", "yaw"});
    world.start_pose = reader.Pose(start, "start");
    if (!InsideRoom(world.room, world.start_pose.translation())) {
      reader.Fail("start.position", "expected a position inside the room", start.get("position"));
    }
  }

  const std::vector<const toml::table*> objects = reader.Tables(root, "", "objects");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    world.statics.push_back(ReadObject(reader, *objects[i], Index("objects", i)));
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < world.statics.size(); ++i) {
    if (!names.insert(world.statics[i].name).second) {
      reader.Fail(Index("objects", i) + ".name",
                  "duplicate object name \"" + world.statics[i].name + "\"",
                  objects[i]->get("name"));
    }
  }

  std::set<int> marker_ids;
  auto claim_marker = [&](int id, const std::string& key, const toml::node* node) {
    if (!marker_ids.insert(id).second) {
      reader.Fail(key, "duplicate marker id " + std::to_string(id), node);
    }
  };

  const std::vector<const toml::table*> slots = reader.Tables(root, "", "slots");
  std::set<int> slot_ids;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const std::string path = Index("slots", i);
    world.slots.push_back(ReadSlot(reader, *slots[i], path));
    if (!slot_ids.insert(world.slots.back().id).second) {
      reader.Fail(path + ".id", "duplicate slot id " + std::to_string(world.slots.back().id),
                  slots[i]->get("id"));
    }
    if (world.slots.back().marker) {
      claim_marker(world.slots.back().marker->id, path + ".marker.id",
                   slots[i]->get("marker")->as_table()->get("id"));
    }
  }

  const std::vector<const toml::table*> markers = reader.Tables(root, "", "markers");
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const std::string path = Index("markers", i);
    world.markers.push_back(ReadMarker(reader, *markers[i], path));
    claim_marker(world.markers.back().id, path + ".id", markers[i]->get("id"));
  }

  const std::vector<const toml::table*> packages = reader.Tables(root, "", "packages");
  for (std::size_t i = 0; i < packages.size(); ++i) {
    const std::string path = Index("packages", i);
    world.packages.push_back(ReadPackage(reader, *packages[i], path));
    const Package& package = world.packages.back();
    claim_marker(package.marker_id, path + ".marker.id",
                 packages[i]->get("marker")->as_table()->get("id"));
    if (!slot_ids.contains(package.destination_slot)) {
      reader.Fail(path + ".destination_slot",
                  "expected the id of a slot, found " + std::to_string(package.destination_slot) +
                      " (no such slot)",
                  packages[i]->get("destination_slot"));
    }
    if (!InsideRoom(world.room, package.pose.translation())) {
      reader.Fail(path + ".position", "expected a position inside the room",
                  packages[i]->get("position"));
    }
    if (!world.InPickArea(package.pose.translation())) {
      reader.Fail(path + ".position",
                  "expected a position inside pick_area (the robot would never look for it)",
                  packages[i]->get("position"));
    }
  }

  if (const toml::node* node = root.get("octomap")) {
    const toml::table& table = reader.Table(*node, "octomap");
    reader.CheckKeys(table, "octomap", {"file", "resolution", "boxes"});
    OctomapSource source;
    source.resolution = reader.Double(table, "octomap", "resolution", 0.05, 0.005, 1.0, "m");
    source.resolution_given = table.contains("resolution");
    if (source.resolution_given) source.resolution_line = LineOf(table.get("resolution"));
    if (table.contains("file")) {
      source.file_line = LineOf(table.get("file"));
      std::filesystem::path path = reader.String(table, "octomap", "file", std::nullopt);
      if (path.is_relative()) path = reader.file().parent_path() / path;
      source.file = path;
      if (table.contains("boxes")) {
        reader.Fail("octomap.boxes", "give either octomap.file or octomap.boxes, not both",
                    table.get("boxes"));
      }
    } else {
      const std::vector<const toml::table*> boxes = reader.Tables(table, "octomap", "boxes");
      if (boxes.empty()) {
        reader.Fail("octomap", "expected octomap.file or [[octomap.boxes]]", &table);
      }
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        source.generated_from.push_back(
            ReadObject(reader, *boxes[i], Index("octomap.boxes", i), false));
      }
    }
    world.octomap = source;
  }
  if (const toml::node* node = root.get("plant"))
    world.plant = ReadPlantSection(*node, reader.file());
  return world;
}

}  // namespace

WorldFileError::WorldFileError(std::filesystem::path file, std::string key, std::string message,
                               int line, int column)
    : std::runtime_error(FormatWhat(file, key, message, line, column)),
      file_(std::move(file)),
      key_(std::move(key)),
      message_(std::move(message)),
      line_(line),
      column_(column) {}

bool Slot::Contains(const Eigen::Vector3d& point, double height) const {
  const Eigen::Vector3d local = pose.inverse() * point;
  return std::abs(local.x()) <= 0.5 * footprint.x() && std::abs(local.y()) <= 0.5 * footprint.y() &&
         local.z() >= -0.01 && local.z() <= height;
}

std::vector<StaticObject> WorldDescription::AllStaticObjects() const {
  std::vector<StaticObject> all = statics;
  const Eigen::Vector3d centre = 0.5 * (room.min + room.max);
  const Eigen::Vector3d size = room.max - room.min;
  const double t = room.wall_thickness;
  auto add = [&](const std::string& object_name, const Eigen::Vector3d& box_size,
                 const Eigen::Vector3d& position) {
    StaticObject object;
    object.name = object_name;
    object.shape = Shape::Box(box_size);
    object.pose = MakePose(position);
    all.push_back(object);
  };
  // The floor extends under the walls so that nothing falls through a corner.
  add("floor", {size.x() + 2 * t, size.y() + 2 * t, t},
      {centre.x(), centre.y(), room.min.z() - 0.5 * t});
  if (room.walls) {
    add("wall_+x", {t, size.y() + 2 * t, size.z()},
        {room.max.x() + 0.5 * t, centre.y(), centre.z()});
    add("wall_-x", {t, size.y() + 2 * t, size.z()},
        {room.min.x() - 0.5 * t, centre.y(), centre.z()});
    add("wall_+y", {size.x(), t, size.z()}, {centre.x(), room.max.y() + 0.5 * t, centre.z()});
    add("wall_-y", {size.x(), t, size.z()}, {centre.x(), room.min.y() - 0.5 * t, centre.z()});
    add("ceiling", {size.x() + 2 * t, size.y() + 2 * t, t},
        {centre.x(), centre.y(), room.max.z() + 0.5 * t});
  }
  return all;
}

const Slot* WorldDescription::FindSlot(int id) const {
  for (const Slot& slot : slots) {
    if (slot.id == id) return &slot;
  }
  return nullptr;
}

const Package* WorldDescription::FindPackageByMarker(int marker_id) const {
  for (const Package& package : packages) {
    if (package.marker_id == marker_id) return &package;
  }
  return nullptr;
}

WorldDescription ParseWorldFile(std::string_view text, const std::filesystem::path& file) {
  toml::table root;
  try {
    root = toml::parse(text, file.string());
  } catch (const toml::parse_error& error) {
    throw WorldFileError(file, "", "TOML syntax error: " + std::string(error.description()),
                         static_cast<int>(error.source().begin.line),
                         static_cast<int>(error.source().begin.column));
  }
  WorldDescription world = ReadWorld(Reader(file), root);
  CheckWorldLimits(world, root);
  return world;
}

WorldDescription LoadWorldFile(const std::filesystem::path& file) {
  std::string error;
  const std::optional<std::string> text = ReadBoundedFile(file, kMaxWorldFileBytes, &error);
  if (!text) throw WorldFileError(file, "", "cannot read the world file: " + error);
  return ParseWorldFile(*text, file);
}

std::shared_ptr<const octomap::OcTree> LoadOctomap(const WorldDescription& world) {
  if (!world.octomap) return nullptr;
  const OctomapSource& source = *world.octomap;
  if (!source.file) {
    std::shared_ptr<const octomap::OcTree> tree;
    try {
      tree = BuildOctree(source.generated_from, source.resolution);
    } catch (const std::invalid_argument& error) {  // LoadWorldFile's limits prevent this
      throw WorldFileError(world.source, "octomap.boxes", error.what());
    }
    CheckStartPoseClearOfOctomap(world, tree);
    return tree;
  }
  const std::filesystem::path& path = *source.file;
  std::string error;
  const std::optional<std::string> bytes = ReadBoundedFile(path, kMaxOctomapFileBytes, &error);
  if (!bytes) {
    throw WorldFileError(world.source, "octomap.file",
                         "cannot read the OctoMap file " + path.string() + ": " + error,
                         source.file_line);
  }
  std::shared_ptr<const octomap::OcTree> tree = ParseOctomapBinary(*bytes, &error);
  if (tree == nullptr) {
    throw WorldFileError(world.source, "octomap.file",
                         "expected a binary OctoMap (.bt) file: " + path.string() + ": " + error,
                         source.file_line);
  }
  const double file_resolution = tree->getResolution();
  if (source.resolution_given &&
      std::abs(file_resolution - source.resolution) > 1e-9 * source.resolution) {
    std::ostringstream out;
    out << "expected the resolution of " << path.filename().string() << " (" << file_resolution
        << " m), found " << source.resolution << " m";
    throw WorldFileError(world.source, "octomap.resolution", out.str(), source.resolution_line);
  }
  CheckStartPoseClearOfOctomap(world, tree);
  return tree;
}

}  // namespace sortie::world
