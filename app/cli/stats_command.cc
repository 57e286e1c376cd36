// `sortie stats [DB] [--campaign ID] [--compare ID2] [--format table|json|csv] [--plots DIR]
// [--list]`: Tables 6.3 and 6.4 and Figures 6.10 / 6.11 from a trial database (app/statistics.h).
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>
#include <sstream>

#include "app/cli/command_options.h"
#include "app/robot/robot_system.h"
#include "app/stats/statistics.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

namespace po = boost::program_options;

namespace {

// What each tracker of the table's campaigns contains, from this build's RobotSystemConfig (a
// campaign records no tracker configuration of its own: controller_config "" means the
// defaults). The integral action is an addition to the thesis's trackers and is said so.
void WriteTrackerNotes(std::ostream& out, const std::vector<CampaignStatistics>& campaigns) {
  const RobotSystemConfig config;
  const Eigen::Vector3d& k_i = config.integral_gain;
  const bool integral = config.max_integral_acceleration > 0.0 && k_i.cwiseAbs().maxCoeff() > 0.0;
  std::ostringstream addition;
  if (integral) {
    addition << " + integral action on the position error (not in the thesis): K_i = (" << k_i.x()
             << ", " << k_i.y() << ", " << k_i.z() << ") 1/s^3, bounded at "
             << config.max_integral_acceleration << " m/s^2";
  }
  std::set<std::string> seen;
  out << "\nTrackers (this build's defaults):\n";
  for (const CampaignStatistics& s : campaigns) {
    const std::string& name = s.campaign.controller;
    if (!seen.insert(name).second) continue;
    if (name == "acceleration") {
      out << "  acceleration  (6.1)-(6.6)" << (integral ? addition.str() : " exactly") << "\n";
    } else if (name == "mpc") {
      out << "  mpc           MPC of §6.3.2, one solve every " << config.mpc.time_step << " s"
          << (integral ? addition.str() + ", entering as the external acceleration a_e of (4.1)"
                       : std::string())
          << "\n";
    }
  }
}

// `--list`: an aligned table (each column as wide as its widest cell), or JSON.
void ListCampaigns(const TrialDatabase& database, bool json, std::ostream& out) {
  const std::vector<std::string> header = {"id",    "created",    "trials", "mission",
                                           "world", "controller", "engine", "faults"};
  std::vector<std::vector<std::string>> rows;
  if (json) out << "{\"campaigns\": [";
  bool first = true;
  for (const CampaignRecord& c : database.Campaigns()) {
    const CampaignCounts counts = database.Counts(c.id);
    if (json) {
      out << (first ? "\n" : ",\n") << "  {\"id\": " << c.id
          << ", \"created\": " << JsonString(c.created) << ", \"trials\": " << counts.trials
          << ", \"trials_planned\": " << c.trial_count << ", \"successes\": " << counts.successes
          << ", \"mission\": " << JsonString(c.mission_name)
          << ", \"world\": " << JsonString(c.world)
          << ", \"controller\": " << JsonString(c.controller)
          << ", \"engine\": " << JsonString(c.engine)
          << ", \"fault_scenario\": " << JsonString(c.fault_scenario_path) << "}";
      first = false;
      continue;
    }
    rows.push_back({std::to_string(c.id), c.created,
                    std::to_string(counts.trials) + "/" + std::to_string(c.trial_count),
                    c.mission_name, c.world, c.controller, c.engine,
                    c.fault_scenario_path.empty() ? "none" : c.fault_scenario_path});
  }
  if (json) {
    out << (first ? "]}\n" : "\n]}\n");
    return;
  }
  std::vector<std::size_t> widths;
  for (const std::string& h : header) widths.push_back(h.size());
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  const auto print = [&](const std::vector<std::string>& cells) {
    std::string line;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      // Numbers right-aligned (id, trials), text left-aligned.
      const std::string pad(widths[i] - cells[i].size(), ' ');
      line += (i == 0 || i == 2) ? pad + cells[i] : cells[i] + pad;
      if (i + 1 < cells.size()) line += "  ";
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << "\n";
  };
  print(header);
  for (const auto& row : rows) print(row);
}

}  // namespace

int StatsCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("database", po::value<std::string>()->default_value("sortie.db"),
                        "trial database (positional; default ./sortie.db)")(
      "campaign", po::value<std::int64_t>(), "campaign id (default: the latest)")(
      "compare", po::value<std::int64_t>(), "a second campaign id, shown side by side")(
      "format", po::value<std::string>()->default_value("table")->value_name("FORMAT"),
      "table, json, csv (one row per trial) or csv-metrics (one row per metric); --list: "
      "table or json")(
      "plots", po::value<std::string>(),
      "directory for figure_6_10_tracking_errors.svg and figure_6_11_pick_times.svg")(
      "force", "overwrite figure files in DIR even if sortie did not write them")(
      "list", "list the database's campaigns");
  po::positional_options_description positional;
  positional.add("database", 1);
  const auto parsed = ParseCommandOptions(
      context, "stats",
      "[DB] [--campaign ID] [--compare ID] [--format FORMAT] [--plots DIR] [--list]", options,
      positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const po::variables_map& values = parsed->values;

  const std::string format_name = values["format"].as<std::string>();
  StatisticsFormat format = StatisticsFormat::kTable;
  if (format_name == "json") {
    format = StatisticsFormat::kJson;
  } else if (format_name == "csv") {
    format = StatisticsFormat::kCsv;
  } else if (format_name == "csv-metrics") {
    format = StatisticsFormat::kCsvMetrics;
  } else if (format_name != "table") {
    context.err << "sortie stats: unknown format '" << format_name
                << "' (expected table, json, csv or csv-metrics)\n";
    return kExitUsage;
  }

  try {
    TrialDatabase::Options open;
    open.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase database(values["database"].as<std::string>(), open);
    if (values.count("list") > 0) {
      ListCampaigns(database, format == StatisticsFormat::kJson, context.out);
      return kExitOk;
    }
    std::int64_t campaign_id = 0;
    if (values.count("campaign") > 0) {
      campaign_id = values["campaign"].as<std::int64_t>();
    } else if (const auto latest = database.LatestCampaign()) {
      campaign_id = *latest;
    } else {
      context.err << "sortie stats: " << database.path().string()
                  << ": no campaigns yet (run `sortie run` first)\n";
      return kExitUsage;
    }
    std::vector<CampaignStatistics> statistics = {ComputeStatistics(database, campaign_id)};
    if (values.count("compare") > 0) {
      statistics.push_back(ComputeStatistics(database, values["compare"].as<std::int64_t>()));
    }
    if (format == StatisticsFormat::kCsv) {
      WriteTrialCsv(context.out, database, statistics);
    } else {
      WriteStatistics(context.out, statistics, format);
      if (format == StatisticsFormat::kTable) WriteTrackerNotes(context.out, statistics);
    }
    for (const std::string& warning : StatisticsWarnings(statistics)) {
      context.err << "sortie stats: warning: " << warning << "\n";
    }

    if (values.count("plots") > 0) {
      // One directory level is created (its parent must exist), never a tree (issue 17).
      const std::filesystem::path directory = values["plots"].as<std::string>();
      std::error_code error;
      if (!std::filesystem::is_directory(directory, error)) {
        const std::filesystem::path parent =
            directory.has_parent_path() ? directory.parent_path() : ".";
        if (!std::filesystem::is_directory(parent, error) ||
            !std::filesystem::create_directory(directory, error) || error) {
          context.err << "sortie stats: cannot create " << directory.string()
                      << (error ? ": " + error.message()
                                : std::string(": ") + parent.string() + " is not a directory")
                      << "\n";
          return kExitUsage;
        }
      }
      const bool force = values.count("force") > 0;
      const auto mark = [](const std::string& svg) {
        return "<!-- Drawn by `sortie stats` -->\n" + svg;
      };
      const std::filesystem::path errors_svg = directory / "figure_6_10_tracking_errors.svg";
      const std::filesystem::path times_svg = directory / "figure_6_11_pick_times.svg";
      if (!WriteOutputFile(errors_svg, mark(TrackingErrorSvg(statistics)), force, "stats",
                           context.err) ||
          !WriteOutputFile(times_svg, mark(PickTimeHistogramSvg(statistics)), force, "stats",
                           context.err)) {
        return kExitUsage;
      }
      context.err << "sortie stats: wrote " << errors_svg.string() << " and " << times_svg.string()
                  << "\n";
    }
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie stats: " << error.what() << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

}  // namespace sortie::app
