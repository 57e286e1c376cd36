#include "world/simulation.h"

#include <btBulletDynamicsCommon.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#include "base/check.h"
#include "world/aerodynamics.h"
#include "world/free_flight.h"
#include "world/ray_cast.h"
#include "world/surface_height.h"

namespace sortie::world {
namespace {

// Collision margins: Bullet keeps box and cylinder surfaces at their true size (the margin lies
// inside), but spheres and capsules grow by it; small objects need small margins.
constexpr double kSmallMargin = 0.002;  // m
constexpr double kPositionGain = 8.0;
constexpr int kRobotGroup =
    btBroadphaseProxy::CharacterFilter;  // collision group of robot parts   // 1/s, servo position
                                         // loop before the speed limit
// Bullet's hinge motor drives the relative rotation of body B about the hinge axis of body A;
// with the hinge axis along body +y this is +1 (checked by ArmJointFollowsPositiveRateCommand).
constexpr double kMotorSign = 1.0;

btVector3 ToBullet(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d FromBullet(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

btTransform ToBullet(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  btMatrix3x3 basis(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1),
                    r(2, 2));
  return btTransform(basis, ToBullet(pose.translation()));
}

Eigen::Isometry3d FromBullet(const btTransform& transform) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = transform.getBasis();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) pose.linear()(i, j) = b[i][j];
  }
  pose.translation() = FromBullet(transform.getOrigin());
  return pose;
}

std::unique_ptr<btCollisionShape> MakeShape(const Shape& shape) {
  switch (shape.kind) {
    case ShapeKind::kBox:
      return std::make_unique<btBoxShape>(ToBullet(shape.half_extents));
    case ShapeKind::kCylinder:
      return std::make_unique<btCylinderShapeZ>(
          btVector3(shape.radius, shape.radius, 0.5 * shape.length));
    case ShapeKind::kSphere:
      return std::make_unique<btSphereShape>(shape.radius);
    case ShapeKind::kCapsule:
      return std::make_unique<btCapsuleShapeZ>(shape.radius, shape.length);
  }
  SORTIE_CHECK(false, "unknown shape kind");
}

double WrapAngle(double angle) { return std::remainder(angle, 2.0 * std::numbers::pi); }

// Angle of a direction in the body x-z plane as in robot_model.h: d = Ry(angle) e_x.
double PlaneAngle(const Eigen::Vector3d& direction_in_body) {
  return std::atan2(-direction_in_body.z(), direction_in_body.x());
}

void HashBytes(std::uint64_t& hash, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ull;
  }
}

void HashDouble(std::uint64_t& hash, double value) { HashBytes(hash, &value, sizeof(value)); }

// Flush-to-zero and denormals-are-zero for the duration of one Bullet step (x86 SSE), restoring
// the caller's floating-point mode after. A robot hovering level at rest leaves hinge impulses and
// velocities decaying into subnormal numbers, which the CPU handles ~100x slower: measured, the
// quadrotor and arm alone took 110 us per 1 ms step instead of 6 us (world_bench
// BM_WarehouseStep, tests/peer/mujoco's BM_BulletRobot). Deterministic like any other mode; a
// trial that never meets a subnormal is unchanged bit for bit.
class ScopedFlushDenormals {
 public:
#if defined(__SSE2__)
  ScopedFlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }  // FTZ | DAZ
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }

 private:
  unsigned saved_;
#endif
};

}  // namespace

struct Simulation::Impl {
  WorldDescription world;
  SimulationConfig config;
  std::vector<StaticObject> statics;
  std::shared_ptr<const octomap::OcTree> octree;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_configuration;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> dynamics;

  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> static_bodies;
  std::unique_ptr<btRigidBody> body;
  std::unique_ptr<btRigidBody> upper_arm;
  std::unique_ptr<btRigidBody> forearm;  // forearm and gripper
  std::vector<std::unique_ptr<btRigidBody>> packages;
  std::unique_ptr<btHingeConstraint> shoulder_hinge;
  std::unique_ptr<btHingeConstraint> elbow_hinge;
  std::unique_ptr<btTypedConstraint> grip;

  // Forearm body frame: origin at the forearm+gripper centre of mass, z along d2; the
  // forearm's shape frame (link centre) is at -forearm_com_offset along z.
  double forearm_com_offset = 0.0;

  double thrust = 0.0;
  Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d external_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();
  AerodynamicsState aerodynamics;
  std::optional<double> magnet_override;
  MagnetState magnet;
  btJointFeedback grip_feedback;
  bool switch_pressed = false;
  std::optional<int> pulled_off_package;  // no re-attach until it leaves the tolerance
  bool position_mode = true;
  double shoulder_target = 0.0, elbow_target = 0.0;
  double shoulder_rate_command = 0.0, elbow_rate_command = 0.0;
  bool gripper_engaged = false;
  std::optional<int> attached;
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  std::int64_t steps = 0;
  CrashInfo crash;

  // Analytic free flight: the robot's model without a payload (built with the bodies), the
  // carried package's pose in the forearm frame (the grip's frame), the motors' last targets.
  FreeFlightModel free_flight_model;
  Eigen::Isometry3d grip_in_forearm = Eigen::Isometry3d::Identity();
  Eigen::Vector2d motor_rate = Eigen::Vector2d::Zero();  // rad/s
  std::int64_t free_flight_steps = 0;

  // The static world's solids for the analytic ground-effect height (world/surface_height.h).
  std::unique_ptr<StaticSurfaces> static_surfaces;
  // The same solids for the analytic line of sight (world/ray_cast.h), and its counts.
  std::unique_ptr<StaticSight> static_sight;
  mutable LineOfSightCounts sight_counts;
  mutable std::optional<ArmState> joints_cache;  // Joints() of the bodies' current state

  // Body poses relative to the quadrotor body for a given arm configuration.
  Eigen::Isometry3d UpperArmInBody(double shoulder) const {
    RobotConfiguration arm;
    arm.shoulder = shoulder;
    return RobotPartPoses(world.robot, arm)[static_cast<std::size_t>(RobotPart::kUpperArm)];
  }
  Eigen::Isometry3d ForearmInBody(double shoulder, double elbow) const {
    RobotConfiguration arm;
    arm.shoulder = shoulder;
    arm.elbow = elbow;
    Eigen::Isometry3d pose =
        RobotPartPoses(world.robot, arm)[static_cast<std::size_t>(RobotPart::kForearm)];
    pose.translation() += pose.linear().col(2) * forearm_com_offset;
    return pose;
  }

  btRigidBody* AddBody(double mass, btCollisionShape* shape, const Eigen::Isometry3d& pose,
                       const btVector3& inertia, BodyKind kind, int index, double friction) {
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    info.m_startWorldTransform = ToBullet(pose);
    info.m_friction = friction;
    info.m_restitution = 0.0;
    auto rigid = std::make_unique<btRigidBody>(info);
    rigid->setUserIndex(static_cast<int>(kind));
    rigid->setUserIndex2(index);
    btRigidBody* raw = rigid.get();
    if (kind == BodyKind::kStatic) {
      dynamics->addRigidBody(raw);
      static_bodies.push_back(std::move(rigid));
    } else if (kind == BodyKind::kPackage) {
      dynamics->addRigidBody(raw);
      packages.push_back(std::move(rigid));
    } else {
      // The robot's own parts never collide with each other (the hinges keep them apart).
      raw->setActivationState(DISABLE_DEACTIVATION);
      dynamics->addRigidBody(raw, kRobotGroup, btBroadphaseProxy::AllFilter & ~kRobotGroup);
      if (kind == BodyKind::kQuadrotor) body = std::move(rigid);
      if (kind == BodyKind::kUpperArm) upper_arm = std::move(rigid);
      if (kind == BodyKind::kForearm) forearm = std::move(rigid);
    }
    return raw;
  }

  btCollisionShape* Keep(std::unique_ptr<btCollisionShape> shape) {
    shapes.push_back(std::move(shape));
    return shapes.back().get();
  }

  void Build(double shoulder, double elbow) {
    collision_configuration = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_configuration.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    dynamics = std::make_unique<btDiscreteDynamicsWorld>(
        dispatcher.get(), broadphase.get(), solver.get(), collision_configuration.get());
    dynamics->setGravity(btVector3(0, 0, -world.gravity));
    // Static bodies never move: do not recompute their bounding boxes every step.
    dynamics->setForceUpdateAllAabbs(false);
    btContactSolverInfo& info = dynamics->getSolverInfo();
    info.m_numIterations = config.solver_iterations;
    info.m_splitImpulse = 1;
    // Warm starting and the solver's default randomisation are deterministic (seeded per solver);
    // keep SOLVER_RANDMIZE_ORDER off anyway.
    info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;

    // Static environment.
    for (std::size_t i = 0; i < statics.size(); ++i) {
      const StaticObject& object = statics[i];
      btCollisionShape* shape = Keep(MakeShape(object.shape));
      AddBody(0.0, shape, object.pose, btVector3(0, 0, 0), BodyKind::kStatic, static_cast<int>(i),
              object.friction);
    }
    if (octree && config.include_octomap) {
      auto compound = std::make_unique<btCompoundShape>(true, 1024);
      const double resolution = octree->getResolution();
      auto cube = std::make_unique<btBoxShape>(btVector3(0.5, 0.5, 0.5) * resolution);
      btBoxShape* cube_raw = cube.get();
      Keep(std::move(cube));
      for (auto it = octree->begin_leafs(), end = octree->end_leafs(); it != end; ++it) {
        if (!octree->isNodeOccupied(*it)) continue;
        const octomap::point3d c = it.getCoordinate();
        btCollisionShape* child = cube_raw;
        if (std::abs(it.getSize() - resolution) > 1e-9) {
          child = Keep(std::make_unique<btBoxShape>(btVector3(0.5, 0.5, 0.5) * it.getSize()));
        }
        btTransform transform;
        transform.setIdentity();
        transform.setOrigin(btVector3(c.x(), c.y(), c.z()));
        compound->addChildShape(transform, child);
      }
      btCollisionShape* shape = Keep(std::move(compound));
      AddBody(0.0, shape, Eigen::Isometry3d::Identity(), btVector3(0, 0, 0), BodyKind::kStatic,
              static_cast<int>(statics.size()), 0.8);
    }

    // Quadrotor body.
    const RobotDescription& robot = world.robot;
    {
      auto box = std::make_unique<btBoxShape>(ToBullet(robot.body_half_extents));
      box->setMargin(0.01);
      btCollisionShape* shape = Keep(std::move(box));
      AddBody(robot.body_mass, shape, world.start_pose, ToBullet(robot.body_inertia_diagonal),
              BodyKind::kQuadrotor, 0, 0.6);
      body->setDamping(config.body_linear_damping, config.body_angular_damping);
    }
    // Upper arm: a capsule, frame at the link centre, z along d1.
    {
      auto capsule = std::make_unique<btCapsuleShapeZ>(robot.link_radius, robot.upper_arm_length);
      capsule->setMargin(kSmallMargin);
      btVector3 inertia;
      capsule->calculateLocalInertia(robot.upper_arm_mass, inertia);
      btCollisionShape* shape = Keep(std::move(capsule));
      AddBody(robot.upper_arm_mass, shape, world.start_pose * UpperArmInBody(shoulder), inertia,
              BodyKind::kUpperArm, 0, 0.5);
    }
    // Forearm with the gripper: compound about the common centre of mass.
    {
      const double gripper_centre = 0.5 * robot.forearm_length + 0.5 * robot.gripper_length;
      const double total = robot.forearm_mass + robot.gripper_mass;
      forearm_com_offset = robot.gripper_mass * gripper_centre / total;
      auto compound = std::make_unique<btCompoundShape>(false, 2);
      auto capsule = std::make_unique<btCapsuleShapeZ>(robot.link_radius, robot.forearm_length);
      capsule->setMargin(kSmallMargin);
      auto disc = std::make_unique<btCylinderShapeZ>(
          btVector3(robot.gripper_radius, robot.gripper_radius, 0.5 * robot.gripper_length));
      disc->setMargin(kSmallMargin);
      btTransform child;
      child.setIdentity();
      child.setOrigin(btVector3(0, 0, -forearm_com_offset));
      compound->addChildShape(child, capsule.get());
      child.setOrigin(btVector3(0, 0, gripper_centre - forearm_com_offset));
      compound->addChildShape(child, disc.get());
      Keep(std::move(capsule));
      Keep(std::move(disc));
      // Rod plus disc inertia about the common centre of mass (x, y across the axis).
      const double l2 = robot.forearm_length;
      const double rod =
          robot.forearm_mass * (l2 * l2 / 12.0 + forearm_com_offset * forearm_com_offset);
      const double rg = robot.gripper_radius;
      const double disc_lever = gripper_centre - forearm_com_offset;
      const double disc_inertia =
          robot.gripper_mass * (rg * rg / 4.0 + robot.gripper_length * robot.gripper_length / 12.0 +
                                disc_lever * disc_lever);
      const double axial = 0.5 * robot.forearm_mass * robot.link_radius * robot.link_radius +
                           0.5 * robot.gripper_mass * rg * rg;
      btCollisionShape* shape = Keep(std::move(compound));
      AddBody(total, shape, world.start_pose * ForearmInBody(shoulder, elbow),
              btVector3(rod + disc_inertia, rod + disc_inertia, axial), BodyKind::kForearm, 0, 0.6);
    }
    // Hinges: frames whose z axis is body +y, angle measured about it (useReferenceFrameA).
    {
      Eigen::Isometry3d joint = Eigen::Isometry3d::Identity();
      joint.linear().col(0) = Eigen::Vector3d::UnitX();
      joint.linear().col(1) = -Eigen::Vector3d::UnitZ();
      joint.linear().col(2) = Eigen::Vector3d::UnitY();
      joint.translation() = robot.shoulder_in_body;
      const Eigen::Isometry3d shoulder_in_link = UpperArmInBody(0.0).inverse() * joint;
      shoulder_hinge = std::make_unique<btHingeConstraint>(*body, *upper_arm, ToBullet(joint),
                                                           ToBullet(shoulder_in_link), true);
      Eigen::Isometry3d elbow_joint = joint;
      elbow_joint.translation() =
          robot.shoulder_in_body + robot.upper_arm_length * Eigen::Vector3d::UnitX();
      const Eigen::Isometry3d elbow_in_upper = UpperArmInBody(0.0).inverse() * elbow_joint;
      const Eigen::Isometry3d elbow_in_forearm = ForearmInBody(0.0, 0.0).inverse() * elbow_joint;
      elbow_hinge = std::make_unique<btHingeConstraint>(
          *upper_arm, *forearm, ToBullet(elbow_in_upper), ToBullet(elbow_in_forearm), true);
      for (btHingeConstraint* hinge : {shoulder_hinge.get(), elbow_hinge.get()}) {
        hinge->enableAngularMotor(true, 0.0, robot.joint_max_torque * config.time_step);
        dynamics->addConstraint(hinge, true);
      }
    }

    // Packages.
    for (std::size_t i = 0; i < world.packages.size(); ++i) {
      const Package& package = world.packages[i];
      auto box = std::make_unique<btBoxShape>(ToBullet(package.HalfExtents()));
      box->setMargin(kSmallMargin);
      btVector3 inertia;
      box->calculateLocalInertia(package.mass, inertia);
      btCollisionShape* shape = Keep(std::move(box));
      btRigidBody* rigid = AddBody(package.mass, shape, package.pose, inertia, BodyKind::kPackage,
                                   static_cast<int>(i), package.friction);
      rigid->setDamping(0.05, 0.1);
      if (!config.enable_sleeping) rigid->setActivationState(DISABLE_DEACTIVATION);
    }
    shoulder_target = shoulder;
    elbow_target = elbow;
    BuildFreeFlightModel();
    BuildStaticSurfaces();
  }

  // The static bodies as solids for the analytic height, each with its Bullet shape's margin.
  void BuildStaticSurfaces() {
    std::vector<StaticSurfaces::Solid> solids;
    for (std::size_t i = 0; i < statics.size(); ++i) {
      solids.push_back(
          {statics[i].shape, statics[i].pose, static_bodies[i]->getCollisionShape()->getMargin()});
    }
    if (octree && config.include_octomap) {
      std::vector<StaticSurfaces::Solid> cells = StaticSurfaces::OctomapSolids(*octree);
      solids.insert(solids.end(), cells.begin(), cells.end());
    }
    static_sight = std::make_unique<StaticSight>(solids);
    static_surfaces = std::make_unique<StaticSurfaces>(std::move(solids));
  }

  // Folds a dynamic body's Bullet shape at its world transform into a line-of-sight test: the
  // shapes world/simulation.cc builds (boxes, Z cylinders and capsules, spheres, compounds).
  static void FoldShape(const btCollisionShape& shape, const btTransform& transform,
                        SightTest& test) {
    switch (shape.getShapeType()) {
      case BOX_SHAPE_PROXYTYPE:
        test.Box(FromBullet(transform),
                 FromBullet(static_cast<const btBoxShape&>(shape).getHalfExtentsWithMargin()));
        return;
      case CYLINDER_SHAPE_PROXYTYPE: {
        const auto& cylinder = static_cast<const btCylinderShape&>(shape);
        if (cylinder.getUpAxis() != 2) break;
        test.Cylinder(FromBullet(transform), cylinder.getRadius(),
                      cylinder.getHalfExtentsWithMargin().z(), cylinder.getMargin());
        return;
      }
      case CAPSULE_SHAPE_PROXYTYPE: {
        const auto& capsule = static_cast<const btCapsuleShape&>(shape);
        if (capsule.getUpAxis() != 2) break;
        test.Capsule(FromBullet(transform), capsule.getRadius(), capsule.getHalfHeight());
        return;
      }
      case SPHERE_SHAPE_PROXYTYPE:
        test.Capsule(FromBullet(transform), static_cast<const btSphereShape&>(shape).getRadius(),
                     0.0);
        return;
      case COMPOUND_SHAPE_PROXYTYPE: {
        const auto& compound = static_cast<const btCompoundShape&>(shape);
        for (int k = 0; k < compound.getNumChildShapes() && !test.blocked(); ++k) {
          FoldShape(*compound.getChildShape(k), transform * compound.getChildTransform(k), test);
        }
        return;
      }
      default:
        break;
    }
    test.Unsure();
  }

  // The line of sight analytically (world/ray_cast.h): the static solids, the packages (the
  // carried one too) and the arm; the quadrotor body is ignored, as by RayCast.
  Sight LineOfSightAnalytic(const Eigen::Vector3d& from, const Eigen::Vector3d& target,
                            double tolerance) const {
    SightTest test(from, target, tolerance);
    static_sight->Fold(test);
    for (std::size_t i = 0; i < packages.size() && !test.blocked(); ++i) {
      FoldShape(*packages[i]->getCollisionShape(), packages[i]->getWorldTransform(), test);
    }
    for (const btRigidBody* part : {upper_arm.get(), forearm.get()}) {
      if (!test.blocked()) FoldShape(*part->getCollisionShape(), part->getWorldTransform(), test);
    }
    return test.result();
  }

  static FreeFlightLink LinkOf(const btRigidBody& rigid, const Eigen::Isometry3d& frame_at_zero,
                               int joints) {
    FreeFlightLink link;
    link.mass = 1.0 / rigid.getInvMass();
    link.inertia_diagonal = FromBullet(rigid.getLocalInertia());
    link.frame_at_zero = frame_at_zero;
    link.joints = joints;
    link.linear_damping = rigid.getLinearDamping();
    link.angular_damping = rigid.getAngularDamping();
    return link;
  }

  void BuildFreeFlightModel() {
    const RobotDescription& robot = world.robot;
    FreeFlightModel& model = free_flight_model;
    model.link_count = 3;
    model.links[0] = LinkOf(*body, Eigen::Isometry3d::Identity(), 0);
    model.links[1] = LinkOf(*upper_arm, UpperArmInBody(0.0), 1);
    model.links[2] = LinkOf(*forearm, ForearmInBody(0.0, 0.0), 2);
    model.shoulder_in_body = robot.shoulder_in_body;
    model.elbow_in_body_at_zero =
        robot.shoulder_in_body + robot.upper_arm_length * Eigen::Vector3d::UnitX();
    model.gravity = Eigen::Vector3d(0.0, 0.0, -world.gravity);
  }

  bool IsRobot(const btCollisionObject* object) const {
    const BodyKind kind = KindOf(object);
    return kind == BodyKind::kQuadrotor || kind == BodyKind::kUpperArm ||
           kind == BodyKind::kForearm ||
           (attached && object == packages[static_cast<std::size_t>(*attached)].get());
  }

  // Whether this step may be flown analytically (SimulationConfig::free_flight).
  bool FreeFlightAllowed() const {
    if (!config.free_flight) return false;
    // A carry under a magnet stays on Bullet unless free_flight_carries: the demand is the same
    // wrench in both engines (CheckMagnet), but the handover into free flight turns Bullet's joint
    // lag into a one-step impulse on the package (SimulationConfig::free_flight_carries).
    if (attached && HoldingForce() && !config.free_flight_carries) return false;
    for (std::size_t i = 0; i < packages.size(); ++i) {
      if (attached && *attached == static_cast<int>(i)) continue;
      if (packages[i]->isActive()) return false;
    }
    for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      if (manifold->getNumContacts() > 0 &&
          (IsRobot(manifold->getBody0()) || IsRobot(manifold->getBody1()))) {
        return false;
      }
    }
    btVector3 low(BT_LARGE_FLOAT, BT_LARGE_FLOAT, BT_LARGE_FLOAT);
    btVector3 high = -low;
    const btRigidBody* parts[] = {
        body.get(), upper_arm.get(), forearm.get(),
        attached ? packages[static_cast<std::size_t>(*attached)].get() : nullptr};
    for (const btRigidBody* part : parts) {
      if (part == nullptr) continue;
      btVector3 part_low, part_high;
      part->getCollisionShape()->getAabb(part->getWorldTransform(), part_low, part_high);
      // Conservative motion within the step: every point of the part lies within its box's
      // half diagonal of its centre of mass.
      const btScalar reach =
          0.5 * (part_high - part_low).length() +
          (part->getCenterOfMassPosition() - 0.5 * (part_high + part_low)).length();
      const btScalar motion = config.time_step * (part->getLinearVelocity().length() +
                                                  part->getAngularVelocity().length() * reach);
      low.setMin(part_low - btVector3(motion, motion, motion));
      high.setMax(part_high + btVector3(motion, motion, motion));
    }
    const btScalar grow = gContactBreakingThreshold + config.free_flight_margin;
    low -= btVector3(grow, grow, grow);
    high += btVector3(grow, grow, grow);

    struct Blocked : btBroadphaseAabbCallback {
      Blocked(const Impl& impl, const btVector3& a, const btVector3& b)
          : impl_(impl), low_(a), high_(b) {}
      bool process(const btBroadphaseProxy* proxy) override {
        const auto* object = static_cast<const btCollisionObject*>(proxy->m_clientObject);
        if (impl_.IsRobot(object)) return true;
        const btCollisionShape* shape = object->getCollisionShape();
        if (shape->isCompound()) {
          const auto* compound = static_cast<const btCompoundShape*>(shape);
          if (const btDbvt* tree = compound->getDynamicAabbTree(); tree && tree->m_root) {
            // The OctoMap's cells: test the box against each cell's, in the compound's frame.
            const btTransform inverse = object->getWorldTransform().inverse();
            const btTransform box(inverse.getBasis(), inverse * (0.5 * (low_ + high_)));
            btVector3 local_low, local_high;
            btTransformAabb(0.5 * (high_ - low_), gContactBreakingThreshold, box, local_low,
                            local_high);
            struct Any : btDbvt::ICollide {
              bool hit = false;
              void Process(const btDbvtNode*) override { hit = true; }
            } any;
            tree->collideTV(tree->m_root, btDbvtVolume::FromMM(local_low, local_high), any);
            if (!any.hit) return true;
          }
        }
        blocked = true;
        return false;
      }
      const Impl& impl_;
      btVector3 low_, high_;
      bool blocked = false;
    } blocked(*this, low, high);
    broadphase->aabbTest(low, high, blocked);
    return !blocked.blocked;
  }

  // One analytic step of the robot (world/free_flight.h) from the state in Bullet's bodies, the
  // forces applied to them this step and the motors' targets; the result is written back.
  void FreeFlightStep() {
    // The robot's model as built; a copy with the payload only while one is carried.
    std::optional<FreeFlightModel> with_payload;
    btRigidBody* payload = attached ? packages[static_cast<std::size_t>(*attached)].get() : nullptr;
    if (payload != nullptr) {
      with_payload = free_flight_model;
      with_payload->link_count = 4;
      with_payload->links[3] = LinkOf(*payload, ForearmInBody(0.0, 0.0) * grip_in_forearm, 2);
    }
    const FreeFlightModel& model = with_payload ? *with_payload : free_flight_model;
    const ArmState arm = Joints();
    FreeFlightState state;
    state.body_pose = FromBullet(body->getWorldTransform());
    state.linear_velocity = FromBullet(body->getLinearVelocity());
    state.angular_velocity = FromBullet(body->getAngularVelocity());
    state.joints = {arm.shoulder, arm.elbow};
    state.joint_rates = {arm.shoulder_rate, arm.elbow_rate};
    FreeFlightInput input;
    input.body_force = FromBullet(body->getTotalForce());
    input.body_torque = FromBullet(body->getTotalTorque());
    input.motor_rate = motor_rate;
    input.max_motor_impulse = world.robot.joint_max_torque * config.time_step;
    dynamics->clearForces();
    const FreeFlightStepResult result = StepFreeFlight(model, state, input, config.time_step);
    btRigidBody* parts[] = {body.get(), upper_arm.get(), forearm.get(), payload};
    for (int i = 0; i < model.link_count; ++i) {
      btRigidBody& rigid = *parts[i];
      const LinkMotion& motion = result.links[static_cast<std::size_t>(i)];
      rigid.setCenterOfMassTransform(ToBullet(motion.pose));
      rigid.setLinearVelocity(ToBullet(motion.linear_velocity));
      rigid.setAngularVelocity(ToBullet(motion.angular_velocity));
      dynamics->updateSingleAabb(&rigid);
    }
    if (payload != nullptr) {
      grip_feedback.m_appliedForceBodyB = ToBullet(result.payload_force);
      grip_feedback.m_appliedTorqueBodyB = ToBullet(result.payload_torque);
      grip_feedback.m_appliedForceBodyA = -grip_feedback.m_appliedForceBodyB;
      grip_feedback.m_appliedTorqueBodyA = btVector3(0, 0, 0);
    }
  }

  // The joints as read from the bodies, evaluated once per state: the servos, the free-flight
  // step and the drivers' read-backs (JointState, Configuration) all ask for them each step. A
  // pure function of the bodies' transforms and velocities, so the cache changes no result; it
  // is dropped wherever those change (Step, SetQuadrotorState).
  ArmState Joints() const {
    if (!joints_cache) joints_cache = ReadJoints();
    return *joints_cache;
  }

  ArmState ReadJoints() const {
    const Eigen::Matrix3d body_rotation = FromBullet(body->getWorldTransform()).linear();
    const Eigen::Matrix3d upper = FromBullet(upper_arm->getWorldTransform()).linear();
    const Eigen::Matrix3d fore = FromBullet(forearm->getWorldTransform()).linear();
    ArmState state;
    state.shoulder = PlaneAngle(body_rotation.transpose() * upper.col(2));
    const double forearm_angle = PlaneAngle(body_rotation.transpose() * fore.col(2));
    state.elbow = WrapAngle(forearm_angle - state.shoulder);
    const Eigen::Vector3d axis = body_rotation.col(1);
    const Eigen::Vector3d w_body = FromBullet(body->getAngularVelocity());
    const Eigen::Vector3d w_upper = FromBullet(upper_arm->getAngularVelocity());
    const Eigen::Vector3d w_fore = FromBullet(forearm->getAngularVelocity());
    state.shoulder_rate = (w_upper - w_body).dot(axis);
    state.elbow_rate = (w_fore - w_upper).dot(axis);
    return state;
  }

  Eigen::Isometry3d GripperFrame() const {
    // Forearm end (gripper base), z along d2.
    Eigen::Isometry3d pose = FromBullet(forearm->getWorldTransform());
    pose.translation() +=
        pose.linear().col(2) * (0.5 * world.robot.forearm_length - forearm_com_offset);
    return pose;
  }

  Eigen::Isometry3d EndEffector() const {
    Eigen::Isometry3d pose = GripperFrame();
    pose.translation() += pose.linear().col(2) * world.robot.gripper_length;
    return pose;
  }

  // Whether the end effector at `effector` (world) is farther from package `index`'s centre than
  // any point within `reach` of the package's plate centre: then no plate test can pass. A
  // conservative, exact early rejection (1 um of slack against rounding), so that the per-step
  // plate tests cost nothing for the packages far from the gripper.
  bool BeyondPlate(int index, const Eigen::Vector3d& effector, double reach) const {
    const Package& package = world.packages[static_cast<std::size_t>(index)];
    const Eigen::Vector3d centre =
        FromBullet(packages[static_cast<std::size_t>(index)]->getWorldTransform().getOrigin());
    const double bound = package.plate_in_package.translation().norm() + reach + 1e-6;
    return (effector - centre).squaredNorm() > bound * bound;
  }

  bool WithinTolerance(int index) const {
    const RobotDescription& robot = world.robot;
    const Eigen::Isometry3d effector = EndEffector();
    if (BeyondPlate(index, effector.translation(),
                    std::hypot(std::max(0.005, robot.attach_perpendicular_tolerance),
                               robot.attach_parallel_tolerance))) {
      return false;
    }
    const auto [normal, perpendicular, parallel] = PlateOffsetOf(index, effector.translation());
    const double facing = -effector.linear().col(2).dot(normal);
    // Slightly behind the plate surface is allowed: contacts penetrate by a few millimetres.
    return perpendicular >= -0.005 && perpendicular <= robot.attach_perpendicular_tolerance &&
           parallel <= robot.attach_parallel_tolerance &&
           facing >= std::cos(robot.attach_max_angle);
  }

  std::optional<double> HoldingForce() const {
    if (magnet_override) return magnet_override;
    if (world.plant.magnet.enabled) return world.plant.magnet.holding_force_n;
    return std::nullopt;
  }

  // Where a point (the end effector) lies from package `index`'s plate centre: along the plate's
  // normal (out of the package) and across it.
  struct PlateOffset {
    Eigen::Vector3d normal;
    double perpendicular = 0.0;
    double parallel = 0.0;
  };
  PlateOffset PlateOffsetOf(int index, const Eigen::Vector3d& point) const {
    const Package& package = world.packages[static_cast<std::size_t>(index)];
    const Eigen::Isometry3d plate =
        FromBullet(packages[static_cast<std::size_t>(index)]->getWorldTransform()) *
        package.plate_in_package;
    PlateOffset result;
    result.normal = plate.linear().col(2);
    const Eigen::Vector3d offset = point - plate.translation();
    result.perpendicular = offset.dot(result.normal);
    result.parallel = (offset - result.perpendicular * result.normal).norm();
    return result;
  }

  void Attach(int index) {
    btRigidBody& package = *packages[static_cast<std::size_t>(index)];
    if (world.plant.magnet.enabled) {
      // The magnets pull the plate flush against the gripper face (a few ms in reality).
      const Package& description = world.packages[static_cast<std::size_t>(index)];
      const Eigen::Isometry3d pose = FromBullet(package.getWorldTransform());
      const Eigen::Vector3d normal = (pose * description.plate_in_package).linear().col(2);
      Eigen::Isometry3d snapped = pose;
      snapped.translation() +=
          PlateOffsetOf(index, EndEffector().translation()).perpendicular * normal;
      package.setWorldTransform(ToBullet(snapped));
      package.setCenterOfMassTransform(ToBullet(snapped));
    }
    const btTransform in_forearm =
        forearm->getWorldTransform().inverse() * package.getWorldTransform();
    btTransform identity;
    identity.setIdentity();
    grip_in_forearm = FromBullet(in_forearm);
    grip = std::make_unique<btFixedConstraint>(*forearm, package, in_forearm, identity);
    grip_feedback = btJointFeedback{};
    grip->setJointFeedback(&grip_feedback);
    dynamics->addConstraint(grip.get(), true);
    // The constraint disables the pair's collision, but a manifold the pair already had (the
    // plate touching the gripper face before the grasp) stays in the pair cache: never refreshed
    // again, still solved every step, a phantom contact at its last world point that fights the
    // constraint for the package's load (measured: a 0.26 N push 0.5 m away from the carried
    // package, the constraint's share of the demand 13.6 N for a 6.5 N load). Drop it.
    btOverlappingPairCache& pairs = *broadphase->getOverlappingPairCache();
    if (btBroadphasePair* pair =
            pairs.findPair(forearm->getBroadphaseHandle(), package.getBroadphaseHandle())) {
      pairs.cleanOverlappingPair(*pair, dispatcher.get());
    }
    package.setActivationState(DISABLE_DEACTIVATION);
    attached = index;
  }

  void Release() {
    if (!attached) return;
    dynamics->removeConstraint(grip.get());
    grip.reset();
    btRigidBody& package = *packages[static_cast<std::size_t>(*attached)];
    package.forceActivationState(ACTIVE_TAG);
    package.activate(true);
    if (!config.enable_sleeping) package.setActivationState(DISABLE_DEACTIVATION);
    attached.reset();
  }

  void UpdateServos() {
    const RobotDescription& robot = world.robot;
    const ArmState state = Joints();
    double shoulder_rate = shoulder_rate_command;
    double elbow_rate = elbow_rate_command;
    if (position_mode) {
      shoulder_rate = kPositionGain * (shoulder_target - state.shoulder);
      elbow_rate = kPositionGain * (elbow_target - state.elbow);
    }
    // Stop at the joint limits.
    if ((state.shoulder >= robot.shoulder_max && shoulder_rate > 0) ||
        (state.shoulder <= robot.shoulder_min && shoulder_rate < 0)) {
      shoulder_rate = 0.0;
    }
    if ((state.elbow >= robot.elbow_max && elbow_rate > 0) ||
        (state.elbow <= robot.elbow_min && elbow_rate < 0)) {
      elbow_rate = 0.0;
    }
    const double limit = robot.joint_speed_limit;
    shoulder_rate = std::clamp(shoulder_rate, -limit, limit);
    elbow_rate = std::clamp(elbow_rate, -limit, limit);
    const double max_impulse = robot.joint_max_torque * config.time_step;
    motor_rate = {shoulder_rate, elbow_rate};
    shoulder_hinge->enableAngularMotor(true, kMotorSign * shoulder_rate, max_impulse);
    elbow_hinge->enableAngularMotor(true, kMotorSign * elbow_rate, max_impulse);
  }

  BodyKind KindOf(const btCollisionObject* object) const {
    return static_cast<BodyKind>(object->getUserIndex());
  }

  void DetectCrash(double speed) {
    if (crash.crashed) return;
    const int manifolds = dispatcher->getNumManifolds();
    for (int m = 0; m < manifolds; ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      if (manifold->getNumContacts() == 0) continue;
      const btCollisionObject* a = manifold->getBody0();
      const btCollisionObject* b = manifold->getBody1();
      const BodyKind kind_a = KindOf(a);
      const BodyKind kind_b = KindOf(b);
      const bool robot_a = kind_a == BodyKind::kQuadrotor || kind_a == BodyKind::kUpperArm ||
                           kind_a == BodyKind::kForearm;
      const bool robot_b = kind_b == BodyKind::kQuadrotor || kind_b == BodyKind::kUpperArm ||
                           kind_b == BodyKind::kForearm;
      if (robot_a == robot_b) continue;  // robot-robot (excluded anyway) or environment only
      const btCollisionObject* robot_object = robot_a ? a : b;
      const btCollisionObject* other = robot_a ? b : a;
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        const btManifoldPoint& point = manifold->getContactPoint(c);
        if (point.getDistance() > 0.001) continue;
        if (KindOf(robot_object) == BodyKind::kForearm) {
          // Contacts on the gripper disc (the forearm's far end) are handling, not crashes.
          const btVector3 local = robot_a ? point.m_localPointA : point.m_localPointB;
          const double gripper_start = 0.5 * world.robot.forearm_length - forearm_com_offset;
          if (local.z() >= gripper_start - 0.005) continue;
        }
        const double impulse = point.getAppliedImpulse();
        if (impulse > config.crash_impulse || speed > config.crash_speed) {
          crash.crashed = true;
          crash.time = static_cast<double>(steps) * config.time_step;
          crash.robot_body = KindOf(robot_object);
          crash.other = KindOf(other);
          crash.other_index = other->getUserIndex2();
          crash.impulse = impulse;
          crash.speed = speed;
          return;
        }
      }
    }
  }

  // Height of `from` over the first surface straight below it that is not the robot or the
  // package it carries; +inf when nothing is within `range`. Bullet's ray test.
  double HeightOverSurfaceByRay(const Eigen::Vector3d& from_point, double range) const {
    const btVector3 from = ToBullet(from_point);
    const btVector3 to = from - btVector3(0, 0, range);
    struct Callback : btCollisionWorld::ClosestRayResultCallback {
      Callback(const btVector3& a, const btVector3& b, const btCollisionObject* carried)
          : ClosestRayResultCallback(a, b), carried_(carried) {
        m_collisionFilterMask = btBroadphaseProxy::AllFilter & ~kRobotGroup;
      }
      bool needsCollision(btBroadphaseProxy* proxy) const override {
        if (proxy->m_clientObject == carried_) return false;
        return ClosestRayResultCallback::needsCollision(proxy);
      }
      const btCollisionObject* carried_;
    } callback(from, to, attached ? packages[static_cast<std::size_t>(*attached)].get() : nullptr);
    dynamics->rayTest(from, to, callback);
    if (!callback.hasHit()) return std::numeric_limits<double>::infinity();
    return callback.m_closestHitFraction * range;
  }

  // The same analytically (world/surface_height.h): the static solids, then every package not
  // carried as a box; the ray where a shape is not handled exactly or `from` lies in a solid.
  SurfaceHeight HeightOverSurface(const Eigen::Vector3d& from, double range) const {
    SurfaceLook look = static_surfaces->Look(from, range);
    for (std::size_t i = 0; i < packages.size() && look.exact; ++i) {
      if (attached && *attached == static_cast<int>(i)) continue;
      const btTransform& transform = packages[i]->getWorldTransform();
      const Eigen::Vector3d centre = FromBullet(transform.getOrigin());
      const Eigen::Vector3d half = world.packages[i].HalfExtents();
      // Beyond the package's bounding sphere the line cannot meet it.
      if (std::hypot(from.x() - centre.x(), from.y() - centre.y()) > half.norm() + 1e-9) continue;
      if (const auto span = BoxVerticalSpan(FromBullet(transform), half, from.x(), from.y())) {
        FoldSpan(*span, from.z(), range, look);
      }
    }
    if (look.exact) return {look.height, false};
    return {HeightOverSurfaceByRay(from, range), true};
  }

  // The plant's aerodynamics (world/plant.h) for this step: the thrust after ground effect and
  // the drag forces on the body; downwash forces on the packages are applied here.
  double ApplyAerodynamics() {
    const PlantDescription& plant = world.plant;
    const Eigen::Isometry3d pose = FromBullet(body->getWorldTransform());
    const Eigen::Vector3d body_z = pose.linear().col(2);
    double applied_thrust = thrust;
    aerodynamics.ground_effect_gain = 1.0;
    if (plant.ground_effect.enabled && thrust > 0.0) {
      aerodynamics.height_over_surface =
          HeightOverSurface(pose.translation(), 8.0 * plant.ground_effect.rotor_radius_m).height;
      aerodynamics.ground_effect_gain =
          GroundEffectGain(aerodynamics.height_over_surface, plant.ground_effect);
      applied_thrust *= aerodynamics.ground_effect_gain;
    }
    const Eigen::Vector3d v_air = FromBullet(body->getLinearVelocity()) - wind;
    aerodynamics.rotor_drag = RotorDragForce(applied_thrust, v_air, body_z, plant.rotor_drag);
    aerodynamics.body_drag = BodyDragForce(v_air, pose.linear(), plant.body_drag);
    body->applyCentralForce(ToBullet(aerodynamics.rotor_drag + aerodynamics.body_drag));
    if (plant.downwash.enabled) {
      aerodynamics.downwash_on_package.assign(packages.size(), Eigen::Vector3d::Zero());
      for (std::size_t i = 0; i < packages.size(); ++i) {
        if (attached && *attached == static_cast<int>(i)) continue;  // moves with the robot
        btRigidBody& package = *packages[i];
        const Eigen::Isometry3d package_pose = FromBullet(package.getWorldTransform());
        const double speed = DownwashSpeed(package_pose.translation(), pose.translation(), -body_z,
                                           applied_thrust, plant.downwash);
        const Eigen::Vector3d force = DownwashForce(speed, -body_z, world.packages[i].size,
                                                    package_pose.linear(), plant.downwash);
        aerodynamics.downwash_on_package[i] = force;
        if (force.squaredNorm() < 1e-6) continue;
        // A resting package wakes when the jet's force is a noticeable part of its weight.
        if (!package.isActive() && force.norm() < 0.05 * world.packages[i].mass * world.gravity) {
          continue;
        }
        package.activate(true);
        package.applyCentralForce(ToBullet(force));
      }
    }
    return applied_thrust;
  }

  // With a holding force, the plate comes off when the magnet's demand (world/plant.h,
  // MagnetConfig) exceeds it. The demand is computed from the whole wrench the gripper applies to
  // the package. In Bullet that is the grip constraint's feedback alone: the constraint disables
  // the forearm-package pair's collision and Attach drops the pair's manifold, so no face contact
  // shares the load (MagnetLoadTest.*); contacts of the body or the upper arm with the package do
  // not pass through the magnet. Analytically it is the payload's Newton-Euler wrench
  // (FreeFlightStepResult::payload_force/torque), written into grip_feedback by FreeFlightStep.
  void CheckMagnet() {
    magnet.pulled_off = false;
    const std::optional<double> holding = HoldingForce();
    magnet.holding_force = holding.value_or(0.0);
    magnet.demand = 0.0;
    if (!attached || !holding) return;
    const Package& package = world.packages[static_cast<std::size_t>(*attached)];
    const Eigen::Isometry3d pose =
        FromBullet(packages[static_cast<std::size_t>(*attached)]->getWorldTransform());
    const Eigen::Isometry3d plate = pose * package.plate_in_package;
    const Eigen::Vector3d normal = plate.linear().col(2);  // out of the package, to the gripper
    const Eigen::Vector3d force = FromBullet(grip_feedback.m_appliedForceBodyB);
    const Eigen::Vector3d torque_com = FromBullet(grip_feedback.m_appliedTorqueBodyB);
    // The same wrench about the plate centre.
    const Eigen::Vector3d torque_plate =
        torque_com + (pose.translation() - plate.translation()).cross(force);
    const double pull = std::max(0.0, force.dot(normal));
    const double shear = (force - force.dot(normal) * normal).norm();
    const double prying = (torque_plate - torque_plate.dot(normal) * normal).norm();
    magnet.demand =
        pull + prying / (0.5 * package.plate_size) + shear / world.plant.magnet.shear_friction;
    if (magnet.demand > *holding) {
      pulled_off_package = attached;
      Release();
      magnet.pulled_off = true;
      ++magnet.pull_offs;
    }
  }

  bool PlateAgainstGripper() const {
    const RobotDescription& robot = world.robot;
    const Eigen::Isometry3d effector = EndEffector();
    const Eigen::Vector3d face_normal = effector.linear().col(2);
    for (int i = 0; i < static_cast<int>(packages.size()); ++i) {
      const Package& package = world.packages[static_cast<std::size_t>(i)];
      if (BeyondPlate(i, effector.translation(), std::hypot(0.005, 0.5 * package.plate_size))) {
        continue;
      }
      const auto [plate_normal, perpendicular, parallel] = PlateOffsetOf(i, effector.translation());
      if (perpendicular >= -0.005 && perpendicular <= 0.004 &&
          parallel <= 0.5 * package.plate_size &&
          -face_normal.dot(plate_normal) >= std::cos(robot.attach_max_angle)) {
        return true;
      }
    }
    return false;
  }

  void Step() {
    UpdateServos();
    const btMatrix3x3& rotation = body->getWorldTransform().getBasis();
    const double applied_thrust = ApplyAerodynamics();
    body->applyCentralForce(rotation * btVector3(0, 0, applied_thrust) + ToBullet(external_force));
    body->applyTorque(rotation * ToBullet(torque_body));
    const btVector3 velocity_before = body->getLinearVelocity();
    if (FreeFlightAllowed()) {
      const ScopedFlushDenormals flush;
      FreeFlightStep();
      ++free_flight_steps;
    } else {
      const ScopedFlushDenormals flush;
      dynamics->stepSimulation(config.time_step, 0, config.time_step);
    }
    joints_cache.reset();
    ++steps;
    acceleration = FromBullet((body->getLinearVelocity() - velocity_before) / config.time_step);
    CheckMagnet();
    if (pulled_off_package && !WithinTolerance(*pulled_off_package)) pulled_off_package.reset();
    if (gripper_engaged && !attached) {
      for (int i = 0; i < static_cast<int>(packages.size()); ++i) {
        if (pulled_off_package && *pulled_off_package == i) continue;
        if (WithinTolerance(i)) {
          Attach(i);
          break;
        }
      }
    }
    DetectCrash(velocity_before.length());
    switch_pressed = world.plant.magnet.enabled ? PlateAgainstGripper() : attached.has_value();
  }

  std::vector<const btRigidBody*> DynamicBodies() const {
    std::vector<const btRigidBody*> all = {body.get(), upper_arm.get(), forearm.get()};
    for (const auto& package : packages) all.push_back(package.get());
    return all;
  }
};

Simulation::Simulation(const WorldDescription& world, const SimulationConfig& config,
                       double initial_shoulder, double initial_elbow)
    : Simulation(world, LoadOctomap(world), config, initial_shoulder, initial_elbow) {}

Simulation::Simulation(const WorldDescription& world, std::shared_ptr<const octomap::OcTree> octree,
                       const SimulationConfig& config, double initial_shoulder,
                       double initial_elbow)
    : impl_(std::make_unique<Impl>()) {
  SORTIE_CHECK(config.time_step > 0.0 && config.time_step <= 0.01,
               "simulation time step must lie in (0, 10 ms]");
  impl_->world = world;
  impl_->config = config;
  impl_->statics = world.AllStaticObjects();
  impl_->octree = std::move(octree);
  impl_->Build(initial_shoulder, initial_elbow);
}

Simulation::~Simulation() {
  Impl& impl = *impl_;
  if (impl.grip) impl.dynamics->removeConstraint(impl.grip.get());
  impl.dynamics->removeConstraint(impl.shoulder_hinge.get());
  impl.dynamics->removeConstraint(impl.elbow_hinge.get());
  for (const btRigidBody* rigid : impl.DynamicBodies()) {
    impl.dynamics->removeRigidBody(const_cast<btRigidBody*>(rigid));
  }
  for (auto& rigid : impl.static_bodies) impl.dynamics->removeRigidBody(rigid.get());
}

void Simulation::Step() { impl_->Step(); }

void Simulation::StepMany(int count) {
  for (int i = 0; i < count; ++i) impl_->Step();
}

void Simulation::Advance(double seconds) {
  StepMany(static_cast<int>(std::llround(seconds / impl_->config.time_step)));
}

double Simulation::time() const {
  return static_cast<double>(impl_->steps) * impl_->config.time_step;
}
std::int64_t Simulation::step_count() const { return impl_->steps; }
std::int64_t Simulation::free_flight_steps() const { return impl_->free_flight_steps; }
double Simulation::time_step() const { return impl_->config.time_step; }

void Simulation::SetRotorWrench(double thrust, const Eigen::Vector3d& torque_body) {
  impl_->thrust = thrust;
  impl_->torque_body = torque_body;
}

void Simulation::SetExternalForce(const Eigen::Vector3d& force_world) {
  impl_->external_force = force_world;
}

BodyState Simulation::QuadrotorState() const {
  return {FromBullet(impl_->body->getWorldTransform()),
          FromBullet(impl_->body->getLinearVelocity()),
          FromBullet(impl_->body->getAngularVelocity())};
}

Eigen::Vector3d Simulation::QuadrotorAcceleration() const { return impl_->acceleration; }

double Simulation::RobotMass() const {
  double mass = impl_->world.robot.TotalMass();
  if (impl_->attached)
    mass += impl_->world.packages[static_cast<std::size_t>(*impl_->attached)].mass;
  return mass;
}

void Simulation::SetQuadrotorState(const BodyState& state) {
  Impl& impl = *impl_;
  const ArmState joints = impl.Joints();
  const Eigen::Isometry3d old_body = FromBullet(impl.body->getWorldTransform());
  std::vector<btRigidBody*> moving = {impl.body.get(), impl.upper_arm.get(), impl.forearm.get()};
  if (impl.attached)
    moving.push_back(impl.packages[static_cast<std::size_t>(*impl.attached)].get());
  for (btRigidBody* rigid : moving) {
    const Eigen::Isometry3d relative = old_body.inverse() * FromBullet(rigid->getWorldTransform());
    const Eigen::Isometry3d pose = state.pose * relative;
    rigid->setWorldTransform(ToBullet(pose));
    rigid->setCenterOfMassTransform(ToBullet(pose));
    const Eigen::Vector3d r = pose.translation() - state.pose.translation();
    rigid->setLinearVelocity(ToBullet(state.linear_velocity + state.angular_velocity.cross(r)));
    rigid->setAngularVelocity(ToBullet(state.angular_velocity));
    rigid->activate(true);
  }
  impl.joints_cache.reset();
  (void)joints;
}

void Simulation::SetJointTargets(double shoulder, double elbow) {
  const RobotDescription& robot = impl_->world.robot;
  impl_->position_mode = true;
  impl_->shoulder_target = std::clamp(shoulder, robot.shoulder_min, robot.shoulder_max);
  impl_->elbow_target = std::clamp(elbow, robot.elbow_min, robot.elbow_max);
}

void Simulation::SetJointVelocities(double shoulder_rate, double elbow_rate) {
  impl_->position_mode = false;
  impl_->shoulder_rate_command = shoulder_rate;
  impl_->elbow_rate_command = elbow_rate;
}

ArmState Simulation::JointState() const { return impl_->Joints(); }

RobotConfiguration Simulation::Configuration() const {
  const ArmState joints = impl_->Joints();
  RobotConfiguration config;
  config.body_pose = FromBullet(impl_->body->getWorldTransform());
  config.shoulder = joints.shoulder;
  config.elbow = joints.elbow;
  return config;
}

void Simulation::SetGripperEngaged(bool engaged) {
  impl_->gripper_engaged = engaged;
  if (!engaged) impl_->Release();
}

GripperState Simulation::Gripper() const {
  return {impl_->gripper_engaged, impl_->attached, impl_->switch_pressed};
}

void Simulation::SetWindVelocity(const Eigen::Vector3d& wind_world) { impl_->wind = wind_world; }

AerodynamicsState Simulation::Aerodynamics() const { return impl_->aerodynamics; }

void Simulation::SetMagnetHoldingForce(std::optional<double> newtons) {
  impl_->magnet_override = newtons;
}

MagnetState Simulation::Magnet() const { return impl_->magnet; }

void Simulation::ApplyPackageImpulse(int index, const Eigen::Vector3d& impulse_world) {
  SORTIE_CHECK(index >= 0 && index < package_count(), "package index out of range");
  btRigidBody& rigid = *impl_->packages[static_cast<std::size_t>(index)];
  rigid.activate(true);
  rigid.applyCentralImpulse(ToBullet(impulse_world));
}

std::optional<Eigen::Isometry3d> Simulation::AttachedPackageInGripper() const {
  if (!impl_->attached) return std::nullopt;
  return impl_->GripperFrame().inverse() *
         FromBullet(
             impl_->packages[static_cast<std::size_t>(*impl_->attached)]->getWorldTransform());
}

bool Simulation::WithinAttachTolerance(int package_index) const {
  SORTIE_CHECK(package_index >= 0 && package_index < package_count(), "package index out of range");
  return impl_->WithinTolerance(package_index);
}

Eigen::Isometry3d Simulation::EndEffectorPose() const { return impl_->EndEffector(); }

int Simulation::package_count() const { return static_cast<int>(impl_->packages.size()); }

BodyState Simulation::PackageState(int index) const {
  SORTIE_CHECK(index >= 0 && index < package_count(), "package index out of range");
  const btRigidBody& rigid = *impl_->packages[static_cast<std::size_t>(index)];
  return {FromBullet(rigid.getWorldTransform()), FromBullet(rigid.getLinearVelocity()),
          FromBullet(rigid.getAngularVelocity())};
}

bool Simulation::PackageSleeping(int index) const {
  SORTIE_CHECK(index >= 0 && index < package_count(), "package index out of range");
  return impl_->packages[static_cast<std::size_t>(index)]->getActivationState() == ISLAND_SLEEPING;
}

void Simulation::SetPackagePose(int index, const Eigen::Isometry3d& pose) {
  SORTIE_CHECK(index >= 0 && index < package_count(), "package index out of range");
  if (impl_->attached && *impl_->attached == index) impl_->Release();
  btRigidBody& rigid = *impl_->packages[static_cast<std::size_t>(index)];
  rigid.setWorldTransform(ToBullet(pose));
  rigid.setCenterOfMassTransform(ToBullet(pose));
  rigid.setLinearVelocity(btVector3(0, 0, 0));
  rigid.setAngularVelocity(btVector3(0, 0, 0));
  rigid.activate(true);
}

std::optional<Eigen::Isometry3d> Simulation::MarkerPose(int marker_id) const {
  const WorldDescription& world = impl_->world;
  for (std::size_t i = 0; i < world.packages.size(); ++i) {
    if (world.packages[i].marker_id == marker_id) {
      return FromBullet(impl_->packages[i]->getWorldTransform()) *
             world.packages[i].marker_in_package;
    }
  }
  for (const Slot& slot : world.slots) {
    if (slot.marker && slot.marker->id == marker_id) return slot.marker->pose;
  }
  for (const Marker& marker : world.markers) {
    if (marker.id == marker_id) return marker.pose;
  }
  return std::nullopt;
}

std::optional<int> Simulation::PackageSlot(int index) const {
  // Resting: let go of by the gripper and (nearly) still, not carried or falling past the slot.
  if (impl_->attached && *impl_->attached == index) return std::nullopt;
  const BodyState state = PackageState(index);
  constexpr double kRestingSpeed = 0.05;  // m/s
  if (state.linear_velocity.norm() > kRestingSpeed) return std::nullopt;
  const Package& package = impl_->world.packages[static_cast<std::size_t>(index)];
  for (const Slot& slot : impl_->world.slots) {
    // The centre sits half the package height above the surface when resting.
    const Eigen::Vector3d bottom =
        state.pose.translation() - Eigen::Vector3d(0, 0, 0.5 * package.size.z());
    if (slot.Contains(bottom, 0.05)) return slot.id;
  }
  return std::nullopt;
}

namespace {

// Closest hit, ignoring the quadrotor body (the camera sits inside its collision box).
struct RayCallback : btCollisionWorld::ClosestRayResultCallback {
  RayCallback(const btVector3& from, const btVector3& to, const btCollisionObject* ignored)
      : ClosestRayResultCallback(from, to), ignored_(ignored) {}
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    if (proxy->m_clientObject == ignored_) return false;
    return ClosestRayResultCallback::needsCollision(proxy);
  }
  const btCollisionObject* ignored_;
};

}  // namespace

RayHit Simulation::RayCast(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  RayCallback callback(ToBullet(from), ToBullet(to), impl_->body.get());
  impl_->dynamics->rayTest(ToBullet(from), ToBullet(to), callback);
  RayHit hit;
  if (!callback.hasHit()) return hit;
  hit.hit = true;
  hit.kind = impl_->KindOf(callback.m_collisionObject);
  hit.index = callback.m_collisionObject->getUserIndex2();
  hit.fraction = callback.m_closestHitFraction;
  hit.point = FromBullet(callback.m_hitPointWorld);
  hit.normal = FromBullet(callback.m_hitNormalWorld);
  return hit;
}

bool Simulation::LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& target,
                             double tolerance) const {
  const double length = (target - from).norm();
  if (length <= tolerance) return true;
  const Sight sight = impl_->LineOfSightAnalytic(from, target, tolerance);
  if (sight != Sight::kUnsure) {
    ++impl_->sight_counts.analytic;
    return sight == Sight::kClear;
  }
  ++impl_->sight_counts.by_ray;
  return LineOfSightByRay(from, target, tolerance);
}

LineOfSightCounts Simulation::line_of_sight_counts() const { return impl_->sight_counts; }

bool Simulation::LineOfSightByRay(const Eigen::Vector3d& from, const Eigen::Vector3d& target,
                                  double tolerance) const {
  const double length = (target - from).norm();
  if (length <= tolerance) return true;
  const RayHit hit = RayCast(from, target);
  if (!hit.hit) return true;
  return (hit.point - target).norm() <= tolerance;
}

std::vector<Contact> Simulation::Contacts() const {
  std::vector<Contact> contacts;
  btCollisionDispatcher& dispatcher = *impl_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      const btManifoldPoint& point = manifold->getContactPoint(c);
      if (point.getDistance() > 0.001) continue;
      Contact contact;
      contact.kind_a = impl_->KindOf(manifold->getBody0());
      contact.kind_b = impl_->KindOf(manifold->getBody1());
      contact.index_a = manifold->getBody0()->getUserIndex2();
      contact.index_b = manifold->getBody1()->getUserIndex2();
      contact.point = FromBullet(point.getPositionWorldOnA());
      contact.impulse = point.getAppliedImpulse();
      contact.distance = point.getDistance();
      contacts.push_back(contact);
    }
  }
  return contacts;
}

CrashInfo Simulation::Crash() const { return impl_->crash; }

SurfaceHeight Simulation::HeightOverSurface(const Eigen::Vector3d& from, double range) const {
  return impl_->HeightOverSurface(from, range);
}

double Simulation::HeightOverSurfaceByRay(const Eigen::Vector3d& from, double range) const {
  return impl_->HeightOverSurfaceByRay(from, range);
}

std::uint64_t Simulation::StateHash() const {
  std::uint64_t hash = 14695981039346656037ull;
  const Impl& impl = *impl_;
  HashBytes(hash, &impl.steps, sizeof(impl.steps));
  for (const btRigidBody* rigid : impl.DynamicBodies()) {
    const btTransform& transform = rigid->getWorldTransform();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) HashDouble(hash, transform.getBasis()[i][j]);
      HashDouble(hash, transform.getOrigin()[i]);
      HashDouble(hash, rigid->getLinearVelocity()[i]);
      HashDouble(hash, rigid->getAngularVelocity()[i]);
    }
    const int activation = rigid->getActivationState();
    HashBytes(hash, &activation, sizeof(activation));
  }
  HashDouble(hash, impl.shoulder_target);
  HashDouble(hash, impl.elbow_target);
  const int attached = impl.attached.value_or(-1);
  HashBytes(hash, &attached, sizeof(attached));
  HashBytes(hash, &impl.gripper_engaged, sizeof(impl.gripper_engaged));
  return hash;
}

const WorldDescription& Simulation::world() const { return impl_->world; }
const std::vector<StaticObject>& Simulation::StaticObjects() const { return impl_->statics; }

}  // namespace sortie::world
