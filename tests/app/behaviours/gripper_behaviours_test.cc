// The gripper behaviours' bookkeeping of what the robot holds and has placed: a release is a
// placement only when the gripper accepted it, it was at a slot, and the contact switch then
// stopped reporting the plate (audit finding: a refused release was counted placed, so a hardware
// trial could succeed with the package still on the magnet). The gripper is a scripted driver so
// that its answers can be set; the rest of the robot is the simulated hardware.
#include <gtest/gtest.h>

#include <string>

#include "app/behaviours/behaviour_context.h"
#include "app/behaviours/behaviour_registry.h"
#include "app/robot/robot_system.h"
#include "dsl/clock.h"
#include "dsl/mission_model.h"
#include "dsl/vector_trace_sink.h"
#include "hw/gripper.h"
#include "hw/sim/sim_hardware.h"
#include "tests/app/behaviours/behaviour_harness.h"

namespace sortie::app {
namespace {

class ScriptedGripper : public hw::Gripper {
 public:
  hw::GripperReading State() const override { return reading_; }
  hw::DriverStatus Status() const override { return {}; }
  hw::CommandResult Grip() override { return grip_result; }
  hw::CommandResult Release() override { return release_result; }
  void set_contact(bool contact) { reading_.contact = contact; }

  hw::CommandResult grip_result = hw::CommandResult::kAccepted;
  hw::CommandResult release_result = hw::CommandResult::kAccepted;

 private:
  hw::GripperReading reading_;
};

class GripperBookkeeping : public ::testing::Test {
 protected:
  GripperBookkeeping()
      : world_(testing::WarehouseWorld()),
        hardware_(world_, 1),
        robot_(hardware_.autopilot(), hardware_.arm(), gripper_, hardware_.motion_capture(),
               hardware_.tracker(), world_.robot),
        clock_(hardware_.time()),
        context_(model_, robot_, world_, nullptr, clock_, &notes_) {
    marker_ = world_.packages.front().marker_id;
    // Carrying the first package to its slot, the switch reporting its plate.
    gripper_.set_contact(true);
    MissionMemory& memory = context_.memory();
    memory.held_marker = marker_;
    memory.carrying = true;
    memory.target_kind = ServoTarget::kSlot;
  }

  void Act(const char* name) {
    const BehaviourDefinition& definition = *RobotBehaviours().Find(name);
    const dsl::BehaviourCall call = testing::BehaviourHarness::CallWithDefaults(definition);
    context_.ObserveRelease();  // as BehaviourLibrary does before every behaviour
    definition.action(context_, Arguments(definition, call), {});
  }

  bool Guard(const char* name) {
    const BehaviourDefinition& definition = *RobotBehaviours().Find(name);
    const dsl::BehaviourCall call = testing::BehaviourHarness::CallWithDefaults(definition);
    context_.ObserveRelease();
    return definition.guard(context_, Arguments(definition, call), {});
  }

  std::string LastNote(const std::string& what) const {
    std::string detail = "(none)";
    for (const dsl::TraceRecord& record : notes_.records()) {
      if (record.event == what) detail = record.detail;
    }
    return detail;
  }

  world::WorldDescription world_;
  hw::sim::SimHardware hardware_;
  ScriptedGripper gripper_;
  RobotSystem robot_;
  dsl::ManualClock clock_;
  dsl::MissionModel model_;
  dsl::VectorTraceSink notes_;
  BehaviourContext context_;
  int marker_ = -1;
};

TEST_F(GripperBookkeeping, AReleaseTheGripperRefusesLeavesThePackageHeldAndUnplaced) {
  gripper_.release_result = hw::CommandResult::kRejectedNotResponding;
  Act("gripper_release");
  EXPECT_EQ(context_.memory().held_marker, std::optional<int>(marker_));
  EXPECT_TRUE(context_.memory().carrying);
  EXPECT_FALSE(Guard("some_placed"));
  EXPECT_EQ(LastNote("gripper_release").rfind("refused", 0), 0u) << LastNote("gripper_release");
  // Even once the switch clears (the package fell off later), a refused release placed nothing.
  gripper_.set_contact(false);
  EXPECT_FALSE(Guard("some_placed"));
}

TEST_F(GripperBookkeeping, AnAcceptedReleaseIsAPlacementOnlyOnceTheSwitchClears) {
  Act("gripper_release");
  EXPECT_FALSE(context_.memory().held_marker);
  EXPECT_FALSE(context_.memory().carrying);
  // The magnet has not let go: the switch still reports the plate.
  EXPECT_FALSE(Guard("some_placed"));
  EXPECT_FALSE(Guard("some_placed"));
  gripper_.set_contact(false);
  EXPECT_TRUE(Guard("some_placed"));
  EXPECT_EQ(LastNote("package_left"), "package " + std::to_string(marker_) + " at its slot");
  // Latched: a later plate on the switch (the next package) does not un-place it.
  gripper_.set_contact(true);
  EXPECT_TRUE(Guard("some_placed"));
}

TEST_F(GripperBookkeeping, AGripWhileTheSwitchStillReportsTheReleasedPlateHoldsItAgain) {
  Act("gripper_release");
  Act("gripper_grip");  // the mission's retry: the package is still on the gripper
  EXPECT_EQ(context_.memory().held_marker, std::optional<int>(marker_));
  EXPECT_TRUE(context_.memory().carrying);
  gripper_.set_contact(false);
  EXPECT_FALSE(Guard("some_placed"));  // held again, not released: nothing placed
}

TEST_F(GripperBookkeeping, AReleaseAwayFromASlotIsNotAPlacement) {
  context_.memory().target_kind = ServoTarget::kPackage;  // an abort while picking
  Act("gripper_release");
  gripper_.set_contact(false);
  EXPECT_FALSE(Guard("some_placed"));
  EXPECT_EQ(LastNote("package_left"), "package " + std::to_string(marker_) + " away from a slot");
}

}  // namespace
}  // namespace sortie::app
