// Cartesian position controller of the 2-DOF arm (thesis §6.5.3.1): the end effector is steered
// by commanding joint velocities to the servos. With two joints only two translational
// coordinates of the end effector can be set.
//
// Geometry and frames. Both joints pitch about the body y axis, so the arm moves in the body x-z
// plane (body frame B: x forward, y left, z up, types.h). The shoulder sits at shoulder_position
// in B. q_1 (shoulder) is the angle of link 1 from body +x, q_2 (elbow) the angle of link 2
// relative to link 1; positive angles point the arm down (a rotation about +y):
//
//   R(a) (u, w) = (u cos a + w sin a, −u sin a + w cos a)     (x, z) components
//   p(q) = shoulder + R(q_1) (L_1, 0) + R(q_1 + q_2) (L_2 + e_u, e_w)
//
// with (e_u, e_w) the end-effector (gripper) offset along and perpendicular to link 2. q = 0 is
// the arm straight forward; q = (π/2, 0) straight down. Positions in m, angles in rad.
//
// Control: v = K_p (p_goal − p) capped at max_cartesian_speed; q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ v, damped
// least squares whose damping λ grows as |det J| falls below singularity_threshold (stretched
// or folded arm); q̇ is scaled down uniformly to |q̇_i| ≤ max_joint_speed (0.7 rad/s, the servos'
// limit) and then clamped so q + q̇ dt stays inside the joint limits.
#pragma once

#include <optional>

#include <Eigen/Core>

namespace sortie::controllers {

struct ArmGeometry {
  Eigen::Vector2d shoulder_position{0.10, -0.08};  // (x, z) of the shoulder axis in B, m
  double link1_length = 0.25;                      // carbon tube, shoulder to elbow, m
  double link2_length = 0.20;                      // carbon tube, elbow to gripper mount, m
  Eigen::Vector2d effector_offset{0.05, 0.0};      // gripper tip along / across link 2, m
  Eigen::Vector2d min_joint_angles{-1.2, -2.6};    // rad
  Eigen::Vector2d max_joint_angles{2.0, 2.6};      // rad
};

struct ArmControllerConfig {
  ArmGeometry geometry;
  double position_gain = 3.0;           // K_p, 1/s
  double max_cartesian_speed = 0.25;    // m/s
  double max_joint_speed = 0.7;         // rad/s, per joint
  double max_damping = 0.03;            // λ at a singularity, m
  double singularity_threshold = 0.01;  // |det J| (m^2) below which damping is applied
  double goal_tolerance = 0.002;        // m, converged within this distance
};

struct ArmCommand {
  Eigen::Vector2d joint_velocities = Eigen::Vector2d::Zero();  // (q̇_1, q̇_2), rad/s
  double position_error = 0.0;                                 // m, ‖p_goal − p(q)‖
  bool converged = false;                                      // position_error ≤ goal_tolerance
  bool goal_reachable = true;   // the goal lies in the annulus the links can span
  bool speed_limited = false;   // joint speeds were scaled down
  bool at_joint_limit = false;  // a joint velocity was clamped by a joint limit
  bool input_valid = true;      // false: non-finite angles or goal; zero velocities commanded
};

// p(q), (x, z) in B.
Eigen::Vector2d ArmForwardKinematics(const ArmGeometry& geometry, const Eigen::Vector2d& q);
// ∂p/∂q, 2 x 2.
Eigen::Matrix2d ArmJacobian(const ArmGeometry& geometry, const Eigen::Vector2d& q);
// The end effector in B as a 3-vector (y = 0).
Eigen::Vector3d ArmEffectorInBody(const ArmGeometry& geometry, const Eigen::Vector2d& q);
// The joints that put the effector at `goal` ((x, z) in B), on the elbow branch of `branch`
// (two solutions mirror each other about the shoulder-goal line; the controller's damped least
// squares does not cross the stretched-arm singularity between them, so the arm converges to the
// solution on the branch it is on). With γ the angle of the link-2 vector l = (L_2 + e_u, e_w)
// from link 1 and d = goal − shoulder: |d|² = L_1² + |l|² + 2 L_1 |l| cos γ,
// q_2 = ∠l − γ, q_1 = atan2(|l| sin γ, L_1 + |l| cos γ) − ∠d. nullopt outside the annulus.
// Joint limits are not applied.
std::optional<Eigen::Vector2d> ArmInverseKinematics(const ArmGeometry& geometry,
                                                    const Eigen::Vector2d& goal,
                                                    const Eigen::Vector2d& branch);

class ArmController {
 public:
  explicit ArmController(ArmControllerConfig config = {});

  // joint_angles: measured q; goal: end-effector (x, z) in B; dt: s until the next command
  // (for the joint-limit clamp; ≤ 0 skips the clamp).
  ArmCommand Compute(const Eigen::Vector2d& joint_angles, const Eigen::Vector2d& goal,
                     double dt) const;

  const ArmControllerConfig& config() const { return config_; }

 private:
  ArmControllerConfig config_;
};

}  // namespace sortie::controllers
