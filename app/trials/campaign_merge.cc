#include "app/trials/campaign_merge.h"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <utility>
#include <variant>

#include "app/trials/sqlite_uri.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

namespace {

// The shard of a campaign (issue 22). Created by RecordCampaignShard, not by the schema, so that a
// shard can be recorded in any version-1 database; docs/campaigns.md documents it.
constexpr const char* kShardTableSql = R"sql(
CREATE TABLE IF NOT EXISTS campaign_shards (
  campaign_id INTEGER PRIMARY KEY REFERENCES campaigns (id) ON DELETE CASCADE,
  shard       INTEGER NOT NULL CHECK (shard >= 1),
  shard_count INTEGER NOT NULL CHECK (shard <= shard_count),
  trial_first INTEGER NOT NULL,
  trial_end   INTEGER NOT NULL CHECK (trial_end >= trial_first)
))sql";
constexpr const char* kShardTable = "campaign_shards";
// The claims of processes running a campaign (TrialDatabase::ClaimCampaign, created on first use):
// not part of a campaign's content, so neither compared nor merged.
constexpr const char* kClaimTable = "campaign_runs";

[[noreturn]] void Fail(const std::string& message) { throw CampaignMergeError(message); }

std::string FileUri(const std::filesystem::path& path, const char* query) {
  return PercentEncodedFileUri(path) + query;
}

std::string Quoted(const std::string& identifier) {
  std::string quoted = "\"";
  for (const char c : identifier) {
    quoted += c;
    if (c == '"') quoted += '"';
  }
  return quoted + "\"";
}

// One sqlite value, compared exactly (type and bytes; a REAL by its bit pattern).
struct Cell {
  int type = SQLITE_NULL;
  std::string bytes;
  friend bool operator==(const Cell&, const Cell&) = default;
  friend auto operator<=>(const Cell&, const Cell&) = default;

  std::string Show() const {
    switch (type) {
      case SQLITE_NULL:
        return "NULL";
      case SQLITE_INTEGER:
      case SQLITE_FLOAT:
        return bytes;
      case SQLITE_TEXT: {
        std::string text = bytes.size() > 60 ? bytes.substr(0, 57) + "..." : bytes;
        for (char& c : text) {
          if (c == '\n') c = ' ';
        }
        return "'" + text + "'";
      }
      default:
        return "a blob of " + std::to_string(bytes.size()) + " bytes";
    }
  }
};
using Row = std::vector<Cell>;

// The integer a cell of a sortie table holds; a cell of another type (a damaged or hand-edited
// file: `UPDATE trials SET seed = 'abc'`) or out of T's range is refused, naming `where` (the
// file, the table and column, the row).
template <typename T>
T IntegerCell(const Cell& cell, const std::string& where) {
  T value = 0;
  if (cell.type == SQLITE_INTEGER) {
    const auto [end, status] =
        std::from_chars(cell.bytes.data(), cell.bytes.data() + cell.bytes.size(), value);
    if (status == std::errc() && end == cell.bytes.data() + cell.bytes.size()) return value;
  }
  Fail(where + " is " + cell.Show() + ", not an integer" +
       (cell.type == SQLITE_INTEGER ? " in range" : "") + "; the file is damaged");
}

// A plain sqlite connection with the few queries the merge needs. `label` names the file in
// messages.
class Connection {
 public:
  Connection(const std::string& name, int flags, std::string label) : label_(std::move(label)) {
    const int rc = sqlite3_open_v2(name.c_str(), &db_, flags | SQLITE_OPEN_URI, nullptr);
    if (rc != SQLITE_OK) {
      const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close_v2(db_);
      db_ = nullptr;
      Fail(label_ + ": cannot open: " + message);
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  ~Connection() {
    if (db_ != nullptr) sqlite3_close_v2(db_);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  const std::string& label() const { return label_; }

  // Runs `sql` with text or integer parameters ?1, ?2, ... and returns its rows and column names.
  std::vector<Row> Query(const std::string& sql,
                         const std::vector<std::variant<std::int64_t, std::string>>& binds = {},
                         std::vector<std::string>* column_names = nullptr) {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &statement, nullptr) != SQLITE_OK) Error(sql);
    const std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> owner(statement, sqlite3_finalize);
    for (std::size_t i = 0; i < binds.size(); ++i) {
      const int index = static_cast<int>(i) + 1;
      if (const auto* number = std::get_if<std::int64_t>(&binds[i])) {
        sqlite3_bind_int64(statement, index, *number);
      } else {
        const std::string& text = std::get<std::string>(binds[i]);
        sqlite3_bind_text(statement, index, text.data(), static_cast<int>(text.size()),
                          SQLITE_TRANSIENT);
      }
    }
    const int columns = sqlite3_column_count(statement);
    if (column_names != nullptr) {
      column_names->clear();
      for (int c = 0; c < columns; ++c) column_names->push_back(sqlite3_column_name(statement, c));
    }
    std::vector<Row> rows;
    for (;;) {
      const int rc = sqlite3_step(statement);
      if (rc == SQLITE_DONE) break;
      if (rc != SQLITE_ROW) Error(sql);
      Row row(static_cast<std::size_t>(columns));
      for (int c = 0; c < columns; ++c) {
        Cell& cell = row[static_cast<std::size_t>(c)];
        cell.type = sqlite3_column_type(statement, c);
        if (cell.type == SQLITE_FLOAT) {
          // 17 significant digits round-trip: equal text, equal doubles.
          char buffer[40];
          std::snprintf(buffer, sizeof buffer, "%.17g", sqlite3_column_double(statement, c));
          cell.bytes = buffer;
        } else if (cell.type != SQLITE_NULL) {
          const auto* data = static_cast<const char*>(sqlite3_column_blob(statement, c));
          cell.bytes.assign(data == nullptr ? "" : data,
                            static_cast<std::size_t>(sqlite3_column_bytes(statement, c)));
        }
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }

  // The first column of the first row (0 when there is no row); a cell that is no integer is
  // refused, naming the file and the query.
  std::int64_t QueryInt(const std::string& sql,
                        const std::vector<std::variant<std::int64_t, std::string>>& binds = {}) {
    const std::vector<Row> rows = Query(sql, binds);
    if (rows.empty() || rows[0].empty()) return 0;
    return IntegerCell<std::int64_t>(rows[0][0], label_ + ": the value of `" + sql + "`");
  }

  void Exec(const std::string& sql,
            const std::vector<std::variant<std::int64_t, std::string>>& binds = {}) {
    Query(sql, binds);
  }

  bool HasTable(const std::string& name) {
    return QueryInt("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = ?1",
                    {name}) > 0;
  }

  std::vector<std::string> Columns(const std::string& table) {
    std::vector<std::string> names;
    for (const Row& row : Query("SELECT name FROM pragma_table_info(?1) ORDER BY cid", {table})) {
      names.push_back(row[0].bytes);
    }
    return names;
  }

  void Close() {
    if (db_ != nullptr && sqlite3_close(db_) != SQLITE_OK) Error("closing");
    db_ = nullptr;
  }

 private:
  [[noreturn]] void Error(const std::string& doing) {
    Fail(label_ + ": " + sqlite3_errmsg(db_) + " (" + doing.substr(0, 80) + ")");
  }

  std::string label_;
  sqlite3* db_ = nullptr;
};

// A shard database to merge.
struct Input {
  std::filesystem::path path;
  std::string label;
  std::unique_ptr<Connection> db;
  CampaignRecord campaign;
  std::optional<CampaignShard> shard;
  std::vector<std::pair<int, std::int64_t>> trials;  // (trial_index, seed), by index
};

bool IgnoredColumn(const std::string& name) {
  return name == "id" || name == "campaign_id" || name == "created";
}

std::string Ranges(const std::vector<int>& indices, std::uint64_t seed_first) {
  std::ostringstream text;
  int shown = 0;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (shown == 4) {
      text << ", ...";
      break;
    }
    if (shown++ > 0) text << ", ";
    if (i == j) {
      text << "trial " << indices[i] << " (seed " << TrialSeed(seed_first, indices[i]) << ")";
    } else {
      text << "trials " << indices[i] << ".." << indices[j] << " (seeds "
           << TrialSeed(seed_first, indices[i]) << ".." << TrialSeed(seed_first, indices[j]) << ")";
    }
    i = j + 1;
  }
  return text.str();
}

std::string ShardText(const CampaignShard& shard) {
  return std::to_string(shard.index) + "/" + std::to_string(shard.count);
}

Input OpenInput(const std::filesystem::path& path) {
  Input input;
  input.path = path;
  input.label = path.string();
  try {
    TrialDatabase::Options read_only;
    read_only.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase database(path, read_only);
    const std::vector<CampaignRecord> campaigns = database.Campaigns();
    if (campaigns.size() != 1) {
      std::string ids;
      for (const CampaignRecord& c : campaigns)
        ids += (ids.empty() ? "" : ", ") + std::to_string(c.id);
      Fail(input.label + ": holds " + std::to_string(campaigns.size()) + " campaigns" +
           (ids.empty() ? "" : " (" + ids + ")") +
           "; a shard database holds exactly one (`sortie run --shard K/N --db NEW.db`)");
    }
    input.campaign = campaigns[0];
  } catch (const TrialDatabaseError& error) {
    Fail(error.what());
  }
  input.db =
      std::make_unique<Connection>(FileUri(path, "?mode=ro"), SQLITE_OPEN_READONLY, input.label);
  input.shard = ReadCampaignShard(path, input.campaign.id);
  for (const Row& row :
       input.db->Query("SELECT trial_index, seed FROM trials WHERE campaign_id = ?1 ORDER BY "
                       "trial_index",
                       {input.campaign.id})) {
    const std::string row_text = input.label + ": trials row (campaign_id " +
                                 std::to_string(input.campaign.id) + ", trial_index " +
                                 row[0].Show() + "): ";
    input.trials.emplace_back(IntegerCell<int>(row[0], row_text + "trial_index"),
                              IntegerCell<std::int64_t>(row[1], row_text + "seed"));
  }
  return input;
}

std::string SchemaOf(Connection& db) {
  std::string schema = "user_version " + std::to_string(db.QueryInt("PRAGMA user_version")) + "\n";
  for (const Row& row :
       db.Query("SELECT type, name, coalesce(sql, '') FROM sqlite_schema WHERE name NOT LIKE "
                "'sqlite_%' AND name <> ?1 AND name <> ?2 ORDER BY type, name",
                {std::string(kShardTable), std::string(kClaimTable)})) {
    schema += row[0].bytes + " " + row[1].bytes + ": " + row[2].bytes + "\n";
  }
  return schema;
}

// Every column but id / created of the campaign rows, by name.
void CompareCampaigns(Input& first, Input& other) {
  std::vector<std::string> names_first, names_other;
  const std::vector<Row> a =
      first.db->Query("SELECT * FROM campaigns WHERE id = ?1", {first.campaign.id}, &names_first);
  const std::vector<Row> b =
      other.db->Query("SELECT * FROM campaigns WHERE id = ?1", {other.campaign.id}, &names_other);
  if (a.size() != 1 || b.size() != 1 || names_first != names_other) {
    Fail(other.label + ": its campaigns table differs in shape from " + first.label + "'s");
  }
  for (std::size_t c = 0; c < names_first.size(); ++c) {
    if (IgnoredColumn(names_first[c])) continue;
    if (a[0][c] != b[0][c]) {
      Fail(other.label + ": not a shard of the same campaign as " + first.label + ": campaigns." +
           names_first[c] + " is " + b[0][c].Show() + ", not " + a[0][c].Show());
    }
  }
}

// Rows of a table that is not keyed by trial, for one campaign (or all rows when the table has no
// campaign_id), without the ignored columns, in a canonical order.
std::vector<Row> ContentRows(Input& input, const std::string& table,
                             const std::vector<std::string>& columns) {
  std::string select, order;
  bool by_campaign = false;
  int selected = 0;
  for (const std::string& column : columns) {
    if (column == "campaign_id") by_campaign = true;
    if (IgnoredColumn(column)) continue;
    select += (select.empty() ? "" : ", ") + Quoted(column);
    order += (order.empty() ? "" : ", ") + std::to_string(++selected);
  }
  std::string sql =
      "SELECT " + (selected == 0 ? std::string("count(*)") : select) + " FROM " + Quoted(table);
  if (by_campaign) sql += " WHERE campaign_id = ?1";
  if (selected > 0) sql += " ORDER BY " + order;
  return by_campaign ? input.db->Query(sql, {input.campaign.id}) : input.db->Query(sql);
}

// Every trial index of the campaign in exactly one input, each with its campaign seed.
void CheckCoverage(const std::vector<Input>& inputs) {
  const CampaignRecord& campaign = inputs[0].campaign;
  const int total = campaign.trial_count;
  std::vector<int> owner(static_cast<std::size_t>(std::max(0, total)), -1);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const Input& input = inputs[k];
    std::optional<TrialRange> range;
    if (input.shard) range = ShardTrials(total, *input.shard);
    for (const auto& [index, seed] : input.trials) {
      if (index < 0 || index >= total) {
        Fail(input.label + ": holds trial " + std::to_string(index) + ", outside the campaign's " +
             std::to_string(total) + " trials");
      }
      if (static_cast<std::uint64_t>(seed) != TrialSeed(campaign.seed_first, index)) {
        Fail(input.label + ": trial " + std::to_string(index) + " has seed " +
             std::to_string(static_cast<std::uint64_t>(seed)) + ", not the campaign's " +
             std::to_string(TrialSeed(campaign.seed_first, index)));
      }
      if (range && (index < range->first || index >= range->end)) {
        Fail(input.label + ": shard " + ShardText(*input.shard) + " holds trial " +
             std::to_string(index) + ", outside its slice (trials " + std::to_string(range->first) +
             ".." + std::to_string(range->end - 1) + ")");
      }
      int& seen = owner[static_cast<std::size_t>(index)];
      if (seen >= 0) {
        Fail("trial " + std::to_string(index) + " (seed " +
             std::to_string(TrialSeed(campaign.seed_first, index)) + ") is in both " +
             inputs[static_cast<std::size_t>(seen)].label + " and " + input.label +
             ": duplicated seeds; give each shard once");
      }
      seen = static_cast<int>(k);
    }
  }
  std::vector<int> missing;
  for (int index = 0; index < total; ++index) {
    if (owner[static_cast<std::size_t>(index)] < 0) missing.push_back(index);
  }
  if (missing.empty()) return;
  std::string message = "seeds missing: " + Ranges(missing, campaign.seed_first) + " of campaign " +
                        campaign.mission_name + " are in none of the inputs";
  // Name the shards that would hold them: not given, or given but not finished.
  std::optional<int> count;
  for (const Input& input : inputs) {
    if (input.shard) count = input.shard->count;
  }
  if (count) {
    std::string absent, incomplete;
    for (int k = 1; k <= *count; ++k) {
      const TrialRange range = ShardTrials(total, {k, *count});
      const bool lacks = std::any_of(missing.begin(), missing.end(), [&](int index) {
        return index >= range.first && index < range.end;
      });
      if (!lacks) continue;
      const auto given = std::find_if(inputs.begin(), inputs.end(), [&](const Input& input) {
        return input.shard && input.shard->index == k;
      });
      std::string& list = given == inputs.end() ? absent : incomplete;
      list += (list.empty() ? "" : ", ") +
              (given == inputs.end() ? ShardText({k, *count})
                                     : given->label + " (shard " + ShardText({k, *count}) + ")");
    }
    if (!absent.empty()) message += "; shards not given: " + absent;
    if (!incomplete.empty()) {
      message += "; unfinished (complete with `sortie run --resume --db FILE`): " + incomplete;
    }
  }
  Fail(message);
}

// Removes the merge's temporary file (and sqlite's side files) unless released.
class TemporaryFile {
 public:
  explicit TemporaryFile(std::filesystem::path path) : path_(std::move(path)) {}
  ~TemporaryFile() {
    if (!armed_) return;
    std::error_code ignored;
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::filesystem::remove(path_.string() + suffix, ignored);
    }
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  void Arm() { armed_ = true; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool armed_ = false;
};

}  // namespace

void RecordCampaignShard(const std::filesystem::path& path, std::int64_t campaign_id,
                         const CampaignShard& shard) {
  Connection db(FileUri(path, ""), SQLITE_OPEN_READWRITE, path.string());
  const std::int64_t trial_count =
      db.QueryInt("SELECT trial_count FROM campaigns WHERE id = ?1", {campaign_id});
  const TrialRange range = ShardTrials(static_cast<int>(trial_count), shard);
  db.Exec(kShardTableSql);
  db.Exec(
      "INSERT INTO campaign_shards (campaign_id, shard, shard_count, trial_first, trial_end) "
      "VALUES (?1, ?2, ?3, ?4, ?5)",
      {campaign_id, std::int64_t{shard.index}, std::int64_t{shard.count}, std::int64_t{range.first},
       std::int64_t{range.end}});
  db.Close();
}

std::optional<CampaignShard> ReadCampaignShard(const std::filesystem::path& path,
                                               std::int64_t campaign_id) {
  Connection db(FileUri(path, "?mode=ro"), SQLITE_OPEN_READONLY, path.string());
  if (!db.HasTable(kShardTable)) return std::nullopt;
  const std::vector<Row> rows = db.Query(
      "SELECT shard, shard_count FROM campaign_shards WHERE campaign_id = ?1", {campaign_id});
  if (rows.empty()) return std::nullopt;
  const std::string where =
      path.string() + ": campaign_shards row of campaign " + std::to_string(campaign_id) + ": ";
  return CampaignShard{IntegerCell<int>(rows[0][0], where + "shard"),
                       IntegerCell<int>(rows[0][1], where + "shard_count")};
}

MergeReport MergeCampaignShards(const std::filesystem::path& output,
                                const std::vector<std::filesystem::path>& inputs_paths) {
  if (inputs_paths.empty()) Fail("no input databases to merge");
  std::error_code error;
  if (std::filesystem::symlink_status(output, error).type() !=
      std::filesystem::file_type::not_found) {
    Fail(output.string() +
         ": already exists; sortie merge writes only a new file (choose another name)");
  }

  const std::filesystem::path directory =
      output.has_parent_path() ? output.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(directory, error)) {
    Fail(output.string() + ": no such directory " + directory.string());
  }

  std::vector<Input> inputs;
  for (const std::filesystem::path& path : inputs_paths) {
    for (const Input& earlier : inputs) {
      if (std::filesystem::equivalent(earlier.path, path, error)) {
        Fail(path.string() + ": given twice (as " + earlier.label + ")");
      }
    }
    inputs.push_back(OpenInput(path));
  }

  // Same schema, same campaign, same campaign-level content.
  Input& first = inputs[0];
  const std::string schema = SchemaOf(*first.db);
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    if (SchemaOf(*inputs[k].db) != schema) {
      Fail(inputs[k].label + ": another schema than " + first.label +
           "'s (written by another sortie version); merge shards of one sortie");
    }
    CompareCampaigns(first, inputs[k]);
  }
  std::vector<std::string> trial_tables;
  std::map<std::string, std::vector<std::string>> columns_of;
  for (const Row& row : first.db->Query(
           "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
           "ORDER BY name")) {
    const std::string& table = row[0].bytes;
    if (table == "campaigns" || table == "meta" || table == kShardTable || table == kClaimTable) {
      continue;
    }
    const std::vector<std::string> columns = first.db->Columns(table);
    columns_of[table] = columns;
    const bool by_campaign =
        std::find(columns.begin(), columns.end(), "campaign_id") != columns.end();
    const bool by_trial = std::find(columns.begin(), columns.end(), "trial_index") != columns.end();
    if (by_trial && !by_campaign) {
      Fail(first.label + ": table " + table +
           " is keyed by trial_index but not campaign_id; this sortie cannot merge it");
    }
    if (by_trial) {
      trial_tables.push_back(table);
      continue;
    }
    const std::vector<Row> expected = ContentRows(first, table, columns);
    for (std::size_t k = 1; k < inputs.size(); ++k) {
      if (ContentRows(inputs[k], table, columns) != expected) {
        Fail(inputs[k].label + ": not a shard of the same campaign as " + first.label +
             ": the rows of table " + table + " differ");
      }
    }
  }

  // Recorded shards: one N, each K once.
  std::map<int, std::string> shard_files;
  for (const Input& input : inputs) {
    if (!input.shard) continue;
    if (input.shard->count != first.shard.value_or(*input.shard).count) {
      Fail(input.label + ": shard " + ShardText(*input.shard) + ", but " + first.label +
           " is shard " + ShardText(*first.shard) + ": shards of one split have one N");
    }
    const auto [it, inserted] = shard_files.emplace(input.shard->index, input.label);
    if (!inserted) {
      Fail(input.label + " and " + it->second + " are both shard " + ShardText(*input.shard));
    }
  }
  CheckCoverage(inputs);

  // Write a copy of the first input beside OUT, add the other inputs' trials, link it into place.
  TemporaryFile temporary(
      directory / ("." + output.filename().string() + ".merging-" + std::to_string(::getpid())));
  if (std::filesystem::symlink_status(temporary.path(), error).type() !=
      std::filesystem::file_type::not_found) {
    Fail(temporary.path().string() + ": exists (left by an earlier merge?); remove it and retry");
  }
  temporary.Arm();
  first.db->Exec("VACUUM INTO ?1", {temporary.path().string()});
  {
    Connection out(FileUri(temporary.path(), ""), SQLITE_OPEN_READWRITE, output.string());
    out.Exec("PRAGMA foreign_keys = OFF");
    if (out.HasTable(kShardTable)) out.Exec(std::string("DROP TABLE ") + kShardTable);
    if (out.HasTable(kClaimTable)) out.Exec(std::string("DELETE FROM ") + kClaimTable);
    for (std::size_t k = 1; k < inputs.size(); ++k) {
      out.Exec("ATTACH DATABASE ?1 AS shard", {FileUri(inputs[k].path, "?mode=ro")});
      out.Exec("BEGIN IMMEDIATE");
      for (const std::string& table : trial_tables) {
        std::string names, values;
        for (const std::string& column : columns_of[table]) {
          names += (names.empty() ? "" : ", ") + Quoted(column);
          values +=
              (values.empty() ? "" : ", ") + (column == "campaign_id" ? "?2" : Quoted(column));
        }
        out.Exec("INSERT INTO main." + Quoted(table) + " (" + names + ") SELECT " + values +
                     " FROM shard." + Quoted(table) + " WHERE campaign_id = ?1",
                 {inputs[k].campaign.id, first.campaign.id});
      }
      out.Exec("COMMIT");
      out.Exec("DETACH DATABASE shard");
    }
    if (!out.Query("PRAGMA foreign_key_check").empty()) {
      Fail(output.string() + ": the merged rows break a foreign key (a bug in sortie merge)");
    }
    const std::int64_t trials =
        out.QueryInt("SELECT count(*) FROM trials WHERE campaign_id = ?1", {first.campaign.id});
    if (trials != first.campaign.trial_count) {
      Fail(output.string() + ": merged " + std::to_string(trials) + " trials, expected " +
           std::to_string(first.campaign.trial_count) + " (a bug in sortie merge)");
    }
    out.Query("PRAGMA journal_mode = WAL");
    out.Close();
  }
  // link() fails rather than replace a file that appeared meanwhile.
  if (::link(temporary.path().c_str(), output.c_str()) != 0) {
    Fail(output.string() + ": cannot create: " + std::strerror(errno));
  }

  MergeReport report;
  report.campaign_id = first.campaign.id;
  report.trials = first.campaign.trial_count;
  report.inputs = static_cast<int>(inputs.size());
  return report;
}

}  // namespace sortie::app
