#include "app/hardware/hardware_trial.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "app/behaviours/behaviour_library.h"
#include "app/trials/pick_observer.h"
#include "app/trials/trial_verdict.h"
#include "base/check.h"
#include "dsl/clock.h"
#include "world/collision_world.h"

namespace sortie::app {

namespace {

dsl::TraceRecord Note(double time, std::string what, std::string detail) {
  dsl::TraceRecord record;
  record.kind = dsl::TraceRecord::Kind::kNote;
  record.time = time;
  record.event = std::move(what);
  record.detail = std::move(detail);
  return record;
}

std::string Seconds(double seconds) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << seconds << " s";
  return out.str();
}

// The mission's declared abort event, -1 if none.
int AbortEvent(const dsl::MissionModel& model) {
  for (std::size_t i = 0; i < model.events.size(); ++i) {
    if (model.events[i].abort_event) return static_cast<int>(i);
  }
  return -1;
}

// The trial's trace, and a copy of each record to a live sink.
class TeeTrace final : public dsl::TraceSink {
 public:
  TeeTrace(TrialTraceBuffer& buffer, dsl::TraceSink* live) : buffer_(buffer), live_(live) {}
  void Record(const dsl::TraceRecord& record) override {
    buffer_.Record(record);
    if (live_ != nullptr) live_->Record(record);
  }

 private:
  TrialTraceBuffer& buffer_;
  dsl::TraceSink* live_;
};

}  // namespace

dsl::TraceRecord LinkRecordNote(const hw::mavlink::LinkRecord& record) {
  return Note(record.time_s, "autopilot_" + std::string(hw::mavlink::ToString(record.kind)),
              (record.refusal ? "refused: " : "") + record.text);
}

HardwareTrialResult RunHardwareTrial(const HardwareTrialSetup& setup, HardwareDrivers& drivers,
                                     const hw::mavlink::Clock& clock) {
  SORTIE_CHECK(setup.model != nullptr && setup.vocabulary != nullptr,
               "RunHardwareTrial: no mission model or vocabulary");
  SORTIE_CHECK(drivers.autopilot != nullptr && drivers.arm != nullptr &&
                   drivers.gripper != nullptr && drivers.tracker != nullptr,
               "RunHardwareTrial: a driver is missing");
  const dsl::MissionModel& model = *setup.model;
  hw::mavlink::MavlinkAutopilot& autopilot = *drivers.autopilot;

  const world::CollisionWorld collision(setup.world, setup.octree);
  RobotSystem robot(autopilot, *drivers.arm, *drivers.gripper, autopilot, *drivers.tracker,
                    setup.world.robot, setup.robot);
  // The autopilot's link is read at every wake-up; the other devices once per control period.
  const auto poll = [&](double) { autopilot.Poll(); };
  const auto poll_devices = [&](double now) {
    if (drivers.poll) drivers.poll(now);
  };
  TrialTraceBuffer buffer;
  TeeTrace trace(buffer, setup.live_trace);
  std::string first_refusal;  // the vehicle's first refusal of the control sequence
  const auto take_link_records = [&] {
    for (const hw::mavlink::LinkRecord& record : autopilot.TakeRecords()) {
      if (record.refusal && record.kind == hw::mavlink::LinkRecord::Kind::kControl &&
          first_refusal.empty()) {
        first_refusal = record.text;
      }
      trace.Record(LinkRecordNote(record));
    }
  };

  const double start = clock.Now();
  dsl::ManualClock mission_clock(start);
  poll(start);
  poll_devices(start);
  robot.Update(start);
  BehaviourLibrary library(model, *setup.vocabulary, robot, setup.world, &collision, mission_clock,
                           &trace);
  std::string error;
  std::unique_ptr<dsl::Engine> engine =
      MakeEngine(setup.engine, model, library, mission_clock, &error);
  SORTIE_CHECK_INPUT(engine != nullptr, error);
  engine->AddSink(trace);
  dsl::EventScriptRunner operator_script(setup.operator_script, *engine);
  engine->AddSink(operator_script);
  if (setup.watcher != nullptr) setup.watcher->Attach(*engine);
  engine->Start();

  const double control_period = 1.0 / setup.robot.control_rate_hz;
  const double tick_period = 1.0 / model.tick_hz;
  double next_control = start + control_period;
  double next_tick = start + tick_period;
  const int abort_event = AbortEvent(model);

  HardwareTrialResult outcome;
  int last_state = engine->state();
  bool flew = false;
  double safe_since = start;
  std::optional<double> stop_since;       // when `stop` was first seen
  std::optional<double> link_lost_since;  // when the driver last turned not responding
  TrialEnding ending;
  bool ended = false;

  while (!ended) {
    const double now = std::max(clock.Now(), mission_clock.Now());
    poll(now);
    take_link_records();
    if (now >= next_control) {
      poll_devices(now);
      robot.Update(now);
      next_control = std::max(next_control + control_period, now);
    }
    if (now >= next_tick) {
      next_tick = std::max(next_tick + tick_period, now);
      mission_clock.Set(now);
      if (!stop_since && setup.stop != nullptr && setup.stop->load()) {
        stop_since = now;
        outcome.interrupted = true;
        trace.Record(Note(now, "hardware_stop", "stop requested (Ctrl-C)"));
        if (!outcome.overridden && abort_event >= 0 &&
            autopilot.State().mode != hw::FlightMode::kLanded) {
          engine->Post(abort_event);
        }
      }
      if (!stop_since) operator_script.Poll(now);
      if (autopilot.TakeOverride()) {
        outcome.overridden = true;
        trace.Record(Note(now, "hardware_override", "the pilot took over"));
        if (setup.override_event >= 0) engine->Post(setup.override_event);
      }
      if (engine->state() != last_state) {
        last_state = engine->state();
        safe_since = now;
      }
      engine->Tick();
      if (setup.watcher != nullptr) {
        setup.watcher->OnTick(HardwareTick{now, *engine, robot, drivers});
      }
      const bool responding = autopilot.Status().health != hw::DriverHealth::kNotResponding;
      if (responding) {
        link_lost_since.reset();
      } else if (!link_lost_since) {
        link_lost_since = now;
      }
      const hw::AutopilotState state = autopilot.State();
      flew = flew || state.mode != hw::FlightMode::kLanded;
      const int machine_state = engine->state();
      const bool on_ground = state.mode == hw::FlightMode::kLanded;
      if (engine->finished()) {
        ending.end = TrialEnd::kFinal;
        ended = true;
      } else if (flew && machine_state == model.initial_state && on_ground) {
        ending.end = TrialEnd::kLanded;
        ended = true;
      } else if (stop_since) {
        // Stopping: on the ground already, or the pilot has it, or the abort had its time.
        const bool safe = model.states[machine_state].is_safe;
        if (on_ground || outcome.overridden || safe || now - *stop_since >= setup.abort_grace_s) {
          ending.end = TrialEnd::kTimeout;
          ended = true;
        }
      } else if (link_lost_since && now - *link_lost_since >= setup.link_loss_limit_s) {
        outcome.link_lost = true;
        trace.Record(Note(now, "hardware_link_lost",
                          "no vehicle heartbeat for " + Seconds(now - *link_lost_since) +
                              ": ending the trial; the vehicle's own failsafe has it"));
        ending.end = TrialEnd::kTimeout;
        ended = true;
      } else if (outcome.overridden && flew && on_ground) {
        ending.end = TrialEnd::kSafeWait;  // the pilot landed it
        ended = true;
      } else if (setup.watcher == nullptr && flew && operator_script.pending() == 0 &&
                 machine_state != model.initial_state && model.states[machine_state].is_safe &&
                 now - safe_since >= setup.safe_wait_limit) {
        ending.end = TrialEnd::kSafeWait;
        ended = true;
      } else if (now - start >= setup.max_time) {
        ending.end = TrialEnd::kTimeout;
        ended = true;
      }
    }
    if (!ended) {
      const double wait = std::min(next_control, next_tick) - clock.Now();
      if (wait > 0.0) autopilot.link().WaitReadable(std::min(wait, 0.02));
    }
  }
  ending.final_state = engine->state();
  const double end_time = mission_clock.Now();

  // Make safe: a vehicle sortie still flies is landed and disarmed before the trial is recorded.
  const auto airborne = [&] { return autopilot.State().mode != hw::FlightMode::kLanded; };
  if ((airborne() || autopilot.armed()) && !outcome.overridden) {
    bool wait = true;
    if (autopilot.control_state() == hw::mavlink::ControlState::kLanding) {
      trace.Record(Note(clock.Now(), "hardware_safe_state", "landing: waiting for touchdown"));
    } else if (airborne()) {
      const hw::CommandResult land = autopilot.Land();
      trace.Record(Note(clock.Now(), "hardware_safe_state",
                        "landing at the end of the trial: " + std::string(hw::ToString(land))));
      // A vehicle that cannot be reached lands or holds by its own failsafe; nothing to wait for.
      wait = land == hw::CommandResult::kAccepted;
    } else {
      const hw::CommandResult release = autopilot.DisableComputerControl();
      trace.Record(Note(
          clock.Now(), "hardware_safe_state",
          "on the ground: releasing control and disarming: " + std::string(hw::ToString(release))));
    }
    const double deadline = clock.Now() + (wait ? setup.land_timeout_s : 0.0);
    while (clock.Now() < deadline && (airborne() || autopilot.armed())) {
      const double now = clock.Now();
      poll(now);
      take_link_records();
      if (now >= next_control) {
        poll_devices(now);
        robot.Update(now);
        next_control = now + control_period;
      }
      autopilot.link().WaitReadable(0.02);
    }
  }
  outcome.landed_safely = !airborne() && !autopilot.armed();
  if (!outcome.overridden) {
    trace.Record(Note(clock.Now(), "hardware_safe_state",
                      outcome.landed_safely ? "on the ground and disarmed"
                                            : "not on the ground and disarmed within " +
                                                  Seconds(setup.land_timeout_s)));
  }
  take_link_records();

  TrialResult& result = outcome.result;
  result.end = ending.end;
  result.sim_time = end_time - start;
  result.tracking = robot.tracking_metrics();
  result.trackers = robot.tracker_usage();
  result.final_state = engine->state_name();
  // Packages: what the behaviours' notes say was picked; where a package came to rest is not
  // observable on hardware, so none counts placed.
  PackageTally packages;
  packages.picks = PicksFromTrace(buffer.records(), setup.world);
  packages.total = static_cast<int>(setup.world.packages.size());
  RecordPackages(packages, &result);
  // The mission's declared outcome decides. On hardware no simulated world answers `all_placed`:
  // the behaviours answer it from what the robot itself observed (the packages it released in
  // their slots).
  MissionVerdict(
      model, ending,
      [&library](const dsl::BehaviourCall& call) { return library.EvaluateGuard(call, {}); },
      &result);
  if (outcome.overridden) {
    result.outcome = TrialOutcome::kFailure;
    result.failure_mode = std::string(failure_mode::kManual);
    result.failure_detail = "the pilot took over in state " + result.final_state;
  } else if (outcome.interrupted && ending.end != TrialEnd::kFinal) {
    result.outcome = TrialOutcome::kFailure;
    result.failure_mode = std::string(failure_mode::kInterrupted);
    result.failure_detail =
        "stopped (Ctrl-C) in state " + result.final_state +
        (outcome.landed_safely ? "; landed and disarmed" : "; NOT landed and disarmed");
  } else if (outcome.link_lost) {
    result.outcome = TrialOutcome::kFailure;
    result.failure_mode = std::string(failure_mode::kLinkLost);
    result.failure_detail =
        "vehicle heartbeat lost in state " + result.final_state +
        (outcome.landed_safely ? "; on the ground and disarmed"
                               : "; left to the vehicle's failsafe, NOT confirmed landed");
  }
  if (result.outcome != TrialOutcome::kSuccess && !first_refusal.empty()) {
    result.failure_detail +=
        (result.failure_detail.empty() ? "" : "; ") + std::string("the vehicle: ") + first_refusal;
  }
  result.trace = buffer.Take();
  std::stable_sort(
      result.trace.begin(), result.trace.end(),
      [](const dsl::TraceRecord& a, const dsl::TraceRecord& b) { return a.time < b.time; });
  for (std::size_t i = 0; i < result.trace.size(); ++i) result.trace[i].sequence = i;
  return outcome;
}

}  // namespace sortie::app
