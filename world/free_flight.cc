#include "world/free_flight.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <numbers>

namespace sortie::world {
namespace {

using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
using Jacobian = Eigen::Matrix<double, 6, 8>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// A rotation by `angle` about body +y through `point` (body frame).
Eigen::Isometry3d HingeMotion(const Eigen::Vector3d& point, double angle) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  motion.translation() = point - motion.linear() * point;
  return motion;
}

// Positions, inertias and Jacobians of every link at a state.
struct Kinematics {
  int count = 0;
  std::array<Eigen::Isometry3d, kMaxFreeFlightLinks> pose;
  std::array<Eigen::Matrix3d, kMaxFreeFlightLinks> inertia;  // world, about the centre
  std::array<Jacobian, kMaxFreeFlightLinks> jacobian;
  Eigen::Vector3d axis, shoulder, elbow;  // world
};

// `with_inertia` false leaves `inertia` unset: the link motions (Motions) need only the poses and
// Jacobians, and the world-frame inertias are four 3x3 products per link.
Kinematics Evaluate(const FreeFlightModel& model, const FreeFlightState& state,
                    bool with_inertia = true) {
  Kinematics k;
  k.count = model.link_count;
  const Eigen::Matrix3d& rotation = state.body_pose.linear();
  const Eigen::Vector3d& p = state.body_pose.translation();
  const Eigen::Isometry3d shoulder_motion = HingeMotion(model.shoulder_in_body, state.joints(0));
  const Eigen::Isometry3d elbow_motion =
      shoulder_motion * HingeMotion(model.elbow_in_body_at_zero, state.joints(1));
  k.axis = rotation.col(1);
  k.shoulder = state.body_pose * model.shoulder_in_body;
  k.elbow = state.body_pose * (shoulder_motion * model.elbow_in_body_at_zero);
  for (int i = 0; i < k.count; ++i) {
    const FreeFlightLink& link = model.links[static_cast<std::size_t>(i)];
    const auto index = static_cast<std::size_t>(i);
    const Eigen::Isometry3d in_body = link.joints == 0   ? link.frame_at_zero
                                      : link.joints == 1 ? shoulder_motion * link.frame_at_zero
                                                         : elbow_motion * link.frame_at_zero;
    k.pose[index] = state.body_pose * in_body;
    const Eigen::Matrix3d& r = k.pose[index].linear();
    if (with_inertia) k.inertia[index] = r * link.inertia_diagonal.asDiagonal() * r.transpose();
    const Eigen::Vector3d c = k.pose[index].translation();
    Jacobian& j = k.jacobian[index];
    j.setZero();
    j.block<3, 3>(0, 0).setIdentity();
    j.block<3, 3>(0, 3) = -Skew(c - p);
    j.block<3, 3>(3, 3).setIdentity();
    if (link.joints >= 1) {
      j.block<3, 1>(0, 6) = k.axis.cross(c - k.shoulder);
      j.block<3, 1>(3, 6) = k.axis;
    }
    if (link.joints >= 2) {
      j.block<3, 1>(0, 7) = k.axis.cross(c - k.elbow);
      j.block<3, 1>(3, 7) = k.axis;
    }
  }
  return k;
}

// Velocity-product (bias) accelerations of each link's centre: the acceleration at du/dt = 0,
// propagated outwards from the body (the hinge axis turns with the body).
void BiasAccelerations(const FreeFlightModel& model, const FreeFlightState& state,
                       const Kinematics& k,
                       std::array<Eigen::Vector3d, kMaxFreeFlightLinks>& linear,
                       std::array<Eigen::Vector3d, kMaxFreeFlightLinks>& angular,
                       std::array<Eigen::Vector3d, kMaxFreeFlightLinks>& omega) {
  const Eigen::Vector3d& w = state.angular_velocity;
  const Eigen::Vector3d p = state.body_pose.translation();
  const Eigen::Vector3d w1 = w + state.joint_rates(0) * k.axis;
  const Eigen::Vector3d alpha1 = w.cross(state.joint_rates(0) * k.axis);
  const Eigen::Vector3d w2 = w1 + state.joint_rates(1) * k.axis;
  const Eigen::Vector3d alpha2 = alpha1 + w1.cross(state.joint_rates(1) * k.axis);
  const Eigen::Vector3d a_shoulder = w.cross(w.cross(k.shoulder - p));
  const Eigen::Vector3d a_elbow =
      a_shoulder + alpha1.cross(k.elbow - k.shoulder) + w1.cross(w1.cross(k.elbow - k.shoulder));
  for (int i = 0; i < k.count; ++i) {
    const auto index = static_cast<std::size_t>(i);
    const Eigen::Vector3d c = k.pose[index].translation();
    switch (model.links[index].joints) {
      case 0:
        linear[index] = w.cross(w.cross(c - p));
        angular[index].setZero();
        omega[index] = w;
        break;
      case 1:
        linear[index] =
            a_shoulder + alpha1.cross(c - k.shoulder) + w1.cross(w1.cross(c - k.shoulder));
        angular[index] = alpha1;
        omega[index] = w1;
        break;
      default:
        linear[index] = a_elbow + alpha2.cross(c - k.elbow) + w2.cross(w2.cross(c - k.elbow));
        angular[index] = alpha2;
        omega[index] = w2;
        break;
    }
  }
}

Vector8d Generalised(const FreeFlightState& state) {
  Vector8d u;
  u << state.linear_velocity, state.angular_velocity, state.joint_rates;
  return u;
}

Matrix8d MassMatrix(const FreeFlightModel& model, const Kinematics& k) {
  Matrix8d mass = Matrix8d::Zero();
  for (int i = 0; i < k.count; ++i) {
    const auto index = static_cast<std::size_t>(i);
    const Jacobian& j = k.jacobian[index];
    // Coefficient-wise (lazy) products: at these sizes Eigen's blocked GEMM path costs more.
    const Eigen::Matrix<double, 8, 3> linear = model.links[index].mass * j.topRows<3>().transpose();
    const Eigen::Matrix<double, 8, 3> angular = j.bottomRows<3>().transpose() * k.inertia[index];
    mass.noalias() += linear.lazyProduct(j.topRows<3>());
    mass.noalias() += angular.lazyProduct(j.bottomRows<3>());
  }
  return mass;
}

// The motors' impulses: lambda within [-limit, limit] per joint such that each joint whose
// impulse is inside the bounds reaches its target rate, and one at a bound falls short of it
// (the box-constrained LCP  rate = rate_free + A lambda,  A = S M^-1 S^T positive definite, whose
// unique solution projected Gauss-Seidel converges to). The nine active sets are tried in turn.
Eigen::Vector2d MotorImpulses(const Eigen::Matrix2d& a, const Eigen::Vector2d& shortfall,
                              double limit) {
  constexpr double kSlack = 1e-12;
  for (int sets = 0; sets < 9; ++sets) {
    const std::array<int, 2> bound = {sets % 3 - (sets % 3 == 2 ? 3 : 0),
                                      sets / 3 - (sets / 3 == 2 ? 3 : 0)};  // 0, +1, -1
    Eigen::Vector2d lambda(bound[0] * limit, bound[1] * limit);
    if (bound[0] == 0 && bound[1] == 0) {
      lambda = a.ldlt().solve(shortfall);
    } else if (bound[0] == 0) {
      lambda(0) = (shortfall(0) - a(0, 1) * lambda(1)) / a(0, 0);
    } else if (bound[1] == 0) {
      lambda(1) = (shortfall(1) - a(1, 0) * lambda(0)) / a(1, 1);
    }
    const Eigen::Vector2d residual = shortfall - a * lambda;  // target - rate after
    bool valid = true;
    for (int j = 0; j < 2; ++j) {
      if (bound[static_cast<std::size_t>(j)] == 0) {
        valid = valid && std::abs(lambda(j)) <= limit * (1.0 + kSlack);
      } else if (bound[static_cast<std::size_t>(j)] > 0) {
        valid = valid && residual(j) >= -kSlack;
      } else {
        valid = valid && residual(j) <= kSlack;
      }
    }
    if (valid) return lambda;
  }
  // Unreachable for a positive definite A; saturate the unconstrained solution.
  return a.ldlt().solve(shortfall).cwiseMax(-limit).cwiseMin(limit);
}

// Bullet's btTransformUtil::integrateTransform for the orientation: the exponential map as a
// quaternion, the angle limited to a quarter turn per step, renormalised.
Eigen::Matrix3d IntegrateOrientation(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& w,
                                     double dt) {
  constexpr double kAngularMotionThreshold = 0.25 * std::numbers::pi;
  const double angle_squared = w.squaredNorm();
  double angle = 0.0;
  if (angle_squared > std::numeric_limits<double>::epsilon()) angle = std::sqrt(angle_squared);
  if (angle * dt > kAngularMotionThreshold) angle = kAngularMotionThreshold / dt;
  const Eigen::Vector3d axis =
      angle < 0.001
          ? Eigen::Vector3d(w * (0.5 * dt - dt * dt * dt * 0.020833333333 * angle * angle))
          : Eigen::Vector3d(w * (std::sin(0.5 * angle * dt) / angle));
  const Eigen::Quaterniond turn(std::cos(0.5 * angle * dt), axis.x(), axis.y(), axis.z());
  Eigen::Quaterniond next = turn * Eigen::Quaterniond(rotation);
  next.normalize();
  return next.toRotationMatrix();
}

std::array<LinkMotion, kMaxFreeFlightLinks> Motions(const Kinematics& k, const Vector8d& u) {
  std::array<LinkMotion, kMaxFreeFlightLinks> links{};
  for (int i = 0; i < k.count; ++i) {
    const auto index = static_cast<std::size_t>(i);
    const Eigen::Matrix<double, 6, 1> velocity = k.jacobian[index] * u;
    links[index] = {k.pose[index], velocity.head<3>(), velocity.tail<3>()};
  }
  return links;
}

}  // namespace

std::array<LinkMotion, kMaxFreeFlightLinks> FreeFlightLinks(const FreeFlightModel& model,
                                                            const FreeFlightState& state) {
  return Motions(Evaluate(model, state, false), Generalised(state));
}

Eigen::Matrix<double, 8, 8> FreeFlightMassMatrix(const FreeFlightModel& model,
                                                 const FreeFlightState& state) {
  return MassMatrix(model, Evaluate(model, state));
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> FreeFlightMomentum(const FreeFlightModel& model,
                                                               const FreeFlightState& state) {
  const std::array<LinkMotion, kMaxFreeFlightLinks> links = FreeFlightLinks(model, state);
  const Kinematics k = Evaluate(model, state);
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
  for (int i = 0; i < model.link_count; ++i) {
    const auto index = static_cast<std::size_t>(i);
    const Eigen::Vector3d p = model.links[index].mass * links[index].linear_velocity;
    linear += p;
    angular +=
        links[index].pose.translation().cross(p) + k.inertia[index] * links[index].angular_velocity;
  }
  return {linear, angular};
}

FreeFlightStepResult StepFreeFlight(const FreeFlightModel& model, const FreeFlightState& state,
                                    const FreeFlightInput& input, double dt) {
  const Kinematics k = Evaluate(model, state);
  const Matrix8d mass = MassMatrix(model, k);
  const Eigen::LLT<Matrix8d> factor(mass);
  const Vector8d u = Generalised(state);

  // Damping first, as btRigidBody::applyDamping: each link's velocity scaled, then projected
  // back onto the joint space in the kinetic-energy metric (exact when every link's factor is the
  // same; skipped when there is no damping, so that the undamped step is exact).
  Vector8d u_damped = u;
  bool damped = false;
  for (int i = 0; i < k.count; ++i) {
    const FreeFlightLink& link = model.links[static_cast<std::size_t>(i)];
    damped = damped || link.linear_damping != 0.0 || link.angular_damping != 0.0;
  }
  if (damped) {
    Vector8d momentum = Vector8d::Zero();
    for (int i = 0; i < k.count; ++i) {
      const auto index = static_cast<std::size_t>(i);
      const FreeFlightLink& link = model.links[index];
      const Jacobian& j = k.jacobian[index];
      const Eigen::Vector3d v = std::pow(1.0 - link.linear_damping, dt) * (j.topRows<3>() * u);
      const Eigen::Vector3d w = std::pow(1.0 - link.angular_damping, dt) * (j.bottomRows<3>() * u);
      momentum.noalias() += j.topRows<3>().transpose() * (link.mass * v);
      momentum.noalias() += j.bottomRows<3>().transpose() * (k.inertia[index] * w);
    }
    u_damped = factor.solve(momentum);
  }

  // Generalised forces: gravity on every link, the body's force and torque, less the
  // velocity-product terms and the gyroscopic torques.
  std::array<Eigen::Vector3d, kMaxFreeFlightLinks> bias_linear{}, bias_angular{}, omega{};
  FreeFlightState damped_state = state;
  damped_state.linear_velocity = u_damped.segment<3>(0);
  damped_state.angular_velocity = u_damped.segment<3>(3);
  damped_state.joint_rates = u_damped.segment<2>(6);
  BiasAccelerations(model, damped_state, k, bias_linear, bias_angular, omega);
  Vector8d force = Vector8d::Zero();
  for (int i = 0; i < k.count; ++i) {
    const auto index = static_cast<std::size_t>(i);
    const FreeFlightLink& link = model.links[index];
    const Jacobian& j = k.jacobian[index];
    Eigen::Vector3d f = link.mass * (model.gravity - bias_linear[index]);
    Eigen::Vector3d tau = -k.inertia[index] * bias_angular[index] -
                          omega[index].cross(k.inertia[index] * omega[index]);
    if (i == 0) {
      f += input.body_force;
      tau += input.body_torque;
    }
    force.noalias() += j.topRows<3>().transpose() * f + j.bottomRows<3>().transpose() * tau;
  }
  const Vector8d u_free = u_damped + dt * factor.solve(force);

  // The joint motors (velocity rows with a bounded impulse).
  Eigen::Matrix<double, 8, 2> response;  // M^-1 S^T, column by column (vector solves)
  response.col(0) = factor.solve(Vector8d::Unit(6));
  response.col(1) = factor.solve(Vector8d::Unit(7));
  const Eigen::Matrix2d a = response.bottomRows<2>();
  const Eigen::Vector2d lambda =
      MotorImpulses(a, input.motor_rate - u_free.tail<2>(), input.max_motor_impulse);
  const Vector8d u_next = u_free + response * lambda;

  FreeFlightStepResult result;
  result.motor_impulse = lambda;
  FreeFlightState& next = result.state;
  next.linear_velocity = u_next.segment<3>(0);
  next.angular_velocity = u_next.segment<3>(3);
  next.joint_rates = u_next.segment<2>(6);
  next.body_pose = Eigen::Isometry3d::Identity();
  next.body_pose.translation() = state.body_pose.translation() + dt * next.linear_velocity;
  next.body_pose.linear() =
      IntegrateOrientation(state.body_pose.linear(), next.angular_velocity, dt);
  next.joints = state.joints + dt * next.joint_rates;
  result.links = Motions(Evaluate(model, next, false), u_next);

  if (model.link_count == kMaxFreeFlightLinks) {
    // The payload's Newton-Euler equations over the step give the load the forearm carried.
    constexpr std::size_t kPayload = kMaxFreeFlightLinks - 1;
    const Jacobian& j = k.jacobian[kPayload];
    const Vector8d du = (u_next - u) / dt;
    const double m = model.links[kPayload].mass;
    result.payload_force = m * (j.topRows<3>() * du + bias_linear[kPayload] - model.gravity);
    result.payload_torque =
        k.inertia[kPayload] * (j.bottomRows<3>() * du + bias_angular[kPayload]) +
        omega[kPayload].cross(k.inertia[kPayload] * omega[kPayload]);
  }
  return result;
}

}  // namespace sortie::world
