#include "app/robot/robot_system.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sortie::app {

namespace {

controllers::ArmGeometry ArmGeometryOf(const world::RobotDescription& robot) {
  // The controller's planar arm model (x, z in the body frame) with the simulated robot's
  // dimensions; both use the same joint convention (positive angles lower the arm).
  controllers::ArmGeometry geometry;
  geometry.shoulder_position = {robot.shoulder_in_body.x(), robot.shoulder_in_body.z()};
  geometry.link1_length = robot.upper_arm_length;
  geometry.link2_length = robot.forearm_length;
  geometry.effector_offset = {robot.gripper_length, 0.0};
  geometry.min_joint_angles = {robot.shoulder_min, robot.elbow_min};
  geometry.max_joint_angles = {robot.shoulder_max, robot.elbow_max};
  return geometry;
}

// §6.5.3.1's Cartesian controller on that arm, its joint rates within the servos' limit.
controllers::ArmControllerConfig ArmControllerConfigOf(const world::RobotDescription& robot) {
  controllers::ArmControllerConfig config;
  config.geometry = ArmGeometryOf(robot);
  config.max_joint_speed = robot.joint_speed_limit;
  return config;
}

controllers::ReferencePoint AtRest(const controllers::QuadrotorState& state) {
  controllers::ReferencePoint point;
  point.position = state.position;
  point.yaw = state.yaw();
  return point;
}

}  // namespace

std::string_view TrackingControllerName(TrackingController controller) {
  switch (controller) {
    case TrackingController::kAcceleration:
      return "acceleration";
    case TrackingController::kMpc:
      return "mpc";
    case TrackingController::kMpcManipulator:
      return "mpc_manipulator";
  }
  return "acceleration";
}

std::optional<TrackingController> ParseTrackingController(std::string_view name) {
  for (const TrackingController controller :
       {TrackingController::kAcceleration, TrackingController::kMpc,
        TrackingController::kMpcManipulator}) {
    if (name == TrackingControllerName(controller)) return controller;
  }
  return std::nullopt;
}

RobotSystem::RobotSystem(hw::Autopilot& autopilot, hw::Arm& arm, hw::Gripper& gripper,
                         hw::PoseSource& motion_capture, hw::Tracker& tracker,
                         const world::RobotDescription& robot, RobotSystemConfig config)
    : autopilot_(autopilot),
      arm_(arm),
      gripper_(gripper),
      motion_capture_(motion_capture),
      tracker_(tracker),
      config_(config),
      arm_geometry_(ArmGeometryOf(robot)),
      body_front_(robot.body_half_extents.x()),
      arm_controller_(ArmControllerConfigOf(robot)),
      tracking_controller_(config.tracking_controller),
      flying_controller_(config.tracking_controller),
      acceleration_controller_(config.acceleration),
      monitor_(config.status),
      thrust_gain_estimator_(config.thrust_gain),
      bias_estimator_(config.euler_bias) {
  arm_target_ = arm_.State().angles;
  camera_in_body_ = tracker_.CameraInBody();
  set_tracking_controller(tracking_controller_);
}

void RobotSystem::set_tracking_controller(TrackingController controller) {
  tracking_controller_ = controller;
  if (controller == TrackingController::kMpc && !mpc_controller_) {
    mpc_controller_ = std::make_unique<controllers::MpcQuadrotorController>(config_.mpc);
  }
  if (controller == TrackingController::kMpcManipulator && !manipulator_mpc_) {
    controllers::MpcAerialManipulatorControllerConfig manipulator = config_.mpc_manipulator;
    manipulator.quadrotor = config_.mpc;
    manipulator_mpc_ = std::make_unique<controllers::MpcAerialManipulatorController>(manipulator);
  }
}

double RobotSystem::MotionCaptureAge(double now) const {
  if (last_mocap_stamp_ < -1e299) return std::numeric_limits<double>::infinity();
  return now - last_mocap_stamp_;
}

void RobotSystem::UpdateEstimate(double now) {
  const hw::AutopilotState state = autopilot_.State();
  battery_fraction_ = state.battery_percent / 100.0;
  const auto pose = motion_capture_.Latest();
  if (pose && pose->stamp_s > last_mocap_stamp_) {
    last_mocap_stamp_ = pose->stamp_s;
    body_pose_ = pose->pose;
    vehicle_.position = pose->pose.translation();
    vehicle_.velocity = pose->velocity;
    last_mocap_position_ = vehicle_.position;
  } else if (pose) {
    // Dead-reckon across a dropout from the last sample.
    vehicle_.position = last_mocap_position_ + vehicle_.velocity * MotionCaptureAge(now);
    body_pose_.translation() = vehicle_.position;
  }
  vehicle_.euler_angles = state.vehicle.euler_angles;
  vehicle_.angular_velocity = state.vehicle.angular_velocity;
  vehicle_valid_ = pose.has_value() && MotionCaptureAge(now) <= config_.mocap_timeout;

  // (6.8)-(6.9): only while the computer's thrust commands are what the vehicle flies.
  if (state.mode == hw::FlightMode::kRpyt && last_thrust_command_ > 0.0) {
    thrust_gain_estimator_.Update(1.0 / config_.control_rate_hz, last_thrust_command_,
                                  state.vehicle.euler_angles, state.body_acceleration);
    bias_estimator_.Update(state.vehicle.euler_angles, state.body_acceleration);  // (6.10)-(6.11)
  }
  tracker_output_ = tracker_.Output();
}

std::optional<Eigen::Isometry3d> RobotSystem::MarkerInWorld(int marker_id) const {
  if (!tracker_output_.healthy) return std::nullopt;
  const hw::TrackedMarker* marker = tracker_output_.Find(marker_id);
  if (marker == nullptr || marker->age_s > config_.marker_timeout) return std::nullopt;
  return body_pose_ * camera_in_body_ * marker->pose_in_camera;
}

bool RobotSystem::StartController(std::unique_ptr<controllers::ReferenceTrajectory> reference,
                                  UavMode mode, double now) {
  if (!vehicle_valid_) return false;
  if (autopilot_.EnableComputerControl() != hw::CommandResult::kAccepted) return false;
  active_.trajectory = std::move(reference);
  active_.start_time = now;
  uav_mode_ = mode;
  servo_ = nullptr;
  monitor_.Activate();
  acceleration_controller_.set_thrust_gain(thrust_gain_estimator_.thrust_gain());
  flying_controller_ = tracking_controller_;      // a tracker switch takes effect here
  if (mpc_controller_) mpc_controller_->Reset();  // a new reference: no stale warm start
  if (manipulator_mpc_) manipulator_mpc_->Reset();
  mpc_status_.reset();
  next_mpc_solve_ = now;
  return true;
}

bool RobotSystem::FlyTo(const Eigen::Vector3d& position, double yaw, double now) {
  auto polynomial = std::make_unique<controllers::PolynomialReference>(
      controllers::PolynomialReference::RestToRest(vehicle_.position, vehicle_.yaw(), position, yaw,
                                                   config_.polynomial));
  return StartController(std::move(polynomial), UavMode::kTrajectory, now);
}

bool RobotSystem::Track(std::unique_ptr<controllers::ReferenceTrajectory> reference, double now) {
  return StartController(std::move(reference), UavMode::kTrajectory, now);
}

bool RobotSystem::ServoToMarker(int marker_id, const Eigen::Isometry3d& goal_in_marker,
                                const Eigen::Isometry3d& prior_marker_in_world, double now,
                                bool slow) {
  controllers::VisualServoingConfig servo_config;
  servo_config.goal_in_marker.position = goal_in_marker.translation();
  servo_config.goal_in_marker.orientation = Eigen::Quaterniond(goal_in_marker.linear());
  servo_config.marker_filter_gain = config_.marker_filter_gain;
  servo_config.replan_distance = config_.servo_replan_distance;
  servo_config.polynomial = slow ? config_.approach_polynomial : config_.polynomial;
  auto servo = std::make_unique<controllers::VisualServoing>(servo_config);
  controllers::ReferencePoint start = AtRest(vehicle_);
  servo->Start(start);
  controllers::Pose prior;
  prior.position = prior_marker_in_world.translation();
  prior.orientation = Eigen::Quaterniond(prior_marker_in_world.linear());
  servo->UpdateMarker(0.0, prior);
  controllers::VisualServoing* raw = servo.get();
  if (!StartController(std::move(servo), UavMode::kVisualServo, now)) return false;
  servo_ = raw;
  servo_marker_ = marker_id;
  return true;
}

void RobotSystem::AbortUav() {
  active_.trajectory.reset();
  servo_ = nullptr;
  servo_marker_ = -1;
  monitor_.Deactivate();
  uav_mode_ = UavMode::kAutopilot;
  last_thrust_command_ = 0.0;
  last_command_ = {};
  autopilot_.Hover();
}

std::optional<controllers::DdpStatus> RobotSystem::mpc_solver_status() const {
  if (uav_mode_ == UavMode::kAutopilot || flying_controller_ == TrackingController::kAcceleration) {
    return std::nullopt;
  }
  return mpc_status_;
}

controllers::ControllerStatus RobotSystem::uav_status() const {
  if (uav_mode_ != UavMode::kAutopilot && controller_fault_ && controller_fault_()) {
    return controllers::ControllerStatus::kCritical;
  }
  return monitor_.status();
}

void RobotSystem::UpdateVisualServo(double now) {
  if (servo_ == nullptr) return;
  const auto marker = MarkerInWorld(servo_marker_);
  if (!marker) return;
  controllers::Pose pose;
  pose.position = marker->translation();
  pose.orientation = Eigen::Quaterniond(marker->linear());
  servo_->UpdateMarker(now - active_.start_time, pose);
}

void RobotSystem::UpdateIntegralAction(double dt) {
  // See RobotSystemConfig::integral_gain; frozen while the command saturates.
  const Eigen::Vector3d position_error = reference_point_.position - vehicle_.position;
  if (vehicle_valid_ && !last_saturated_ && position_error.allFinite()) {
    integral_acceleration_ += config_.integral_gain.cwiseProduct(position_error) * dt;
    integral_acceleration_ = integral_acceleration_.cwiseMax(-config_.max_integral_acceleration)
                                 .cwiseMin(config_.max_integral_acceleration);
  }
}

RobotSystem::TrackerOutput RobotSystem::RunAccelerationController() {
  acceleration_controller_.set_thrust_gain(thrust_gain_estimator_.thrust_gain());
  acceleration_controller_.set_attitude_bias(bias_estimator_.bias());
  controllers::ReferencePoint commanded = reference_point_;
  commanded.acceleration += integral_acceleration_;
  const controllers::AccelerationControllerOutput output =
      acceleration_controller_.Compute(vehicle_, commanded);
  return {output.command, output.saturation.any(), output.input_valid};
}

RobotSystem::TrackerOutput RobotSystem::RunMpcController(double now, double t) {
  // Solve once per MPC step (the horizon's h); the autopilot holds the sent set point between.
  const double period = config_.mpc.time_step;
  if (now + 1e-9 < next_mpc_solve_) return mpc_output_;
  next_mpc_solve_ = std::max(next_mpc_solve_ + period, now + 0.5 * period);
  // The integral term enters the MPC as the external acceleration a_e of (4.1) it must cancel:
  // commanding a_r + I (acceleration controller) is planning against a_e = -I.
  auto configure = [&](auto& mpc) {
    mpc.set_thrust_gain(thrust_gain_estimator_.thrust_gain());
    mpc.set_attitude_bias(bias_estimator_.bias());
    mpc.set_external_acceleration(-integral_acceleration_);
  };
  controllers::MpcQuadrotorControllerOutput output;
  if (flying_controller_ == TrackingController::kMpcManipulator) {
    // The arm as measured, heading for the arm group's target joints (the plan's joint rates
    // are not sent: the arm group drives the arm).
    configure(*manipulator_mpc_);
    const hw::ArmJointState joints = arm_.State();
    output =
        manipulator_mpc_
            ->Compute(vehicle_, joints.angles, joints.rates, arm_target_, *active_.trajectory, t)
            .vehicle;
  } else {
    configure(*mpc_controller_);
    output = mpc_controller_->Compute(vehicle_, *active_.trajectory, t);
  }
  mpc_status_ = output.solver.status;
  ++tracker_usage_.mpc_solves;
  if (output.solver.status == controllers::DdpStatus::kConverged) {
    ++tracker_usage_.mpc_converged_solves;
  }
  if (output.status == controllers::ControllerStatus::kCritical) ++tracker_usage_.mpc_failed_solves;
  mpc_output_ = {output.command, output.saturated, output.input_valid, output.reason};
  return mpc_output_;
}

void RobotSystem::RunUavController(double now, double dt) {
  const double t = now - active_.start_time;
  reference_point_ = active_.trajectory->Evaluate(t);
  const bool finished = active_.trajectory->Finished(t);
  UpdateIntegralAction(dt);
  const bool mpc = flying_controller_ != TrackingController::kAcceleration;
  ++(mpc ? tracker_usage_.mpc_periods : tracker_usage_.acceleration_periods);
  const TrackerOutput output = mpc ? RunMpcController(now, t) : RunAccelerationController();
  last_saturated_ = output.saturated;
  // A pose estimate dead-reckoned past mocap_timeout is no input to fly on: report critical (no
  // state estimate, which is not a non-finite input) so that the mission aborts to the
  // autopilot's hover before the drift flies the robot into something. A diverged MPC solve is
  // critical too; its command is already the safe one.
  if (!vehicle_valid_) monitor_.ReportCritical(controllers::CriticalReason::kNoStateEstimate);
  // The integral term pinned at its bound is a command limit too: the disturbance it cancels (a
  // biased level, a weak rotor) is beyond its authority, and the error left standing never
  // converges; held for the monitor's max_saturation_time it is critical.
  const bool integral_at_limit =
      config_.max_integral_acceleration > 0.0 &&
      (integral_acceleration_.cwiseAbs().array() >= config_.max_integral_acceleration).any();
  monitor_.Update(dt, vehicle_, reference_point_, finished, output.saturated || integral_at_limit,
                  output.input_valid);
  if (output.critical != controllers::CriticalReason::kNone)
    monitor_.ReportCritical(output.critical);
  if (autopilot_.CommandRpyt(output.command) == hw::CommandResult::kAccepted) {
    last_thrust_command_ = output.command.thrust;
    last_command_ = output.command;
  }
  AccumulateMetrics(now);
}

void RobotSystem::Update(double now) {
  const double dt =
      updated_once_ ? std::max(now - last_update_, 1e-6) : 1.0 / config_.control_rate_hz;
  last_update_ = now;
  updated_once_ = true;
  UpdateEstimate(now);
  RunArmController(dt);
  if (uav_mode_ == UavMode::kAutopilot || !active_.trajectory) {
    reference_point_ = AtRest(vehicle_);
    return;
  }
  UpdateVisualServo(now);
  RunUavController(now, dt);
}

void RobotSystem::AccumulateMetrics(double now) {
  if (!vehicle_valid_) return;
  const Eigen::Vector3d e = vehicle_.position - reference_point_.position;
  const Eigen::Vector3d ev = vehicle_.velocity - reference_point_.velocity;
  // A non-finite reference (the controller refuses it and reports critical) is no error sample:
  // one NaN would make the whole trial's MAE NaN (and the database refuses NaN). Diverging and
  // after-critical periods are left out and counted (robot_metrics.h).
  if (!e.allFinite() || !ev.allFinite() || !std::isfinite(reference_point_.yaw) ||
      monitor_.status() == controllers::ControllerStatus::kCritical ||
      !(e.norm() <= config_.status.divergence_position_error)) {
    ++tracker_usage_.excluded_tracking_periods;
    return;
  }
  error_samples_.push_back(
      {now, static_cast<float>(std::abs(e.x())), static_cast<float>(std::abs(e.y())),
       static_cast<float>(std::abs(e.z())),
       static_cast<float>(std::abs(controllers::WrapAngle(vehicle_.yaw() - reference_point_.yaw))),
       static_cast<float>(std::abs(ev.x())), static_cast<float>(std::abs(ev.y())),
       static_cast<float>(std::abs(ev.z())), e.squaredNorm()});
}

namespace {

// Means of the samples `take` accepts; nullopt when it accepts none.
template <typename Samples, typename Take>
std::optional<TrackingMetrics> MeanErrors(const Samples& samples, Take take) {
  double x = 0, y = 0, z = 0, yaw = 0, vx = 0, vy = 0, vz = 0, squared = 0;
  std::int64_t n = 0;
  for (const auto& sample : samples) {
    if (!take(sample.time)) continue;
    x += sample.x;
    y += sample.y;
    z += sample.z;
    yaw += sample.yaw;
    vx += sample.vx;
    vy += sample.vy;
    vz += sample.vz;
    squared += sample.squared;
    ++n;
  }
  if (n == 0) return std::nullopt;
  const double count = static_cast<double>(n);
  TrackingMetrics metrics;
  metrics.mae_x = x / count;
  metrics.mae_y = y / count;
  metrics.mae_z = z / count;
  metrics.mae_yaw = yaw / count;
  metrics.mae_vx = vx / count;
  metrics.mae_vy = vy / count;
  metrics.mae_vz = vz / count;
  metrics.rms_position = std::sqrt(squared / count);
  metrics.samples = n;
  return metrics;
}

}  // namespace

std::optional<TrackingMetrics> RobotSystem::tracking_metrics() const {
  return MeanErrors(error_samples_, [](double) { return true; });
}

std::optional<TrackingMetrics> RobotSystem::TrackingMetricsDuring(
    const std::vector<TimeInterval>& intervals) const {
  return MeanErrors(error_samples_, [&intervals](double t) {
    return std::any_of(intervals.begin(), intervals.end(),
                       [t](const TimeInterval& span) { return t >= span.begin && t < span.end; });
  });
}

hw::CommandResult RobotSystem::FoldArm(hw::ArmFoldPose pose) {
  arm_goal_.reset();
  arm_command_.reset();
  arm_target_ = arm_.FoldPoseAngles(pose);
  return arm_.Fold(pose);
}

hw::JointVector RobotSystem::ExtendArm(double reach) {
  // The goal: forearm level (q1 + q2 = 0), so p_x = s_x + L1 cos q1 + L2' and the effector is
  // `reach` ahead of the body front (half the body length ahead of the centre).
  const double front = body_front_;
  const double link2 = arm_geometry_.link2_length + arm_geometry_.effector_offset.x();
  const double cos_q1 = std::clamp(
      (front + reach - arm_geometry_.shoulder_position.x() - link2) / arm_geometry_.link1_length,
      -1.0, 1.0);
  const double q1 = std::clamp(std::acos(cos_q1), arm_geometry_.min_joint_angles.x(),
                               arm_geometry_.max_joint_angles.x());
  SetArmGoal(controllers::ArmForwardKinematics(arm_geometry_, hw::JointVector(q1, -q1)));
  return arm_target_;
}

bool RobotSystem::SetArmGoal(const Eigen::Vector2d& goal_in_body) {
  const auto joints =
      controllers::ArmInverseKinematics(arm_geometry_, goal_in_body, arm_.State().angles);
  if (!joints) return false;
  arm_goal_ = goal_in_body;
  arm_target_ = *joints;
  return true;
}

void RobotSystem::RunArmController(double dt) {
  // §6.5.3.1: the Cartesian position controller commands joint velocities, every period.
  if (!arm_goal_) return;
  const hw::ArmJointState joints = arm_.State();
  arm_command_ = arm_controller_.Compute(joints.angles, *arm_goal_, dt);
  if (joints.powered) arm_.CommandJointVelocities(arm_command_->joint_velocities);
}

Eigen::Vector3d RobotSystem::TargetEffectorInBody() const {
  if (arm_goal_) return {arm_goal_->x(), 0.0, arm_goal_->y()};
  return controllers::ArmEffectorInBody(arm_geometry_, arm_target_);
}

}  // namespace sortie::app
