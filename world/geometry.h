// Geometric primitives shared by world files, the collision world (FCL) and the simulation
// (Bullet). Frames: world frame z-up, metres, radians. A shape is expressed in its own frame,
// centred at the origin; cylinders and capsules have their axis along the local z axis.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <string_view>

namespace sortie::world {

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule };

struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // m, boxes only
  double radius = 0.0;                                     // m, cylinder, sphere, capsule
  double length = 0.0;  // m, cylinder and capsule: length of the axis (capsule: without caps)

  static Shape Box(const Eigen::Vector3d& full_size);  // full edge lengths, m
  static Shape Cylinder(double radius, double length);
  static Shape Sphere(double radius);
  static Shape Capsule(double radius, double length);

  // Half extents of the axis-aligned box bounding the shape in its own frame.
  Eigen::Vector3d LocalHalfExtents() const;
  double Volume() const;  // m^3
};

std::string_view ShapeKindName(ShapeKind kind);

// An axis-aligned box, world frame.
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  bool Overlaps(const Aabb& other) const;
  Aabb Inflated(double margin) const;
  double DistanceTo(const Aabb& other) const;  // 0 when overlapping
};

// Bounding box of `shape` placed at `pose` (shape frame in world frame).
Aabb ComputeAabb(const Shape& shape, const Eigen::Isometry3d& pose);

// One of the six faces of a box, named by its outward normal in the box frame.
enum class BoxFace { kPlusX, kMinusX, kPlusY, kMinusY, kPlusZ, kMinusZ };

std::string_view BoxFaceName(BoxFace face);  // "+x", "-x", ...

// The frame of a face of a box with the given half extents, in the box frame: origin at the face
// centre, z along the outward normal, y "up" (box +z for side faces, box +x for the top and
// bottom faces), x = y cross z. Marker and mating-plate poses use this convention (an AR marker's
// z axis points out of the marker).
Eigen::Isometry3d FaceFrame(const Eigen::Vector3d& half_extents, BoxFace face);

// R = Rz(yaw) Ry(pitch) Rx(roll), as in (6.2).
Eigen::Matrix3d RotationFromRollPitchYaw(double roll, double pitch, double yaw);
Eigen::Isometry3d MakePose(const Eigen::Vector3d& position, double roll = 0.0, double pitch = 0.0,
                           double yaw = 0.0);

}  // namespace sortie::world
