// The engine semantics of dsl/interpreter.h (docs/engine.md), one test per rule, written once
// and instantiated for every engine: include this in exactly one test file of a test binary and
// INSTANTIATE_TEST_SUITE_P(Name, EngineTest, ::testing::Values(factory)).
#pragma once

#include <gtest/gtest.h>

#include <thread>

#include "tests/dsl/engine_test_support.h"

namespace sortie::dsl::testing {

using Kind = TraceRecord::Kind;

TEST_P(EngineTest, StartEntersTheInitialStateAndRecordsIt) {
  Engine& engine = Run(UavBasicModel());
  EXPECT_EQ(engine.state_name(), "Landed");
  ASSERT_EQ(sink_.records().size(), 1u);
  EXPECT_EQ(sink_.records()[0].kind, Kind::kNote);
  EXPECT_EQ(sink_.records()[0].event, "started");
  EXPECT_EQ(sink_.records()[0].to, "Landed");
  EXPECT_EQ(sink_.records()[0].sequence, 0u);
}

// Table 6.1: "if the robot battery is low, the Take-off event will not transition".
TEST_P(EngineTest, TakeoffIsRejectedOnLowBatteryNamingTheGuard) {
  Engine& engine = Run(UavBasicModel());
  host_.SetGuard("battery_above", false);
  Dispatch("Takeoff");
  EXPECT_EQ(engine.state_name(), "Landed");
  EXPECT_EQ(Last().kind, Kind::kRejected);
  EXPECT_EQ(Last().reason, "guard battery_above blocked");
  ASSERT_EQ(Last().guards.size(), 1u);
  EXPECT_EQ(Last().guards[0].call, "battery_above");
  EXPECT_FALSE(Last().guards[0].passed);
  EXPECT_TRUE(Actions().empty());
}

// Table 6.1: "if the robot is on the ground, the user cannot send a waypoint".
TEST_P(EngineTest, PositionGoalIsRejectedWhileLandedWithNoRowReason) {
  Engine& engine = Run(UavBasicModel());
  const std::vector<Value> goal = {
      Value::Number(1, Dimension::kLength), Value::Number(2, Dimension::kLength),
      Value::Number(1.5, Dimension::kLength), Value::Number(0, Dimension::kAngle)};
  Dispatch("PositionYaw", goal);
  EXPECT_EQ(engine.state_name(), "Landed");
  EXPECT_EQ(Last().kind, Kind::kRejected);
  EXPECT_EQ(Last().reason, "no row for PositionYaw in Landed");
  EXPECT_EQ(Last().event_arguments, goal);
}

TEST_P(EngineTest, FiredRowRecordsFromEventGuardsTargetAndRow) {
  Engine& engine = Run(UavBasicModel());
  clock_.Set(2.5);
  Dispatch("Takeoff");
  EXPECT_EQ(engine.state_name(), "TakingOff");
  EXPECT_EQ(Last().kind, Kind::kFired);
  EXPECT_EQ(Last().from, "Landed");
  EXPECT_EQ(Last().event, "Takeoff");
  EXPECT_EQ(Last().to, "TakingOff");
  EXPECT_EQ(Last().transition, 0);
  EXPECT_DOUBLE_EQ(Last().time, 2.5);
  ASSERT_EQ(Last().guards.size(), 1u);
  EXPECT_TRUE(Last().guards[0].passed);
  EXPECT_EQ(Actions(), (std::vector<std::string>{"takeoff"}));
}

// Table 6.2: Taking Off "triggers Completed event when above a certain height".
TEST_P(EngineTest, InternalActionRaisesItsEventOnTick) {
  Engine& engine = Run(UavBasicModel());
  Dispatch("Takeoff");
  TickAt(1.0);
  EXPECT_EQ(engine.state_name(), "TakingOff");
  host_.SetInternal("altitude_above", ScriptedHost::Firing::kOnce);
  TickAt(1.02);
  EXPECT_EQ(engine.state_name(), "Hovering");
  const auto& records = sink_.records();
  ASSERT_GE(records.size(), 2u);
  EXPECT_EQ(records[records.size() - 2].kind, Kind::kInternalAction);
  EXPECT_EQ(records[records.size() - 2].detail, "altitude_above");
  EXPECT_EQ(records[records.size() - 2].event, "Completed");
  EXPECT_EQ(Last().kind, Kind::kFired);
  EXPECT_EQ(Last().from, "TakingOff");
  EXPECT_EQ(Last().to, "Hovering");
}

// Table 6.1: Completed takes Reaching-Goal back to Hovering.
TEST_P(EngineTest, CompletedFromReachingGoalReturnsToHovering) {
  Engine& engine = Run(UavBasicModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  Dispatch("PositionYaw",
           {Value::Number(1, Dimension::kLength), Value::Number(0, Dimension::kLength),
            Value::Number(1, Dimension::kLength), Value::Number(0, Dimension::kAngle)});
  EXPECT_EQ(engine.state_name(), "ReachingGoal");
  host_.SetInternal("goal_reached", ScriptedHost::Firing::kOnce);
  TickAt(3.0);
  EXPECT_EQ(engine.state_name(), "Hovering");
  EXPECT_EQ(Fired().back(), "ReachingGoal --Completed--> Hovering");
}

// Table 6.2: "If battery or controller status is critical, trigger Abort" — and the first
// internal action that fires wins the tick, even if a later one (converged) would also fire.
TEST_P(EngineTest, BatteryCriticalAbortsAndTheFirstInternalActionWins) {
  Engine& engine = Run(UavBasicModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  Dispatch("PositionYaw",
           {Value::Number(1, Dimension::kLength), Value::Number(0, Dimension::kLength),
            Value::Number(1, Dimension::kLength), Value::Number(0, Dimension::kAngle)});
  host_.SetInternal("battery_critical", ScriptedHost::Firing::kAlways);
  host_.SetInternal("goal_reached", ScriptedHost::Firing::kAlways);
  host_.ClearLog();
  TickAt(1.0);
  EXPECT_EQ(engine.state_name(), "Hovering");
  EXPECT_EQ(Fired().back(), "ReachingGoal --Abort--> Hovering");
  EXPECT_EQ(RecordsOf(Kind::kInternalAction).size(), 1u);
  EXPECT_EQ(Actions(), (std::vector<std::string>{"abort_controller"}));
  for (const auto& line : host_.log()) EXPECT_NE(line, "poll goal_reached=fire");
}

TEST_P(EngineTest, OrderIsExitActionsThenTransitionActionsThenEntryActions) {
  Run(PickPlaceModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  Dispatch("ObjectId", {Value::Integer(4)});
  host_.ClearLog();
  Dispatch(
      "Completed");  // PrePick (exit stop_servo) --/ poke_grasp_start--> Pick (entry poke_grasp)
  EXPECT_EQ(Actions(), (std::vector<std::string>{"stop_servo", "poke_grasp_start", "poke_grasp"}));
}

TEST_P(EngineTest, InternalRowRunsItsActionsWithoutExitEntryOrTimerRestart) {
  Engine& engine = Run(PickPlaceModel());
  FlyToPick();
  const double entered = engine.entered_at();
  host_.ClearLog();
  clock_.Set(10.0);
  Dispatch("Hold");  // Pick's internal row [holding] / hold_position
  EXPECT_EQ(engine.state_name(), "Pick");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"hold_position"}));
  EXPECT_EQ(Last().detail, "internal");
  EXPECT_EQ(Last().from, "Pick");
  EXPECT_EQ(Last().to, "Pick");
  EXPECT_DOUBLE_EQ(engine.entered_at(), entered);
  TickAt(19.9);
  EXPECT_EQ(engine.state_name(), "Pick");
  TickAt(20.0);  // the timeout counts from the entry, not from the internal row
  EXPECT_EQ(RecordsOf(Kind::kTimeout).size(), 1u);
  EXPECT_EQ(engine.state_name(), "ResetVisualServoing");
}

TEST_P(EngineTest, StateRowsAreTriedBeforeGroupRows) {
  Engine& engine = Run(PickPlaceModel());
  FlyToPick();
  host_.SetGuard("holding", false);
  Dispatch("Hold");  // Pick's own row is blocked; then the airborne group row fires
  EXPECT_EQ(engine.state_name(), "Hovering");
  ASSERT_EQ(Last().guards.size(), 2u);
  EXPECT_EQ(Last().guards[0].call, "holding");
  EXPECT_FALSE(Last().guards[0].passed);
  EXPECT_EQ(Last().guards[1].call, "hold_allowed");
  EXPECT_TRUE(Last().guards[1].passed);
}

TEST_P(EngineTest, RowsAreTriedInOrderAndTheFirstPassingGuardFires) {
  Engine& engine = Run(PickPlaceModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  host_.SetGuard("tracking_valid", false);
  host_.SetGuard("camera_required", true);
  Dispatch("ObjectId", {Value::Integer(2)});
  EXPECT_EQ(engine.state_name(), "ReachingGoal");
  ASSERT_EQ(Last().guards.size(), 3u);
  EXPECT_EQ(Last().guards[0].call, "tracking_valid");
  EXPECT_EQ(Last().guards[1].call, "camera_required");
  EXPECT_EQ(Last().guards[2].call, "object_known");
}

TEST_P(EngineTest, GuardsShortCircuitLeftToRight) {
  Engine& engine = Run(PickPlaceModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  host_.SetGuard("tracking_valid", true);
  Dispatch("ObjectId", {Value::Integer(2)});
  EXPECT_EQ(engine.state_name(), "PrePick");
  ASSERT_EQ(Last().guards.size(), 1u);  // `tracking_valid || ...` needs nothing more
}

TEST_P(EngineTest, AllGuardsBlockedRejectsNamingEveryBlockingGuard) {
  Engine& engine = Run(PickPlaceModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  host_.SetGuard("tracking_valid", false);
  host_.SetGuard("camera_required", true);
  host_.SetGuard("object_known", false);
  Dispatch("ObjectId", {Value::Integer(2)});
  EXPECT_EQ(engine.state_name(), "Hovering");
  EXPECT_EQ(Last().kind, Kind::kRejected);
  EXPECT_EQ(Last().reason,
            "guard tracking_valid || !camera_required blocked; guard object_known blocked");
}

TEST_P(EngineTest, TimeoutIsRaisedWhenItsDurationHasElapsedSinceEntry) {
  Engine& engine = Run(UavBasicModel());
  clock_.Set(1.0);
  Dispatch("Takeoff");
  TickAt(15.99);
  EXPECT_EQ(engine.state_name(), "TakingOff");
  EXPECT_TRUE(RecordsOf(Kind::kTimeout).empty());
  TickAt(16.0);
  ASSERT_EQ(RecordsOf(Kind::kTimeout).size(), 1u);
  EXPECT_EQ(RecordsOf(Kind::kTimeout)[0].event, "Abort");
  EXPECT_EQ(RecordsOf(Kind::kTimeout)[0].detail, "timeout 15 s");
  EXPECT_EQ(engine.state_name(), "Hovering");
  EXPECT_EQ(Actions().back(), "abort_controller");
}

TEST_P(EngineTest, RetryRowFiresUpToItsBoundThenTakesTheFallback) {
  Engine& engine = Run(PickPlaceModel());
  FlyToPick();
  const int reset_row = 11;
  ASSERT_TRUE(model_.transitions[reset_row].retry);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    Dispatch("Reset");
    EXPECT_EQ(engine.state_name(), "ResetVisualServoing");
    EXPECT_EQ(Last().detail, "attempt " + std::to_string(attempt) + " of 3");
    EXPECT_EQ(engine.retry_count(reset_row), attempt);
    Dispatch("Completed");
    Dispatch("Completed");
    ASSERT_EQ(engine.state_name(), "Pick");
  }
  host_.ClearLog();
  Dispatch("Reset");
  EXPECT_EQ(engine.state_name(), "Hovering");
  EXPECT_EQ(Last().kind, Kind::kRetryExhausted);
  EXPECT_EQ(Last().from, "Pick");
  EXPECT_EQ(Last().to, "Hovering");
  EXPECT_EQ(Last().transition, reset_row);
  EXPECT_EQ(engine.retry_count(reset_row), 0);
  EXPECT_TRUE(Actions().empty());  // no transition actions on the fallback; Pick has no exit
}

TEST_P(EngineTest, RetryCounterResetsWhenTheSourceIsLeftThroughAnotherRow) {
  Engine& engine = Run(PickPlaceModel());
  FlyToPick();
  Dispatch("Reset");
  Dispatch("Completed");
  Dispatch("Completed");
  EXPECT_EQ(engine.retry_count(11), 1);
  Dispatch("Hold");  // internal row: Pick is not left, the counter stays
  EXPECT_EQ(engine.retry_count(11), 1);
  host_.SetGuard("tracking_lost", false);
  Dispatch("ObjectId", {Value::Integer(4)});  // Pick --ObjectId--> Transit
  EXPECT_EQ(engine.state_name(), "Transit");
  EXPECT_EQ(engine.retry_count(11), 0);
}

TEST_P(EngineTest, AnyRowAppliesInEveryState) {
  Engine& engine = Run(PickPlaceModel());
  Dispatch("ManualOverride");
  EXPECT_EQ(engine.state_name(), "ManualControl");
  Dispatch("Land");
  Dispatch("Completed");
  FlyToPick();
  Dispatch("ManualOverride");
  EXPECT_EQ(engine.state_name(), "ManualControl");
}

TEST_P(EngineTest, FinalStateEndsTheRunAndLaterEventsAreRejected) {
  Engine& engine = Run(PickPlaceModel());
  Dispatch("Finish");
  EXPECT_TRUE(engine.finished());
  EXPECT_EQ(Last().kind, Kind::kFinal);
  EXPECT_EQ(Last().to, "Done");
  Dispatch("Takeoff");
  EXPECT_EQ(Last().kind, Kind::kRejected);
  EXPECT_EQ(Last().reason, "run ended in final state Done");
  const auto count = sink_.records().size();
  TickAt(100.0);
  EXPECT_EQ(sink_.records().size(), count);
}

// An action that posts events: they wait until the current event has completed, in FIFO order.
class PostingHost final : public BehaviourHost {
 public:
  void RunAction(const BehaviourCall& call, EventArguments) override {
    log.push_back(call.name);
    if (call.name == "takeoff" && engine != nullptr) {
      engine->Dispatch(engine->model().FindEvent("Completed"));
      engine->Post(engine->model().FindEvent("Land"));
      log.push_back("after posting in " + engine->state_name());
    }
  }
  bool EvaluateGuard(const BehaviourCall&, EventArguments) override { return true; }
  bool PollInternalAction(const BehaviourCall&, double, std::vector<Value>&) override {
    return false;
  }
  Engine* engine = nullptr;
  std::vector<std::string> log;
};

TEST_P(EngineTest, EventsPostedWhileProcessingWaitTheirTurnInFifoOrder) {
  PostingHost host;
  MissionModel model = UavBasicModel();
  std::unique_ptr<Engine> engine = GetParam()(model, host, clock_);
  host.engine = engine.get();
  engine->AddSink(sink_);
  engine->Start();
  engine->Dispatch(model.FindEvent("Takeoff"));
  EXPECT_EQ(engine->state_name(), "Landing");
  EXPECT_EQ(host.log[1], "after posting in Landed");  // still inside Takeoff's processing
  EXPECT_EQ(Fired(), (std::vector<std::string>{"Landed --Takeoff--> TakingOff",
                                               "TakingOff --Completed--> Hovering",
                                               "Hovering --Land--> Landing"}));
}

TEST_P(EngineTest, EventsPostedFromAnotherThreadAreProcessedOnTheEngineThread) {
  Engine& engine = Run(UavBasicModel());
  std::thread operator_thread([&] {
    engine.Post(EventIndex("Takeoff"));
    engine.Post(EventIndex("Completed"));
  });
  operator_thread.join();
  EXPECT_EQ(engine.state_name(), "Landed");  // nothing runs until the engine drains
  engine.Drain();
  EXPECT_EQ(engine.state_name(), "Hovering");
}

TEST_P(EngineTest, UndeclaredOperatorEventIsRefusedAndRecorded) {
  Engine& engine = Run(UavBasicModel());
  EXPECT_EQ(engine.PostByName("Fly"), "mission uav_basic declares no event 'Fly'");
  engine.Drain();
  EXPECT_EQ(Last().kind, Kind::kOperatorRefused);
  EXPECT_EQ(Last().event, "Fly");
  EXPECT_EQ(Last().reason, "mission uav_basic declares no event 'Fly'");
  EXPECT_EQ(engine.state_name(), "Landed");
}

TEST_P(EngineTest, OperatorEventWithMissingOrMistypedArgumentsIsRefused) {
  Engine& engine = Run(UavBasicModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  EXPECT_EQ(engine.PostByName("PositionYaw", {Value::Number(1, Dimension::kLength)}),
            "PositionYaw expects 4 arguments (x, y, z, yaw), got 1");
  EXPECT_EQ(engine.PostByName(
                "PositionYaw",
                {Value::Number(1, Dimension::kLength), Value::Number(1, Dimension::kLength),
                 Value::Number(1, Dimension::kLength), Value::Number(1, Dimension::kLength)}),
            "PositionYaw argument 'yaw' must be an angle, got a length");
  engine.Drain();
  EXPECT_EQ(RecordsOf(Kind::kOperatorRefused).size(), 2u);
  EXPECT_EQ(engine.state_name(), "Hovering");
}

TEST_P(EngineTest, InternalActionEventArgumentsAreCheckedBeforeDispatch) {
  Engine& engine = Run(PickPlaceModel());
  Dispatch("Takeoff");
  Dispatch("Completed");
  host_.SetInternal("pick_requested", ScriptedHost::Firing::kOnce);  // ObjectId needs an id
  TickAt(1.0);
  EXPECT_EQ(engine.state_name(), "Hovering");
  EXPECT_EQ(Last().kind, Kind::kRejected);
  EXPECT_EQ(Last().reason, "ObjectId expects 1 argument (id), got 0");
  host_.SetInternal("pick_requested", ScriptedHost::Firing::kOnce, {Value::Integer(7)});
  TickAt(1.02);
  EXPECT_EQ(engine.state_name(), "PrePick");
  EXPECT_EQ(Last().event_arguments, (std::vector<Value>{Value::Integer(7)}));
}

TEST_P(EngineTest, SameInputsGiveTheSameTraceBitForBit) {
  auto run = [&] {
    MissionModel model = PickPlaceModel();
    ScriptedHost host;
    ManualClock clock;
    VectorTraceSink sink;
    auto engine = GetParam()(model, host, clock);
    engine->AddSink(sink);
    engine->Start();
    for (int i = 0; i < 200; ++i) {
      host.SetGuard("tracking_valid", i % 3 == 0);
      host.SetInternal("tracking_lost",
                       i % 7 == 0 ? ScriptedHost::Firing::kOnce : ScriptedHost::Firing::kIdle);
      engine->Dispatch(
          i % static_cast<int>(model.events.size()),
          model.events[static_cast<std::size_t>(i) % model.events.size()].parameters.empty()
              ? std::vector<Value>{}
              : std::vector<Value>{Value::Integer(i)});
      clock.Advance(0.02);
      engine->Tick();
    }
    return sink.records();
  };
  const auto first = run();
  EXPECT_GT(first.size(), 200u);
  EXPECT_EQ(first, run());
}

TEST_P(EngineTest, RunsWithoutSinksAndStillCountsRecords) {
  MissionModel model = UavBasicModel();
  auto engine = GetParam()(model, host_, clock_);
  engine->Start();
  engine->Dispatch(model.FindEvent("Takeoff"));
  EXPECT_EQ(engine->state_name(), "TakingOff");
  EXPECT_EQ(engine->sequence(), 2u);
}

// ---- Hierarchy, raised events, shared counters, fallback actions (docs/engine.md) -----------

// Drives pick_place into the composite Service (initial sub-state Inspect) at mission time 1 s.
#define SORTIE_ENTER_SERVICE()                 \
  do {                                         \
    clock_.Set(1.0);                           \
    Dispatch("ManualOverride");                \
    host_.ClearLog();                          \
    Dispatch("Service");                       \
    ASSERT_EQ(engine.state_name(), "Inspect"); \
  } while (false)

TEST_P(EngineTest, EnteringACompositeRunsEntryOutermostFirstIntoItsInitialSubState) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  EXPECT_EQ(Actions(), (std::vector<std::string>{"svc_start", "svc_enter", "inspect_in"}));
  EXPECT_EQ(Fired().back(), "ManualControl --Service--> Inspect");
}

TEST_P(EngineTest, MovingBetweenSubStatesLeavesTheCompositeAndItsTimerAlone) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  host_.ClearLog();
  clock_.Set(20.0);
  Dispatch("Step");
  EXPECT_EQ(engine.state_name(), "Repair");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"inspect_out", "step_act", "repair_in"}));
  host_.ClearLog();
  TickAt(30.9);
  EXPECT_EQ(engine.state_name(), "Repair");
  TickAt(31.0);  // 30 s after the composite was entered, not after Repair was
  ASSERT_EQ(RecordsOf(Kind::kTimeout).size(), 1u);
  EXPECT_EQ(RecordsOf(Kind::kTimeout)[0].detail, "timeout 30 s of Service");
  EXPECT_EQ(engine.state_name(), "ManualControl");
  // A composite's row from a sub-state: exits innermost first, then the row's actions.
  EXPECT_EQ(Actions(), (std::vector<std::string>{"repair_out", "svc_exit", "svc_leave"}));
  EXPECT_EQ(Fired().back(), "Repair --Leave--> ManualControl");
}

TEST_P(EngineTest, ASubStatesOwnRowsAreTriedBeforeItsCompositesRows) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  host_.ClearLog();
  host_.SetGuard("inspect_pokable", true);
  Dispatch("Poke");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"inspect_poked"}));
  host_.ClearLog();
  host_.SetGuard("inspect_pokable", false);
  Dispatch("Poke");  // the inner row's guard blocks: the composite's internal row fires
  EXPECT_EQ(Actions(), (std::vector<std::string>{"poked"}));
  EXPECT_EQ(engine.state_name(), "Inspect");
  EXPECT_EQ(Last().detail, "internal");
}

TEST_P(EngineTest, ACompositesInternalActionsArePolledBeforeTheSubStates) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  host_.SetInternal("svc_alarm", ScriptedHost::Firing::kAlways);
  host_.SetInternal("inspect_done", ScriptedHost::Firing::kAlways);
  TickAt(2.0);
  EXPECT_EQ(engine.state_name(), "ManualControl");
  ASSERT_EQ(RecordsOf(Kind::kInternalAction).size(), 1u);
  EXPECT_EQ(RecordsOf(Kind::kInternalAction)[0].detail, "svc_alarm");
  for (const auto& line : host_.log()) EXPECT_NE(line, "poll inspect_done=fire");
}

TEST_P(EngineTest, AnAnyRowFromASubStateExitsItAndItsComposite) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  Dispatch("Step");
  host_.ClearLog();
  Dispatch("ManualOverride");
  EXPECT_EQ(engine.state_name(), "ManualControl");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"repair_out", "svc_exit", "abort_controllers"}));
}

TEST_P(EngineTest, ARowToItsOwnCompositeReentersItAndARaisedEventWaitsForTheRowToComplete) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  Dispatch("Step");
  host_.ClearLog();
  host_.SetGuard("inspect_pokable", false);
  const std::size_t before = sink_.records().size();
  Dispatch("Step");  // Repair --Step--> Service / raise Poke
  EXPECT_EQ(engine.state_name(), "Inspect");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"repair_out", "svc_exit", "svc_enter",
                                                 "inspect_in", "poked"}));
  const auto& records = sink_.records();
  ASSERT_EQ(records.size(), before + 2);
  EXPECT_EQ(records[before].kind, Kind::kFired);
  EXPECT_EQ(records[before].to, "Inspect");
  EXPECT_EQ(records[before + 1].kind, Kind::kFired);
  EXPECT_EQ(records[before + 1].event, "Poke");
  EXPECT_EQ(records[before + 1].detail, "internal");
}

TEST_P(EngineTest, ANamedCounterIsSharedByItsRowsAndTheFallbackRunsItsOwnActions) {
  Engine& engine = Run(PickPlaceModel());
  SORTIE_ENTER_SERVICE();
  ASSERT_EQ(model_.retry_counters.size(), 1u);
  ASSERT_EQ(model_.retry_counters[0].rows.size(), 2u);  // Inspect --Fault--> and Repair --Fault-->
  const int inspect_fault = model_.retry_counters[0].rows[0];
  const int repair_fault = model_.retry_counters[0].rows[1];
  Dispatch("Fault");  // Inspect -> Repair, attempt 1 of 2
  EXPECT_EQ(Last().detail, "attempt 1 of 2");
  Dispatch("Fault");  // Repair -> Inspect, attempt 2 of 2 on the same counter
  EXPECT_EQ(Last().detail, "attempt 2 of 2");
  EXPECT_EQ(engine.retry_count(inspect_fault), 2);
  EXPECT_EQ(engine.retry_count(repair_fault), 2);
  host_.ClearLog();
  Dispatch("Fault");  // spent: the fallback, with its own actions and raised Poke
  EXPECT_EQ(engine.state_name(), "ManualControl");
  EXPECT_EQ(Actions(), (std::vector<std::string>{"inspect_out", "svc_exit", "give_up"}));
  EXPECT_EQ(RecordsOf(Kind::kRetryExhausted).size(), 1u);
  EXPECT_EQ(Last().kind, Kind::kRejected);
  EXPECT_EQ(Last().event, "Poke");
  EXPECT_EQ(Last().reason, "no row for Poke in ManualControl");
  EXPECT_EQ(engine.retry_count(inspect_fault), 0);
  // Leaving the counter's source set (Inspect, Repair) some other way resets it too.
  Dispatch("Service");
  Dispatch("Fault");
  EXPECT_EQ(engine.retry_count(repair_fault), 1);
  Dispatch("ManualOverride");
  EXPECT_EQ(engine.retry_count(repair_fault), 0);
}

#undef SORTIE_ENTER_SERVICE

}  // namespace sortie::dsl::testing
