// Fault scenarios: which faults a simulated trial injects, read from a TOML file and drawn per
// trial from the trial seed. Off by default: a trial without a scenario injects nothing.
//
// File format (every key except the fault tables is optional):
//
//   [scenario]
//   name = "thesis_mix"
//   description = "Table 6.4 failure mix"
//
//   [faults.camera_stops]            # one table per fault, or [[faults.camera_stops]] for several
//   probability = 0.03               # chance per trial that the fault happens, in [0, 1]; default
//   1 window = [10.0, 60.0]            # sim seconds [start, end) in which it may happen; end may
//   be
//                                    # inf; default [0, inf]
//   onset = "uniform"                # time-triggered faults: "start" of the window (default) or
//                                    # "uniform" in it (needs a finite end)
//   duration_s = 5.0                 # how long it stays active once started; default inf (until
//                                    # the end of the window)
//
// Fault-specific keys are listed with FaultKind below. Two kinds of trigger exist: time-triggered
// faults start at their onset; event-triggered faults (those "while gripping", "in transit", "on
// the shelf") are armed during the window and start when the event happens (plus `delay_s`).
//
// Errors: any problem — unknown fault or key, a value of the wrong type, a probability outside
// [0, 1], an empty or negative window, a fault the simulator cannot produce — throws
// FaultScenarioError naming the file, the line and the dotted key; nothing is loaded.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sortie::hw::sim {

// Every fault the simulator produces. The first seven are the failure modes of Table 6.4. Each
// acts only on the plant (forces, the magnet, the motors) or on a sensor (motion capture, camera,
// contact switch); none sets a controller's status or moves a package by hand. Whether a failure
// follows is up to the physics and the mission's monitors.
enum class FaultKind {
  // Table 6.4 "Object misplaced in shelf while placing". Event: gripper release in the window.
  // The magnet wheel flips too hard (§6.5.3.2: release repels the plate): the released package
  // gets an impulse in a seeded horizontal direction (or `direction = [x, y]`, world frame), of
  // `impulse_n_s` or, when `offset_m` (default 0.12 m) is given instead, of m √(2 μ g offset_m):
  // the knock that would slide it offset_m on a flat surface of its friction μ. Where it comes to
  // rest (in its slot against a panel, in the next slot, on the floor) is physics.
  kObjectMisplacedOnShelf,
  // "Gripper failed to hold onto object". Event: gripper attach. After `delay_s = [low, high]`
  // (uniform, default [1, 5] s) the magnet's holding force drops to `holding_force_n` (default
  // 0.5 N, below a package's weight) until the next release; the package comes off when its load
  // exceeds that (world::Simulation's magnet) and falls.
  kGripperFailsToHold,
  // "Lost motion capture while gripping". Event: gripper attach; after `delay_s` (default
  // [0, 0.5] s), for `duration_s` (default 5 s), the motion-capture system `mode = "dropout"`
  // (default: delivers no samples), `"freeze"` (keeps sending its last pose with new stamps) or
  // `"lag"` (delivers samples `extra_latency_s`, default 0.3 s, late).
  kMocapLostWhileGripping,
  // "Controller failed after multiple retries". Time-triggered, acting on the propulsion:
  // `mode = "motor_degraded"` (default): rotor `motor` (0-3, default -1: seeded) gives only
  // `efficiency` (default 0.25) of its commanded thrust; `"actuator_saturation"`: every rotor's
  // thrust is limited to `max_thrust_command` / 4 normalised units (default 40 of 100: an ESC
  // current limit below hover); `"corrupt_commands"`: the autopilot adds `bias_rad` (default
  // 0.15 rad) to the commanded roll and pitch (a miscalibrated level). The controller status
  // monitor must see the tracking error, saturation or divergence that follows.
  kControllerFailure,
  // "Proximity sensor failed to detect object". Time window; the gripper's contact switch is
  // `mode = "stuck_open"` (default: never reports contact) or `"stuck_closed"` (always does).
  kGripperSwitchFailsToDetect,
  // "Object went out of workspace". Time-triggered: an object (`object = "<world id>"`, default:
  // a seeded choice among objects not held) is knocked horizontally in a seeded direction (or
  // `direction = [x, y]`, world frame; a knock into a neighbour pushes it too) with
  // `impulse_n_s`, or, with `distance_m` (default 2 m) instead, m √(2 μ g distance_m): the knock
  // that would slide it that far on a flat surface. Whether it leaves the pick area is physics.
  kObjectOutOfWorkspace,
  // "Camera stops responding due to driver errors". Time-triggered: no frames for `duration_s`.
  kCameraStops,
  // Wind gusts on top of the plant's turbulence: an Ornstein-Uhlenbeck wind velocity around
  // `mean_velocity_mps = [x, y, z]` (default [1.5, 0, 0]) with `gust_std_mps` (default 1.0) and
  // `correlation_time_s` (default 2.0), pushing the quadrotor with force `drag_n_per_mps`
  // (default 0.4 N per m/s, the drag linearised about hover) times wind.
  kWindGusts,
  // Battery sag: at onset the charge drops `drop_percent` (default 15) and then drains an extra
  // `extra_drain_percent_per_s` (default 0) while active.
  kBatterySag,
  // Marker occlusion: marker `marker_id` (default -1: every marker) is never detected while
  // active.
  kMarkerOcclusion,
  // Tracker ID confusion: while active each detection of a marker in `swap = [a, b]` reports the
  // other ID (default: no swap given, every ID is reported as ID + 1), with
  // `probability_per_frame` (default 1).
  kTrackerIdConfusion,
};

inline constexpr int kFaultKindCount = 11;

// The scenario-file name of a fault ("camera_stops", ...), and back.
std::string_view FaultName(FaultKind kind);
std::optional<FaultKind> FaultKindFromName(std::string_view name);
// True when the fault starts on a gripper event rather than at a time.
bool IsEventTriggered(FaultKind kind);
// Every kind, in declaration order.
std::span<const FaultKind> AllFaultKinds();

enum class ControllerFailureMode { kMotorDegraded, kActuatorSaturation, kCorruptCommands };
enum class MocapFailureMode { kDropout, kFreeze, kLag };
enum class SwitchFailureMode { kStuckOpen, kStuckClosed };

inline constexpr double kForever = std::numeric_limits<double>::infinity();

struct TimeWindow {
  double start_s = 0.0;
  double end_s = kForever;
  bool Contains(double time_s) const { return time_s >= start_s && time_s < end_s; }
};

// Fault-specific parameters; each kind reads only its own (see FaultKind).
struct FaultParameters {
  double offset_m = 0.12;
  std::optional<double> impulse_n_s;  // given: used instead of offset_m / distance_m
  double holding_force_n = 0.5;
  MocapFailureMode mocap_mode = MocapFailureMode::kDropout;
  double extra_latency_s = 0.3;
  int motor = -1;  // -1: seeded
  double efficiency = 0.25;
  double max_thrust_command = 40.0;
  double delay_min_s = 0.0;
  double delay_max_s = 0.0;
  ControllerFailureMode controller_mode = ControllerFailureMode::kMotorDegraded;
  double bias_rad = 0.15;
  SwitchFailureMode switch_mode = SwitchFailureMode::kStuckOpen;
  std::string object;  // empty: seeded choice
  double distance_m = 2.0;
  std::optional<Eigen::Vector2d> direction;  // of a knock, world x-y, unit; empty: seeded
  Eigen::Vector3d mean_velocity_mps{1.5, 0.0, 0.0};
  double gust_std_mps = 1.0;
  double correlation_time_s = 2.0;
  double drag_n_per_mps = 0.4;
  double drop_percent = 15.0;
  double extra_drain_percent_per_s = 0.0;
  int marker_id = -1;  // -1: every marker
  std::optional<std::pair<int, int>> swap;
  double probability_per_frame = 1.0;
};

// Defaults for `kind` (delay ranges differ per kind).
FaultParameters DefaultFaultParameters(FaultKind kind);

struct FaultSpec {
  FaultKind kind = FaultKind::kCameraStops;
  double probability = 1.0;
  TimeWindow window;
  bool uniform_onset = false;
  double duration_s = kForever;
  FaultParameters parameters;
  std::string key;  // dotted key in the file, e.g. "faults.camera_stops" or "faults.x[1]"
  int line = 0;     // of the fault's table in the file, 0 when built in code
};

struct FaultScenario {
  std::string file;  // where it was read from ("" when built in code)
  std::string name;
  std::string description;
  std::vector<FaultSpec> faults;

  bool Empty() const { return faults.empty(); }
};

// Bad scenario input. what() reads "file:line: key: message".
class FaultScenarioError : public std::runtime_error {
 public:
  FaultScenarioError(std::string file, int line, std::string key, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 0 when unknown
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

// Reads and validates a scenario file. Throws FaultScenarioError (also for an unreadable file or
// a TOML syntax error, with key "").
FaultScenario LoadFaultScenario(const std::string& path);
// The same, from text; `file_name` is used in messages.
FaultScenario ParseFaultScenario(std::string_view text, const std::string& file_name);

// One fault of one trial, after the per-trial draw.
struct ScheduledFault {
  FaultSpec spec;
  std::size_t index = 0;  // position in the scenario
  bool occurs = false;    // the per-trial Bernoulli draw
  // Time-triggered: when it starts. Event-triggered: unused until the event (see FaultInjector).
  double onset_s = kForever;
  double delay_s = 0.0;           // event-triggered: drawn delay after the event
  std::uint64_t effect_seed = 0;  // seed for the fault's own random effects (direction, gusts)
};

// The faults of one trial: each spec draws from its own stream "fault/<name>/<n>" (n-th spec of
// that kind), so adding
// a fault to a scenario leaves the draws of the others unchanged.
class FaultSchedule {
 public:
  FaultSchedule() = default;  // nothing injected
  static FaultSchedule Draw(const FaultScenario& scenario, std::uint64_t trial_seed);

  const std::vector<ScheduledFault>& Faults() const { return faults_; }
  // Number of faults that occur in this trial.
  int OccurringCount() const;

 private:
  std::vector<ScheduledFault> faults_;
};

}  // namespace sortie::hw::sim
