// Hand-built MissionModels for engine tests while (and besides) the shipped missions: uav_basic
// after Tables 6.1/6.2 of the thesis, and a pick-and-place machine with groups, `any` rows,
// internal rows, retries, timeouts and a final state.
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
  b.Initial("Landed");
  return b.Build();
}

}  // namespace sortie::dsl::testing
