#include "app/trials/trial_database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <functional>
#include <limits>

#include "dsl/diagnostics.h"
#include "tests/app/database_test_support.h"

namespace sortie::app {
namespace {

using testing_support::DumpDatabase;
using testing_support::FileBytes;
using testing_support::Sql;
using testing_support::TempDirectory;
using testing_support::TestCampaignSpec;
using Kind = TrialDatabaseError::Kind;

// Runs `body` and returns the kind of TrialDatabaseError it threw (fails the test if none).
template <typename Body>
std::optional<Kind> ErrorKindOf(Body body, std::string* message = nullptr) {
  try {
    body();
  } catch (const TrialDatabaseError& error) {
    if (message != nullptr) *message = error.what();
    return error.kind();
  }
  return std::nullopt;
}

TrialResult HandMadeTrial() {
  TrialResult r;
  r.outcome = TrialOutcome::kFailure;
  r.failure_mode = std::string(failure_mode::kMotionCaptureLost);
  r.failure_detail = "pose source dropped for 2.0 s in Pick";
  r.packages_placed = 1;
  r.packages_total = 2;
  r.picks = {PickRecord{7, "shelf_top_2", 1, 9.25, 33.5, true},
             PickRecord{3, "shelf_bottom_1", 3, std::nullopt, std::nullopt, false}};
  r.tracking = TrackingMetrics{0.021, 0.025, 0.01, 0.03, 0.012, 0.011, 0.004, 0.041, 1834};
  r.sim_time = 61.75;
  r.wall_time = 1.5;

  using K = dsl::TraceRecord::Kind;
  dsl::TraceRecord fired;
  fired.kind = K::kFired;
  fired.sequence = 0;
  fired.time = 0.0;
  fired.from = "Landed";
  fired.event = "Takeoff";
  fired.to = "TakingOff";
  fired.transition = 0;
  fired.guards = {{"battery_above", true}};
  dsl::TraceRecord internal;
  internal.kind = K::kInternalAction;
  internal.sequence = 1;
  internal.time = 3.02;
  internal.from = "TakingOff";
  internal.event = "Completed";
  internal.detail = "altitude_above";
  dsl::TraceRecord rejected;
  rejected.kind = K::kRejected;
  rejected.sequence = 2;
  rejected.time = 3.04;
  rejected.from = "Hovering";
  rejected.event = "PositionYaw";
  rejected.event_arguments = {dsl::Value::Number(1.5, dsl::Dimension::kLength),
                              dsl::Value::Number(-0.25, dsl::Dimension::kLength),
                              dsl::Value::Number(2.0),
                              dsl::Value::Number(0.1, dsl::Dimension::kAngle),
                              dsl::Value::Integer(42),
                              dsl::Value::Boolean(true),
                              dsl::Value::String("shelf \"A\"\n\\ 1")};
  rejected.guards = {{"path_clear", false}, {"battery_above", true}};
  rejected.reason = "guard path_clear blocked";
  dsl::TraceRecord timeout;
  timeout.kind = K::kTimeout;
  timeout.sequence = 3;
  timeout.time = 23.04;
  timeout.from = "Pick";
  timeout.event = "Reset";
  dsl::TraceRecord retry;
  retry.kind = K::kRetryExhausted;
  retry.sequence = 4;
  retry.time = 23.04;
  retry.from = "Pick";
  retry.event = "Reset";
  retry.to = "Hovering";
  retry.transition = 9;
  retry.detail = "retry 3/3";
  dsl::TraceRecord refused;
  refused.kind = K::kOperatorRefused;
  refused.sequence = 5;
  refused.time = 30.0;
  refused.event = "Teleport";
  refused.reason = "undeclared event";
  dsl::TraceRecord note;
  note.kind = K::kNote;
  note.sequence = 6;
  note.time = 31.0;
  note.detail = "destination = shelf_top_2";
  dsl::TraceRecord final_state;
  final_state.kind = K::kFinal;
  final_state.sequence = 7;
  final_state.time = 61.75;
  final_state.from = "Landed";
  r.trace = {fired, internal, rejected, timeout, retry, refused, note, final_state};
  return r;
}

TEST(TrialDatabase, NewFileGetsVersionedSortieSchemaInWalMode) {
  TempDirectory dir("schema");
  const auto path = dir / "sortie.db";
  { TrialDatabase database(path); }
  EXPECT_EQ(Sql(path, "PRAGMA user_version"), "3\n");
  EXPECT_EQ(Sql(path, "PRAGMA application_id"), std::to_string(kTrialDatabaseApplicationId) + "\n");
  EXPECT_EQ(Sql(path, "PRAGMA journal_mode"), "wal\n");
  EXPECT_EQ(Sql(path, "SELECT key, value FROM meta WHERE key != 'created_by' ORDER BY key"),
            "application|sortie\nschema_version|3\n");
  EXPECT_EQ(
      Sql(path, "SELECT name FROM sqlite_schema WHERE type IN ('table', 'view') ORDER BY name"),
      "campaign_files\ncampaign_parameters\ncampaign_summary\ncampaigns\nfailure_modes\n"
      "hardware_trials\ninjected_faults\nmeta\npick_times\npicking_tracking\npicks\nrejections\n"
      "tracker_usage\ntracking\n"
      "tracking_summary\ntransitions\ntrial_samples\ntrials\n");
}

// Issue 15: the `param` values a campaign ran with, overrides marked, in declaration order.
TEST(TrialDatabase, CampaignParametersRoundTripInOrder) {
  TempDirectory dir("parameters");
  TrialDatabase database(dir / "sortie.db");
  CampaignSpec spec = TestCampaignSpec(3, 10);
  spec.mission_parameters = {{"approach_height", "1.9m", true}, {"hover_time", "3 s", false}};
  const std::int64_t with = database.CreateCampaign(spec);
  const std::int64_t without = database.CreateCampaign(TestCampaignSpec(3, 20));
  EXPECT_EQ(database.CampaignParameters(with), spec.mission_parameters);
  EXPECT_TRUE(database.CampaignParameters(without).empty());
  EXPECT_EQ(ErrorKindOf([&] { database.CampaignParameters(99); }), Kind::kNoSuchCampaign);
}

TEST(TrialDatabase, ReopeningKeepsEverythingAndCampaignIdsCount) {
  TempDirectory dir("reopen");
  const auto path = dir / "sortie.db";
  {
    TrialDatabase database(path);
    EXPECT_EQ(database.CreateCampaign(TestCampaignSpec(3, 10)), 1);
  }
  TrialDatabase database(path);
  EXPECT_EQ(database.CreateCampaign(TestCampaignSpec(3, 20)), 2);
  EXPECT_EQ(database.LatestCampaign(), 2);
  ASSERT_EQ(database.Campaigns().size(), 2u);
  EXPECT_EQ(database.Campaigns()[0].seed_first, 10u);
}

TEST(TrialDatabase, CampaignRoundTripsWithSha256OfMissionText) {
  TempDirectory dir("campaign");
  TrialDatabase database(dir / "sortie.db");
  CampaignSpec spec = TestCampaignSpec(101, 1000);
  spec.mission_text = "abc";
  spec.notes = "with recovery";
  const std::int64_t id = database.CreateCampaign(spec);
  const CampaignRecord c = database.ReadCampaign(id);
  EXPECT_EQ(c.id, id);
  EXPECT_EQ(c.mission_name, "pick_place");
  EXPECT_EQ(c.mission_path, "missions/pick_place.mission");
  EXPECT_EQ(c.mission_hash, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(c.world, "worlds/warehouse.toml");
  EXPECT_EQ(c.fault_scenario_path, "faults/table_6_4.toml");
  EXPECT_EQ(c.fault_scenario_text, "[faults]\n");
  EXPECT_EQ(c.fault_scenario_hash, Sha256Hex("[faults]\n"));
  EXPECT_EQ(c.seed_first, 1000u);
  EXPECT_EQ(c.seed_last, 1100u);
  EXPECT_EQ(c.trial_count, 101);
  EXPECT_EQ(c.engine, "interpreter");
  EXPECT_EQ(c.controller, "acceleration");
  EXPECT_FALSE(c.sortie_version.empty());
  EXPECT_EQ(c.notes, "with recovery");
  EXPECT_EQ(c.created.size(), 20u) << c.created;  // 2024-05-01T12:00:00Z
}

TEST(TrialDatabase, TrialRoundTripsExactly) {
  TempDirectory dir("trial");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(2, 7));
  const TrialResult written = HandMadeTrial();
  database.WriteTrial(id, 1, 8, written);

  const auto stored = database.ReadTrial(id, 1);
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->campaign_id, id);
  EXPECT_EQ(stored->trial_index, 1);
  EXPECT_EQ(stored->seed, 8u);
  EXPECT_EQ(stored->result.trace, written.trace);
  EXPECT_EQ(stored->result.picks, written.picks);
  EXPECT_EQ(stored->result, written);
  EXPECT_FALSE(database.ReadTrial(id, 0).has_value());
  EXPECT_EQ(database.FinishedTrials(id), std::vector<int>{1});
}

TEST(TrialDatabase, SuccessfulTrialWithoutTrackingRoundTrips) {
  TempDirectory dir("success");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(1, 0));
  TrialResult written;
  written.outcome = TrialOutcome::kSuccess;
  written.packages_total = 0;
  written.sim_time = 1.0 / 3.0;
  database.WriteTrial(id, 0, std::numeric_limits<std::uint64_t>::max(), written);
  const auto stored = database.ReadTrial(id, 0);
  ASSERT_TRUE(stored.has_value());
  EXPECT_EQ(stored->result, written);
  EXPECT_EQ(stored->seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(Sql(database.path(), "SELECT outcome, failure_mode FROM trials"), "success|NULL\n");
}

TEST(TrialDatabase, TransitionRowsAreQueryableWithPlainSql) {
  TempDirectory dir("sql");
  const auto path = dir / "sortie.db";
  {
    TrialDatabase database(path);
    database.WriteTrial(database.CreateCampaign(TestCampaignSpec(1, 0)), 0, 0, HandMadeTrial());
  }
  EXPECT_EQ(Sql(path,
                "SELECT sequence, kind, from_state, event, to_state, fired, reason FROM "
                "transitions WHERE kind IN ('fired', 'rejected') ORDER BY sequence"),
            "0|fired|Landed|Takeoff|TakingOff|1|NULL\n"
            "2|rejected|Hovering|PositionYaw|NULL|0|guard path_clear blocked\n");
  EXPECT_EQ(Sql(path,
                "SELECT json_extract(arguments, '$[0].value'), json_extract(arguments, "
                "'$[0].unit'), json_extract(arguments, '$[4]'), json_extract(guards, "
                "'$[0].guard') FROM transitions WHERE sequence = 2"),
            "1.5|m|42|path_clear\n");
  EXPECT_EQ(Sql(path, "SELECT from_state, event, reason, count FROM rejections"),
            "Hovering|PositionYaw|guard path_clear blocked|1\n");
}

TEST(TrialDatabase, DuplicateTrialIsRefusedAndTheFirstIsKept) {
  TempDirectory dir("duplicate");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(1, 0));
  database.WriteTrial(id, 0, 0, HandMadeTrial());
  TrialResult other;
  other.outcome = TrialOutcome::kSuccess;
  EXPECT_EQ(ErrorKindOf([&] { database.WriteTrial(id, 0, 0, other); }), Kind::kDuplicateTrial);
  EXPECT_EQ(database.ReadTrial(id, 0)->result, HandMadeTrial());
}

TEST(TrialDatabase, FailedWriteLeavesNoRowsOfThatTrial) {
  TempDirectory dir("rollback");
  TrialDatabase database(dir / "sortie.db");
  const std::int64_t id = database.CreateCampaign(TestCampaignSpec(1, 0));
  TrialResult bad = HandMadeTrial();
  bad.picks[1].attempts = -1;  // violates CHECK (attempts >= 0) after the trial and transitions
  EXPECT_EQ(ErrorKindOf([&] { database.WriteTrial(id, 0, 0, bad); }), Kind::kSqlite);
  EXPECT_EQ(Sql(database.path(),
                "SELECT (SELECT count(*) FROM trials) + (SELECT count(*) FROM transitions) + "
                "(SELECT count(*) FROM picks)"),
            "0\n");
  database.WriteTrial(id, 0, 0, HandMadeTrial());  // the connection is usable afterwards
  EXPECT_EQ(database.FinishedTrials(id), std::vector<int>{0});
}

TEST(TrialDatabase, UnknownCampaignIsATypedErrorListingTheKnownOnes) {
  TempDirectory dir("unknown");
  TrialDatabase database(dir / "sortie.db");
  database.CreateCampaign(TestCampaignSpec(1, 0));
  database.CreateCampaign(TestCampaignSpec(1, 0));
  std::string message;
  EXPECT_EQ(ErrorKindOf([&] { database.ReadCampaign(9); }, &message), Kind::kNoSuchCampaign);
  EXPECT_NE(message.find("no campaign 9 (campaigns: 1, 2)"), std::string::npos) << message;
  EXPECT_EQ(ErrorKindOf([&] { database.FinishedTrials(9); }), Kind::kNoSuchCampaign);
  EXPECT_EQ(ErrorKindOf([&] { database.Counts(9); }), Kind::kNoSuchCampaign);
  EXPECT_EQ(ErrorKindOf([&] { database.WriteTrial(9, 0, 0, HandMadeTrial()); }),
            Kind::kNoSuchCampaign);
  EXPECT_EQ(Sql(database.path(), "SELECT count(*) FROM trials"), "0\n");
}

TEST(TrialDatabase, TextFileIsNotASortieDatabaseAndIsLeftUntouched) {
  TempDirectory dir("text");
  const auto path = dir / "notes.db";
  const std::string bytes(5000, 'x');
  testing_support::WriteBytes(path, bytes);
  std::string message;
  EXPECT_EQ(ErrorKindOf([&] { TrialDatabase database(path); }, &message), Kind::kNotSortieDatabase);
  EXPECT_NE(message.find("not a sortie trial database"), std::string::npos) << message;
  EXPECT_EQ(FileBytes(path), bytes);
  EXPECT_FALSE(std::filesystem::exists(path.string() + "-wal"));
  EXPECT_EQ(
      ErrorKindOf([&] { TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly}); }),
      Kind::kNotSortieDatabase);
  EXPECT_EQ(FileBytes(path), bytes);
}

TEST(TrialDatabase, OtherSqliteDatabaseIsRefusedAndLeftUntouched) {
  TempDirectory dir("foreign");
  const auto path = dir / "other.db";
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db, "CREATE TABLE accounts (name TEXT); INSERT INTO accounts VALUES ('x')", nullptr,
               nullptr, nullptr);
  sqlite3_close(db);
  const std::string bytes = FileBytes(path);
  std::string message;
  EXPECT_EQ(ErrorKindOf([&] { TrialDatabase database(path); }, &message), Kind::kNotSortieDatabase);
  EXPECT_NE(message.find("application id 0"), std::string::npos) << message;
  EXPECT_EQ(FileBytes(path), bytes);
  EXPECT_EQ(Sql(path, "PRAGMA journal_mode"), "delete\n");
}

TEST(TrialDatabase, NewerSchemaIsRefusedAndLeftUntouched) {
  TempDirectory dir("newer");
  const auto path = dir / "sortie.db";
  {
    TrialDatabase database(path);
    database.CreateCampaign(TestCampaignSpec(1, 0));
  }
  Sql(path, "PRAGMA user_version = " + std::to_string(kTrialDatabaseSchemaVersion + 1));
  const std::string bytes = FileBytes(path);
  std::string message;
  EXPECT_EQ(ErrorKindOf([&] { TrialDatabase database(path); }, &message), Kind::kNewerSchema);
  EXPECT_NE(message.find("schema version " + std::to_string(kTrialDatabaseSchemaVersion + 1)),
            std::string::npos)
      << message;
  EXPECT_EQ(
      ErrorKindOf([&] { TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly}); }),
      Kind::kNewerSchema);
  EXPECT_EQ(FileBytes(path), bytes);
}

TEST(TrialDatabase, ReadOnlyModeNeverCreatesAFile) {
  TempDirectory dir("missing");
  const auto path = dir / "absent.db";
  std::string message;
  EXPECT_EQ(
      ErrorKindOf([&] { TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly}); },
                  &message),
      Kind::kCannotOpen);
  EXPECT_NE(message.find("no such trial database"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(TrialDatabase, ReadOnlyConnectionRefusesWrites) {
  TempDirectory dir("ro_connection");
  const auto path = dir / "sortie.db";
  { TrialDatabase database(path); }
  TrialDatabase reader(path, {.mode = TrialDatabase::Mode::kReadOnly});
  EXPECT_EQ(ErrorKindOf([&] { reader.CreateCampaign(TestCampaignSpec(1, 0)); }), Kind::kReadOnly);
}

// Root ignores file permissions, so the check runs in a child process that has given up root
// (as user "nobody") when the tests run as root. Returns the child's findings as text.
std::string InChildWithoutWriteAccess(const std::filesystem::path& path,
                                      const std::function<std::string()>& body) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return "pipe failed";
  const pid_t child = fork();
  if (child == 0) {
    close(pipe_fds[0]);
    std::string text;
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) {
      text = "skip: cannot drop root";
    } else {
      text = body();
    }
    [[maybe_unused]] const auto written = write(pipe_fds[1], text.data(), text.size());
    _exit(0);
  }
  close(pipe_fds[1]);
  std::string text;
  char buffer[256];
  ssize_t n;
  while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0) text.append(buffer, n);
  close(pipe_fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  (void)path;
  return text;
}

TEST(TrialDatabase, ReadOnlyFileIsRefusedForWritingButReadableForStats) {
  TempDirectory dir("readonly");
  const auto path = dir / "sortie.db";
  {
    TrialDatabase database(path);
    database.WriteTrial(database.CreateCampaign(TestCampaignSpec(1, 0)), 0, 0, HandMadeTrial());
  }
  const std::string bytes = FileBytes(path);
  std::filesystem::permissions(path, std::filesystem::perms::owner_read |
                                         std::filesystem::perms::group_read |
                                         std::filesystem::perms::others_read);
  std::filesystem::permissions(
      dir.path(), std::filesystem::perms::owner_all | std::filesystem::perms::group_read |
                      std::filesystem::perms::group_exec | std::filesystem::perms::others_read |
                      std::filesystem::perms::others_exec);
  const std::string findings = InChildWithoutWriteAccess(path, [&] {
    std::string text;
    try {
      TrialDatabase database(path);
      text += "write-open succeeded;";
    } catch (const TrialDatabaseError& error) {
      text += error.kind() == Kind::kReadOnly ? "write-open read-only;" : "write-open other;";
      text += error.what();
      text += ";";
    }
    try {
      TrialDatabase database(path, {.mode = TrialDatabase::Mode::kReadOnly});
      text += "trials " + std::to_string(database.Counts(1).trials) + ";";
    } catch (const TrialDatabaseError& error) {
      text += std::string("read failed: ") + error.what() + ";";
    }
    return text;
  });
  if (findings.starts_with("skip")) GTEST_SKIP() << findings;
  EXPECT_NE(findings.find("write-open read-only;"), std::string::npos) << findings;
  EXPECT_NE(findings.find("read-only (check the permissions"), std::string::npos) << findings;
  EXPECT_NE(findings.find("trials 1;"), std::string::npos) << findings;
  EXPECT_EQ(FileBytes(path), bytes);
}

TEST(TrialDatabase, LockedDatabaseIsABusyErrorAndNothingIsWritten) {
  TempDirectory dir("locked");
  const auto path = dir / "sortie.db";
  { TrialDatabase database(path); }
  sqlite3* other = nullptr;
  sqlite3_open(path.c_str(), &other);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  TrialDatabase database(path, {.busy_timeout_ms = 20});
  std::string message;
  EXPECT_EQ(ErrorKindOf([&] { database.CreateCampaign(TestCampaignSpec(1, 0)); }, &message),
            Kind::kBusy);
  EXPECT_NE(message.find("locked by another"), std::string::npos) << message;
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_EQ(database.Campaigns().size(), 0u);
  EXPECT_EQ(database.CreateCampaign(TestCampaignSpec(1, 0)), 1);  // free again: it works
}

TEST(TrialDatabase, ReaderQueriesWhileAWriterHoldsItsTransaction) {
  TempDirectory dir("wal");
  const auto path = dir / "sortie.db";
  TrialDatabase writer(path);
  const std::int64_t id = writer.CreateCampaign(TestCampaignSpec(3, 0));
  writer.WriteTrial(id, 0, 0, HandMadeTrial());

  // A second writer in the middle of its transaction (as a campaign is while logging a trial).
  sqlite3* busy_writer = nullptr;
  sqlite3_open(path.c_str(), &busy_writer);
  ASSERT_EQ(sqlite3_exec(busy_writer,
                         "BEGIN IMMEDIATE; INSERT INTO trials VALUES (1, 1, 1, 'success', NULL, "
                         "NULL, 0, 0, 1.0, 1.0)",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  TrialDatabase reader(path, {.mode = TrialDatabase::Mode::kReadOnly, .busy_timeout_ms = 0});
  EXPECT_EQ(reader.Counts(id).trials, 1);  // the committed snapshot, without waiting
  EXPECT_EQ(reader.ReadTrial(id, 0)->result, HandMadeTrial());
  ASSERT_EQ(sqlite3_exec(busy_writer, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(busy_writer);
  EXPECT_EQ(reader.Counts(id).trials, 2);
  EXPECT_EQ(reader.IntegrityCheck(), "ok");
}

TEST(TrialDatabase, EmptyExistingFileBecomesADatabase) {
  TempDirectory dir("empty");
  const auto path = dir / "sortie.db";
  testing_support::WriteBytes(path, "");
  TrialDatabase database(path);
  EXPECT_EQ(database.CreateCampaign(TestCampaignSpec(1, 0)), 1);
}

TEST(TrialDatabaseEncoding, Sha256MatchesTheFipsVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(TrialDatabaseEncoding, ArgumentsJsonIsReadableAndLossless) {
  const std::vector<dsl::Value> arguments = {
      dsl::Value::Number(0.1, dsl::Dimension::kLength), dsl::Value::Number(2.0),
      dsl::Value::Integer(-3), dsl::Value::Boolean(false), dsl::Value::String("a\tb")};
  const std::string json = ArgumentsToJson(arguments);
  EXPECT_EQ(json, R"([{"value":0.1,"unit":"m"},2.0,-3,false,"a\tb"])");
  EXPECT_EQ(ArgumentsFromJson(json), arguments);
  EXPECT_EQ(ArgumentsFromJson(" [ 1 , 2.5e1 ] "),
            (std::vector<dsl::Value>{dsl::Value::Integer(1), dsl::Value::Number(25.0)}));
  EXPECT_THROW(ArgumentsFromJson("[1,"), TrialDatabaseError);
  EXPECT_THROW(ArgumentsFromJson(R"([{"value":1.0,"unit":"furlong"}])"), TrialDatabaseError);
  EXPECT_EQ(JsonNumber(std::nan("")), "null");
  EXPECT_EQ(JsonNumber(1e300), "1e+300");
}

TEST(TrialDatabaseEncoding, OneJsonStringWriterKeepsUtf8AndReplacesInvalidBytes) {
  // The database's writer is the checker's (dsl::JsonQuote): one escaper for all of sortie.
  EXPECT_EQ(JsonString("caf\xc3\xa9 \"q\"\n"), "\"caf\xc3\xa9 \\\"q\\\"\\n\"");
  EXPECT_EQ(JsonString("bad \xff byte"), "\"bad \\ufffd byte\"");
  EXPECT_EQ(JsonString("bad \xff byte"), dsl::JsonQuote("bad \xff byte"));
  // And what it writes is read back by the JSON parser.
  const std::vector<dsl::Value> text = {dsl::Value::String("caf\xc3\xa9\t\x01")};
  EXPECT_EQ(ArgumentsFromJson(ArgumentsToJson(text)), text);
}

TEST(TrialDatabaseEncoding, MalformedGuardColumnsAreDatabaseErrorsNotCrashes) {
  const std::vector<dsl::GuardResult> guards = {{"battery_above(30 %)", true},
                                                {"goal_valid", false}};
  const std::vector<dsl::GuardResult> read = GuardsFromJson(GuardsToJson(guards));
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].call, "battery_above(30 %)");
  EXPECT_TRUE(read[0].passed);
  EXPECT_FALSE(read[1].passed);
  for (const char* bad : {"", "{}", "[{\"guard\":1,\"passed\":true}]", "[{\"guard\":\"g\"}]",
                          "[\"g\"]", "[{\"guard\":\"g\",\"passed\":\"yes\"}]", "[[[[", "nul"}) {
    EXPECT_THROW(GuardsFromJson(bad), TrialDatabaseError) << bad;
  }
}

TEST(TrialDatabaseEncoding, TraceKindNamesRoundTrip) {
  using K = dsl::TraceRecord::Kind;
  for (const K kind : {K::kFired, K::kRejected, K::kInternalAction, K::kTimeout, K::kRetryExhausted,
                       K::kOperatorRefused, K::kFinal, K::kNote}) {
    EXPECT_EQ(TraceKindFromName(TraceKindName(kind)), kind);
  }
  EXPECT_EQ(TraceKindFromName("teleported"), std::nullopt);
}

}  // namespace
}  // namespace sortie::app
