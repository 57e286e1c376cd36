#include "hw/sim/fault_scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace sortie::hw::sim {
namespace {

const std::string kFaultsDir = std::string(SORTIE_SOURCE_DIR) + "/missions/faults/";

// The error a scenario text raises, or "" when it parses.
FaultScenarioError ErrorOf(const std::string& text) {
  try {
    ParseFaultScenario(text, "test.toml");
  } catch (const FaultScenarioError& error) {
    return error;
  }
  ADD_FAILURE() << "expected an error for:\n" << text;
  return FaultScenarioError("", 0, "", "");
}

TEST(FaultScenarioTest, EmptyFileInjectsNothing) {
  const FaultScenario scenario = ParseFaultScenario("", "empty.toml");
  EXPECT_TRUE(scenario.Empty());
  EXPECT_EQ(FaultSchedule::Draw(scenario, 1).OccurringCount(), 0);
}

TEST(FaultScenarioTest, ReadsCommonAndSpecificKeys) {
  const FaultScenario scenario = ParseFaultScenario(R"(
[scenario]
name = "mix"
[faults.camera_stops]
probability = 0.25
window = [10, 60.5]
onset = "uniform"
duration_s = 4
[faults.wind_gusts]
mean_velocity_mps = [1, -2, 0]
gust_std_mps = 0.5
)",
                                                    "mix.toml");
  ASSERT_EQ(scenario.faults.size(), 2u);
  EXPECT_EQ(scenario.name, "mix");
  const FaultSpec& camera = scenario.faults[0];
  EXPECT_EQ(camera.kind, FaultKind::kCameraStops);
  EXPECT_DOUBLE_EQ(camera.probability, 0.25);
  EXPECT_DOUBLE_EQ(camera.window.start_s, 10.0);
  EXPECT_DOUBLE_EQ(camera.window.end_s, 60.5);
  EXPECT_TRUE(camera.uniform_onset);
  EXPECT_DOUBLE_EQ(camera.duration_s, 4.0);
  EXPECT_EQ(camera.key, "faults.camera_stops");
  const FaultSpec& wind = scenario.faults[1];
  EXPECT_EQ(wind.parameters.mean_velocity_mps, Eigen::Vector3d(1, -2, 0));
  EXPECT_DOUBLE_EQ(wind.parameters.gust_std_mps, 0.5);
  EXPECT_DOUBLE_EQ(wind.probability, 1.0);
  EXPECT_TRUE(std::isinf(wind.window.end_s));
}

TEST(FaultScenarioTest, ArrayOfTablesGivesSeveralFaultsOfOneKind) {
  const FaultScenario scenario = ParseFaultScenario(R"(
[[faults.marker_occlusion]]
window = [1, 2]
[[faults.marker_occlusion]]
window = [5, 6]
marker_id = 3
)",
                                                    "two.toml");
  ASSERT_EQ(scenario.faults.size(), 2u);
  EXPECT_EQ(scenario.faults[1].key, "faults.marker_occlusion[1]");
  EXPECT_EQ(scenario.faults[1].parameters.marker_id, 3);
}

// A knock's direction may be given (world x-y, normalised); a zero one is refused with its key.
TEST(FaultScenarioTest, AKnockDirectionIsReadNormalisedAndAZeroOneRefused) {
  const FaultScenario scenario = ParseFaultScenario(
      "[faults.object_out_of_workspace]\ndirection = [3.0, 4.0]\n"
      "[faults.object_misplaced_on_shelf]\noffset_m = 0.3\n",
      "test.toml");
  ASSERT_EQ(scenario.faults.size(), 2u);
  for (const FaultSpec& spec : scenario.faults) {
    if (spec.kind == FaultKind::kObjectOutOfWorkspace) {
      ASSERT_TRUE(spec.parameters.direction.has_value());
      EXPECT_DOUBLE_EQ(spec.parameters.direction->x(), 0.6);
      EXPECT_DOUBLE_EQ(spec.parameters.direction->y(), 0.8);
    } else {
      EXPECT_FALSE(spec.parameters.direction.has_value());  // seeded
    }
  }
  const FaultScenarioError error =
      ErrorOf("[faults.object_misplaced_on_shelf]\ndirection = [0.0, 0.0]\n");
  EXPECT_NE(std::string(error.what()).find("faults.object_misplaced_on_shelf.direction"),
            std::string::npos)
      << error.what();
  ErrorOf("[faults.camera_stops]\ndirection = [1.0, 0.0]\n");  // not a key of this fault
}

TEST(FaultScenarioTest, UnknownFaultIsAnErrorNamingFileAndKey) {
  const FaultScenarioError error = ErrorOf("[faults.gremlins]\nprobability = 0.1\n");
  EXPECT_EQ(error.file(), "test.toml");
  EXPECT_EQ(error.key(), "faults.gremlins");
  EXPECT_EQ(error.line(), 1);
  EXPECT_NE(std::string(error.what()).find("test.toml:1: faults.gremlins: unknown fault"),
            std::string::npos)
      << error.what();
  EXPECT_NE(std::string(error.what()).find("camera_stops"), std::string::npos);
}

TEST(FaultScenarioTest, FaultTheSimulatorCannotProduceIsRefused) {
  const FaultScenarioError error = ErrorOf("[faults.motor_failure]\nprobability = 0.1\n");
  EXPECT_EQ(error.key(), "faults.motor_failure");
  EXPECT_NE(std::string(error.what()).find("cannot produce"), std::string::npos);
  const FaultScenarioError mode =
      ErrorOf("[faults.gripper_switch_fails_to_detect]\nmode = \"flaky\"\n");
  EXPECT_EQ(mode.key(), "faults.gripper_switch_fails_to_detect.mode");
  EXPECT_NE(std::string(mode.what()).find("cannot produce"), std::string::npos);
}

TEST(FaultScenarioTest, ImpossibleProbabilityIsAnError) {
  for (const char* value : {"1.5", "-0.1", "nan", "\"high\""}) {
    const FaultScenarioError error =
        ErrorOf(std::string("[faults.camera_stops]\nprobability = ") + value + "\n");
    EXPECT_EQ(error.key(), "faults.camera_stops.probability") << value;
    EXPECT_EQ(error.line(), 2) << value;
  }
}

TEST(FaultScenarioTest, ImpossibleWindowIsAnError) {
  for (const char* value : {"[5, 2]", "[-1, 3]", "[3, 3]", "[1]", "[inf, inf]", "4"}) {
    const FaultScenarioError error =
        ErrorOf(std::string("[faults.camera_stops]\nwindow = ") + value + "\n");
    EXPECT_EQ(error.key(), "faults.camera_stops.window") << value;
  }
  EXPECT_EQ(ErrorOf("[faults.camera_stops]\nonset = \"uniform\"\n").key(),
            "faults.camera_stops.onset");
}

TEST(FaultScenarioTest, UnknownKeysAndBadParametersAreErrors) {
  EXPECT_EQ(ErrorOf("[faults.camera_stops]\nspeed = 3\n").key(), "faults.camera_stops.speed");
  EXPECT_EQ(ErrorOf("[faults.battery_sag]\ndrop_percent = 120\n").key(),
            "faults.battery_sag.drop_percent");
  EXPECT_EQ(ErrorOf("[faults.gripper_fails_to_hold]\ndelay_s = [3, 1]\n").key(),
            "faults.gripper_fails_to_hold.delay_s");
  EXPECT_EQ(ErrorOf("[faults.gripper_fails_to_hold]\nonset = \"start\"\n").key(),
            "faults.gripper_fails_to_hold.onset");
  EXPECT_EQ(ErrorOf("[faults.tracker_id_confusion]\nswap = [2, 2]\n").key(),
            "faults.tracker_id_confusion.swap");
  EXPECT_EQ(ErrorOf("[surprise]\nx = 1\n").key(), "surprise");
  EXPECT_EQ(ErrorOf("[scenario]\nauthor = \"me\"\n").key(), "scenario.author");
}

TEST(FaultScenarioTest, SyntaxErrorAndMissingFileNameTheFile) {
  const FaultScenarioError syntax = ErrorOf("[faults.camera_stops\n");
  EXPECT_EQ(syntax.file(), "test.toml");
  EXPECT_GT(syntax.line(), 0);
  try {
    LoadFaultScenario("/nonexistent/scenario.toml");
    FAIL();
  } catch (const FaultScenarioError& error) {
    EXPECT_EQ(error.file(), "/nonexistent/scenario.toml");
  }
}

TEST(FaultScenarioTest, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kFaultsDir)) {
    if (entry.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(LoadFaultScenario(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 12);
  // One file per fault kind, named after it.
  for (const FaultKind kind : AllFaultKinds()) {
    const FaultScenario scenario =
        LoadFaultScenario(kFaultsDir + std::string(FaultName(kind)) + ".toml");
    ASSERT_EQ(scenario.faults.size(), 1u);
    EXPECT_EQ(scenario.faults[0].kind, kind);
    EXPECT_DOUBLE_EQ(scenario.faults[0].probability, 1.0);
  }
}

TEST(FaultScenarioTest, ThesisMixInjectsTable64RatesOverManyTrials) {
  const FaultScenario mix = LoadFaultScenario(kFaultsDir + "thesis_mix.toml");
  ASSERT_EQ(mix.faults.size(), 7u);  // the seven modes of Table 6.4
  double total_probability = 0.0;
  for (const FaultSpec& spec : mix.faults) total_probability += spec.probability;
  EXPECT_NEAR(total_probability * 101.0, 15.0, 0.01);
  int occurring = 0;
  const int trials = 20000;
  for (int seed = 0; seed < trials; ++seed) {
    occurring += FaultSchedule::Draw(mix, static_cast<std::uint64_t>(seed)).OccurringCount();
  }
  // 15 per 101 trials; binomial standard error about 0.003 per trial here.
  EXPECT_NEAR(static_cast<double>(occurring) / trials, 15.0 / 101.0, 0.01);
}

TEST(FaultScheduleTest, SameSeedGivesTheSameScheduleAndOnsetsLieInTheWindow) {
  const FaultScenario scenario = ParseFaultScenario(
      "[faults.camera_stops]\nprobability = 0.5\nwindow = [10, 20]\nonset = \"uniform\"\n", "s");
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const FaultSchedule a = FaultSchedule::Draw(scenario, seed);
    const FaultSchedule b = FaultSchedule::Draw(scenario, seed);
    EXPECT_EQ(a.Faults()[0].occurs, b.Faults()[0].occurs);
    EXPECT_EQ(a.Faults()[0].onset_s, b.Faults()[0].onset_s);
    EXPECT_GE(a.Faults()[0].onset_s, 10.0);
    EXPECT_LT(a.Faults()[0].onset_s, 20.0);
  }
}

TEST(FaultScheduleTest, AddingAFaultDoesNotChangeTheDrawsOfTheOthers) {
  const std::string camera =
      "[faults.camera_stops]\nprobability = 0.5\nwindow = [0, 50]\nonset = \"uniform\"\n";
  const FaultScenario alone = ParseFaultScenario(camera, "a");
  const FaultScenario with_more =
      ParseFaultScenario("[faults.battery_sag]\nprobability = 0.3\n" + camera, "b");
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const FaultSchedule schedule_alone = FaultSchedule::Draw(alone, seed);
    const FaultSchedule schedule_with_more = FaultSchedule::Draw(with_more, seed);
    const ScheduledFault& a = schedule_alone.Faults()[0];
    const ScheduledFault& b = schedule_with_more.Faults()[1];
    ASSERT_EQ(b.spec.kind, FaultKind::kCameraStops);
    EXPECT_EQ(a.occurs, b.occurs);
    EXPECT_EQ(a.onset_s, b.onset_s);
    EXPECT_EQ(a.effect_seed, b.effect_seed);
  }
}

}  // namespace
}  // namespace sortie::hw::sim
