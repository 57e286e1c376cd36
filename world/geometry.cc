#include "world/geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/check.h"

namespace sortie::world {

Shape Shape::Box(const Eigen::Vector3d& full_size) {
  Shape shape;
  shape.kind = ShapeKind::kBox;
  shape.half_extents = 0.5 * full_size;
  return shape;
}

Shape Shape::Cylinder(double radius, double length) {
  Shape shape;
  shape.kind = ShapeKind::kCylinder;
  shape.radius = radius;
  shape.length = length;
  return shape;
}

Shape Shape::Sphere(double radius) {
  Shape shape;
  shape.kind = ShapeKind::kSphere;
  shape.radius = radius;
  return shape;
}

Shape Shape::Capsule(double radius, double length) {
  Shape shape;
  shape.kind = ShapeKind::kCapsule;
  shape.radius = radius;
  shape.length = length;
  return shape;
}

Eigen::Vector3d Shape::LocalHalfExtents() const {
  switch (kind) {
    case ShapeKind::kBox:
      return half_extents;
    case ShapeKind::kCylinder:
      return {radius, radius, 0.5 * length};
    case ShapeKind::kSphere:
      return {radius, radius, radius};
    case ShapeKind::kCapsule:
      return {radius, radius, 0.5 * length + radius};
  }
  SORTIE_CHECK(false, "unknown shape kind");
}

double Shape::Volume() const {
  constexpr double kPi = std::numbers::pi;
  switch (kind) {
    case ShapeKind::kBox:
      return 8.0 * half_extents.prod();
    case ShapeKind::kCylinder:
      return kPi * radius * radius * length;
    case ShapeKind::kSphere:
      return 4.0 / 3.0 * kPi * radius * radius * radius;
    case ShapeKind::kCapsule:
      return kPi * radius * radius * length + 4.0 / 3.0 * kPi * radius * radius * radius;
  }
  SORTIE_CHECK(false, "unknown shape kind");
}

std::string_view ShapeKindName(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kCapsule:
      return "capsule";
  }
  return "?";
}

bool Aabb::Overlaps(const Aabb& other) const {
  return (min.array() <= other.max.array()).all() && (other.min.array() <= max.array()).all();
}

Aabb Aabb::Inflated(double margin) const {
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(margin);
  return {min - m, max + m};
}

double Aabb::DistanceTo(const Aabb& other) const {
  const Eigen::Vector3d gap =
      (other.min - max).cwiseMax(min - other.max).cwiseMax(Eigen::Vector3d::Zero());
  return gap.norm();
}

Aabb ComputeAabb(const Shape& shape, const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d local = shape.LocalHalfExtents();
  Eigen::Vector3d half;
  if (shape.kind == ShapeKind::kSphere) {
    half = local;
  } else {
    half = pose.linear().cwiseAbs() * local;
    if (shape.kind == ShapeKind::kCapsule || shape.kind == ShapeKind::kCylinder) {
      // Tighter: the axis segment's extent plus the radius (cylinder: the disc's extent).
      const Eigen::Vector3d axis = pose.linear().col(2);
      const double half_axis = 0.5 * shape.length;
      Eigen::Vector3d tight;
      for (int i = 0; i < 3; ++i) {
        const double disc = shape.kind == ShapeKind::kCapsule
                                ? shape.radius
                                : shape.radius * std::sqrt(std::max(0.0, 1.0 - axis[i] * axis[i]));
        tight[i] = std::abs(axis[i]) * half_axis + disc;
      }
      half = half.cwiseMin(tight);
    }
  }
  return {pose.translation() - half, pose.translation() + half};
}

std::string_view BoxFaceName(BoxFace face) {
  switch (face) {
    case BoxFace::kPlusX:
      return "+x";
    case BoxFace::kMinusX:
      return "-x";
    case BoxFace::kPlusY:
      return "+y";
    case BoxFace::kMinusY:
      return "-y";
    case BoxFace::kPlusZ:
      return "+z";
    case BoxFace::kMinusZ:
      return "-z";
  }
  return "?";
}

Eigen::Isometry3d FaceFrame(const Eigen::Vector3d& half_extents, BoxFace face) {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d up = Eigen::Vector3d::UnitX();
  switch (face) {
    case BoxFace::kPlusX:
      normal = Eigen::Vector3d::UnitX();
      up = Eigen::Vector3d::UnitZ();
      break;
    case BoxFace::kMinusX:
      normal = -Eigen::Vector3d::UnitX();
      up = Eigen::Vector3d::UnitZ();
      break;
    case BoxFace::kPlusY:
      normal = Eigen::Vector3d::UnitY();
      up = Eigen::Vector3d::UnitZ();
      break;
    case BoxFace::kMinusY:
      normal = -Eigen::Vector3d::UnitY();
      up = Eigen::Vector3d::UnitZ();
      break;
    case BoxFace::kPlusZ:
      normal = Eigen::Vector3d::UnitZ();
      up = Eigen::Vector3d::UnitX();
      break;
    case BoxFace::kMinusZ:
      normal = -Eigen::Vector3d::UnitZ();
      up = Eigen::Vector3d::UnitX();
      break;
  }
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear().col(0) = up.cross(normal);
  frame.linear().col(1) = up;
  frame.linear().col(2) = normal;
  frame.translation() = normal.cwiseProduct(half_extents);
  return frame;
}

Eigen::Matrix3d RotationFromRollPitchYaw(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d MakePose(const Eigen::Vector3d& position, double roll, double pitch, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = RotationFromRollPitchYaw(roll, pitch, yaw);
  pose.translation() = position;
  return pose;
}

}  // namespace sortie::world
