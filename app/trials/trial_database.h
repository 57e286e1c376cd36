// TrialDatabase: the sqlite trial database (DESIGN.md, "Trial database"; users' documentation in
// docs/database.md). One file, WAL mode, a versioned schema recognised by its application id; each
// trial's rows (trial, transitions, picks, tracking) are written in one transaction, so a crash
// loses at most the trials in flight.
//
// Errors that come from the user's input (a file that is not a sortie database, a newer schema, a
// read-only or locked file, an unknown campaign id) are thrown as TrialDatabaseError; the command
// prints what() and exits 2. The database file is never modified before it has been recognised as
// a sortie database of a schema version this build reads.
//
// Thread safety: one TrialDatabase is used by one thread at a time (Campaign serialises its
// writers). Several TrialDatabase objects, in this or other processes, may use one file at once:
// WAL lets readers query while a writer writes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "app/trials/trial_result.h"

namespace sortie::app {

// The schema this build writes (PRAGMA user_version). Older versions are migrated on open for
// writing, read as they are when opened read-only (MissingFeatures() says what they lack); newer
// ones are refused. 1: sortie 0.1; 2: campaigns by content, trial samples (issues 17, 21);
// 3: the trackers' periods and the MPC's solve counts per trial (issue 16, table tracker_usage).
inline constexpr int kTrialDatabaseSchemaVersion = 3;
// PRAGMA application_id of a sortie database: "SRTI" as a big-endian 32-bit integer.
inline constexpr std::int32_t kTrialDatabaseApplicationId = 0x53525449;

class TrialDatabaseError : public std::runtime_error {
 public:
  enum class Kind {
    kCannotOpen,         // missing file (read-only mode), bad path, I/O error
    kNotSortieDatabase,  // not sqlite, or sqlite without sortie's application id / meta table
    kNewerSchema,        // written by a newer sortie
    kReadOnly,           // opened for writing, but the file or its directory is not writable
    kBusy,               // another connection held a lock past the busy timeout
    kNoSuchCampaign,     // a campaign id that is not in the file
    kDuplicateTrial,     // (campaign, trial index) already written
    kSqlite,             // any other sqlite error (corruption, disk full, ...)
  };
  TrialDatabaseError(Kind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// One input file of a campaign, by content (table campaign_files). `path` is the absolute,
// canonical path it was read from, so that the files' relative references (imports, the world's
// OctoMap) resolve the same way when replay writes them out again under another root.
struct CampaignFile {
  std::string role;  // "mission", "import", "world", "octomap", "faults", "events"
  std::string path;
  std::string content;
  std::string sha256;  // filled by CreateCampaign / read back; ignored in a spec
  friend bool operator==(const CampaignFile&, const CampaignFile&) = default;
};

// What a campaign is, as given by `sortie run`. Text fields are stored verbatim; hashes are
// computed by CreateCampaign (SHA-256, hex, so `sha256sum mission.sm` matches).
// Issue 15: one `param` of the mission as a campaign ran it: its effective value as written
// (`1.9m`, or the declaration's text) and whether `--set` overrode it.
struct CampaignParameter {
  std::string name;
  std::string value;
  bool overridden = false;
  friend bool operator==(const CampaignParameter&, const CampaignParameter&) = default;
};

struct CampaignSpec {
  std::string mission_name;         // `mission NAME` in the file
  std::string mission_path;         // as given on the command line
  std::string mission_text;         // the file's full text (hashed; not stored)
  std::string world;                // world file path or name
  std::string fault_scenario_path;  // "" = no fault scenario
  std::string fault_scenario_text;  // stored in full (small) and hashed
  std::uint64_t seed = 0;           // trial i runs with TrialSeed(seed, i)
  int trial_count = 0;
  std::string engine;          // "interp" or "msm"
  std::string controller;      // e.g. "acceleration", "mpc"
  std::string sortie_version;  // "" = this build's version
  std::string notes;
  // Schema 2: everything else that decides the results, so that `sortie replay` needs nothing
  // but the database.
  std::vector<CampaignFile> files;  // mission first, then imports, world, octomap, faults, events
  double max_time = 900.0;          // s of simulated time per trial (--max-time)
  std::string controller_config;    // the tracker's configuration ("" = this build's defaults)
  std::string parameters;           // JSON object of the other run parameters (docs/database.md)
  double sample_rate = 0.0;         // Hz of the trials' samples; 0: none (--samples off)
  std::string sortie_source;        // "" = this build's SortieSourceHash()
  // The campaign is recorded by content (content_recorded = 1) iff `files` is not empty.
  // Issue 15: the mission's `param` values the campaign ran with (campaign_parameters table).
  std::vector<CampaignParameter> mission_parameters;
};

// A campaign as stored.
struct CampaignRecord {
  std::int64_t id = 0;
  std::string created;  // UTC, ISO 8601 ("2024-05-01T12:00:00Z")
  std::string mission_name;
  std::string mission_path;
  std::string mission_hash;
  std::string world;
  std::string fault_scenario_path;
  std::string fault_scenario_text;
  std::string fault_scenario_hash;  // "" when there is no scenario
  std::uint64_t seed_first = 0;     // == CampaignSpec::seed
  std::uint64_t seed_last = 0;      // TrialSeed(seed, trial_count - 1)
  int trial_count = 0;
  std::string engine;
  std::string controller;
  std::string sortie_version;
  std::string notes;
  // Schema 2 (defaults for a campaign of a version-1 file: content_recorded false, max_time 0).
  double max_time = 0.0;
  std::string controller_config;
  std::string parameters;
  double sample_rate = 0.0;
  std::string sortie_source;
  std::string inputs_hash;  // SHA-256 over every file's role, path and SHA-256 (see .cc)
  bool content_recorded = false;
};

// The seed of trial `trial_index` of a campaign seeded with `campaign_seed`: consecutive, so trial
// i of `--seed S` is reproduced alone by `--seed S+i` (the campaign's seed range is stored).
inline std::uint64_t TrialSeed(std::uint64_t campaign_seed, int trial_index) {
  return campaign_seed + static_cast<std::uint64_t>(trial_index);
}

// Aggregates of one campaign from the database's views (docs/database.md).
struct CampaignCounts {
  int trials = 0;           // trials written so far
  int successes = 0;        // outcome = 'success'
  int packages_total = 0;   // sum of trials.packages_total
  int packages_picked = 0;  // picks that were held (pick_time not NULL)
  int packages_placed = 0;  // sum of trials.packages_placed
};

struct FailureModeCount {
  std::string failure_mode;
  int failures = 0;
  friend bool operator==(const FailureModeCount&, const FailureModeCount&) = default;
};

// A trial read back: what was written, plus its identity.
// Issue 16: one trial beside one fault injected into it (a row per fault; a trial without any
// has one row with fault ""), for the injected-vs-diagnosed confusion matrix.
struct InjectedVsDiagnosed {
  int trial_index = 0;
  std::string diagnosed;  // trials.failure_mode; "" for a success
  std::string fault;      // injected_faults.fault; "" when none was injected
  bool took_effect = false;
  friend bool operator==(const InjectedVsDiagnosed&, const InjectedVsDiagnosed&) = default;
};

struct StoredTrial {
  std::int64_t campaign_id = 0;
  int trial_index = 0;
  std::uint64_t seed = 0;
  TrialResult result;
};

// Issue 18: what marks a trial flown on hardware (the hardware_trials table).
struct HardwareTrialMark {
  std::string hardware_path;  // robot.toml as given
  std::string hardware_text;  // its full text
  std::string drivers;        // what flew: "autopilot mavlink:udp://..., arm dynamixel ..."
  friend bool operator==(const HardwareTrialMark&, const HardwareTrialMark&) = default;
};

class TrialDatabase {
 public:
  enum class Mode {
    kReadWrite,  // create the file (and schema) if missing; refuse a read-only file
    kReadOnly,   // the file must exist; never written
  };
  struct Options {
    Mode mode = Mode::kReadWrite;
    int busy_timeout_ms = 5000;   // how long to wait for another connection's lock
    bool durable_commits = true;  // synchronous=FULL: a committed trial survives power loss, not
                                  // only a crash of the process (NORMAL when false)
  };

  // Opens (or, in kReadWrite, creates) the database at `path`. Throws TrialDatabaseError.
  explicit TrialDatabase(const std::filesystem::path& path) : TrialDatabase(path, Options{}) {}
  TrialDatabase(const std::filesystem::path& path, const Options& options);
  ~TrialDatabase();
  TrialDatabase(TrialDatabase&&) noexcept;
  TrialDatabase& operator=(TrialDatabase&&) noexcept;
  TrialDatabase(const TrialDatabase&) = delete;
  TrialDatabase& operator=(const TrialDatabase&) = delete;

  const std::filesystem::path& path() const;

  // Adds a campaign and returns its id (1, 2, ... in creation order).
  std::int64_t CreateCampaign(const CampaignSpec& spec);
  // Throws kNoSuchCampaign.
  CampaignRecord ReadCampaign(std::int64_t campaign_id) const;
  std::vector<CampaignRecord> Campaigns() const;       // by id
  std::optional<std::int64_t> LatestCampaign() const;  // highest id; empty if none
  // Issue 15: CampaignSpec::parameters as stored, in declaration order (throws kNoSuchCampaign).
  std::vector<CampaignParameter> CampaignParameters(std::int64_t campaign_id) const;

  // Writes one finished trial and all its rows in one transaction. Throws kDuplicateTrial if the
  // trial is already stored, kNoSuchCampaign, kBusy; on any throw nothing of the trial is stored.
  void WriteTrial(std::int64_t campaign_id, int trial_index, std::uint64_t seed,
                  const TrialResult& result);
  // Trial indices already stored for the campaign, ascending.
  std::vector<int> FinishedTrials(std::int64_t campaign_id) const;
  std::optional<StoredTrial> ReadTrial(std::int64_t campaign_id, int trial_index) const;

  // The statistics' inputs, all for one campaign (throw kNoSuchCampaign).
  CampaignCounts Counts(std::int64_t campaign_id) const;
  std::vector<FailureModeCount> FailureModes(std::int64_t campaign_id) const;  // most first
  std::vector<PickRecord> Picks(std::int64_t campaign_id) const;  // by trial, then pick order
  // By trial index, then fault order; a database created before the table: no faults (issue 16).
  std::vector<InjectedVsDiagnosed> InjectedVsDiagnosedFaults(std::int64_t campaign_id) const;
  // By trial index: over the whole flight (table tracking) or while picking (picking_tracking,
  // trials that picked; none from a database made before the table).
  enum class TrackingPhase { kFlight, kPicking };
  std::vector<TrackingMetrics> Tracking(std::int64_t campaign_id,
                                        TrackingPhase phase = TrackingPhase::kFlight) const;

  // Schema 3 (issue 16): how the trajectory trackers flew each trial (periods, the MPC's solves
  // and how they ended), by trial index; empty from a file older than version 3.
  std::vector<TrackerUsage> TrackerUsages(std::int64_t campaign_id) const;

  // The input files of a campaign, in order (empty for a version-1 campaign).
  std::vector<CampaignFile> CampaignFiles(std::int64_t campaign_id) const;
  // The samples of a trial (empty when the trial has none or the file predates them). Throws
  // TrialDatabaseError (kSqlite) for a damaged samples row.
  TrialSamples ReadSamples(std::int64_t campaign_id, int trial_index) const;

  // The file's schema version: kTrialDatabaseSchemaVersion, or older when opened read-only.
  int schema_version() const;
  // What this file cannot do because of its schema version, one line each ("" lines never);
  // empty for a current file. E.g. "campaign inputs by content (sortie replay): schema 2".
  std::vector<std::string> MissingFeatures() const;

  // Issue 18: marks a written trial as flown on hardware; ReadHardwareTrial is empty for a
  // simulated trial (or a database without hardware trials).
  void MarkHardwareTrial(std::int64_t campaign_id, int trial_index, const HardwareTrialMark& mark);
  std::optional<HardwareTrialMark> ReadHardwareTrial(std::int64_t campaign_id,
                                                     int trial_index) const;

  // `PRAGMA integrity_check`: "ok" or sqlite's list of problems.
  std::string IntegrityCheck() const;

  // Issue 17: a campaign is run by one process at a time. ClaimCampaign records this process as
  // the campaign's runner (table campaign_runs, created on first use) and throws kBusy, naming
  // the other process, while a live one holds it; a claim whose process is gone is taken over.
  // ReleaseCampaign drops this process's claim. Prefer CampaignClaim.
  void ClaimCampaign(std::int64_t campaign_id);
  void ReleaseCampaign(std::int64_t campaign_id) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The schema text of version 1 exactly as sortie 0.1 created it (tables and views; the meta rows
// and pragmas aside), so that tests can make a real version-1 file and open it.
std::string_view TrialDatabaseSchemaV1Sql();

// Holds a campaign's claim (TrialDatabase::ClaimCampaign) for its lifetime.
class CampaignClaim {
 public:
  CampaignClaim(TrialDatabase& database, std::int64_t campaign_id);  // throws kBusy
  ~CampaignClaim();
  CampaignClaim(const CampaignClaim&) = delete;
  CampaignClaim& operator=(const CampaignClaim&) = delete;

 private:
  TrialDatabase& database_;
  std::int64_t campaign_id_;
};

// Encoding helpers, shared with the statistics' JSON output and tested on their own.
std::string Sha256Hex(std::string_view data);
std::string JsonString(std::string_view text);  // a quoted, escaped JSON string
std::string JsonNumber(double value);           // shortest round-trip form; null if not finite
// Event arguments as a JSON array: integers, booleans and strings as JSON values; numbers as JSON
// numbers (always with a '.' or an exponent), or {"value": x, "unit": "m"} when they carry a
// dimension (SI unit names: m, s, Hz, ratio, rad, m/s, rad/s).
std::string ArgumentsToJson(const std::vector<dsl::Value>& arguments);
std::vector<dsl::Value> ArgumentsFromJson(std::string_view json);  // throws TrialDatabaseError
// Guard results as [{"guard": "battery_above", "passed": true}, ...].
std::string GuardsToJson(const std::vector<dsl::GuardResult>& guards);
std::vector<dsl::GuardResult> GuardsFromJson(std::string_view json);  // throws TrialDatabaseError
// "fired", "rejected", "internal", "timeout", "retry_exhausted", "operator_refused", "final",
// "note": the transitions.kind column.
std::string_view TraceKindName(dsl::TraceRecord::Kind kind);
std::optional<dsl::TraceRecord::Kind> TraceKindFromName(std::string_view name);

}  // namespace sortie::app
