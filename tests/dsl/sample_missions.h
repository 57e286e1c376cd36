// Hand-built MissionModels for engine tests while (and besides) the shipped missions: uav_basic
// after Tables 6.1/6.2 of the thesis, and a pick-and-place machine with groups, `any` rows,
// internal rows, retries, timeouts and a final state — plus a composite Service state with
// sub-states, composite rows, raised events, a shared retry counter and fallback actions.
#pragma once

#include "dsl/mission_model.h"
#include "tests/dsl/model_builder.h"

namespace sortie::dsl::testing {

inline Parameter Param(const std::string& name, Dimension dimension) {
  return Parameter{name, ValueType::kNumber, dimension, std::nullopt, {}};
}

inline std::vector<Parameter> PositionYawParameters() {
  return {Param("x", Dimension::kLength), Param("y", Dimension::kLength),
          Param("z", Dimension::kLength), Param("yaw", Dimension::kAngle)};
}

// Tables 6.1 (transitions) and 6.2 (internal actions).
inline MissionModel UavBasicModel() {
  ModelBuilder b("uav_basic");
  b.Event("Takeoff").Event("Land").Event("PositionYaw", PositionYawParameters());
  b.Event("Completed").Event("Abort");
  b.State("Landed");
  b.State("TakingOff")
      .While("altitude_above", "Completed", {Value::Number(0.8, Dimension::kLength)})
      .Timeout(15.0, "Abort");
  b.State("Hovering").While("battery_low", "Land");
  b.State("ReachingGoal")
      .While("battery_critical", "Abort")
      .While("controller_critical", "Abort")
      .While("goal_reached", "Completed")
      .Timeout(30.0, "Abort");
  b.State("Landing").While("landed", "Completed");
  b.Row("Landed", "Takeoff", "TakingOff").Guard("battery_above").Actions({"takeoff"});
  b.Row("TakingOff", "Completed", "Hovering").Guard("altitude_ok");
  b.Row("TakingOff", "Abort", "Hovering").Actions({"abort_controller"});
  b.Row("Hovering", "PositionYaw", "ReachingGoal")
      .Guard("battery_above && goal_valid")
      .Actions({"set_position_goal"});
  b.Row("ReachingGoal", "Completed", "Hovering");
  b.Row("ReachingGoal", "Abort", "Hovering").Actions({"abort_controller"});
  b.Row("Hovering", "Land", "Landing").Actions({"abort_controller", "land"});
  b.Row("Landing", "Completed", "Landed");
  b.Initial("Landed");
  return b.Build();
}

inline MissionModel PickPlaceModel() {
  ModelBuilder b("pick_place");
  b.Event("Takeoff").Event("Land").Event("PositionYaw", PositionYawParameters());
  b.Event("Completed")
      .Event("Abort")
      .Event("ObjectId",
             {Parameter{"id", ValueType::kInteger, Dimension::kNone, std::nullopt, {}}});
  b.Event("Reset").Event("ManualOverride").Event("Hold").Event("Dropped").Event("Finish");
  b.Event("Service").Event("Step").Event("Fault").Event("Leave").Event("Poke");
  b.State("Landed");
  b.State("TakingOff").While("altitude_above", "Completed").Timeout(15.0, "Abort");
  b.State("Hovering").While("battery_low", "Land").While("pick_requested", "ObjectId");
  b.State("ReachingGoal").Entry("follow_trajectory").While("goal_reached", "Completed");
  b.State("PrePick").Entry("visual_servo").Exit("stop_servo").While("aligned", "Completed");
  b.State("Pick")
      .Entry("poke_grasp")
      .While("gripper_engaged", "ObjectId")
      .While("tracking_lost", "Reset")
      .Timeout(20.0, "Reset");
  b.State("ResetVisualServoing").Entry("go_home").While("home_reached", "Completed");
  b.State("Transit")
      .Entry("carry")
      .While("object_dropped", "Dropped")
      .While("at_shelf", "Completed");
  b.State("Place").Entry("release").While("released", "Completed").Timeout(10.0, "Abort");
  b.State("Landing").While("landed", "Completed");
  b.State("ManualControl");
  b.State("Done", /*is_final=*/true);
  b.Group("airborne", {"TakingOff", "Hovering", "ReachingGoal", "PrePick", "Pick",
                       "ResetVisualServoing", "Transit", "Place"});
  b.Row("Landed", "Takeoff", "TakingOff").Guard("battery_above").Actions({"arm_fold", "takeoff"});
  b.Row("Landed", "Finish", "Done");
  b.Row("TakingOff", "Completed", "Hovering");
  b.Row("Hovering", "PositionYaw", "ReachingGoal")
      .Guard("battery_above && goal_valid")
      .Actions({"set_goal"});
  b.Row("Hovering", "ObjectId", "PrePick").Guard("tracking_valid || !camera_required");
  b.Row("Hovering", "ObjectId", "ReachingGoal").Guard("object_known").Actions({"set_goal"});
  b.InternalRow("Hovering", "Hold").Actions({"hold_position"});
  b.Row("Hovering", "Land", "Landing").Actions({"land"});
  b.Row("ReachingGoal", "Completed", "Hovering");
  b.Row("PrePick", "Completed", "Pick").Guard("tracking_valid").Actions({"poke_grasp_start"});
  b.Row("Pick", "ObjectId", "Transit").Guard("!tracking_lost && holding").Actions({"lift"});
  b.Row("Pick", "Reset", "ResetVisualServoing")
      .Actions({"arm_fold_right", "go_home"})
      .Retry(3, "Hovering");
  b.Row("ResetVisualServoing", "Completed", "PrePick");
  b.InternalRow("Pick", "Hold").Guard("holding").Actions({"hold_position"});
  b.Row("Transit", "Completed", "Place");
  b.Row("Transit", "Dropped", "Hovering").Actions({"abort_controllers"}).Retry(2, "Landing");
  b.Row("Place", "Completed", "Hovering").Actions({"count_placed"});
  b.Row("Landing", "Completed", "Landed");
  b.GroupRow("airborne", "Abort", "Hovering").Actions({"abort_controllers"});
  b.GroupRow("airborne", "Hold", "Hovering").Guard("hold_allowed");
  b.AnyRow("ManualOverride", "ManualControl").Actions({"abort_controllers"});
  b.Row("ManualControl", "Land", "Landing").Actions({"land"});
  // Appended so that the rows above keep their indices: a composite Service state (hierarchy,
  // raised events, a shared retry counter and fallback actions), entered from ManualControl.
  b.State("Service")
      .Entry("svc_enter")
      .Exit("svc_exit")
      .While("svc_alarm", "Leave")
      .Timeout(30.0, "Leave");
  b.SubState("Service", "Inspect")
      .Entry("inspect_in")
      .Exit("inspect_out")
      .While("inspect_done", "Step");
  b.SubState("Service", "Repair").Entry("repair_in").Exit("repair_out");
  b.Row("ManualControl", "Service", "Service").Actions({"svc_start"});
  b.Row("Inspect", "Step", "Repair").Actions({"step_act"});
  b.Row("Inspect", "Fault", "Repair")
      .Retry("service", 2, "ManualControl")
      .FallbackActions({"give_up"});
  b.Raise("Poke", /*fallback=*/true);
  b.Row("Repair", "Fault", "Inspect").Retry("service", 2, "ManualControl");
  b.Row("Repair", "Step", "Service").Raise("Poke");
  b.InternalRow("Inspect", "Poke").Guard("inspect_pokable").Actions({"inspect_poked"});
  b.InternalRow("Service", "Poke").Actions({"poked"});
  b.Row("Service", "Leave", "ManualControl").Actions({"svc_leave"});
  b.Initial("Landed");
  return b.Build();
}

}  // namespace sortie::dsl::testing
