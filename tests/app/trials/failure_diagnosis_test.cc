// The failure mode of a failed trial is diagnosed from what was observed (trace notes, driver
// health, where the packages rest), and the diagnosis code cannot see the injected-fault record.
#include "app/trials/failure_diagnosis.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace sortie::app {
namespace {

dsl::TraceRecord Note(double time, const std::string& name, const std::string& detail = "") {
  dsl::TraceRecord record;
  record.kind = dsl::TraceRecord::Kind::kNote;
  record.time = time;
  record.event = name;
  record.detail = detail;
  return record;
}

std::optional<Diagnosis> Diagnose(const std::vector<dsl::TraceRecord>& trace,
                                  std::vector<PackageRest> packages = {},
                                  std::vector<PickRecord> picks = {},
                                  std::vector<HealthObservation> health = {},
                                  std::vector<PlateContact> plate_contacts = {}) {
  DiagnosisInputs inputs;
  inputs.trace = &trace;
  inputs.packages = std::move(packages);
  inputs.picks = std::move(picks);
  inputs.health = std::move(health);
  inputs.plate_contacts = std::move(plate_contacts);
  return DiagnoseFailure(inputs);
}

std::string ReadSource(const std::string& relative) {
  std::ifstream in(std::filesystem::path(SORTIE_SOURCE_DIR) / relative);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The diagnosis, the code that gathers its inputs (the diagnosis observers, the pick observer)
// and the verdict that uses it never include or read the fault injector's record. (The trial
// runner does, for the injected_faults table; it calls ObserveDiagnosis with the world, the
// drivers' statuses and the trace.)
TEST(FailureDiagnosisTest, TheDiagnosisCodeCannotReadTheFaultRecord) {
  for (const std::string file :
       {"app/trials/failure_diagnosis.h", "app/trials/failure_diagnosis.cc",
        "app/trials/diagnosis_observer.h", "app/trials/diagnosis_observer.cc",
        "app/trials/pick_observer.h", "app/trials/pick_observer.cc", "app/trials/trial_verdict.h",
        "app/trials/trial_verdict.cc"}) {
    const std::string text = ReadSource(file);
    ASSERT_FALSE(text.empty()) << file;
    for (const std::string forbidden : {"fault_injector", "fault_scenario", "FaultRecord",
                                        "FaultKind", "faults_injected", "faults()", "Log()"}) {
      // The header comment of failure_diagnosis.h names the injector to forbid it: skip comments.
      std::istringstream lines(text);
      std::string line;
      int number = 0;
      while (std::getline(lines, line)) {
        ++number;
        const std::size_t comment = line.find("//");
        const std::string code = line.substr(0, comment);
        EXPECT_EQ(code.find(forbidden), std::string::npos)
            << file << ":" << number << " uses " << forbidden;
      }
    }
  }
  const std::string diagnosis =
      ReadSource("app/trials/failure_diagnosis.cc") + ReadSource("app/trials/failure_diagnosis.h");
  EXPECT_EQ(diagnosis.find("#include \"hw/"), std::string::npos);
  // The observers see the drivers' status type, never the simulated hardware (hw/sim).
  const std::string observers = ReadSource("app/trials/diagnosis_observer.cc") +
                                ReadSource("app/trials/diagnosis_observer.h") +
                                ReadSource("app/trials/pick_observer.cc") +
                                ReadSource("app/trials/pick_observer.h");
  EXPECT_EQ(observers.find("#include \"hw/sim/"), std::string::npos);
  // The runner hands the diagnosis what ObserveDiagnosis gathered, and fills nothing in itself.
  const std::string runner = ReadSource("app/trials/trial_runner.cc");
  ASSERT_FALSE(runner.empty());
  EXPECT_NE(runner.find("DiagnoseFailure(ObserveDiagnosis("), std::string::npos);
  EXPECT_EQ(runner.find("DiagnosisInputs"), std::string::npos);
  EXPECT_EQ(runner.find("inputs."), std::string::npos);
}

TEST(FailureDiagnosisTest, AControllerCriticalNoteIsAControllerFailure) {
  const auto diagnosis = Diagnose({Note(10.0, "gripper_engaged", "package 11"),
                                   Note(12.5, "controller_critical", "diverging")});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kControllerFailed);
  EXPECT_NE(diagnosis->evidence.find("12.5"), std::string::npos);
}

TEST(FailureDiagnosisTest, ADroppedObjectIsAGripperThatFailedToHold) {
  const auto diagnosis = Diagnose(
      {Note(10.0, "gripper_engaged", "package 11"), Note(14.0, "object_dropped", "package 11")});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kGripperFailedToHold);
}

// A package dropped, picked again and placed did not fail the trial: what did is named instead.
TEST(FailureDiagnosisTest, ADropRecoveredFromIsNotTheFailure) {
  PickRecord placed;
  placed.object_marker = 4;
  placed.destination_slot = "high_right";
  placed.pick_time = 10.0;
  placed.place_time = 30.0;
  const auto diagnosis = Diagnose(
      {Note(100.0, "gripper_engaged", "package 3"), Note(104.0, "object_dropped", "package 3")},
      {{3, true, false, "in slot high_left"}, {4, false, false, "in slot high_left"}}, {placed});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kObjectMisplaced);
}

TEST(FailureDiagnosisTest, MotionCaptureLostIsNamedWithWhetherAPackageWasHeld) {
  const auto empty_handed = Diagnose({Note(3.0, "mocap_lost", "no pose for 0.4 s")});
  ASSERT_TRUE(empty_handed);
  EXPECT_EQ(empty_handed->failure_mode, failure_mode::kMotionCaptureLost);
  EXPECT_NE(empty_handed->evidence.find("no package reported held"), std::string::npos);
  const auto diagnosis =
      Diagnose({Note(10.0, "gripper_engaged", "package 11"), Note(10.4, "mocap_lost", "no pose")});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kMotionCaptureLost);
  EXPECT_NE(diagnosis->evidence.find("a package reported held"), std::string::npos);
  const auto from_health = Diagnose({Note(10.0, "gripper_engaged", "package 11")}, {}, {},
                                    {{"motion_capture", 10.2, false}});
  ASSERT_TRUE(from_health);
  EXPECT_EQ(from_health->failure_mode, failure_mode::kMotionCaptureLost);
}

// The controller went critical because its pose went stale, not because it failed: the pose
// comes from motion capture, so that is what was lost.
TEST(FailureDiagnosisTest, AControllerWithoutAStateEstimateIsMotionCaptureLost) {
  const auto diagnosis = Diagnose({Note(10.0, "gripper_engaged", "package 11"),
                                   Note(10.6, "controller_critical", "no state estimate")});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kMotionCaptureLost);
  EXPECT_NE(diagnosis->evidence.find("10.6"), std::string::npos);
  const auto diverging = Diagnose({Note(10.6, "controller_critical", "saturated too long")});
  ASSERT_TRUE(diverging);
  EXPECT_EQ(diverging->failure_mode, failure_mode::kControllerFailed);
}

// A dropout the driver came back from names nothing by itself (the plant's motion capture drops
// samples now and then); a driver that stopped for good does.
TEST(FailureDiagnosisTest, ADriverThatCameBackIsNoEvidence) {
  EXPECT_FALSE(Diagnose({}, {}, {}, {{"motion_capture", 38.7, true}, {"camera", 12.0, true}}));
  const auto stopped = Diagnose({}, {}, {}, {{"camera", 12.0, true}, {"camera", 30.0, false}});
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->failure_mode, failure_mode::kCameraStopped);
  EXPECT_NE(stopped->evidence.find("30.0"), std::string::npos) << stopped->evidence;
}

TEST(FailureDiagnosisTest, TheEarliestObservedEventNamesTheFailure) {
  const auto diagnosis =
      Diagnose({Note(20.0, "controller_critical")}, {}, {}, {{"camera", 8.0, false}});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kCameraStopped);
}

TEST(FailureDiagnosisTest, WhereThePackagesRestDiagnosesMisplacedAndOutOfWorkspace) {
  PickRecord placed;
  placed.object_marker = 11;
  placed.destination_slot = "low_left";
  placed.pick_time = 10.0;
  placed.place_time = 30.0;
  const auto misplaced = Diagnose({}, {{11, false, false, "in slot low_right"}}, {placed});
  ASSERT_TRUE(misplaced);
  EXPECT_EQ(misplaced->failure_mode, failure_mode::kObjectMisplaced);
  EXPECT_NE(misplaced->evidence.find("in slot low_right"), std::string::npos);
  const auto gone = Diagnose({}, {{12, false, false, "at (2.3, 0.6, 0.06) m"}}, {});
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->failure_mode, failure_mode::kObjectOutOfWorkspace);
  // Still on the table, never picked: no diagnosis (the caller says how the trial ended).
  EXPECT_FALSE(Diagnose({}, {{12, false, true, ""}}, {}));
  EXPECT_FALSE(Diagnose({}, {{11, true, false, "in slot low_left"}}, {placed}));
}

dsl::TraceRecord Exhausted(double time) {
  dsl::TraceRecord exhausted;
  exhausted.kind = dsl::TraceRecord::Kind::kRetryExhausted;
  exhausted.time = time;
  exhausted.detail = "Picking 3/3";
  return exhausted;
}

// Retries spent without the switch reporting a plate that the world put against the gripper
// face: the switch failed to report it.
TEST(FailureDiagnosisTest, GraspRetriesSpentWhileThePlateTouchedAreASwitchFailure) {
  const std::vector<dsl::TraceRecord> trace = {Note(5.0, "visual_servo_pre_pick", "marker 11"),
                                               Note(8.0, "poke_grasp", "plate (1, 2, 0.8)"),
                                               Exhausted(40.0)};
  const auto diagnosis = Diagnose(trace, {}, {}, {}, {{9.5, 28.0, 11}});
  ASSERT_TRUE(diagnosis);
  EXPECT_EQ(diagnosis->failure_mode, failure_mode::kGripperSwitchFailed);
  EXPECT_NE(diagnosis->evidence.find("package 11"), std::string::npos) << diagnosis->evidence;
}

// The same retries with no plate ever against the face: the grasp missed, and nothing says
// anything about the switch.
TEST(FailureDiagnosisTest, GraspRetriesSpentWithoutTouchingThePlateAreAMissedGrasp) {
  const std::vector<dsl::TraceRecord> trace = {Note(5.0, "visual_servo_pre_pick", "marker 11"),
                                               Note(8.0, "poke_grasp", "plate"),
                                               Note(20.0, "visual_servo_pre_pick", "marker 11"),
                                               Note(23.0, "poke_grasp", "plate"), Exhausted(40.0)};
  const auto missed = Diagnose(trace);
  ASSERT_TRUE(missed);
  EXPECT_EQ(missed->failure_mode, failure_mode::kGraspMissed);
  EXPECT_NE(missed->evidence.find("2 attempt(s)"), std::string::npos) << missed->evidence;
  EXPECT_FALSE(FailureModeDescription(failure_mode::kGraspMissed).empty());
  // A plate held before these attempts (the previous package, placed at 4 s) is not a touch in
  // them; one in the first of them is.
  EXPECT_EQ(Diagnose(trace, {}, {}, {}, {{1.0, 4.0, 12}})->failure_mode,
            failure_mode::kGraspMissed);
  EXPECT_EQ(Diagnose(trace, {}, {}, {}, {{1.0, 4.0, 12}, {10.0, 11.0, 11}})->failure_mode,
            failure_mode::kGripperSwitchFailed);
  // A grasp the switch reported is neither.
  EXPECT_FALSE(
      Diagnose({Note(5.0, "visual_servo_pre_pick", "marker 11"), Note(8.0, "poke_grasp", "plate"),
                Note(9.0, "gripper_engaged", "package 11"), Exhausted(40.0)},
               {}, {}, {}, {{8.5, 30.0, 11}}));
}

// Where the world's plate contacts were observed, the switch's reports are checked against them
// (audit finding: a switch stuck closed made a package "held" and then "misplaced").
std::optional<Diagnosis> DiagnoseObserved(const std::vector<dsl::TraceRecord>& trace,
                                          std::vector<PlateContact> plate_contacts) {
  DiagnosisInputs inputs;
  inputs.trace = &trace;
  inputs.plate_contacts = std::move(plate_contacts);
  inputs.plate_contacts_observed = true;
  return DiagnoseFailure(inputs);
}

TEST(FailureDiagnosisTest, AnEngagedSwitchWithNoPlateAgainstTheFaceIsASwitchFailure) {
  const std::vector<dsl::TraceRecord> trace = {Note(5.0, "visual_servo_pre_pick", "marker 11"),
                                               Note(8.0, "poke_grasp", "plate"),
                                               Note(8.5, "gripper_engaged", "package 11")};
  const auto stuck = DiagnoseObserved(trace, {});
  ASSERT_TRUE(stuck);
  EXPECT_EQ(stuck->failure_mode, failure_mode::kGripperSwitchFailed);
  EXPECT_NE(stuck->evidence.find("no plate lay against the gripper face"), std::string::npos)
      << stuck->evidence;
  // The same note while the world has the plate against the face is no evidence of anything.
  EXPECT_FALSE(DiagnoseObserved(trace, {{8.0, 30.0, 11}}));
  // A contact that ended just before the note (the switch's sample lags a tick) backs it too.
  EXPECT_FALSE(DiagnoseObserved(trace, {{7.9, 8.45, 11}}));
  // Unobserved contacts (hand-built inputs, as on hardware) check nothing.
  EXPECT_FALSE(Diagnose(trace));
}

TEST(FailureDiagnosisTest, ADropTheWorldDidNotSeeIsASwitchFailureNotALostPackage) {
  const std::vector<dsl::TraceRecord> trace = {Note(10.0, "gripper_engaged", "package 11"),
                                               Note(14.0, "object_dropped", "package 11")};
  // The plate stayed against the face for 20 s after the switch reported the drop.
  const auto stuck_open = DiagnoseObserved(trace, {{9.5, 34.0, 11}});
  ASSERT_TRUE(stuck_open);
  EXPECT_EQ(stuck_open->failure_mode, failure_mode::kGripperSwitchFailed);
  // The plate left the face with the report: the magnet let go.
  const auto dropped = DiagnoseObserved(trace, {{9.5, 14.0, 11}});
  ASSERT_TRUE(dropped);
  EXPECT_EQ(dropped->failure_mode, failure_mode::kGripperFailedToHold);
}

TEST(FailureDiagnosisTest, AReleaseTheGripperRefusedLeavesThePackageHeld) {
  // Motion capture lost after a refused release: the package was still held.
  const std::vector<dsl::TraceRecord> trace = {
      Note(10.0, "gripper_engaged", "package 11"),
      Note(20.0, "gripper_release", "refused: package 11 still held: not_responding"),
      Note(21.0, "mocap_lost", "no pose for 0.5 s")};
  const auto lost = Diagnose(trace);
  ASSERT_TRUE(lost);
  EXPECT_EQ(lost->failure_mode, failure_mode::kMotionCaptureLost);
  EXPECT_NE(lost->evidence.find("with a package reported held"), std::string::npos)
      << lost->evidence;
}

}  // namespace
}  // namespace sortie::app
