#include "app/cli/campaign_content.h"

#include <stdlib.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <system_error>

#include "app/trials/campaign_merge.h"
#include "app/trials/source_hash.h"

#ifndef SORTIE_VERSION
#error "SORTIE_VERSION is set by app/CMakeLists.txt"
#endif

namespace sortie::app {

namespace fs = std::filesystem;

std::string Canonical(const std::string& path) {
  std::error_code error;
  fs::path canonical = fs::weakly_canonical(fs::absolute(path), error);
  if (error) canonical = fs::absolute(path).lexically_normal();
  return canonical.string();
}

std::optional<double> ParseSampleRate(const std::string& text) {
  if (text == "off" || text == "0") return 0.0;
  char* end = nullptr;
  const double rate = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(rate > 0.0) || rate > 1000.0) return std::nullopt;
  return rate;
}

bool CollectCampaignFiles(const LoadedRun& loaded, const std::string& mission_path,
                          const std::string& faults_path, const std::string& events_path,
                          std::vector<CampaignFile>* files, std::string* error) {
  files->clear();
  const auto add = [&](const std::string& role, const std::string& path,
                       const std::optional<std::string>& known_text) {
    std::optional<std::string> text = known_text ? known_text : ReadWholeFile(path);
    if (!text) {
      *error = path + ": cannot read it again to record it in the campaign";
      return false;
    }
    files->push_back(CampaignFile{role, Canonical(path), std::move(*text), ""});
    return true;
  };
  if (!add("mission", mission_path, loaded.mission_text)) return false;
  const std::vector<std::string>& sources = loaded.check.result.model->source_files;
  for (std::size_t i = 1; i < sources.size(); ++i) {
    if (!add("import", sources[i], std::nullopt)) return false;
  }
  if (!add("world", loaded.world_path, std::nullopt)) return false;
  if (loaded.world.octomap && loaded.world.octomap->file) {
    if (!add("octomap", loaded.world.octomap->file->string(), std::nullopt)) return false;
  }
  if (!faults_path.empty() && !add("faults", faults_path, loaded.faults_text)) return false;
  if (!events_path.empty() && !add("events", events_path, std::nullopt)) return false;
  return true;
}

std::string RunParametersJson(const TrialSetup& setup, bool monitored) {
  return "{\"max_time\":" + JsonNumber(setup.max_sim_time) +
         ",\"safe_wait_limit\":" + JsonNumber(setup.safe_wait_limit) +
         ",\"control_rate_hz\":" + JsonNumber(setup.robot.control_rate_hz) +
         ",\"sample_rate\":" + JsonNumber(setup.sample_rate_hz) +
         ",\"monitor\":" + (monitored ? "true" : "false") + "}";
}

namespace {

// Builds a flat JSON object in the order of the Add calls.
class JsonObject {
 public:
  JsonObject& Add(const std::string& key, double value) { return Raw(key, JsonNumber(value)); }
  JsonObject& Add(const std::string& key, int value) { return Raw(key, std::to_string(value)); }
  JsonObject& Add(const std::string& key, const Eigen::Vector3d& value) {
    return Raw(key, "[" + JsonNumber(value.x()) + "," + JsonNumber(value.y()) + "," +
                        JsonNumber(value.z()) + "]");
  }
  JsonObject& Raw(const std::string& key, const std::string& json) {
    text_ += (text_.empty() ? "{" : ",") + JsonString(key) + ":" + json;
    return *this;
  }
  std::string Text() const { return text_.empty() ? "{}" : text_ + "}"; }

 private:
  std::string text_;
};

std::string PolynomialJson(const controllers::PolynomialReferenceConfig& p) {
  return JsonObject()
      .Add("max_speed", p.max_speed)
      .Add("max_yaw_rate", p.max_yaw_rate)
      .Add("min_duration", p.min_duration)
      .Add("max_acceleration", p.max_acceleration)
      .Text();
}

const char* RoleName(const std::string& role) {
  if (role == "mission") return "the mission";
  if (role == "import") return "the imported mission file";
  if (role == "world") return "the world";
  if (role == "octomap") return "the OctoMap file";
  if (role == "faults") return "the fault scenario";
  if (role == "events") return "the event script";
  return "the file";
}

}  // namespace

std::string ControllerConfigJson(const RobotSystemConfig& config) {
  const controllers::AccelerationControllerConfig& a = config.acceleration;
  const controllers::MpcQuadrotorControllerConfig& m = config.mpc;
  const controllers::ControllerStatusMonitorConfig& s = config.status;
  const controllers::ThrustGainEstimatorConfig& t = config.thrust_gain;
  const controllers::EulerBiasEstimatorConfig& e = config.euler_bias;
  const std::string acceleration = JsonObject()
                                       .Add("position_gain_xy", a.position_gain_xy)
                                       .Add("velocity_gain_xy", a.velocity_gain_xy)
                                       .Add("position_gain_z", a.position_gain_z)
                                       .Add("velocity_gain_z", a.velocity_gain_z)
                                       .Add("yaw_gain", a.yaw_gain)
                                       .Add("max_acceleration", a.max_acceleration)
                                       .Add("max_tilt", a.max_tilt)
                                       .Add("min_thrust", a.min_thrust)
                                       .Add("max_thrust", a.max_thrust)
                                       .Add("max_yaw_rate", a.max_yaw_rate)
                                       .Add("thrust_gain", a.thrust_gain)
                                       .Add("jerk_feedforward_time", a.jerk_feedforward_time)
                                       .Text();
  const std::string model =
      JsonObject()
          .Add("attitude_stiffness", m.model.attitude_stiffness)
          .Add("attitude_damping", m.model.attitude_damping)
          .Add("command_rate_feedforward", m.model.command_rate_feedforward)
          .Add("thrust_gain", m.model.thrust_gain)
          .Add("external_acceleration", m.model.external_acceleration)
          .Add("external_angular_acceleration", m.model.external_angular_acceleration)
          .Text();
  const std::string mpc = JsonObject()
                              .Raw("model", model)
                              .Add("horizon", m.horizon)
                              .Add("time_step", m.time_step)
                              .Add("iterations_per_tick", m.iterations_per_tick)
                              .Raw("stagewise_newton", m.stagewise_newton ? "true" : "false")
                              .Add("position_weight", m.position_weight)
                              .Add("velocity_weight", m.velocity_weight)
                              .Add("tilt_weight", m.tilt_weight)
                              .Add("yaw_weight", m.yaw_weight)
                              .Add("euler_rate_weight", m.euler_rate_weight)
                              .Add("command_weight", m.command_weight)
                              .Add("thrust_weight", m.thrust_weight)
                              .Add("euler_rate_command_weight", m.euler_rate_command_weight)
                              .Add("terminal_factor", m.terminal_factor)
                              .Add("min_thrust", m.min_thrust)
                              .Add("max_thrust", m.max_thrust)
                              .Add("max_euler_rate_command", m.max_euler_rate_command)
                              .Add("max_yaw_rate", m.max_yaw_rate)
                              .Add("hold_time", m.hold_time)
                              .Text();
  const std::string status = JsonObject()
                                 .Add("position_tolerance", s.position_tolerance)
                                 .Add("velocity_tolerance", s.velocity_tolerance)
                                 .Add("yaw_tolerance", s.yaw_tolerance)
                                 .Add("settle_time", s.settle_time)
                                 .Add("divergence_position_error", s.divergence_position_error)
                                 .Add("divergence_time", s.divergence_time)
                                 .Add("persistent_error_position", s.persistent_error_position)
                                 .Add("persistent_error_time", s.persistent_error_time)
                                 .Add("max_saturation_time", s.max_saturation_time)
                                 .Text();
  const std::string thrust_gain = JsonObject()
                                      .Add("initial_thrust_gain", t.initial_thrust_gain)
                                      .Add("mixing_gain", t.mixing_gain)
                                      .Add("pickup_mixing_gain", t.pickup_mixing_gain)
                                      .Add("pickup_duration", t.pickup_duration)
                                      .Add("min_thrust_gain", t.min_thrust_gain)
                                      .Add("max_thrust_gain", t.max_thrust_gain)
                                      .Add("command_delay_steps", t.command_delay_steps)
                                      .Add("min_thrust_command", t.min_thrust_command)
                                      .Text();
  const std::string euler_bias = JsonObject()
                                     .Add("mixing_gain", e.mixing_gain)
                                     .Add("max_bias", e.max_bias)
                                     .Add("min_thrust_fraction", e.min_thrust_fraction)
                                     .Text();
  return JsonObject()
      .Raw("tracker", JsonString(TrackingControllerName(config.tracking_controller)))
      .Add("control_rate_hz", config.control_rate_hz)
      .Raw("acceleration", acceleration)
      .Raw("mpc", mpc)
      .Raw("status", status)
      .Raw("thrust_gain", thrust_gain)
      .Raw("euler_bias", euler_bias)
      .Raw("polynomial", PolynomialJson(config.polynomial))
      .Raw("approach_polynomial", PolynomialJson(config.approach_polynomial))
      .Add("integral_gain", config.integral_gain)
      .Add("max_integral_acceleration", config.max_integral_acceleration)
      .Add("marker_filter_gain", config.marker_filter_gain)
      .Add("servo_replan_distance", config.servo_replan_distance)
      .Add("mocap_timeout", config.mocap_timeout)
      .Add("marker_timeout", config.marker_timeout)
      .Text();
}

std::string ShortHash(const std::string& sha256) { return sha256.substr(0, 12) + "..."; }

std::vector<std::string> ChangedCampaignFiles(const std::vector<CampaignFile>& recorded) {
  std::vector<std::string> changes;
  for (const CampaignFile& file : recorded) {
    const std::string then = file.sha256.empty() ? Sha256Hex(file.content) : file.sha256;
    const std::optional<std::string> text = ReadWholeFile(file.path);
    if (!text) {
      changes.push_back(std::string(RoleName(file.role)) + " " + file.path +
                        " cannot be read now (SHA-256 " + ShortHash(then) +
                        " when the campaign was created)");
    } else if (const std::string now = Sha256Hex(*text); now != then) {
      changes.push_back(std::string(RoleName(file.role)) + " " + file.path +
                        " changed since the campaign was created (SHA-256 " + ShortHash(then) +
                        " then, " + ShortHash(now) + " now)");
    }
  }
  return changes;
}

std::vector<std::string> CampaignFileListDifferences(const std::vector<CampaignFile>& recorded,
                                                     const std::vector<CampaignFile>& now) {
  const auto same = [](const CampaignFile& a, const CampaignFile& b) {
    return a.role == b.role && a.path == b.path && a.content == b.content;
  };
  // Each file of one list that the other has not got alike, named by the way it differs.
  struct Direction {
    const std::vector<CampaignFile>& files;
    const std::vector<CampaignFile>& other;
    const char* reads;
    const char* campaign;
  };
  const Direction directions[] = {
      {now, recorded, "now also reads ", "), which the campaign did not"},
      {recorded, now, "no longer reads ", "), which the campaign did"}};
  std::vector<std::string> differences;
  for (const Direction& direction : directions) {
    for (const CampaignFile& file : direction.files) {
      if (std::none_of(direction.other.begin(), direction.other.end(),
                       [&](const CampaignFile& other) { return same(other, file); })) {
        differences.push_back(direction.reads + std::string(RoleName(file.role)) + " " + file.path +
                              " (SHA-256 " + ShortHash(Sha256Hex(file.content)) +
                              direction.campaign);
      }
    }
  }
  return differences;
}

namespace {

std::string RolePath(const std::vector<CampaignFile>& files, const std::string& role) {
  for (const CampaignFile& file : files) {
    if (file.role == role) return file.path;
  }
  return "";
}

std::string RateText(double rate_hz) { return rate_hz > 0.0 ? JsonNumber(rate_hz) : "off"; }

// Where two JSON texts differ, as "KEY: RECORDED then, NOW now" per difference (JSON pointer
// keys, e.g. "/acceleration/position_gain_xy"); the texts themselves when one does not parse.
std::vector<std::string> JsonDifferences(const std::string& recorded, const std::string& now) {
  const nlohmann::json then_json = nlohmann::json::parse(recorded, nullptr, false);
  const nlohmann::json now_json = nlohmann::json::parse(now, nullptr, false);
  if (then_json.is_discarded() || now_json.is_discarded()) {
    return {recorded + " then, " + now + " now"};
  }
  std::vector<std::string> differences;
  for (const nlohmann::json& operation : nlohmann::json::diff(then_json, now_json)) {
    const std::string path = operation.at("path").get<std::string>();
    const nlohmann::json::json_pointer pointer(path);
    const std::string before = then_json.contains(pointer) ? then_json.at(pointer).dump() : "none";
    const std::string after = now_json.contains(pointer) ? now_json.at(pointer).dump() : "none";
    differences.push_back(path + ": " + before + " then, " + after + " now");
  }
  return differences;
}

}  // namespace

std::optional<ResumedCampaign> ReadResumedCampaign(const std::string& db_path, std::int64_t asked,
                                                   std::ostream& err) {
  ResumedCampaign campaign;
  int schema = 0;
  try {
    TrialDatabase::Options read_only;
    read_only.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase reader(db_path, read_only);
    const std::int64_t id = asked > 0 ? asked : reader.LatestCampaign().value_or(0);
    if (id == 0) {
      err << "sortie run: " << db_path << ": no campaign to resume\n";
      return std::nullopt;
    }
    campaign.record = reader.ReadCampaign(id);
    campaign.files = reader.CampaignFiles(id);
    campaign.parameters = reader.CampaignParameters(id);
    schema = reader.schema_version();
    campaign.shard = ReadCampaignShard(db_path, id);  // issue 22
  } catch (const TrialDatabaseError& error) {
    err << "sortie run: " << DatabaseErrorText(db_path, error) << "\n";
    return std::nullopt;
  } catch (const std::runtime_error& error) {  // CampaignMergeError: a malformed shard record
    err << "sortie run: " << db_path << ": " << error.what() << "\n";
    return std::nullopt;
  }
  const std::int64_t id = campaign.record.id;
  campaign.mission_path = RolePath(campaign.files, "mission");
  campaign.world_path = RolePath(campaign.files, "world");
  campaign.faults_path = RolePath(campaign.files, "faults");
  campaign.events_path = RolePath(campaign.files, "events");
  if (!campaign.record.content_recorded || campaign.mission_path.empty() ||
      campaign.world_path.empty()) {
    err << "sortie run: campaign " << id << " of " << db_path << " was created by sortie "
        << campaign.record.sortie_version
        << (schema < 2 ? " in a version-1 database" : " without its input files")
        << ", so it did not record its inputs by content: nothing shows that resuming it would "
           "run the same campaign, so it is not resumed. Its committed trials stay as they are "
           "(sortie stats "
        << db_path << " --campaign " << id
        << "); run the missing ones as a new campaign (docs/database.md)\n";
    return std::nullopt;
  }
  return campaign;
}

bool ResumeOptionsAgree(const ResumedCampaign& campaign,
                        const boost::program_options::variables_map& values, std::ostream& err) {
  const CampaignRecord& record = campaign.record;
  bool agree = true;
  const auto differs = [&](const std::string& what, const std::string& recorded,
                           const std::string& given) {
    err << "sortie run: campaign " << record.id << " was run with " << what << " '" << recorded
        << "', not '" << given << "'; refusing to mix results\n";
    agree = false;
  };
  const auto given = [&](const char* option) {
    return values.count(option) > 0 && !values[option].defaulted();
  };
  const auto path_option = [&](const char* option, const char* what, const std::string& recorded) {
    if (!given(option)) return;
    const std::string path = values[option].as<std::string>();
    if (Canonical(path) != recorded) differs(what, recorded, path);
  };
  path_option("mission", "mission", campaign.mission_path);
  path_option("world", "world", campaign.world_path);
  path_option("faults", "fault scenario", campaign.faults_path);
  path_option("events", "event script", campaign.events_path);
  if (values.count("no-faults") > 0 && !campaign.faults_path.empty()) {
    differs("fault scenario", campaign.faults_path, "--no-faults");
  }
  if (given("engine") && values["engine"].as<std::string>() != record.engine) {
    differs("engine", record.engine, values["engine"].as<std::string>());
  }
  if (given("controller") && values["controller"].as<std::string>() != record.controller) {
    differs("controller", record.controller, values["controller"].as<std::string>());
  }
  if (given("max-time") && values["max-time"].as<double>() != record.max_time) {
    differs("--max-time", JsonNumber(record.max_time), JsonNumber(values["max-time"].as<double>()));
  }
  if (given("samples")) {
    const std::string text = values["samples"].as<std::string>();
    const std::optional<double> rate = ParseSampleRate(text);
    if (!rate || *rate != record.sample_rate)
      differs("--samples", RateText(record.sample_rate), text);
  }
  if (given("seed")) {
    const std::string text = values["seed"].as<std::string>();
    std::uint64_t seed = 0;
    const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), seed);
    if (status != std::errc() || end != text.data() + text.size() || seed != record.seed_first) {
      differs("--seed", std::to_string(record.seed_first), text);
    }
  }
  if (given("trials") && values["trials"].as<int>() != record.trial_count) {
    differs("--trials", std::to_string(record.trial_count),
            std::to_string(values["trials"].as<int>()));
  }
  if (given("shard")) {  // issue 22: a shard resumes its own slice
    std::string error;
    const std::optional<CampaignShard> shard =
        ParseCampaignShard(values["shard"].as<std::string>(), &error);
    if (shard != campaign.shard) {
      err << "sortie run: campaign " << record.id << " was run as "
          << (campaign.shard ? "shard " + std::to_string(campaign.shard->index) + "/" +
                                   std::to_string(campaign.shard->count)
                             : std::string("a whole campaign"))
          << ", not --shard " << values["shard"].as<std::string>() << "; refusing to mix results\n";
      agree = false;
    }
  }
  return agree;
}

bool ResumedSettingsAgree(const ResumedCampaign& campaign, const TrialSetup& setup,
                          std::ostream& err) {
  const CampaignRecord& record = campaign.record;
  std::vector<std::string> reasons;
  if (record.sortie_version != SORTIE_VERSION) {
    reasons.push_back("it was run by sortie " + record.sortie_version + ", this is sortie " +
                      SORTIE_VERSION);
  }
  if (!record.sortie_source.empty() && record.sortie_source != SortieSourceHash()) {
    reasons.push_back("it was run by a build of source " + ShortHash(record.sortie_source) +
                      ", this sortie was built from source " +
                      ShortHash(std::string(SortieSourceHash())) +
                      " (other code may give other results)");
  }
  // The settings recorded as JSON, compared key by key. An empty controller configuration: a
  // campaign of a sortie that did not record it yet (the source hash above covers it).
  struct RecordedJson {
    const std::string& recorded;
    std::string now;
    const char* differ;
    bool recorded_by_every_version;
  };
  const RecordedJson settings[] = {
      {record.parameters, RunParametersJson(setup, /*monitored=*/false),
       "its run parameters differ: ", true},
      {record.controller_config, ControllerConfigJson(setup.robot),
       "its controller configuration differs: ", false}};
  for (const RecordedJson& setting : settings) {
    if (setting.recorded.empty() && !setting.recorded_by_every_version) continue;
    for (const std::string& difference : JsonDifferences(setting.recorded, setting.now)) {
      reasons.push_back(setting.differ + difference);
    }
  }
  if (reasons.empty()) return true;
  RefuseResume(campaign, reasons, err);
  return false;
}

void RefuseResume(const ResumedCampaign& campaign, const std::vector<std::string>& reasons,
                  std::ostream& err) {
  for (const std::string& reason : reasons) {
    err << "sortie run: campaign " << campaign.record.id << ": " << reason << "\n";
  }
  err << "sortie run: campaign " << campaign.record.id
      << " not resumed: its remaining trials would not run as its committed ones did, mixing "
         "results; restore what changed, or start a new campaign\n";
}

MaterializedCampaign::MaterializedCampaign(const std::vector<CampaignFile>& files) {
  std::string pattern = (fs::temp_directory_path() / "sortie-replay-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary folder for the campaign's files");
  }
  root_ = pattern;
  for (const CampaignFile& file : files) {
    // Only the recorded absolute path, below our root: never a '..' that would leave it.
    const fs::path relative = fs::path(file.path).lexically_normal().relative_path();
    for (const fs::path& part : relative) {
      if (part == "..") throw std::runtime_error(file.path + ": recorded path leaves its root");
    }
    const fs::path target = root_ / relative;
    std::error_code error;
    fs::create_directories(target.parent_path(), error);
    std::ofstream out(target, std::ios::binary | std::ios::trunc);
    out.write(file.content.data(), static_cast<std::streamsize>(file.content.size()));
    if (error || !out) throw std::runtime_error(target.string() + ": cannot write");
    written_.emplace_back(file.role, target);
  }
}

MaterializedCampaign::~MaterializedCampaign() {
  std::error_code error;
  fs::remove_all(root_, error);
}

std::string MaterializedCampaign::PathOf(const std::string& role) const {
  for (const auto& [r, path] : written_) {
    if (r == role) return path.string();
  }
  return "";
}

}  // namespace sortie::app
