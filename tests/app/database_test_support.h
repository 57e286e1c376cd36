// Helpers for the trial-database, campaign and statistics tests (and the database benchmark):
// unique temporary directories, file bytes, a version-1 file, a file's schema state, an ordered
// dump of a database's rows, and FakeTrialForTests, a deterministic stand-in for the simulator's
// trial runner.
#pragma once

#include <sqlite3.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "app/trials/trial_database.h"
#include "app/trials/trial_result.h"

namespace sortie::app::testing_support {

// A fresh directory under the system temp dir, removed (with everything in it) on destruction.
class TempDirectory {
 public:
  explicit TempDirectory(const std::string& name) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("sortie_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDirectory(const TempDirectory&) = delete;
  TempDirectory& operator=(const TempDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string FileBytes(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

inline void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << bytes;
}

// Runs `sql` on a plain sqlite3 connection (the way a user's `sqlite3` shell would); returns the
// rows as "a|b|c\n" lines, or "error: ..." on failure.
inline std::string Sql(const std::filesystem::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
  std::string rows;
  char* error = nullptr;
  const int rc = sqlite3_exec(
      db, sql.c_str(),
      [](void* out, int columns, char** values, char**) {
        auto& text = *static_cast<std::string*>(out);
        for (int i = 0; i < columns; ++i) {
          if (i > 0) text += "|";
          text += values[i] != nullptr ? values[i] : "NULL";
        }
        text += "\n";
        return 0;
      },
      &rows, &error);
  if (rc != SQLITE_OK) rows = std::string("error: ") + (error != nullptr ? error : "?");
  sqlite3_free(error);
  sqlite3_close(db);
  return rows;
}

// A version-1 database as sortie 0.1 made it, at `path` (a new file): version 1's schema text,
// meta rows and pragmas, with one campaign (of the mission at `mission_path`) and one trial.
// "" when it is made, else sqlite's error.
inline std::string MakeVersion1File(const std::filesystem::path& path,
                                    const std::string& mission_path) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    const std::string error = sqlite3_errmsg(db);
    sqlite3_close(db);
    return "cannot open: " + error;
  }
  const std::string sql =
      std::string(TrialDatabaseSchemaV1Sql()) +
      "INSERT INTO meta VALUES ('application', 'sortie'), ('schema_version', '1'), "
      "('created_by', 'sortie 0.1.0');"
      "PRAGMA application_id = 1397904457; PRAGMA user_version = 1;"
      "INSERT INTO campaigns (mission_name, mission_path, mission_hash, world, "
      "fault_scenario_path, fault_scenario, fault_scenario_hash, seed_first, seed_last, "
      "trial_count, engine, controller, sortie_version, notes) VALUES ('pick_place', '" +
      mission_path +
      "', 'abc', 'warehouse.toml', '', '', '', 7, 8, 2, 'interp', 'acceleration', '0.1.0', '');"
      "INSERT INTO trials VALUES (1, 0, 7, 'success', NULL, NULL, 2, 2, 80.5, 1.25);";
  char* error = nullptr;
  std::string result;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    result = error != nullptr ? error : "?";
  }
  sqlite3_free(error);
  sqlite3_close(db);
  return result;
}

// What a migration must leave of a file's schema: its version stamps (user_version, then meta's
// schema_version), its integrity check, and the tables, columns and views sqlite_schema lists.
// A migrated file's equals NewFileSchemaState's.
inline std::string SchemaState(const std::filesystem::path& path) {
  return Sql(path, "PRAGMA user_version") +
         Sql(path, "SELECT value FROM meta WHERE key = 'schema_version'") +
         Sql(path, "PRAGMA integrity_check") +
         Sql(path, "SELECT type, name, sql FROM sqlite_schema ORDER BY type, name");
}

// SchemaState of a new, empty database made at `path`.
inline std::string NewFileSchemaState(const std::filesystem::path& path) {
  { TrialDatabase database(path); }
  return SchemaState(path);
}

// Every row of every table, in key order, without the columns that are not a function of the
// seeds (trials.wall_time, campaigns.created): equal dumps mean equal campaign results.
inline std::string DumpDatabase(const std::filesystem::path& path) {
  return Sql(path,
             "SELECT id, mission_name, mission_hash, world, fault_scenario_hash, seed_first, "
             "seed_last, trial_count, engine, controller FROM campaigns ORDER BY id;"
             "SELECT campaign_id, trial_index, seed, outcome, failure_mode, failure_detail, "
             "packages_placed, packages_total, quote(sim_time) FROM trials "
             "ORDER BY campaign_id, trial_index;"
             "SELECT * FROM transitions ORDER BY campaign_id, trial_index, sequence;"
             "SELECT * FROM picks ORDER BY campaign_id, trial_index, pick_index;"
             "SELECT * FROM tracking ORDER BY campaign_id, trial_index;"
             "SELECT * FROM tracker_usage ORDER BY campaign_id, trial_index;");
}

// A unit-test stand-in for the simulator's trial runner: a TrialResult that depends only on the
// seed (outcome with the thesis's failure modes, one package, pick times, tracking errors and
// `records` trace records). It flies nothing.
struct FakeTrialForTests {
  int records = 40;

  TrialResult operator()(int /*trial_index*/, std::uint64_t seed) const {
    std::mt19937_64 random(seed);
    const auto uniform = [&](double low, double high) {
      return low + (high - low) * static_cast<double>(random() >> 11) * 0x1.0p-53;
    };
    TrialResult result;
    result.packages_total = 1;
    static constexpr std::string_view kModes[] = {
        failure_mode::kObjectMisplaced,     failure_mode::kGripperFailedToHold,
        failure_mode::kMotionCaptureLost,   failure_mode::kControllerFailed,
        failure_mode::kGripperSwitchFailed, failure_mode::kObjectOutOfWorkspace,
        failure_mode::kCameraStopped};
    const bool success = uniform(0, 1) < 0.85;
    PickRecord pick;
    pick.object_marker = static_cast<int>(random() % 8);
    pick.destination_slot = "shelf_" + std::to_string(pick.object_marker % 4);
    pick.attempts = 1 + static_cast<int>(random() % 2);
    pick.pick_time = uniform(6.0, 16.0);
    if (success) {
      result.outcome = TrialOutcome::kSuccess;
      result.packages_placed = 1;
      pick.place_time = *pick.pick_time + uniform(22.0, 26.0);
      pick.success = true;
    } else {
      result.outcome = TrialOutcome::kFailure;
      result.failure_mode = std::string(kModes[random() % std::size(kModes)]);
      result.failure_detail = "injected by the fake trial";
      if (random() % 2 == 0) pick.pick_time.reset();
    }
    result.picks.push_back(pick);
    result.tracking = TrackingMetrics{uniform(0.01, 0.03),
                                      uniform(0.01, 0.035),
                                      uniform(0.005, 0.015),
                                      uniform(0.01, 0.05),
                                      uniform(0.005, 0.02),
                                      uniform(0.005, 0.02),
                                      uniform(0.002, 0.01),
                                      uniform(0.02, 0.05),
                                      static_cast<std::int64_t>(1000 + random() % 1000)};
    double time = 0.0;
    static const char* kStates[] = {"Landed", "TakingOff",     "Hovering", "PrePick",
                                    "Pick",   "ReachingShelf", "Place",    "GoingHome"};
    for (int i = 0; i < records; ++i) {
      dsl::TraceRecord record;
      record.sequence = static_cast<std::uint64_t>(i);
      time += uniform(0.0, 0.1);
      record.time = time;
      record.from = kStates[i % 8];
      record.to = kStates[(i + 1) % 8];
      record.event = i % 3 == 0 ? "PositionYaw" : "Completed";
      if (i % 3 == 0) {
        record.event_arguments = {dsl::Value::Number(uniform(-1, 1), dsl::Dimension::kLength),
                                  dsl::Value::Number(uniform(-1, 1), dsl::Dimension::kLength),
                                  dsl::Value::Number(1.0, dsl::Dimension::kLength),
                                  dsl::Value::Number(uniform(-3, 3), dsl::Dimension::kAngle)};
      }
      const bool rejected = i % 7 == 6;
      record.kind = rejected ? dsl::TraceRecord::Kind::kRejected : dsl::TraceRecord::Kind::kFired;
      record.guards = {{"battery_above", !rejected}};
      if (rejected) {
        record.to.clear();
        record.reason = "guard battery_above blocked";
      } else {
        record.transition = i % 11;
      }
      result.trace.push_back(std::move(record));
    }
    // Drawn last, so that the fields above are what they were before schema 3 (issue 16).
    result.trackers.mpc_periods = static_cast<std::int64_t>(1000 + random() % 1000);
    result.trackers.acceleration_periods = static_cast<std::int64_t>(random() % 100);
    result.trackers.mpc_solves = result.trackers.mpc_periods;
    result.trackers.mpc_failed_solves = static_cast<std::int64_t>(random() % 3);
    result.trackers.mpc_converged_solves = result.trackers.mpc_solves -
                                           result.trackers.mpc_failed_solves -
                                           static_cast<std::int64_t>(random() % 50);
    result.sim_time = time;
    return result;
  }
};

inline CampaignSpec TestCampaignSpec(int trials, std::uint64_t seed) {
  CampaignSpec spec;
  spec.mission_name = "pick_place";
  spec.mission_path = "missions/pick_place.mission";
  spec.mission_text = "mission pick_place\n";
  spec.world = "worlds/warehouse.toml";
  spec.fault_scenario_path = "faults/table_6_4.toml";
  spec.fault_scenario_text = "[faults]\n";
  spec.seed = seed;
  spec.trial_count = trials;
  spec.engine = "interpreter";
  spec.controller = "acceleration";
  return spec;
}

}  // namespace sortie::app::testing_support
