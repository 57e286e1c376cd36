// The robot system of §6.2.2: connectors that feed the controllers from the hardware drivers and
// send their output back at the control rate, grouped as in the thesis — a UAV group (built-in
// autopilot modes, or the acceleration-based trajectory tracker of (6.1)-(6.6) following a
// polynomial, visual-servoing or poking reference), and an arm group (servo poses) — each with at
// most one active controller and a status the state machine's internal actions read. The
// thrust-gain (6.7)-(6.9) and roll/pitch-bias (6.10)-(6.11) estimators run in the loop.
//
// It sees the robot only through the hw/ interfaces, so the same system drives simulated or real
// drivers. Time is passed in (simulated time in sim); nothing here sleeps or reads a wall clock.
//
// Frames and units: world frame z up, metres, seconds, radians (controllers/types.h).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "app/robot/robot_metrics.h"
#include "controllers/acceleration_controller.h"
#include "controllers/arm_controller.h"
#include "controllers/controller_status_monitor.h"
#include "controllers/euler_bias_estimator.h"
#include "controllers/mpc_aerial_manipulator_controller.h"
#include "controllers/mpc_quadrotor_controller.h"
#include "controllers/polynomial_reference.h"
#include "controllers/reference_trajectory.h"
#include "controllers/thrust_gain_estimator.h"
#include "controllers/visual_servoing.h"
#include "hw/arm.h"
#include "hw/autopilot.h"
#include "hw/gripper.h"
#include "hw/pose_source.h"
#include "hw/tracker.h"
#include "world/robot_model.h"

namespace sortie::app {

// The UAV group's trajectory tracker (§6.3.1 or §6.3.2): both follow the same references and
// send roll, pitch, yaw rate and thrust to the autopilot.
enum class TrackingController {
  kAcceleration,    // (6.1)-(6.6) plus the integral term below, every control period
  kMpc,             // DDP / Stagewise-Newton MPC on the model (4.1), every MPC time step
  kMpcManipulator,  // the same MPC on the aerial-manipulator model (5.2)-(5.8) with the arm
};

// "acceleration", "mpc", "mpc_manipulator"
std::string_view TrackingControllerName(TrackingController controller);
std::optional<TrackingController> ParseTrackingController(std::string_view name);

struct RobotSystemConfig {
  double control_rate_hz = 100.0;  // the UAV connector's rate (50-100 Hz in the thesis)
  TrackingController tracking_controller = TrackingController::kAcceleration;
  controllers::AccelerationControllerConfig acceleration;
  // The MPC solves once per mpc.time_step (0.01 s: every period at 100 Hz, §6.3.2); were the
  // step longer than the period, the connector would re-send the last command between solves.
  controllers::MpcQuadrotorControllerConfig mpc;
  // The aerial-manipulator MPC (mpc_manipulator); its `quadrotor` part is replaced by `mpc`.
  controllers::MpcAerialManipulatorControllerConfig mpc_manipulator;
  controllers::ControllerStatusMonitorConfig status;
  controllers::ThrustGainEstimatorConfig thrust_gain;
  controllers::EulerBiasEstimatorConfig euler_bias;
  controllers::PolynomialReferenceConfig polynomial{0.6, 0.6, 1.5};
  controllers::PolynomialReferenceConfig approach_polynomial{0.12, 0.3, 3.0};
  // Integral action on the position error, added to the feed-forward acceleration of (6.1) (for
  // the MPC: the external acceleration a_e of (4.1) it plans against):
  // a carried package on the extended arm shifts the centre of mass, and the autopilot's attitude
  // loop then holds a small steady tilt error that (6.1)'s PD terms leave as a position offset.
  // Not in the thesis; zero gains give (6.1) exactly. 1/s^3, and a bound in m/s^2.
  Eigen::Vector3d integral_gain{1.5, 1.5, 1.0};
  double max_integral_acceleration = 1.5;
  double marker_filter_gain = 0.1;      // λ of the visual-servoing marker filter, per sighting
  double servo_replan_distance = 0.04;  // m the filtered goal moves before the servo re-plans
  // s without a pose sample before the estimate is stale: short dropouts are bridged by the
  // last pose moved on by its velocity; longer ones are the mission's mocap_lost.
  double mocap_timeout = 0.5;
  double marker_timeout = 0.3;  // s a marker sighting stays usable for servoing
};

// What the UAV group is doing.
enum class UavMode {
  kAutopilot,    // the autopilot's own modes (landed, take-off, hover, landing)
  kTrajectory,   // the tracking controller on a fixed reference (polynomial, poke)
  kVisualServo,  // the tracking controller on a reference re-planned from a marker
};

// A reference tracked by the UAV group, with when it started.
struct ActiveReference {
  std::unique_ptr<controllers::ReferenceTrajectory> trajectory;
  double start_time = 0.0;
};

class RobotSystem {
 public:
  RobotSystem(hw::Autopilot& autopilot, hw::Arm& arm, hw::Gripper& gripper,
              hw::PoseSource& motion_capture, hw::Tracker& tracker,
              const world::RobotDescription& robot, RobotSystemConfig config = {});

  // The connectors' work for one control period ending at `now`: state estimate, estimators,
  // the active UAV controller and its status. Call at control_rate_hz.
  void Update(double now);

  // --- State estimate -------------------------------------------------------------------------
  // Position and velocity from motion capture, attitude and rates from the autopilot.
  const controllers::QuadrotorState& vehicle() const { return vehicle_; }
  bool vehicle_valid() const { return vehicle_valid_; }
  // Seconds since the last motion-capture sample (infinite before the first).
  double MotionCaptureAge(double now) const;
  double battery_fraction() const { return battery_fraction_; }
  // A marker's pose in the world from the last tracker output: the body pose from motion
  // capture composed with the camera mounting and the tracked pose; nullopt when not seen within
  // marker_timeout.
  std::optional<Eigen::Isometry3d> MarkerInWorld(int marker_id) const;
  const hw::TrackerOutput& tracker_output() const { return tracker_output_; }

  // --- UAV group ------------------------------------------------------------------------------
  // Rest-to-rest degree-9 polynomial from the current estimate to a goal (§6.3.3).
  bool FlyTo(const Eigen::Vector3d& position, double yaw, double now);
  // Any reference (e.g. the poke of §6.3.4), from `now`.
  bool Track(std::unique_ptr<controllers::ReferenceTrajectory> reference, double now);
  // Visual servoing to `goal_in_marker` relative to `marker_id`, starting from `prior` (the map's
  // or the last seen marker pose) and following live sightings as they arrive.
  // `slow` plans with the gentle approach_polynomial (small tilt: an extended arm dips by
  // reach * sin(pitch) while the vehicle accelerates).
  bool ServoToMarker(int marker_id, const Eigen::Isometry3d& goal_in_marker,
                     const Eigen::Isometry3d& prior_marker_in_world, double now, bool slow = false);
  // Stops the active controller and lets the autopilot hold position (hover).
  void AbortUav();
  UavMode uav_mode() const { return uav_mode_; }
  // Which tracker flies the references; a change takes effect with the next reference (FlyTo,
  // Track, ServoToMarker), never in the middle of one.
  void set_tracking_controller(TrackingController controller);
  TrackingController tracking_controller() const { return tracking_controller_; }
  // Control periods per tracker and the MPC's solves so far, with how many met the solver's
  // convergence test within the iteration budget (one that spends it still sends its plan).
  const TrackerUsage& tracker_usage() const { return tracker_usage_; }
  // How the MPC's last solve for the active reference ended; nullopt unless the MPC is flying one.
  std::optional<controllers::DdpStatus> mpc_solver_status() const;
  controllers::ControllerStatus uav_status() const;
  controllers::CriticalReason uav_critical_reason() const { return monitor_.critical_reason(); }
  double position_error() const { return monitor_.position_error(); }
  double yaw_error() const { return monitor_.yaw_error(); }
  // The reference point tracked at the last Update (the vehicle's pose when none is active).
  const controllers::ReferencePoint& reference() const { return reference_point_; }
  double thrust_gain() const { return thrust_gain_estimator_.thrust_gain(); }
  Eigen::Vector2d attitude_bias() const { return bias_estimator_.bias(); }
  void SignalPayloadChange() { thrust_gain_estimator_.SignalPayloadChange(); }
  // The last roll-pitch-yaw-rate-thrust command the autopilot accepted from the tracker (zero
  // after AbortUav and before the first); the trial's samples record it.
  const controllers::RpytCommand& last_command() const { return last_command_; }
  // A hook the simulator's controller-failure fault (Table 6.4) sets: the connector then
  // reports its controller critical, as a real connector does when its controller fails.
  void set_controller_fault(std::function<bool()> fault) { controller_fault_ = std::move(fault); }

  // --- Arm group ------------------------------------------------------------------------------
  // A named fold pose: joint positions to the servos (stops the Cartesian controller).
  hw::CommandResult FoldArm(hw::ArmFoldPose pose);
  // Sets the Cartesian controller's end-effector goal (§6.5.3.1): the point `reach` ahead of the
  // body's front face at the height where the forearm is level (the gripper face looks straight
  // ahead). From then on every Update() steers the effector there by joint velocities
  // (ArmController: q̇ = Jᵀ(JJᵀ + λ²I)⁻¹ K_p (p_goal − p(q))). Returns the joints of the goal on
  // the arm's elbow branch (what it converges to).
  hw::JointVector ExtendArm(double reach);
  // Any effector goal (x, z) in the body frame for the Cartesian controller; false (the goal is
  // not taken) when non-finite or outside the arm's reach.
  bool SetArmGoal(const Eigen::Vector2d& goal_in_body);
  // The effector position in the body frame the arm group drives to: the Cartesian goal, or the
  // effector of the commanded joints of a fold pose.
  Eigen::Vector3d TargetEffectorInBody() const;
  const controllers::ArmGeometry& arm_geometry() const { return arm_geometry_; }
  // The joints the arm group drives the arm to (rad): a fold pose's, or the Cartesian goal's.
  const hw::JointVector& arm_target() const { return arm_target_; }
  // The Cartesian controller's last command; nullopt while no Cartesian goal is active.
  const std::optional<controllers::ArmCommand>& arm_command() const { return arm_command_; }

  // --- Metrics --------------------------------------------------------------------------------
  // Mean absolute tracking errors per axis while a trajectory controller was active (Fig 6.10);
  // nullopt without a sample. What counts: robot_metrics.h.
  std::optional<TrackingMetrics> tracking_metrics() const;
  // The same over the control periods inside `intervals` (s of mission time, e.g. the picking
  // phase of Table 6.3); nullopt without a sample there.
  std::optional<TrackingMetrics> TrackingMetricsDuring(
      const std::vector<TimeInterval>& intervals) const;

  hw::Autopilot& autopilot() { return autopilot_; }
  hw::Arm& arm() { return arm_; }
  hw::Gripper& gripper() { return gripper_; }
  hw::Tracker& tracker() { return tracker_; }
  // Read-only views (the drivers' State() and Status() are const): what guards may use.
  const hw::Autopilot& autopilot() const { return autopilot_; }
  const hw::Arm& arm() const { return arm_; }
  const hw::Gripper& gripper() const { return gripper_; }
  const hw::Tracker& tracker() const { return tracker_; }

 private:
  bool StartController(std::unique_ptr<controllers::ReferenceTrajectory> reference, UavMode mode,
                       double now);
  void UpdateEstimate(double now);
  void RunArmController(double dt);
  void UpdateVisualServo(double now);
  void RunUavController(double now, double dt);
  // One period of the selected tracker on reference_point_ (sampled at reference time t).
  struct TrackerOutput {
    controllers::RpytCommand command;
    bool saturated = false;
    bool input_valid = true;
    controllers::CriticalReason critical = controllers::CriticalReason::kNone;
  };
  void UpdateIntegralAction(double dt);
  TrackerOutput RunAccelerationController();
  TrackerOutput RunMpcController(double now, double t);
  void AccumulateMetrics(double now);

  hw::Autopilot& autopilot_;
  hw::Arm& arm_;
  hw::Gripper& gripper_;
  hw::PoseSource& motion_capture_;
  hw::Tracker& tracker_;
  RobotSystemConfig config_;
  controllers::ArmGeometry arm_geometry_;
  double body_front_;  // m, body centre to its front face
  hw::JointVector arm_target_ = hw::JointVector::Zero();
  controllers::ArmController arm_controller_;
  std::optional<Eigen::Vector2d> arm_goal_;  // (x, z) in B while the Cartesian controller drives
  std::optional<controllers::ArmCommand> arm_command_;

  TrackingController tracking_controller_;  // selected: flies the next reference
  TrackingController flying_controller_;    // flies the active reference
  controllers::AccelerationController acceleration_controller_;
  std::unique_ptr<controllers::MpcQuadrotorController> mpc_controller_;  // made on first use
  std::unique_ptr<controllers::MpcAerialManipulatorController> manipulator_mpc_;  // likewise
  TrackerOutput mpc_output_;  // the last solve's, re-sent until the next solve
  std::optional<controllers::DdpStatus> mpc_status_;  // of the last solve on the active reference
  double next_mpc_solve_ = 0.0;                       // s, time of the next MPC solve
  TrackerUsage tracker_usage_;
  controllers::ControllerStatusMonitor monitor_;
  controllers::ThrustGainEstimator thrust_gain_estimator_;
  controllers::EulerBiasEstimator bias_estimator_;
  std::function<bool()> controller_fault_;

  controllers::QuadrotorState vehicle_;
  bool vehicle_valid_ = false;
  double last_mocap_stamp_ = -1e300;
  Eigen::Vector3d last_mocap_position_ = Eigen::Vector3d::Zero();
  double battery_fraction_ = 1.0;
  hw::TrackerOutput tracker_output_;
  Eigen::Isometry3d body_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_in_body_ = Eigen::Isometry3d::Identity();

  UavMode uav_mode_ = UavMode::kAutopilot;
  ActiveReference active_;
  controllers::VisualServoing* servo_ = nullptr;  // active_.trajectory when servoing
  int servo_marker_ = -1;
  controllers::ReferencePoint reference_point_;
  Eigen::Vector3d integral_acceleration_ = Eigen::Vector3d::Zero();
  bool last_saturated_ = false;
  double last_thrust_command_ = 0.0;
  controllers::RpytCommand last_command_;  // the last RPYT command the autopilot accepted
  double last_update_ = 0.0;
  bool updated_once_ = false;

  // One counted control period: its time and absolute errors (m, rad, m/s), kept so that a
  // phase's errors can be taken after the trial (100 Hz x 900 s at most: ~3 MB).
  struct ErrorSample {
    double time;
    float x, y, z, yaw, vx, vy, vz;
    double squared;
  };
  std::vector<ErrorSample> error_samples_;
};

}  // namespace sortie::app
