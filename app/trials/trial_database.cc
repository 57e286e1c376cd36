#include "app/trials/trial_database.h"

#include <openssl/evp.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "app/trials/source_hash.h"
#include "app/trials/sqlite_uri.h"
#include "base/check.h"
#include "dsl/diagnostics.h"
#include "dsl/dimension_text.h"

#ifndef SORTIE_VERSION
#error "SORTIE_VERSION is set by app/CMakeLists.txt"
#endif

namespace sortie::app {

namespace {

using Kind = TrialDatabaseError::Kind;

// ---------------------------------------------------------------------------------------------
// The schema. docs/database.md documents it for users: change both together, and bump
// kTrialDatabaseSchemaVersion with a migration in Identify() for any change to an existing table.
// A new file is made exactly as an old one is migrated: version 1's text, then each migration in
// order, so that a migrated database and a new one have the same tables (tested).
//
// Version 1, as sortie 0.1 wrote it (never edit: version-1 files in the field were made by it).
constexpr const char* kSchemaV1Sql = R"sql(
CREATE TABLE meta (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
) WITHOUT ROWID;

CREATE TABLE campaigns (
  id                  INTEGER PRIMARY KEY,
  created             TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
  mission_name        TEXT NOT NULL,
  mission_path        TEXT NOT NULL,
  mission_hash        TEXT NOT NULL,
  world               TEXT NOT NULL,
  fault_scenario_path TEXT NOT NULL,
  fault_scenario      TEXT NOT NULL,
  fault_scenario_hash TEXT NOT NULL,
  seed_first          INTEGER NOT NULL,
  seed_last           INTEGER NOT NULL,
  trial_count         INTEGER NOT NULL CHECK (trial_count >= 0),
  engine              TEXT NOT NULL,
  controller          TEXT NOT NULL,
  sortie_version      TEXT NOT NULL,
  notes               TEXT NOT NULL
);

CREATE TABLE trials (
  campaign_id     INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  trial_index     INTEGER NOT NULL CHECK (trial_index >= 0),
  seed            INTEGER NOT NULL,
  outcome         TEXT NOT NULL CHECK (outcome IN ('success', 'failure')),
  failure_mode    TEXT CHECK ((outcome = 'success') = (failure_mode IS NULL)),
  failure_detail  TEXT,
  packages_placed INTEGER NOT NULL CHECK (packages_placed BETWEEN 0 AND packages_total),
  packages_total  INTEGER NOT NULL,
  sim_time        REAL NOT NULL,
  wall_time       REAL NOT NULL,
  PRIMARY KEY (campaign_id, trial_index)
) WITHOUT ROWID;

CREATE TABLE transitions (
  campaign_id INTEGER NOT NULL,
  trial_index INTEGER NOT NULL,
  sequence    INTEGER NOT NULL,
  sim_time    REAL NOT NULL,
  kind        TEXT NOT NULL CHECK (kind IN ('fired', 'rejected', 'internal', 'timeout',
                                            'retry_exhausted', 'operator_refused', 'final',
                                            'note')),
  from_state  TEXT,
  event       TEXT,
  to_state    TEXT,
  fired       INTEGER,
  row_index   INTEGER,
  reason      TEXT,
  guards      TEXT,
  arguments   TEXT,
  detail      TEXT,
  PRIMARY KEY (campaign_id, trial_index, sequence),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;

CREATE TABLE picks (
  campaign_id      INTEGER NOT NULL,
  trial_index      INTEGER NOT NULL,
  pick_index       INTEGER NOT NULL,
  object_marker    INTEGER NOT NULL,
  destination_slot TEXT NOT NULL,
  attempts         INTEGER NOT NULL CHECK (attempts >= 0),
  pick_time        REAL,
  place_time       REAL,
  success          INTEGER NOT NULL CHECK (success IN (0, 1)),
  PRIMARY KEY (campaign_id, trial_index, pick_index),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;

CREATE TABLE tracking (
  campaign_id  INTEGER NOT NULL,
  trial_index  INTEGER NOT NULL,
  mae_x        REAL NOT NULL,
  mae_y        REAL NOT NULL,
  mae_z        REAL NOT NULL,
  mae_yaw      REAL NOT NULL,
  mae_vx       REAL NOT NULL,
  mae_vy       REAL NOT NULL,
  mae_vz       REAL NOT NULL,
  rms_position REAL NOT NULL,
  samples      INTEGER NOT NULL,
  PRIMARY KEY (campaign_id, trial_index),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;

CREATE VIEW campaign_summary AS
SELECT s.*,
       CAST(s.successes AS REAL) / nullif(s.trials, 0) AS success_rate,
       CAST(s.packages_picked AS REAL) / nullif(s.packages_total, 0) AS pick_success_rate
FROM (
  SELECT c.id AS campaign_id, c.created, c.mission_name, c.world, c.engine, c.controller,
         c.trial_count AS trials_planned,
         (SELECT count(*) FROM trials t WHERE t.campaign_id = c.id) AS trials,
         (SELECT count(*) FROM trials t
            WHERE t.campaign_id = c.id AND t.outcome = 'success') AS successes,
         (SELECT coalesce(sum(t.packages_total), 0) FROM trials t
            WHERE t.campaign_id = c.id) AS packages_total,
         (SELECT coalesce(sum(t.packages_placed), 0) FROM trials t
            WHERE t.campaign_id = c.id) AS packages_placed,
         (SELECT count(*) FROM picks p
            WHERE p.campaign_id = c.id AND p.pick_time IS NOT NULL) AS packages_picked
  FROM campaigns c) s;

CREATE VIEW pick_times AS
SELECT campaign_id, trial_index, pick_index, object_marker, destination_slot, attempts,
       pick_time, place_time, success
FROM picks
WHERE pick_time IS NOT NULL;

CREATE VIEW failure_modes AS
SELECT campaign_id, failure_mode, count(*) AS failures
FROM trials
WHERE outcome = 'failure'
GROUP BY campaign_id, failure_mode;

CREATE VIEW tracking_summary AS
SELECT campaign_id, count(*) AS trials,
       avg(mae_x) AS mae_x, avg(mae_y) AS mae_y, avg(mae_z) AS mae_z, avg(mae_yaw) AS mae_yaw,
       avg(mae_vx) AS mae_vx, avg(mae_vy) AS mae_vy, avg(mae_vz) AS mae_vz,
       avg(rms_position) AS rms_position
FROM tracking
GROUP BY campaign_id;

CREATE VIEW rejections AS
SELECT campaign_id, from_state, event, reason, count(*) AS count
FROM transitions
WHERE kind = 'rejected'
GROUP BY campaign_id, from_state, event, reason;
)sql";

// Version 2 (issues 17 and 21): a campaign records by content everything that decides its
// results, and trials keep time series. Only additions: a version-1 file is migrated in place by
// running this text, and its old campaigns keep content_recorded = 0 (replay refuses them).
constexpr const char* kMigrateV1ToV2Sql = R"sql(
ALTER TABLE campaigns ADD COLUMN max_time REAL;
ALTER TABLE campaigns ADD COLUMN controller_config TEXT NOT NULL DEFAULT '';
ALTER TABLE campaigns ADD COLUMN parameters TEXT NOT NULL DEFAULT '';
ALTER TABLE campaigns ADD COLUMN sample_rate REAL NOT NULL DEFAULT 0;
ALTER TABLE campaigns ADD COLUMN sortie_source TEXT NOT NULL DEFAULT '';
ALTER TABLE campaigns ADD COLUMN inputs_hash TEXT NOT NULL DEFAULT '';
ALTER TABLE campaigns ADD COLUMN content_recorded INTEGER NOT NULL DEFAULT 0;

CREATE TABLE campaign_files (
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  ordinal     INTEGER NOT NULL CHECK (ordinal >= 0),
  role        TEXT NOT NULL CHECK (role IN ('mission', 'import', 'world', 'octomap', 'faults',
                                            'events')),
  path        TEXT NOT NULL,
  sha256      TEXT NOT NULL,
  content     BLOB NOT NULL,
  PRIMARY KEY (campaign_id, ordinal)
) WITHOUT ROWID;

CREATE TABLE trial_samples (
  campaign_id  INTEGER NOT NULL,
  trial_index  INTEGER NOT NULL,
  channel      TEXT NOT NULL,
  ordinal      INTEGER NOT NULL,
  encoding     TEXT NOT NULL CHECK (encoding IN ('zlib-f32-columns', 'zlib-f64-columns')),
  fields       TEXT NOT NULL,
  sample_count INTEGER NOT NULL CHECK (sample_count >= 0),
  data         BLOB NOT NULL,
  PRIMARY KEY (campaign_id, trial_index, channel),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;

-- Issue 18: a trial flown on hardware (`sortie run --hardware robot.toml`) is marked by a row
-- here: the hardware file's path and text and the drivers it flew with.
CREATE TABLE hardware_trials (
  campaign_id   INTEGER NOT NULL,
  trial_index   INTEGER NOT NULL,
  hardware_path TEXT NOT NULL,
  hardware_text TEXT NOT NULL,
  drivers       TEXT NOT NULL,
  PRIMARY KEY (campaign_id, trial_index),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;

-- Issue 15: the mission parameters (`param`) a campaign ran with, `--set` overrides marked.
CREATE TABLE campaign_parameters (
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  position    INTEGER NOT NULL CHECK (position >= 0),
  name        TEXT NOT NULL,
  value       TEXT NOT NULL,
  overridden  INTEGER NOT NULL CHECK (overridden IN (0, 1)),
  PRIMARY KEY (campaign_id, position)
) WITHOUT ROWID;

-- Issue 16: the faults the simulator injected into each trial, beside the failure mode the
-- trial was diagnosed with (trials.failure_mode, from what was observed; the diagnosis never
-- reads this table), so that `sortie stats` can set injected against diagnosed. took_effect:
-- the plant or a sensor behaved differently because of the fault (a fault without effect is
-- never blamed).
CREATE TABLE injected_faults (
  campaign_id INTEGER NOT NULL,
  trial_index INTEGER NOT NULL,
  fault_index INTEGER NOT NULL CHECK (fault_index >= 0),
  fault       TEXT NOT NULL,
  start_time  REAL NOT NULL,
  detail      TEXT NOT NULL,
  took_effect INTEGER NOT NULL CHECK (took_effect IN (0, 1)),
  effect_time REAL CHECK ((effect_time IS NULL) = (took_effect = 0)),
  effect      TEXT,
  PRIMARY KEY (campaign_id, trial_index, fault_index),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;

-- Issue 16: the tracking errors while picking (Table 6.3's phase: each pick attempt from the
-- servo to the package until held or given up), beside the whole flight's in `tracking`.
-- Same columns; a trial that never picked has no row.
CREATE TABLE picking_tracking (
  campaign_id  INTEGER NOT NULL,
  trial_index  INTEGER NOT NULL,
  mae_x        REAL NOT NULL,
  mae_y        REAL NOT NULL,
  mae_z        REAL NOT NULL,
  mae_yaw      REAL NOT NULL,
  mae_vx       REAL NOT NULL,
  mae_vy       REAL NOT NULL,
  mae_vz       REAL NOT NULL,
  rms_position REAL NOT NULL,
  samples      INTEGER NOT NULL,
  PRIMARY KEY (campaign_id, trial_index),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;
)sql";

// Version 3 (issue 16): how each trial's trajectory trackers flew (TrackerUsage,
// app/robot/robot_metrics.h): control periods per tracker and how the MPC's solves ended, so that
// `sortie stats` reports the converged fraction. A trial of an older file has no row. No wall
// times: they would break a campaign's determinism.
constexpr const char* kMigrateV2ToV3Sql = R"sql(
CREATE TABLE tracker_usage (
  campaign_id               INTEGER NOT NULL,
  trial_index               INTEGER NOT NULL,
  acceleration_periods      INTEGER NOT NULL CHECK (acceleration_periods >= 0),
  mpc_periods               INTEGER NOT NULL CHECK (mpc_periods >= 0),
  mpc_solves                INTEGER NOT NULL CHECK (mpc_solves >= 0),
  mpc_converged_solves      INTEGER NOT NULL CHECK (mpc_converged_solves BETWEEN 0 AND mpc_solves),
  mpc_failed_solves         INTEGER NOT NULL CHECK (mpc_failed_solves BETWEEN 0 AND mpc_solves),
  excluded_tracking_periods INTEGER NOT NULL CHECK (excluded_tracking_periods >= 0),
  PRIMARY KEY (campaign_id, trial_index),
  FOREIGN KEY (campaign_id, trial_index) REFERENCES trials ON DELETE CASCADE
) WITHOUT ROWID;
)sql";

// The migrations: kMigrations[v - 1] takes version v to v + 1.
constexpr const char* kMigrations[] = {kMigrateV1ToV2Sql, kMigrateV2ToV3Sql};
static_assert(std::size(kMigrations) == kTrialDatabaseSchemaVersion - 1);

// ---------------------------------------------------------------------------------------------
// Errors.

Kind KindOf(int result_code) {
  switch (result_code & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Kind::kBusy;
    case SQLITE_READONLY:
      return Kind::kReadOnly;
    case SQLITE_NOTADB:
      return Kind::kNotSortieDatabase;
    case SQLITE_CANTOPEN:
      return Kind::kCannotOpen;
    default:
      return Kind::kSqlite;
  }
}

std::string Explain(Kind kind) {
  switch (kind) {
    case Kind::kBusy:
      return "the database is locked by another sortie or sqlite3 process (retry when it has "
             "finished)";
    case Kind::kReadOnly:
      return "the database is read-only (check the permissions of the file and its directory)";
    case Kind::kNotSortieDatabase:
      return "not a sortie trial database (not an sqlite file)";
    default:
      return "";
  }
}

// `doing` says what failed; sqlite's message is appended from `db` (or, when `db` is null, the
// caller has put it into `doing`).
[[noreturn]] void ThrowSqlite(sqlite3* db, int result_code, const std::string& path,
                              std::string_view doing) {
  const Kind kind = KindOf(result_code);
  std::string message = path + ": ";
  const std::string explanation = Explain(kind);
  if (!explanation.empty()) {
    message += explanation;
  } else {
    message += std::string(doing);
    if (db != nullptr) message += std::string(": ") + sqlite3_errmsg(db);
  }
  throw TrialDatabaseError(kind, message);
}

// ---------------------------------------------------------------------------------------------
// A prepared statement. Text bound with Bind(std::string_view) is not copied (SQLITE_STATIC): it
// must stay alive until the statement has been stepped.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, std::string_view sql) : db_(db), path_(&path) {
    const int rc = sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &statement_, nullptr);
    if (rc != SQLITE_OK) ThrowSqlite(db, rc, path, "preparing a query");
  }
  ~Statement() { sqlite3_finalize(statement_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int index, std::int64_t value) {
    Check(sqlite3_bind_int64(statement_, index, value));
    return *this;
  }
  Statement& Bind(int index, double value) {
    Check(sqlite3_bind_double(statement_, index, value));
    return *this;
  }
  Statement& Bind(int index, std::string_view text) {
    Check(sqlite3_bind_text(statement_, index, text.data(), static_cast<int>(text.size()),
                            SQLITE_STATIC));
    return *this;
  }
  Statement& BindNull(int index) {
    Check(sqlite3_bind_null(statement_, index));
    return *this;
  }
  // NULL for "" (the trace's "not applicable").
  Statement& BindTextOrNull(int index, std::string_view text) {
    return text.empty() ? BindNull(index) : Bind(index, text);
  }
  Statement& BindBlob(int index, std::string_view bytes) {
    Check(sqlite3_bind_blob64(statement_, index, bytes.data(), bytes.size(), SQLITE_STATIC));
    return *this;
  }
  Statement& BindOptional(int index, const std::optional<double>& value) {
    return value ? Bind(index, *value) : BindNull(index);
  }

  // True while there is a row; false when done. Throws on error (the statement is reset).
  bool Step() {
    const int rc = sqlite3_step(statement_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    last_error_ = sqlite3_extended_errcode(db_);
    const std::string message = sqlite3_errmsg(db_);
    sqlite3_reset(statement_);
    ThrowSqlite(nullptr, last_error_, *path_, "writing or reading the database: " + message);
  }
  // The extended result code of the last failed Step().
  int last_error() const { return last_error_; }
  // Runs a statement that returns no rows, then resets it for the next use.
  void Run() {
    Step();
    Reset();
  }
  void Reset() {
    sqlite3_reset(statement_);
    sqlite3_clear_bindings(statement_);
  }

  bool IsNull(int column) const { return sqlite3_column_type(statement_, column) == SQLITE_NULL; }
  std::int64_t Int(int column) const { return sqlite3_column_int64(statement_, column); }
  double Real(int column) const { return sqlite3_column_double(statement_, column); }
  std::string Text(int column) const {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement_, column));
    if (text == nullptr) return "";
    return std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(statement_, column)));
  }
  std::string Blob(int column) const {
    const auto* bytes = static_cast<const char*>(sqlite3_column_blob(statement_, column));
    if (bytes == nullptr) return "";
    return std::string(bytes, static_cast<std::size_t>(sqlite3_column_bytes(statement_, column)));
  }
  std::optional<double> OptionalReal(int column) const {
    if (IsNull(column)) return std::nullopt;
    return Real(column);
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) ThrowSqlite(db_, rc, *path_, "binding a query parameter");
  }

  sqlite3* db_;
  const std::string* path_;
  sqlite3_stmt* statement_ = nullptr;
  int last_error_ = SQLITE_OK;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
struct TrialDatabase::Impl {
  std::filesystem::path path;
  std::string path_text;
  Options options;
  sqlite3* db = nullptr;
  int file_version = 0;  // the file's schema version (after Open: this build's, unless read-only)
  // Write statements, prepared once (kReadWrite only).
  std::unique_ptr<Statement> begin, commit;
  std::unique_ptr<Statement> insert_trial, insert_transition, insert_pick, insert_tracking,
      insert_samples;
  std::unique_ptr<Statement> insert_injected_fault;    // issue 16; prepared on first use
  std::unique_ptr<Statement> insert_picking_tracking;  // issue 16; prepared on first use
  std::unique_ptr<Statement> insert_tracker_usage;     // schema 3; prepared on first use
  bool empty_sqlite = false;  // Identify() found an sqlite file without any schema

  ~Impl() {
    begin.reset();
    commit.reset();
    insert_trial.reset();
    insert_transition.reset();
    insert_pick.reset();
    insert_tracking.reset();
    insert_samples.reset();
    insert_injected_fault.reset();
    insert_picking_tracking.reset();
    insert_tracker_usage.reset();
    if (db != nullptr) sqlite3_close_v2(db);
  }

  void Exec(const char* sql, std::string_view doing) {
    char* message = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
    sqlite3_free(message);
    if (rc != SQLITE_OK) ThrowSqlite(db, sqlite3_extended_errcode(db), path_text, doing);
  }

  std::int64_t QueryInt(const char* sql) {
    Statement statement(db, path_text, sql);
    return statement.Step() ? statement.Int(0) : 0;
  }
  std::string QueryText(const char* sql) {
    Statement statement(db, path_text, sql);
    return statement.Step() ? statement.Text(0) : "";
  }

  void OpenConnection(const std::string& name, int flags) {
    const int rc = sqlite3_open_v2(name.c_str(), &db, flags, nullptr);
    if (rc != SQLITE_OK) {
      const std::string message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
      sqlite3_close_v2(db);
      db = nullptr;
      throw TrialDatabaseError(Kind::kCannotOpen, path_text + ": cannot open: " + message);
    }
    sqlite3_extended_result_codes(db, 1);
    sqlite3_busy_timeout(db, options.busy_timeout_ms);
  }

  // Issue 17, what `--db` may name: never an sqlite URI or ":memory:" (the results would land
  // elsewhere or vanish while sortie reports them logged), never an existing path that is not a
  // regular file (a device, FIFO or directory: sqlite would create its journal beside /dev/null).
  void RefuseSpecialPath() const {
    std::string lower = path_text.substr(0, 5);
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (path_text.empty() || path_text == ":memory:" || lower == "file:") {
      throw TrialDatabaseError(
          Kind::kCannotOpen,
          "'" + path_text + "': not a file path (sqlite URIs and :memory: are refused; for a " +
              "file so named write ./" + path_text + ")");
    }
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!error && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
      throw TrialDatabaseError(
          Kind::kCannotOpen,
          path_text + ": not a regular file (a device, FIFO, socket or directory); a trial " +
              "database is one regular file");
    }
  }

  // Issue 17: before an existing, non-empty file is opened for writing it is identified through
  // a read-only connection, so that a file that is not a sortie database (another program's
  // sqlite file, a hot journal included) is refused before sqlite could change it.
  void IdentifyBeforeWriting() const {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error) ||
        std::filesystem::file_size(path, error) == 0 || error) {
      return;
    }
    Impl probe;
    probe.path = path;
    probe.path_text = path_text;
    probe.options = options;
    probe.options.mode = Mode::kReadOnly;
    try {
      probe.Open();
    } catch (const TrialDatabaseError&) {
      if (!probe.empty_sqlite) throw;  // an empty sqlite file receives the schema
    }
  }

  void Open() {
    RefuseSpecialPath();
    if (options.mode == Mode::kReadWrite) IdentifyBeforeWriting();
    if (options.mode == Mode::kReadOnly) {
      std::error_code error;
      if (!std::filesystem::is_regular_file(path, error)) {
        throw TrialDatabaseError(Kind::kCannotOpen,
                                 path_text + ": no such trial database (run `sortie run` first)");
      }
      OpenConnection(PercentEncodedFileUri(path) + "?mode=ro",
                     SQLITE_OPEN_READONLY | SQLITE_OPEN_URI);
      try {
        Identify();
      } catch (const TrialDatabaseError& e) {
        if (e.kind() != Kind::kCannotOpen && e.kind() != Kind::kReadOnly) throw;
        // A WAL database in a directory this account cannot write: sqlite cannot create the
        // shared-memory file beside it (SQLITE_CANTOPEN or SQLITE_READONLY_CANTINIT). Nobody writes
        // it through this account, so read the file as immutable.
        sqlite3_close_v2(db);
        db = nullptr;
        OpenConnection(PercentEncodedFileUri(path) + "?mode=ro&immutable=1",
                       SQLITE_OPEN_READONLY | SQLITE_OPEN_URI);
        Identify();
      }
      Exec("PRAGMA query_only = ON", "opening read-only");
      return;
    }
    OpenConnection(path_text, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    if (sqlite3_db_readonly(db, "main") == 1) {
      throw TrialDatabaseError(Kind::kReadOnly, path_text + ": " + Explain(Kind::kReadOnly));
    }
    if (Identify()) {
      Exec("PRAGMA journal_mode = WAL", "switching to WAL");
      CreateSchema();
    } else {
      const std::string journal = QueryText("PRAGMA journal_mode = WAL");
      if (journal != "wal") {
        throw TrialDatabaseError(
            Kind::kSqlite, path_text + ": could not switch to WAL (journal mode " + journal + ")");
      }
    }
    Exec(options.durable_commits ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL",
         "configuring");
    Exec("PRAGMA foreign_keys = ON", "configuring");
    if (file_version < kTrialDatabaseSchemaVersion) Migrate();
    PrepareWrites();
  }

  // Checks that the file is a sortie database this build can use. Returns true if it is empty
  // (a new file) and needs its schema; throws for anything else that is not ours. Reads only.
  bool Identify() {
    const std::int64_t application_id = QueryInt("PRAGMA application_id");
    const std::int64_t version = QueryInt("PRAGMA user_version");
    const std::int64_t objects = QueryInt("SELECT count(*) FROM sqlite_schema");
    if (application_id == 0 && version == 0 && objects == 0) {
      empty_sqlite = true;
      if (options.mode == Mode::kReadOnly) {
        throw TrialDatabaseError(Kind::kNotSortieDatabase,
                                 path_text + ": an empty sqlite file, not a sortie trial database");
      }
      return true;
    }
    if (application_id != kTrialDatabaseApplicationId) {
      std::ostringstream message;
      message << path_text << ": not a sortie trial database (an sqlite file with " << objects
              << " schema objects and application id " << application_id << ", expected "
              << kTrialDatabaseApplicationId << ")";
      throw TrialDatabaseError(Kind::kNotSortieDatabase, message.str());
    }
    if (version > kTrialDatabaseSchemaVersion) {
      std::ostringstream message;
      message << path_text << ": written by a newer sortie (schema version " << version
              << "); this sortie " << SORTIE_VERSION << " reads versions up to "
              << kTrialDatabaseSchemaVersion << ": upgrade sortie";
      throw TrialDatabaseError(Kind::kNewerSchema, message.str());
    }
    if (version < 1 || QueryInt("SELECT count(*) FROM sqlite_schema WHERE name = 'meta'") == 0 ||
        QueryText("SELECT value FROM meta WHERE key = 'application'") != "sortie") {
      throw TrialDatabaseError(Kind::kNotSortieDatabase,
                               path_text + ": damaged sortie trial database (schema version " +
                                   std::to_string(version) + ", meta table missing or wrong)");
    }
    // Older versions are read as they are (ReadCampaign and the samples' readers know what each
    // version lacks); Open() migrates them when the file is opened for writing.
    file_version = static_cast<int>(version);
    return false;
  }

  // Runs the migrations from the file's version to this build's, in one write transaction (a
  // crash leaves the old version intact). Another process may have migrated it meanwhile.
  void Migrate() {
    Exec("BEGIN IMMEDIATE", "migrating the schema");
    try {
      const std::int64_t version = QueryInt("PRAGMA user_version");
      for (std::int64_t v = version; v < kTrialDatabaseSchemaVersion; ++v) {
        Exec(kMigrations[v - 1], "migrating the schema");
      }
      if (version < kTrialDatabaseSchemaVersion) StampVersion();
      Exec("COMMIT", "migrating the schema");
      file_version = kTrialDatabaseSchemaVersion;
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  // meta.schema_version and PRAGMA user_version := this build's version (inside a transaction).
  void StampVersion() {
    const std::string version = std::to_string(kTrialDatabaseSchemaVersion);
    Statement meta(db, path_text,
                   "INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', ?)");
    meta.Bind(1, std::string_view(version)).Run();
    Exec(("PRAGMA user_version = " + version).c_str(), "stamping the schema version");
  }

  bool HasTable(const char* name) const {
    Statement statement(db, path_text,
                        "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = ?");
    statement.Bind(1, std::string_view(name));
    return statement.Step() && statement.Int(0) > 0;
  }

  void CreateSchema() {
    Exec("BEGIN IMMEDIATE", "creating the schema");
    try {
      // Another process may have created it between our check and our lock.
      if (QueryInt("SELECT count(*) FROM sqlite_schema") != 0) {
        Exec("ROLLBACK", "creating the schema");
        Identify();
        return;
      }
      Exec(kSchemaV1Sql, "creating the schema");
      for (const char* migration : kMigrations) Exec(migration, "creating the schema");
      Statement meta(db, path_text, "INSERT INTO meta (key, value) VALUES (?, ?)");
      const std::string created_by = std::string("sortie ") + SORTIE_VERSION;
      meta.Bind(1, std::string_view("application")).Bind(2, std::string_view("sortie")).Run();
      meta.Bind(1, std::string_view("created_by")).Bind(2, std::string_view(created_by)).Run();
      StampVersion();
      const std::string pragma =
          "PRAGMA application_id = " + std::to_string(kTrialDatabaseApplicationId);
      Exec(pragma.c_str(), "creating the schema");
      Exec("COMMIT", "creating the schema");
      file_version = kTrialDatabaseSchemaVersion;
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }

  void PrepareWrites() {
    begin = std::make_unique<Statement>(db, path_text, "BEGIN IMMEDIATE");
    commit = std::make_unique<Statement>(db, path_text, "COMMIT");
    insert_trial = std::make_unique<Statement>(
        db, path_text,
        "INSERT INTO trials (campaign_id, trial_index, seed, outcome, failure_mode, "
        "failure_detail, packages_placed, packages_total, sim_time, wall_time) VALUES (?1, ?2, ?3, "
        "?4, ?5, ?6, ?7, ?8, ?9, ?10)");
    insert_transition = std::make_unique<Statement>(
        db, path_text,
        "INSERT INTO transitions (campaign_id, trial_index, sequence, sim_time, kind, from_state, "
        "event, to_state, fired, row_index, reason, guards, arguments, detail) VALUES (?1, ?2, ?3, "
        "?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
    insert_pick = std::make_unique<Statement>(
        db, path_text,
        "INSERT INTO picks (campaign_id, trial_index, pick_index, object_marker, destination_slot, "
        "attempts, pick_time, place_time, success) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    insert_tracking = std::make_unique<Statement>(
        db, path_text,
        "INSERT INTO tracking (campaign_id, trial_index, mae_x, mae_y, mae_z, mae_yaw, mae_vx, "
        "mae_vy, mae_vz, rms_position, samples) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, "
        "?11)");
    insert_samples = std::make_unique<Statement>(
        db, path_text,
        "INSERT INTO trial_samples (campaign_id, trial_index, channel, ordinal, encoding, fields, "
        "sample_count, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  }

  // `sql` prepared into `insert` on first use (a statement on a table that an older file may
  // not have, or that only some campaigns write to).
  Statement& PreparedOnFirstUse(std::unique_ptr<Statement>& insert, const char* sql) {
    if (!insert) insert = std::make_unique<Statement>(db, path_text, sql);
    return *insert;
  }

  // The insert `sql` into `table`, a table added to the schema after files of its version were
  // written: prepared into `insert` on first use, so that a file without the table still opens;
  // nullptr while the file has not got it.
  Statement* LateInsert(std::unique_ptr<Statement>& insert, const char* table, const char* sql) {
    if (!insert && !HasTable(table)) return nullptr;
    return &PreparedOnFirstUse(insert, sql);
  }

  // Issue 16: the injected_faults table (a file created before it has not got it: writing a fault
  // campaign there is refused).
  bool HasInjectedFaults() const { return HasTable("injected_faults"); }
  Statement& InsertInjectedFault() {
    Statement* insert = LateInsert(
        insert_injected_fault, "injected_faults",
        "INSERT INTO injected_faults (campaign_id, trial_index, fault_index, fault, start_time, "
        "detail, took_effect, effect_time, effect) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    if (insert == nullptr) {
      throw TrialDatabaseError(Kind::kSqlite,
                               path_text +
                                   ": has no injected_faults table (created by an older "
                                   "sortie): log fault campaigns in a new database");
    }
    return *insert;
  }

  // Issue 16: the picking_tracking table (a version-2 file made before it has not got it: its
  // trials' picking-phase errors are not kept, and read back as none).
  bool HasPickingTracking() const { return HasTable("picking_tracking"); }
  Statement* InsertPickingTracking() {
    return LateInsert(
        insert_picking_tracking, "picking_tracking",
        "INSERT INTO picking_tracking (campaign_id, trial_index, mae_x, mae_y, mae_z, mae_yaw, "
        "mae_vx, mae_vy, mae_vz, rms_position, samples) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
        "?8, ?9, ?10, ?11)");
  }

  // Schema 3 (issue 16): the tracker_usage table, in every file of version 3 or later (a
  // read-only older file has none: its trials read back with zero counts).
  bool HasTrackerUsage() const { return file_version >= 3; }
  Statement& InsertTrackerUsage() {
    return PreparedOnFirstUse(
        insert_tracker_usage,
        "INSERT INTO tracker_usage (campaign_id, trial_index, acceleration_periods, mpc_periods, "
        "mpc_solves, mpc_converged_solves, mpc_failed_solves, excluded_tracking_periods) VALUES "
        "(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  }

  // Throws kNoSuchCampaign (listing the campaigns there are) unless the campaign exists.
  void RequireCampaign(std::int64_t campaign_id) {
    Statement statement(db, path_text, "SELECT 1 FROM campaigns WHERE id = ?");
    statement.Bind(1, campaign_id);
    if (!statement.Step()) {
      std::string message = path_text + ": no campaign " + std::to_string(campaign_id);
      Statement ids(db, path_text, "SELECT group_concat(id, ', ') FROM campaigns");
      const std::string known = ids.Step() ? ids.Text(0) : "";
      message += known.empty() ? " (the database has no campaigns)" : " (campaigns: " + known + ")";
      throw TrialDatabaseError(Kind::kNoSuchCampaign, message);
    }
  }

  void RequireWritable() const {
    if (options.mode == Mode::kReadOnly) {
      throw TrialDatabaseError(Kind::kReadOnly, path_text + ": opened read-only");
    }
  }
};

TrialDatabase::TrialDatabase(const std::filesystem::path& path, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->path_text = path.string();
  impl_->options = options;
  impl_->Open();
}

TrialDatabase::~TrialDatabase() = default;
TrialDatabase::TrialDatabase(TrialDatabase&&) noexcept = default;
TrialDatabase& TrialDatabase::operator=(TrialDatabase&&) noexcept = default;

const std::filesystem::path& TrialDatabase::path() const { return impl_->path; }

namespace {

// Schema 3: the tracker_usage columns in TrackerUsage's order, for one campaign (?1).
constexpr const char* kSelectTrackerUsage =
    "SELECT acceleration_periods, mpc_periods, mpc_solves, mpc_converged_solves, "
    "mpc_failed_solves, excluded_tracking_periods FROM "
    "tracker_usage WHERE campaign_id = ?1";

// The tracking and picking_tracking columns in TrackingMetrics' order.
constexpr const char* kTrackingColumns =
    "mae_x, mae_y, mae_z, mae_yaw, mae_vx, mae_vy, mae_vz, rms_position, samples";

TrackingMetrics ReadTrackingRow(const Statement& s) {
  return TrackingMetrics{s.Real(0), s.Real(1), s.Real(2), s.Real(3), s.Real(4),
                         s.Real(5), s.Real(6), s.Real(7), s.Int(8)};
}

// The picks columns in PickRecord's order.
constexpr const char* kPickColumns =
    "object_marker, destination_slot, attempts, pick_time, place_time, success";

PickRecord ReadPickRow(const Statement& s) {
  return PickRecord{static_cast<int>(s.Int(0)), s.Text(1),         static_cast<int>(s.Int(2)),
                    s.OptionalReal(3),          s.OptionalReal(4), s.Int(5) != 0};
}

// One row of a per-trial table: binds ?1 the campaign, ?2 the trial and ?3... the values in
// order, then runs the insert.
template <typename... Values>
void InsertTrialRow(Statement& insert, std::int64_t campaign_id, int trial_index,
                    const Values&... values) {
  insert.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
  int index = 3;
  (insert.Bind(index++, values), ...);
  insert.Run();
}

TrackerUsage ReadTrackerUsageRow(const Statement& s) {
  TrackerUsage u;
  u.acceleration_periods = s.Int(0);
  u.mpc_periods = s.Int(1);
  u.mpc_solves = s.Int(2);
  u.mpc_converged_solves = s.Int(3);
  u.mpc_failed_solves = s.Int(4);
  u.excluded_tracking_periods = s.Int(5);
  return u;
}

CampaignRecord ReadCampaignRow(const Statement& s, int version) {
  CampaignRecord c;
  c.id = s.Int(0);
  c.created = s.Text(1);
  c.mission_name = s.Text(2);
  c.mission_path = s.Text(3);
  c.mission_hash = s.Text(4);
  c.world = s.Text(5);
  c.fault_scenario_path = s.Text(6);
  c.fault_scenario_text = s.Text(7);
  c.fault_scenario_hash = s.Text(8);
  c.seed_first = static_cast<std::uint64_t>(s.Int(9));
  c.seed_last = static_cast<std::uint64_t>(s.Int(10));
  c.trial_count = static_cast<int>(s.Int(11));
  c.engine = s.Text(12);
  c.controller = s.Text(13);
  c.sortie_version = s.Text(14);
  c.notes = s.Text(15);
  if (version >= 2) {
    c.max_time = s.IsNull(16) ? 0.0 : s.Real(16);
    c.controller_config = s.Text(17);
    c.parameters = s.Text(18);
    c.sample_rate = s.Real(19);
    c.sortie_source = s.Text(20);
    c.inputs_hash = s.Text(21);
    c.content_recorded = s.Int(22) != 0;
  }
  return c;
}

// The columns of version 1, then those version 2 added (a read-only version-1 file has only the
// first ones).
std::string SelectCampaign(int version) {
  std::string sql =
      "SELECT id, created, mission_name, mission_path, mission_hash, world, fault_scenario_path, "
      "fault_scenario, fault_scenario_hash, seed_first, seed_last, trial_count, engine, "
      "controller, sortie_version, notes";
  if (version >= 2) {
    sql +=
        ", max_time, controller_config, parameters, sample_rate, sortie_source, inputs_hash, "
        "content_recorded";
  }
  return sql + " FROM campaigns";
}

// One hash over a campaign's inputs: each file's role, path and SHA-256, in order, so that two
// campaigns (or a merge's shards) compare by one column.
std::string InputsHash(const std::vector<CampaignFile>& files) {
  std::string text;
  for (const CampaignFile& file : files) {
    text += file.role;
    text += '\0';
    text += file.path;
    text += '\0';
    text += Sha256Hex(file.content);
    text += '\n';
  }
  return Sha256Hex(text);
}

}  // namespace

std::int64_t TrialDatabase::CreateCampaign(const CampaignSpec& spec) {
  Impl& impl = *impl_;
  impl.RequireWritable();
  const std::string mission_hash = Sha256Hex(spec.mission_text);
  const std::string fault_hash =
      spec.fault_scenario_text.empty() ? "" : Sha256Hex(spec.fault_scenario_text);
  const std::string version = spec.sortie_version.empty() ? SORTIE_VERSION : spec.sortie_version;
  const std::string source =
      spec.sortie_source.empty() ? std::string(SortieSourceHash()) : spec.sortie_source;
  const std::string inputs_hash = spec.files.empty() ? "" : InputsHash(spec.files);
  const std::uint64_t seed_last = TrialSeed(spec.seed, std::max(spec.trial_count - 1, 0));
  impl.Exec("BEGIN IMMEDIATE", "creating a campaign");
  try {
    Statement insert(
        impl.db, impl.path_text,
        "INSERT INTO campaigns (mission_name, mission_path, mission_hash, world, "
        "fault_scenario_path, fault_scenario, fault_scenario_hash, seed_first, seed_last, "
        "trial_count, engine, controller, sortie_version, notes, max_time, controller_config, "
        "parameters, sample_rate, sortie_source, inputs_hash, content_recorded) VALUES (?1, ?2, "
        "?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21)");
    insert.Bind(1, std::string_view(spec.mission_name))
        .Bind(2, std::string_view(spec.mission_path))
        .Bind(3, std::string_view(mission_hash))
        .Bind(4, std::string_view(spec.world))
        .Bind(5, std::string_view(spec.fault_scenario_path))
        .Bind(6, std::string_view(spec.fault_scenario_text))
        .Bind(7, std::string_view(fault_hash))
        .Bind(8, static_cast<std::int64_t>(spec.seed))
        .Bind(9, static_cast<std::int64_t>(seed_last))
        .Bind(10, static_cast<std::int64_t>(spec.trial_count))
        .Bind(11, std::string_view(spec.engine))
        .Bind(12, std::string_view(spec.controller))
        .Bind(13, std::string_view(version))
        .Bind(14, std::string_view(spec.notes))
        .Bind(15, spec.max_time)
        .Bind(16, std::string_view(spec.controller_config))
        .Bind(17, std::string_view(spec.parameters))
        .Bind(18, spec.sample_rate)
        .Bind(19, std::string_view(source))
        .Bind(20, std::string_view(inputs_hash))
        .Bind(21, std::int64_t{spec.files.empty() ? 0 : 1});
    insert.Run();
    const std::int64_t id = sqlite3_last_insert_rowid(impl.db);
    Statement file(impl.db, impl.path_text,
                   "INSERT INTO campaign_files (campaign_id, ordinal, role, path, sha256, content) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
    for (std::size_t i = 0; i < spec.files.size(); ++i) {
      const CampaignFile& f = spec.files[i];
      const std::string sha = Sha256Hex(f.content);
      file.Bind(1, id)
          .Bind(2, static_cast<std::int64_t>(i))
          .Bind(3, std::string_view(f.role))
          .Bind(4, std::string_view(f.path))
          .Bind(5, std::string_view(sha))
          .BindBlob(6, f.content);
      file.Run();
    }
    // Issue 15: the mission's `param` values, in declaration order.
    Statement parameter(impl.db, impl.path_text,
                        "INSERT INTO campaign_parameters (campaign_id, position, name, value, "
                        "overridden) VALUES (?1, ?2, ?3, ?4, ?5)");
    for (std::size_t i = 0; i < spec.mission_parameters.size(); ++i) {
      const CampaignParameter& p = spec.mission_parameters[i];
      parameter.Bind(1, id)
          .Bind(2, static_cast<std::int64_t>(i))
          .Bind(3, std::string_view(p.name))
          .Bind(4, std::string_view(p.value))
          .Bind(5, std::int64_t{p.overridden ? 1 : 0});
      parameter.Run();
    }
    impl.Exec("COMMIT", "creating a campaign");
    return id;
  } catch (...) {
    sqlite3_exec(impl.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<CampaignParameter> TrialDatabase::CampaignParameters(std::int64_t campaign_id) const {
  ReadCampaign(campaign_id);  // throws kNoSuchCampaign
  Statement exists(impl_->db, impl_->path_text,
                   "SELECT count(*) FROM sqlite_master WHERE name = 'campaign_parameters'");
  if (!exists.Step() || exists.Int(0) == 0) return {};  // a file from before issue 15
  Statement select(impl_->db, impl_->path_text,
                   "SELECT name, value, overridden FROM campaign_parameters WHERE campaign_id = ?1 "
                   "ORDER BY position");
  select.Bind(1, campaign_id);
  std::vector<CampaignParameter> parameters;
  while (select.Step()) {
    parameters.push_back({select.Text(0), select.Text(1), select.Int(2) != 0});
  }
  return parameters;
}

CampaignRecord TrialDatabase::ReadCampaign(std::int64_t campaign_id) const {
  Statement select(impl_->db, impl_->path_text,
                   SelectCampaign(impl_->file_version) + " WHERE id = ?");
  select.Bind(1, campaign_id);
  if (!select.Step()) impl_->RequireCampaign(campaign_id);
  return ReadCampaignRow(select, impl_->file_version);
}

std::vector<CampaignRecord> TrialDatabase::Campaigns() const {
  Statement select(impl_->db, impl_->path_text,
                   SelectCampaign(impl_->file_version) + " ORDER BY id");
  std::vector<CampaignRecord> campaigns;
  while (select.Step()) campaigns.push_back(ReadCampaignRow(select, impl_->file_version));
  return campaigns;
}

std::vector<CampaignFile> TrialDatabase::CampaignFiles(std::int64_t campaign_id) const {
  impl_->RequireCampaign(campaign_id);
  std::vector<CampaignFile> files;
  if (impl_->file_version < 2) return files;
  Statement select(impl_->db, impl_->path_text,
                   "SELECT role, path, content, sha256 FROM campaign_files WHERE campaign_id = ? "
                   "ORDER BY ordinal");
  select.Bind(1, campaign_id);
  while (select.Step()) {
    files.push_back(CampaignFile{select.Text(0), select.Text(1), select.Blob(2), select.Text(3)});
  }
  return files;
}

TrialSamples TrialDatabase::ReadSamples(std::int64_t campaign_id, int trial_index) const {
  TrialSamples samples;
  if (impl_->file_version < 2) return samples;
  Statement select(impl_->db, impl_->path_text,
                   "SELECT s.channel, s.encoding, s.fields, s.sample_count, s.data, c.sample_rate "
                   "FROM trial_samples s JOIN campaigns c ON c.id = s.campaign_id WHERE "
                   "s.campaign_id = ?1 AND s.trial_index = ?2 ORDER BY s.ordinal");
  select.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
  while (select.Step()) {
    SampleChannel channel;
    channel.name = select.Text(0);
    channel.type = select.Text(1) == "zlib-f64-columns" ? SampleChannel::Type::kFloat64
                                                        : SampleChannel::Type::kFloat32;
    const std::string fields = select.Text(2);
    for (std::size_t start = 0; start <= fields.size();) {
      const std::size_t comma = std::min(fields.find(',', start), fields.size());
      if (comma > start) channel.fields.push_back(fields.substr(start, comma - start));
      start = comma + 1;
    }
    channel.count = select.Int(3);
    const std::string where = impl_->path_text + ": campaign " + std::to_string(campaign_id) +
                              " trial " + std::to_string(trial_index) + " channel " + channel.name +
                              ": ";
    if (channel.count < 0 || channel.count > (std::int64_t{1} << 28)) {
      throw TrialDatabaseError(Kind::kSqlite, where + "implausible sample count");
    }
    try {
      channel.data = DecompressSampleData(
          select.Blob(4),
          channel.fields.size() * static_cast<std::size_t>(channel.count) * channel.value_bytes());
    } catch (const std::runtime_error& error) {
      throw TrialDatabaseError(Kind::kSqlite, where + error.what());
    }
    samples.rate_hz = select.Real(5);
    samples.channels.push_back(std::move(channel));
  }
  return samples;
}

std::string_view TrialDatabaseSchemaV1Sql() { return kSchemaV1Sql; }

int TrialDatabase::schema_version() const { return impl_->file_version; }

std::vector<std::string> TrialDatabase::MissingFeatures() const {
  std::vector<std::string> missing;
  const int version = impl_->file_version;
  if (version < 2) {
    missing.push_back(
        "campaign inputs by content (sortie replay; --resume's full comparison): schema 2");
    missing.push_back("trial samples (sortie replay, export, plot): schema 2");
    missing.push_back("hardware trial marks (sortie run --hardware): schema 2");
    missing.push_back("the mission parameters a campaign ran with (--set): schema 2");
    missing.push_back(
        "the injected faults beside the diagnosis (stats' confusion matrix): schema 2");
  }
  if (version < 3) {
    missing.push_back(
        "the trackers' periods and the MPC's solve counts (stats' MPC solves): "
        "schema 3");
  }
  return missing;
}

std::optional<std::int64_t> TrialDatabase::LatestCampaign() const {
  Statement select(impl_->db, impl_->path_text, "SELECT max(id) FROM campaigns");
  if (!select.Step() || select.IsNull(0)) return std::nullopt;
  return select.Int(0);
}

void TrialDatabase::WriteTrial(std::int64_t campaign_id, int trial_index, std::uint64_t seed,
                               const TrialResult& result) {
  Impl& impl = *impl_;
  impl.RequireWritable();
  impl.begin->Run();
  try {
    const bool success = result.outcome == TrialOutcome::kSuccess;
    // A failure must name its mode: "" would make it invisible in Table 6.4.
    const std::string_view failure_mode = success ? std::string_view()
                                          : result.failure_mode.empty()
                                              ? std::string_view("unknown")
                                              : std::string_view(result.failure_mode);
    Statement& trial = *impl.insert_trial;
    trial.Bind(1, campaign_id)
        .Bind(2, static_cast<std::int64_t>(trial_index))
        .Bind(3, static_cast<std::int64_t>(seed))
        .Bind(4, std::string_view(success ? "success" : "failure"))
        .BindTextOrNull(5, failure_mode)
        .BindTextOrNull(6, result.failure_detail)
        .Bind(7, static_cast<std::int64_t>(result.packages_placed))
        .Bind(8, static_cast<std::int64_t>(result.packages_total))
        .Bind(9, result.sim_time)
        .Bind(10, result.wall_time);
    try {
      trial.Run();
    } catch (const TrialDatabaseError&) {
      const int code = trial.last_error();
      trial.Reset();
      if (code == SQLITE_CONSTRAINT_PRIMARYKEY) {
        throw TrialDatabaseError(Kind::kDuplicateTrial,
                                 impl.path_text + ": campaign " + std::to_string(campaign_id) +
                                     " already has trial " + std::to_string(trial_index));
      }
      if (code == SQLITE_CONSTRAINT_FOREIGNKEY) impl.RequireCampaign(campaign_id);
      throw;
    }

    Statement& transition = *impl.insert_transition;
    std::string guards, arguments;
    for (const dsl::TraceRecord& record : result.trace) {
      guards = record.guards.empty() ? "" : GuardsToJson(record.guards);
      arguments = record.event_arguments.empty() ? "" : ArgumentsToJson(record.event_arguments);
      transition.Bind(1, campaign_id)
          .Bind(2, static_cast<std::int64_t>(trial_index))
          .Bind(3, static_cast<std::int64_t>(record.sequence))
          .Bind(4, record.time)
          .Bind(5, TraceKindName(record.kind))
          .BindTextOrNull(6, record.from)
          .BindTextOrNull(7, record.event)
          .BindTextOrNull(8, record.to);
      if (record.kind == dsl::TraceRecord::Kind::kFired) {
        transition.Bind(9, std::int64_t{1});
      } else if (record.kind == dsl::TraceRecord::Kind::kRejected) {
        transition.Bind(9, std::int64_t{0});
      } else {
        transition.BindNull(9);
      }
      if (record.transition >= 0) {
        transition.Bind(10, static_cast<std::int64_t>(record.transition));
      } else {
        transition.BindNull(10);
      }
      transition.BindTextOrNull(11, record.reason)
          .BindTextOrNull(12, guards)
          .BindTextOrNull(13, arguments)
          .BindTextOrNull(14, record.detail);
      transition.Run();
    }

    Statement& pick = *impl.insert_pick;
    for (std::size_t i = 0; i < result.picks.size(); ++i) {
      const PickRecord& p = result.picks[i];
      pick.Bind(1, campaign_id)
          .Bind(2, static_cast<std::int64_t>(trial_index))
          .Bind(3, static_cast<std::int64_t>(i))
          .Bind(4, static_cast<std::int64_t>(p.object_marker))
          .Bind(5, std::string_view(p.destination_slot))
          .Bind(6, static_cast<std::int64_t>(p.attempts))
          .BindOptional(7, p.pick_time)
          .BindOptional(8, p.place_time)
          .Bind(9, std::int64_t{p.success ? 1 : 0});
      pick.Run();
    }

    const auto insert_tracking = [&](Statement& insert, const TrackingMetrics& m) {
      InsertTrialRow(insert, campaign_id, trial_index, m.mae_x, m.mae_y, m.mae_z, m.mae_yaw,
                     m.mae_vx, m.mae_vy, m.mae_vz, m.rms_position, m.samples);
    };
    if (result.tracking) insert_tracking(*impl.insert_tracking, *result.tracking);
    if (result.picking_tracking) {
      if (Statement* insert = impl.InsertPickingTracking()) {
        insert_tracking(*insert, *result.picking_tracking);
      }
    }

    Statement& samples = *impl.insert_samples;
    std::string fields, compressed;
    for (std::size_t i = 0; i < result.samples.channels.size(); ++i) {
      const SampleChannel& channel = result.samples.channels[i];
      fields.clear();
      for (const std::string& field : channel.fields) {
        if (!fields.empty()) fields += ',';
        fields += field;
      }
      compressed = CompressSampleData(channel.data);
      samples.Bind(1, campaign_id)
          .Bind(2, static_cast<std::int64_t>(trial_index))
          .Bind(3, std::string_view(channel.name))
          .Bind(4, static_cast<std::int64_t>(i))
          .Bind(5, std::string_view(channel.type == SampleChannel::Type::kFloat64
                                        ? "zlib-f64-columns"
                                        : "zlib-f32-columns"))
          .Bind(6, std::string_view(fields))
          .Bind(7, channel.count)
          .BindBlob(8, compressed);
      samples.Run();
    }

    for (std::size_t i = 0; i < result.faults_injected.size(); ++i) {  // issue 16
      const InjectedFault& f = result.faults_injected[i];
      Statement& fault = impl.InsertInjectedFault();
      fault.Bind(1, campaign_id)
          .Bind(2, static_cast<std::int64_t>(trial_index))
          .Bind(3, static_cast<std::int64_t>(i))
          .Bind(4, std::string_view(f.fault))
          .Bind(5, f.start_time)
          .Bind(6, std::string_view(f.detail))
          .Bind(7, std::int64_t{f.took_effect ? 1 : 0});
      if (f.took_effect) {
        fault.Bind(8, f.effect_time).Bind(9, std::string_view(f.effect));
      } else {
        fault.BindNull(8).BindNull(9);
      }
      fault.Run();
    }

    {  // schema 3 (issue 16): how the trackers flew, every trial
      const TrackerUsage& u = result.trackers;
      InsertTrialRow(impl.InsertTrackerUsage(), campaign_id, trial_index, u.acceleration_periods,
                     u.mpc_periods, u.mpc_solves, u.mpc_converged_solves, u.mpc_failed_solves,
                     u.excluded_tracking_periods);
    }
    impl.commit->Run();
  } catch (...) {
    // Nothing of a failed trial stays. Bindings may point into `result`: clear them.
    for (Statement* s :
         {impl.insert_trial.get(), impl.insert_transition.get(), impl.insert_pick.get(),
          impl.insert_tracking.get(), impl.insert_samples.get(), impl.insert_injected_fault.get(),
          impl.insert_picking_tracking.get(), impl.insert_tracker_usage.get()}) {
      if (s != nullptr) s->Reset();
    }
    sqlite3_exec(impl.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<int> TrialDatabase::FinishedTrials(std::int64_t campaign_id) const {
  impl_->RequireCampaign(campaign_id);
  Statement select(impl_->db, impl_->path_text,
                   "SELECT trial_index FROM trials WHERE campaign_id = ? ORDER BY trial_index");
  select.Bind(1, campaign_id);
  std::vector<int> indices;
  while (select.Step()) indices.push_back(static_cast<int>(select.Int(0)));
  return indices;
}

std::optional<StoredTrial> TrialDatabase::ReadTrial(std::int64_t campaign_id,
                                                    int trial_index) const {
  Impl& impl = *impl_;
  // One read transaction, so that the rows are of one snapshot even while a writer writes.
  impl.Exec("BEGIN", "reading a trial");
  try {
    Statement trial(
        impl.db, impl.path_text,
        "SELECT seed, outcome, failure_mode, failure_detail, packages_placed, packages_total, "
        "sim_time, wall_time FROM trials WHERE campaign_id = ?1 AND trial_index = ?2");
    trial.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
    if (!trial.Step()) {
      impl.RequireCampaign(campaign_id);
      impl.Exec("COMMIT", "reading a trial");
      return std::nullopt;
    }
    StoredTrial stored;
    stored.campaign_id = campaign_id;
    stored.trial_index = trial_index;
    stored.seed = static_cast<std::uint64_t>(trial.Int(0));
    TrialResult& r = stored.result;
    r.outcome = trial.Text(1) == "success" ? TrialOutcome::kSuccess : TrialOutcome::kFailure;
    r.failure_mode = trial.Text(2);
    r.failure_detail = trial.Text(3);
    r.packages_placed = static_cast<int>(trial.Int(4));
    r.packages_total = static_cast<int>(trial.Int(5));
    r.sim_time = trial.Real(6);
    r.wall_time = trial.Real(7);

    Statement transitions(impl.db, impl.path_text,
                          "SELECT sequence, sim_time, kind, from_state, event, to_state, "
                          "row_index, reason, guards, arguments, detail FROM transitions WHERE "
                          "campaign_id = ?1 AND trial_index = ?2 ORDER BY sequence");
    transitions.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
    while (transitions.Step()) {
      dsl::TraceRecord record;
      record.sequence = static_cast<std::uint64_t>(transitions.Int(0));
      record.time = transitions.Real(1);
      const auto kind = TraceKindFromName(transitions.Text(2));
      if (!kind) {
        throw TrialDatabaseError(Kind::kSqlite, impl.path_text + ": unknown transition kind '" +
                                                    transitions.Text(2) + "'");
      }
      record.kind = *kind;
      record.from = transitions.Text(3);
      record.event = transitions.Text(4);
      record.to = transitions.Text(5);
      record.transition = transitions.IsNull(6) ? -1 : static_cast<int>(transitions.Int(6));
      record.reason = transitions.Text(7);
      if (!transitions.IsNull(8)) record.guards = GuardsFromJson(transitions.Text(8));
      if (!transitions.IsNull(9)) record.event_arguments = ArgumentsFromJson(transitions.Text(9));
      record.detail = transitions.Text(10);
      r.trace.push_back(std::move(record));
    }

    Statement picks(impl.db, impl.path_text,
                    std::string("SELECT ") + kPickColumns +
                        " FROM picks WHERE campaign_id = ?1 AND trial_index = ?2 ORDER BY "
                        "pick_index");
    picks.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
    while (picks.Step()) r.picks.push_back(ReadPickRow(picks));

    // The trial's row of a tracking table, if it has one.
    const auto read_tracking = [&](const char* table) -> std::optional<TrackingMetrics> {
      Statement select(impl.db, impl.path_text,
                       std::string("SELECT ") + kTrackingColumns + " FROM " + table +
                           " WHERE campaign_id = ?1 AND trial_index = ?2");
      select.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
      if (!select.Step()) return std::nullopt;
      return ReadTrackingRow(select);
    };
    r.tracking = read_tracking("tracking");
    if (impl.HasPickingTracking()) r.picking_tracking = read_tracking("picking_tracking");
    r.samples = ReadSamples(campaign_id, trial_index);

    if (impl.HasInjectedFaults()) {  // issue 16
      Statement faults(impl.db, impl.path_text,
                       "SELECT fault, start_time, detail, took_effect, effect_time, effect FROM "
                       "injected_faults WHERE campaign_id = ?1 AND trial_index = ?2 ORDER BY "
                       "fault_index");
      faults.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
      while (faults.Step()) {
        r.faults_injected.push_back(
            InjectedFault{faults.Text(0), faults.Real(1), faults.Text(2), faults.Int(3) != 0,
                          faults.OptionalReal(4).value_or(0.0), faults.Text(5)});
      }
    }
    if (impl.HasTrackerUsage()) {  // schema 3
      Statement usage(impl.db, impl.path_text,
                      std::string(kSelectTrackerUsage) + " AND trial_index = ?2");
      usage.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
      if (usage.Step()) r.trackers = ReadTrackerUsageRow(usage);
    }
    impl.Exec("COMMIT", "reading a trial");
    return stored;
  } catch (...) {
    sqlite3_exec(impl.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

CampaignCounts TrialDatabase::Counts(std::int64_t campaign_id) const {
  Statement select(impl_->db, impl_->path_text,
                   "SELECT trials, successes, packages_total, packages_picked, packages_placed "
                   "FROM campaign_summary WHERE campaign_id = ?");
  select.Bind(1, campaign_id);
  if (!select.Step()) impl_->RequireCampaign(campaign_id);
  return CampaignCounts{static_cast<int>(select.Int(0)), static_cast<int>(select.Int(1)),
                        static_cast<int>(select.Int(2)), static_cast<int>(select.Int(3)),
                        static_cast<int>(select.Int(4))};
}

std::vector<FailureModeCount> TrialDatabase::FailureModes(std::int64_t campaign_id) const {
  impl_->RequireCampaign(campaign_id);
  Statement select(impl_->db, impl_->path_text,
                   "SELECT failure_mode, failures FROM failure_modes WHERE campaign_id = ? ORDER "
                   "BY failures DESC, failure_mode");
  select.Bind(1, campaign_id);
  std::vector<FailureModeCount> modes;
  while (select.Step()) modes.push_back({select.Text(0), static_cast<int>(select.Int(1))});
  return modes;
}

std::vector<InjectedVsDiagnosed> TrialDatabase::InjectedVsDiagnosedFaults(
    std::int64_t campaign_id) const {
  impl_->RequireCampaign(campaign_id);
  std::vector<InjectedVsDiagnosed> rows;
  const bool has_faults = impl_->HasInjectedFaults();
  Statement select(impl_->db, impl_->path_text,
                   has_faults
                       ? "SELECT t.trial_index, coalesce(t.failure_mode, ''), "
                         "coalesce(f.fault, ''), coalesce(f.took_effect, 0) FROM trials t LEFT "
                         "JOIN injected_faults f ON f.campaign_id = t.campaign_id AND "
                         "f.trial_index = t.trial_index WHERE t.campaign_id = ? ORDER BY "
                         "t.trial_index, f.fault_index"
                       : "SELECT trial_index, coalesce(failure_mode, ''), '', 0 FROM trials "
                         "WHERE campaign_id = ? ORDER BY trial_index");
  select.Bind(1, campaign_id);
  while (select.Step()) {
    rows.push_back(
        {static_cast<int>(select.Int(0)), select.Text(1), select.Text(2), select.Int(3) != 0});
  }
  return rows;
}

std::vector<PickRecord> TrialDatabase::Picks(std::int64_t campaign_id) const {
  impl_->RequireCampaign(campaign_id);
  Statement select(impl_->db, impl_->path_text,
                   std::string("SELECT ") + kPickColumns +
                       " FROM picks WHERE campaign_id = ? ORDER BY trial_index, pick_index");
  select.Bind(1, campaign_id);
  std::vector<PickRecord> picks;
  while (select.Step()) picks.push_back(ReadPickRow(select));
  return picks;
}

std::vector<TrackingMetrics> TrialDatabase::Tracking(std::int64_t campaign_id,
                                                     TrackingPhase phase) const {
  impl_->RequireCampaign(campaign_id);
  if (phase == TrackingPhase::kPicking && !impl_->HasPickingTracking()) return {};
  Statement select(impl_->db, impl_->path_text,
                   std::string("SELECT ") + kTrackingColumns + " FROM " +
                       (phase == TrackingPhase::kPicking ? "picking_tracking" : "tracking") +
                       " WHERE campaign_id = ? ORDER BY trial_index");
  select.Bind(1, campaign_id);
  std::vector<TrackingMetrics> metrics;
  while (select.Step()) metrics.push_back(ReadTrackingRow(select));
  return metrics;
}

std::vector<TrackerUsage> TrialDatabase::TrackerUsages(std::int64_t campaign_id) const {
  impl_->RequireCampaign(campaign_id);
  if (!impl_->HasTrackerUsage()) return {};
  Statement select(impl_->db, impl_->path_text,
                   std::string(kSelectTrackerUsage) + " ORDER BY trial_index");
  select.Bind(1, campaign_id);
  std::vector<TrackerUsage> usages;
  while (select.Step()) usages.push_back(ReadTrackerUsageRow(select));
  return usages;
}

std::string TrialDatabase::IntegrityCheck() const {
  Statement check(impl_->db, impl_->path_text, "PRAGMA integrity_check");
  std::string problems;
  while (check.Step()) {
    if (!problems.empty()) problems += "\n";
    problems += check.Text(0);
  }
  return problems;
}

// ---------------------------------------------------------------------------------------------
// Issue 17: one process runs a campaign at a time. The claim is a row of campaign_runs (created
// on first use, so that databases without it stay as they are) naming the process; a row whose
// process is gone (killed, crashed) is taken over. Every step is one BEGIN IMMEDIATE transaction.

namespace {

// Field 22 of /proc/PID/stat (start time in clock ticks since boot): with the pid, it tells a
// live claimant from a later process that reuses its pid. "" where /proc cannot tell.
std::string ProcessStartTime(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t paren = text.rfind(')');
  if (paren == std::string::npos) return "";
  std::istringstream fields(text.substr(paren + 1));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i) {
    if (i == 22) return field;
  }
  return "";
}

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "";
  return name;
}

// State (field 3 of /proc/PID/stat): 'Z' (zombie) and 'X' (dead) are gone though kill() finds
// them. ' ' where /proc cannot tell.
char ProcessState(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() ? text[paren + 2] : ' ';
}

bool ProcessAlive(long pid, const std::string& start_time) {
  if (pid <= 0) return false;
  if (kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  const char state = ProcessState(pid);
  if (state == 'Z' || state == 'X') return false;
  return start_time.empty() || ProcessStartTime(pid).empty() || ProcessStartTime(pid) == start_time;
}

}  // namespace

void TrialDatabase::ClaimCampaign(std::int64_t campaign_id) {
  impl_->RequireWritable();
  impl_->RequireCampaign(campaign_id);
  impl_->Exec("BEGIN IMMEDIATE", "claiming the campaign");
  try {
    impl_->Exec(
        "CREATE TABLE IF NOT EXISTS campaign_runs (\n"
        "  campaign_id   INTEGER PRIMARY KEY REFERENCES campaigns (id),\n"
        "  pid           INTEGER NOT NULL,\n"
        "  host          TEXT NOT NULL,\n"
        "  process_start TEXT NOT NULL,\n"
        "  since         TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))\n"
        ")",
        "claiming the campaign");
    Statement holder(impl_->db, impl_->path_text,
                     "SELECT pid, host, process_start, since FROM campaign_runs WHERE "
                     "campaign_id = ?");
    holder.Bind(1, campaign_id);
    const std::string host = HostName();
    if (holder.Step()) {
      const long pid = static_cast<long>(holder.Int(0));
      const std::string other_host = holder.Text(1);
      if (other_host != host || ProcessAlive(pid, holder.Text(2))) {
        const std::string message = impl_->path_text + ": campaign " + std::to_string(campaign_id) +
                                    " is being run by process " + std::to_string(pid) +
                                    (other_host != host ? " on " + other_host : "") + " since " +
                                    holder.Text(3) +
                                    "; wait for it to finish, or stop it and resume";
        throw TrialDatabaseError(Kind::kBusy, message);
      }
    }
    Statement claim(impl_->db, impl_->path_text,
                    "INSERT OR REPLACE INTO campaign_runs (campaign_id, pid, host, process_start) "
                    "VALUES (?, ?, ?, ?)");
    const long self = static_cast<long>(getpid());
    const std::string start_time = ProcessStartTime(self);
    claim.Bind(1, campaign_id)
        .Bind(2, static_cast<std::int64_t>(self))
        .Bind(3, std::string_view(host))
        .Bind(4, std::string_view(start_time))
        .Run();
    impl_->Exec("COMMIT", "claiming the campaign");
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void TrialDatabase::ReleaseCampaign(std::int64_t campaign_id) noexcept {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(impl_->db, "DELETE FROM campaign_runs WHERE campaign_id = ? AND pid = ?",
                         -1, &statement, nullptr) != SQLITE_OK) {
    sqlite3_finalize(statement);
    return;
  }
  sqlite3_bind_int64(statement, 1, campaign_id);
  sqlite3_bind_int64(statement, 2, static_cast<std::int64_t>(getpid()));
  sqlite3_step(statement);  // best effort: a claim left behind is taken over (process gone)
  sqlite3_finalize(statement);
}

CampaignClaim::CampaignClaim(TrialDatabase& database, std::int64_t campaign_id)
    : database_(database), campaign_id_(campaign_id) {
  database_.ClaimCampaign(campaign_id_);
}

CampaignClaim::~CampaignClaim() { database_.ReleaseCampaign(campaign_id_); }

// ---------------------------------------------------------------------------------------------
// Trace kinds.

std::string_view TraceKindName(dsl::TraceRecord::Kind kind) {
  using K = dsl::TraceRecord::Kind;
  switch (kind) {
    case K::kFired:
      return "fired";
    case K::kRejected:
      return "rejected";
    case K::kInternalAction:
      return "internal";
    case K::kTimeout:
      return "timeout";
    case K::kRetryExhausted:
      return "retry_exhausted";
    case K::kOperatorRefused:
      return "operator_refused";
    case K::kFinal:
      return "final";
    case K::kNote:
      return "note";
  }
  return "note";
}

std::optional<dsl::TraceRecord::Kind> TraceKindFromName(std::string_view name) {
  using K = dsl::TraceRecord::Kind;
  for (const K kind : {K::kFired, K::kRejected, K::kInternalAction, K::kTimeout, K::kRetryExhausted,
                       K::kOperatorRefused, K::kFinal, K::kNote}) {
    if (TraceKindName(kind) == name) return kind;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// JSON: a writer for our columns and a small reader for exactly what the writer produces (plus
// whitespace), so that ReadTrial can restore guards and event arguments.

// The one JSON string writer of sortie (dsl/diagnostics.h): escapes quotes, backslashes and
// control characters, keeps valid UTF-8, replaces invalid bytes with U+FFFD.
std::string JsonString(std::string_view text) { return dsl::JsonQuote(text); }

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  std::array<char, 32> buffer;
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), error == std::errc() ? end : buffer.data());
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

namespace {

// The stored unit of a dimension ("m", "ratio", ...), from the one table in dsl/mission_model.h.
std::string_view UnitName(dsl::Dimension dimension) { return dsl::TextOf(dimension).si_unit; }

std::optional<dsl::Dimension> DimensionFromUnit(std::string_view unit) {
  using D = dsl::Dimension;
  for (const D d : {D::kNone, D::kLength, D::kTime, D::kFrequency, D::kRatio, D::kAngle, D::kSpeed,
                    D::kAngularSpeed}) {
    if (UnitName(d) == unit) return d;
  }
  return std::nullopt;
}

// What the database reads back is parsed by nlohmann::json (exceptions off: a malformed column
// is a TrialDatabaseError, never a crash).
nlohmann::json ParseColumn(std::string_view json, const char* what) {
  nlohmann::json document = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded() || !document.is_array()) {
    throw TrialDatabaseError(
        Kind::kSqlite,
        std::string(what) + " in the database are not a JSON array: " + std::string(json));
  }
  return document;
}

std::string ScalarToJson(const dsl::Value& value) {
  switch (value.type) {
    case dsl::ValueType::kInteger:
      return std::to_string(value.integer);
    case dsl::ValueType::kBoolean:
      return value.boolean ? "true" : "false";
    case dsl::ValueType::kString:
      return JsonString(value.text);
    case dsl::ValueType::kNumber:
      return JsonNumber(value.number);
  }
  return "null";
}

dsl::Value ScalarFromJson(const nlohmann::json& json) {
  if (json.is_number_integer()) return dsl::Value::Integer(json.get<std::int64_t>());
  if (json.is_number_float()) return dsl::Value::Number(json.get<double>());
  if (json.is_null()) return dsl::Value::Number(std::numeric_limits<double>::quiet_NaN());
  if (json.is_boolean()) return dsl::Value::Boolean(json.get<bool>());
  if (json.is_string()) return dsl::Value::String(json.get<std::string>());
  throw TrialDatabaseError(Kind::kSqlite, "malformed event argument in the database");
}

}  // namespace

std::string ArgumentsToJson(const std::vector<dsl::Value>& arguments) {
  std::string out = "[";
  for (std::size_t i = 0; i < arguments.size(); ++i) {
    if (i > 0) out += ",";
    const dsl::Value& value = arguments[i];
    if (value.dimension == dsl::Dimension::kNone) {
      out += ScalarToJson(value);
    } else {
      out += "{\"value\":" + ScalarToJson(value) +
             ",\"unit\":" + JsonString(UnitName(value.dimension)) + "}";
    }
  }
  return out + "]";
}

std::vector<dsl::Value> ArgumentsFromJson(std::string_view json) {
  const nlohmann::json document = ParseColumn(json, "event arguments");
  std::vector<dsl::Value> values;
  for (const nlohmann::json& element : document) {
    if (!element.is_object()) {
      values.push_back(ScalarFromJson(element));
      continue;
    }
    const auto value = element.find("value");
    const auto unit = element.find("unit");
    const auto dimension = unit != element.end() && unit->is_string()
                               ? DimensionFromUnit(unit->get<std::string>())
                               : std::nullopt;
    if (value == element.end() || !dimension) {
      throw TrialDatabaseError(Kind::kSqlite,
                               "malformed event argument in the database: " + std::string(json));
    }
    dsl::Value v = ScalarFromJson(*value);
    v.dimension = *dimension;
    values.push_back(std::move(v));
  }
  return values;
}

std::string GuardsToJson(const std::vector<dsl::GuardResult>& guards) {
  std::string out = "[";
  for (std::size_t i = 0; i < guards.size(); ++i) {
    if (i > 0) out += ",";
    out += "{\"guard\":" + JsonString(guards[i].call) +
           ",\"passed\":" + (guards[i].passed ? "true" : "false") + "}";
  }
  return out + "]";
}

std::vector<dsl::GuardResult> GuardsFromJson(std::string_view json) {
  const nlohmann::json document = ParseColumn(json, "guard results");
  std::vector<dsl::GuardResult> guards;
  for (const nlohmann::json& element : document) {
    const auto call = element.is_object() ? element.find("guard") : element.end();
    const auto passed = element.is_object() ? element.find("passed") : element.end();
    if (call == element.end() || passed == element.end() || !call->is_string() ||
        !passed->is_boolean()) {
      throw TrialDatabaseError(Kind::kSqlite,
                               "malformed guard result in the database: " + std::string(json));
    }
    guards.push_back({call->get<std::string>(), passed->get<bool>()});
  }
  return guards;
}

// ---------------------------------------------------------------------------------------------
// SHA-256 from OpenSSL's EVP interface, so that campaigns.mission_hash matches `sha256sum`.

std::string Sha256Hex(std::string_view data) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  const int ok =
      EVP_Digest(data.data(), data.size(), digest.data(), &length, EVP_sha256(), nullptr);
  SORTIE_CHECK(ok == 1 && length == 32, "OpenSSL EVP_Digest(SHA-256) failed");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xf];
  }
  return hex;
}

// Issue 18: hardware trials.
void TrialDatabase::MarkHardwareTrial(std::int64_t campaign_id, int trial_index,
                                      const HardwareTrialMark& mark) {
  Impl& impl = *impl_;
  impl.RequireWritable();
  Statement insert(impl.db, impl.path_text,
                   "INSERT INTO hardware_trials (campaign_id, trial_index, hardware_path, "
                   "hardware_text, drivers) VALUES (?1, ?2, ?3, ?4, ?5)");
  insert.Bind(1, campaign_id)
      .Bind(2, static_cast<std::int64_t>(trial_index))
      .Bind(3, std::string_view(mark.hardware_path))
      .Bind(4, std::string_view(mark.hardware_text))
      .Bind(5, std::string_view(mark.drivers));
  insert.Run();
}

std::optional<HardwareTrialMark> TrialDatabase::ReadHardwareTrial(std::int64_t campaign_id,
                                                                  int trial_index) const {
  Impl& impl = *impl_;
  if (impl.QueryInt("SELECT count(*) FROM sqlite_master WHERE name = 'hardware_trials'") == 0) {
    return std::nullopt;
  }
  Statement select(impl.db, impl.path_text,
                   "SELECT hardware_path, hardware_text, drivers FROM hardware_trials WHERE "
                   "campaign_id = ?1 AND trial_index = ?2");
  select.Bind(1, campaign_id).Bind(2, static_cast<std::int64_t>(trial_index));
  if (!select.Step()) return std::nullopt;
  return HardwareTrialMark{select.Text(0), select.Text(1), select.Text(2)};
}

}  // namespace sortie::app
