// `sortie plot DB TRIAL -o DIR`: a stored trial's time series as SVG figures (issue 21), with the
// mission's states shaded along the time axis:
//   trial_C_T_position.svg     x, y, z (m) and yaw (rad) against the reference
//   trial_C_T_thrust_gain.svg  the thrust-gain estimate (6.7)-(6.9) and the roll/pitch biases
//   trial_C_T_commands.svg     roll and pitch (rad), yaw rate (rad/s), thrust (0-100), arm (rad)
// DIR is created if its parent exists; existing figures are refused unless --force.
#include <filesystem>
#include <fstream>
#include <ostream>

#include "app/cli/campaign_option.h"
#include "app/cli/command_options.h"
#include "app/stats/svg_plot.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

// The time series of `field` of `channel` (empty line when the trial lacks it).
TimeSeriesLine Series(const TrialSamples& samples, const char* channel, const char* field,
                      std::string label, bool dashed = false) {
  TimeSeriesLine line{std::move(label), {}, {}, dashed};
  const SampleChannel* time = samples.Find("time");
  const SampleChannel* c = samples.Find(channel);
  if (time == nullptr || c == nullptr) return line;
  const auto f = c->FindField(field);
  if (!f) return line;
  for (std::int64_t k = 0; k < c->count && k < time->count; ++k) {
    line.t.push_back(time->At(0, k));
    line.v.push_back(c->At(*f, k));
  }
  return line;
}

// The states the mission was in, from the stored trace: from each entry to the next one.
std::vector<TimeBand> StateBands(const std::vector<dsl::TraceRecord>& trace, double end) {
  std::vector<TimeBand> bands;
  for (const dsl::TraceRecord& record : trace) {
    const bool entered = (record.kind == dsl::TraceRecord::Kind::kFired && !record.to.empty()) ||
                         (record.kind == dsl::TraceRecord::Kind::kNote &&
                          record.event == "started" && !record.to.empty());
    if (!entered) continue;
    if (!bands.empty()) bands.back().end = record.time;
    bands.push_back({record.time, end, record.to});
  }
  return bands;
}

}  // namespace

int PlotCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("db", po::value<std::string>(), "trial database file")(
      "trial", po::value<int>(), "trial index within the campaign (0-based)")(
      "campaign", po::value<std::int64_t>(), "campaign id (default: the latest)")(
      "output,o", po::value<std::string>(), "directory for the figures")(
      "force", "overwrite figures that exist");
  po::positional_options_description positional;
  positional.add("db", 1).add("trial", 1);
  const auto parsed =
      ParseCommandOptions(context, "plot", "DB TRIAL -o DIR [--campaign ID]", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const po::variables_map& values = parsed->values;
  if (values.count("db") == 0 || values.count("trial") == 0 || values.count("output") == 0) {
    context.err << "sortie plot: give a database, a TRIAL index and -o DIR\n";
    return kExitUsage;
  }
  const std::string db_path = values["db"].as<std::string>();
  const int trial_index = values["trial"].as<int>();
  const fs::path directory = values["output"].as<std::string>();
  try {
    TrialDatabase::Options read_only;
    read_only.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase database(db_path, read_only);
    const std::optional<std::int64_t> campaign =
        CampaignToRead(database, values, "plot", context.err);
    if (!campaign) return kExitUsage;
    const std::int64_t campaign_id = *campaign;
    const auto stored = database.ReadTrial(campaign_id, trial_index);
    if (!stored) {
      context.err << "sortie plot: campaign " << campaign_id << " has no trial " << trial_index
                  << "\n";
      return kExitUsage;
    }
    const TrialSamples& s = stored->result.samples;
    if (s.empty()) {
      context.err << "sortie plot: campaign " << campaign_id << " trial " << trial_index
                  << " has no samples (run with --samples"
                  << (database.schema_version() < 2 ? "; this database's schema predates them" : "")
                  << ")\n";
      return kExitUsage;
    }
    const std::vector<TimeBand> bands = StateBands(stored->result.trace, stored->result.sim_time);
    const std::string what = "campaign " + std::to_string(campaign_id) + ", trial " +
                             std::to_string(trial_index) + " (seed " +
                             std::to_string(stored->seed) + ")";
    const std::string time_label = "mission time (s)";
    std::vector<std::pair<std::string, std::string>> figures;
    figures.emplace_back(
        "position",
        TimeSeriesFigureSvg(
            "Position and yaw against the reference: " + what, time_label,
            {{"x",
              "x (m)",
              {Series(s, "pose", "x", "estimate"), Series(s, "reference", "x", "reference", true)}},
             {"y",
              "y (m)",
              {Series(s, "pose", "y", "estimate"), Series(s, "reference", "y", "reference", true)}},
             {"z",
              "z (m)",
              {Series(s, "pose", "z", "estimate"), Series(s, "reference", "z", "reference", true)}},
             {"yaw",
              "yaw (rad)",
              {Series(s, "pose", "yaw", "estimate"),
               Series(s, "reference", "yaw", "reference", true)}}},
            bands));
    figures.emplace_back(
        "thrust_gain",
        TimeSeriesFigureSvg("Estimates: " + what, time_label,
                            {{"thrust gain (6.7)-(6.9)",
                              "k_t (m/s² per unit)",
                              {Series(s, "estimates", "thrust_gain", "estimate k_t")}},
                             {"roll and pitch bias (6.10)-(6.11)",
                              "bias (rad)",
                              {Series(s, "estimates", "roll_bias", "roll bias"),
                               Series(s, "estimates", "pitch_bias", "pitch bias")}}},
                            bands));
    figures.emplace_back(
        "commands",
        TimeSeriesFigureSvg(
            "Commands: " + what, time_label,
            {{"attitude",
              "angle (rad)",
              {Series(s, "command", "roll", "roll"), Series(s, "command", "pitch", "pitch")}},
             {"yaw rate", "yaw rate (rad/s)", {Series(s, "command", "yaw_rate", "yaw rate")}},
             {"thrust", "thrust (0-100)", {Series(s, "command", "thrust", "thrust")}},
             {"arm",
              "joint angle (rad)",
              {Series(s, "arm", "shoulder_target", "shoulder target"),
               Series(s, "arm", "elbow_target", "elbow target"),
               Series(s, "arm", "shoulder", "shoulder", true),
               Series(s, "arm", "elbow", "elbow", true)}}},
            bands));

    std::error_code error;
    if (!fs::is_directory(directory, error)) {
      if (!fs::is_directory(directory.parent_path().empty() ? "." : directory.parent_path(),
                            error) ||
          !fs::create_directory(directory, error)) {
        context.err << "sortie plot: " << directory.string()
                    << ": cannot create it (its parent must exist)\n";
        return kExitUsage;
      }
    }
    const std::string stem =
        "trial_" + std::to_string(campaign_id) + "_" + std::to_string(trial_index) + "_";
    for (const auto& [name, svg] : figures) {
      const fs::path path = directory / (stem + name + ".svg");
      if (fs::exists(fs::symlink_status(path, error)) && values.count("force") == 0) {
        context.err << "sortie plot: " << path.string()
                    << " exists; refusing to overwrite it (--force)\n";
        return kExitUsage;
      }
    }
    for (const auto& [name, svg] : figures) {
      const fs::path path = directory / (stem + name + ".svg");
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out << svg;
      out.close();
      if (!out) {
        context.err << "sortie plot: " << path.string() << ": cannot write\n";
        return kExitUsage;
      }
      context.out << path.string() << "\n";
    }
    return kExitOk;
  } catch (const TrialDatabaseError& e) {
    context.err << "sortie plot: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace sortie::app
