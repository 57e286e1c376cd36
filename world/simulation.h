// The Bullet simulation of the aerial manipulator in its world: the quadrotor body driven by a
// thrust along body z and body torques, the 2-DOF arm as motorised hinges (speed-limited servos),
// the magnetic gripper as a fixed constraint to a package's mating plate, packages as dynamic
// boxes, and the static environment (and OctoMap cells) from the same world description.
//
// Frames and units: world frame z up, metres, seconds, kilograms, newtons; body frame as in
// robot_model.h. Inputs are held (zero-order hold) until changed; Step() advances one fixed step.
//
// Determinism: one Simulation is single-threaded and uses no randomness; the same world, config
// and sequence of calls gives the same state bit for bit (StateHash()).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "world/robot_model.h"
#include "world/world_file.h"

namespace octomap {
class OcTree;
}

namespace sortie::world {

struct SimulationConfig {
  // 1 kHz: contacts of 120-170 g packages on the table and shelf and the fixed gripper
  // constraint against a 2.4 kg body stay stiff; a 2 ms step moves the reference trial's approach
  // by 1 cm at take-off and 16 cm after 10 s, about twice what 1 ms differs from 0.5 ms. With 10
  // solver iterations the chained elbow servo lags its commanded rate by ~6 % (the arm test
  // fails), so 20; 40 fly the same approach within 0.2 mm. Measured in docs/performance.md and
  // tests/app/trials/physics_accuracy_test.cc.
  double time_step = 1e-3;  // s
  int solver_iterations = 20;
  bool enable_sleeping = true;  // resting packages sleep until touched
  // Linear and angular damping of the quadrotor body (Bullet damping fractions per second; 0: no
  // drag, so that free fall and hover are exact; hw/sim may add drag).
  double body_linear_damping = 0.0;
  double body_angular_damping = 0.0;
  // A contact impulse on the body or arm above this, or any contact while moving faster than
  // crash_speed, is a crash (the gripper touching a package never is).
  double crash_impulse = 0.5;   // N s in one step (resting weight: 0.024 N s)
  double crash_speed = 1.0;     // m/s
  bool include_octomap = true;  // add the world's OctoMap cells as static boxes
  // Analytic free flight (world/free_flight.h): a step in which no contact can occur integrates
  // the robot (body, arm, carried package) directly instead of stepping Bullet. Such a step is
  // one where every package not carried sleeps, no contact point touches the robot, and the
  // robot's bounding box, grown by Bullet's contact threshold, its motion over the step and
  // free_flight_margin, overlaps no other body's. The state stays in Bullet's bodies, so ray
  // casts, contacts and the hash see it; Bullet steps whenever the test fails. On by default:
  // closer to a converged solver than Bullet's 20 iterations (tests/app/trials/
  // physics_accuracy_test.cc) and ~1.5x faster a trial (docs/performance.md).
  bool free_flight = true;
  double free_flight_margin = 0.05;  // m
  // Whether a carry under a magnet (a package attached, a holding force set) may be flown
  // analytically too. Off: the magnet's demand is the same physical wrench in both engines
  // (tests/world/magnet_load_test.cc), but Bullet's 20 iterations leave the arm's joints lagging
  // their servo rates by 0.03-0.06 rad/s in a carry, and the analytic step removes that lag in its
  // first step as an impulse on the package: the demand jumps at the handover (measured 10.7 to
  // 24.1 N, a pull-off) and a 30-trial campaign's pull-offs rose from 0 to 4 (docs/performance.md).
  bool free_flight_carries = false;
};

struct BodyState {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();      // world frame
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // world frame, m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world frame, rad/s
};

struct ArmState {
  double shoulder = 0.0, elbow = 0.0;            // rad
  double shoulder_rate = 0.0, elbow_rate = 0.0;  // rad/s
};

struct GripperState {
  bool engaged = false;                 // magnets set to attract (commanded)
  std::optional<int> attached_package;  // package index held by the constraint
  // Contact switch. Ideal plant: a plate is attached. With the plant's magnet (world/plant.h) it
  // is its own sensor: a plate lies flush against the gripper face (within 4 mm along its normal,
  // its centre within half a plate edge), attached or not.
  bool switch_pressed = false;
};

// What the plant's aerodynamics (world/plant.h) did in the last step, for tests and logs.
struct AerodynamicsState {
  double ground_effect_gain = 1.0;                       // T_IGE / T_OGE applied to the thrust
  double height_over_surface = 0.0;                      // m, rotor plane to the surface below
  Eigen::Vector3d rotor_drag = Eigen::Vector3d::Zero();  // N, world frame
  Eigen::Vector3d body_drag = Eigen::Vector3d::Zero();   // N, world frame
  std::vector<Eigen::Vector3d> downwash_on_package;      // N, world frame, per package
};

// The magnet's load in the last step (plant magnet on, or a holding force set by a fault).
struct MagnetState {
  double holding_force = 0.0;  // N, what it can hold now
  double demand = 0.0;         // N, pull + prying moment / (a/2) + shear / friction
  bool pulled_off = false;     // the plate came off in the last step
  int pull_offs = 0;           // since construction
};

enum class BodyKind { kNone, kStatic, kQuadrotor, kUpperArm, kForearm, kPackage };

struct RayHit {
  bool hit = false;
  BodyKind kind = BodyKind::kNone;
  int index = -1;         // package index, or static object index (into StaticObjects())
  double fraction = 1.0;  // along from -> to
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

// LineOfSight's decisions since construction: analytic, or by Bullet's ray (unsure analytically).
struct LineOfSightCounts {
  std::int64_t analytic = 0, by_ray = 0;
};

// The height of a point over the first surface below it (the ground effect's height).
struct SurfaceHeight {
  double height = 0.0;  // m; +inf when no surface is within the range
  bool by_ray = false;  // false: computed analytically; true: by Bullet's ray test
};

struct Contact {
  BodyKind kind_a = BodyKind::kNone, kind_b = BodyKind::kNone;
  int index_a = -1, index_b = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world frame, on body a
  double impulse = 0.0;                             // N s, last step
  double distance = 0.0;                            // m, negative when penetrating
};

struct CrashInfo {
  bool crashed = false;
  double time = 0.0;  // s, first crash
  BodyKind robot_body = BodyKind::kNone;
  BodyKind other = BodyKind::kNone;
  int other_index = -1;
  double impulse = 0.0;  // N s
  double speed = 0.0;    // m/s of the robot body at the time
};

class Simulation {
 public:
  // The robot starts at world.start_pose with the arm at (shoulder, elbow) and zero velocity.
  explicit Simulation(const WorldDescription& world, const SimulationConfig& config = {},
                      double initial_shoulder = 0.0, double initial_elbow = 0.0);
  Simulation(const WorldDescription& world, std::shared_ptr<const octomap::OcTree> octree,
             const SimulationConfig& config = {}, double initial_shoulder = 0.0,
             double initial_elbow = 0.0);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Advances one fixed step (config.time_step) / `count` steps / until `seconds` more have passed
  // (rounded to whole steps).
  void Step();
  void StepMany(int count);
  void Advance(double seconds);
  double time() const;  // s since construction
  std::int64_t step_count() const;
  // Steps flown analytically (SimulationConfig::free_flight) since construction.
  std::int64_t free_flight_steps() const;
  double time_step() const;

  // Quadrotor: rotor thrust (N, along body +z) and torque (N m, body frame), held.
  void SetRotorWrench(double thrust, const Eigen::Vector3d& torque_body);
  // An extra world-frame force on the body centre (wind gusts), held; zero to clear.
  void SetExternalForce(const Eigen::Vector3d& force_world);
  // The wind (world frame, m/s) the drag of world.plant acts against, held (turbulence, hw/sim).
  void SetWindVelocity(const Eigen::Vector3d& wind_world);
  AerodynamicsState Aerodynamics() const;
  BodyState QuadrotorState() const;
  // World-frame acceleration of the body over the last step (m/s^2); an IMU reads
  // R^T (a + g e3) from it.
  Eigen::Vector3d QuadrotorAcceleration() const;
  double RobotMass() const;  // body + arm + gripper (+ carried package), kg
  // Teleports the robot (body pose and velocity, arm kept relative to the body); wakes it.
  void SetQuadrotorState(const BodyState& state);

  // Arm servos: each joint tracks its target at most at joint_speed_limit (position mode), or
  // runs at a commanded rate (velocity mode, clamped); the last call selects the mode.
  void SetJointTargets(double shoulder, double elbow);               // rad
  void SetJointVelocities(double shoulder_rate, double elbow_rate);  // rad/s
  ArmState JointState() const;
  RobotConfiguration Configuration() const;  // body pose + joint angles, for CollisionWorld

  // Magnetic gripper. While engaged, the gripper attaches to a package whose mating plate is
  // within the tolerances of RobotDescription (checked every step). Disengaging releases.
  void SetGripperEngaged(bool engaged);
  GripperState Gripper() const;
  // Pose of the attached package in the gripper frame (forearm end), for CollisionWorld.
  std::optional<Eigen::Isometry3d> AttachedPackageInGripper() const;
  // Whether a package's plate is within attach tolerance of the end effector right now.
  bool WithinAttachTolerance(int package_index) const;
  Eigen::Isometry3d EndEffectorPose() const;  // world frame, z = gripper face normal
  // The magnet's holding force: world.plant.magnet's, unless overridden (a fault weakening it);
  // nullopt clears the override. With neither, the attachment is an unbreakable latch.
  void SetMagnetHoldingForce(std::optional<double> newtons);
  MagnetState Magnet() const;

  // Packages.
  int package_count() const;
  BodyState PackageState(int index) const;
  bool PackageSleeping(int index) const;
  void SetPackagePose(int index, const Eigen::Isometry3d& pose);  // teleport; wakes it
  // An impulse (N s, world frame) at the package's centre of mass: a knock or a push; wakes it.
  void ApplyPackageImpulse(int index, const Eigen::Vector3d& impulse_world);
  // World pose of a marker (package markers follow their package), nullopt if unknown.
  std::optional<Eigen::Isometry3d> MarkerPose(int marker_id) const;
  // The slot whose footprint the package's centre lies over, resting within 5 cm of its surface:
  // not attached to the gripper and slower than 5 cm/s (not carried, nor falling past the slot).
  std::optional<int> PackageSlot(int index) const;

  // Ray casts: the first body hit between from and to, ignoring the quadrotor body (the camera
  // and the autopilot's range sensor sit inside its box). Bullet's ray test: its fraction feeds
  // the autopilot's landing descent, and Bullet's convex cast is not exact to the bit (a box face
  // within 6.5e-7 m), so an analytic fraction would move trials (docs/performance.md).
  RayHit RayCast(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;
  // True when nothing blocks the segment from -> target, except a hit within `tolerance` of the
  // target itself (the marker lies on its package's surface): !hit || |point - target| <= tol
  // for RayCast's first hit. Decided analytically (world/ray_cast.h: the static solids, the
  // OctoMap's cells, the packages, the arm) where it is certain, else by RayCast; the outcome is
  // RayCast's (LineOfSightTest.*, tests/world/line_of_sight_test.cc).
  bool LineOfSight(const Eigen::Vector3d& from, const Eigen::Vector3d& target,
                   double tolerance = 0.01) const;
  // The same by Bullet's ray test alone (the reference the analytic decision is tested against).
  bool LineOfSightByRay(const Eigen::Vector3d& from, const Eigen::Vector3d& target,
                        double tolerance = 0.01) const;
  // How many LineOfSight calls were decided analytically and how many cast the ray.
  LineOfSightCounts line_of_sight_counts() const;

  // From `from` (world) straight down to the first surface within `range` m that is not the
  // robot or the package it carries: the ground effect's height (world/plant.h), every step.
  // Analytic (world/surface_height.h: the static world's boxes and vertical cylinders, the
  // OctoMap's cells, the packages) where it can be, else Bullet's ray test; the two agree within
  // 1e-9 m (SurfaceHeightTest.*, tests/world/surface_height_test.cc).
  SurfaceHeight HeightOverSurface(const Eigen::Vector3d& from, double range) const;
  // The same by Bullet's ray test alone (the reference the analytic height is tested against).
  double HeightOverSurfaceByRay(const Eigen::Vector3d& from, double range) const;

  // Contacts of the last step (pairs with at least one dynamic body), and the first crash.
  std::vector<Contact> Contacts() const;
  CrashInfo Crash() const;

  // FNV-1a over time, every body's pose and velocity, joint motor targets and gripper state.
  std::uint64_t StateHash() const;

  const WorldDescription& world() const;
  const std::vector<StaticObject>& StaticObjects() const;  // world.AllStaticObjects()

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sortie::world
