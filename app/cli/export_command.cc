// `sortie export DB TRIAL -o trial.mcap`: a stored trial as an MCAP file for Foxglove
// (app/cli/trial_export.h). An existing output file is refused unless --force.
#include <filesystem>
#include <fstream>
#include <ostream>

#include "app/cli/campaign_option.h"
#include "app/cli/command_options.h"
#include "app/cli/trial_export.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

namespace po = boost::program_options;

int ExportCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("db", po::value<std::string>(), "trial database file")(
      "trial", po::value<int>(), "trial index within the campaign (0-based)")(
      "campaign", po::value<std::int64_t>(), "campaign id (default: the latest)")(
      "output,o", po::value<std::string>(), "the MCAP file to write")(
      "force", "overwrite the output file if it exists");
  po::positional_options_description positional;
  positional.add("db", 1).add("trial", 1);
  const auto parsed = ParseCommandOptions(
      context, "export", "DB TRIAL -o FILE.mcap [--campaign ID] [--force]", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const po::variables_map& values = parsed->values;
  if (values.count("db") == 0 || values.count("trial") == 0 || values.count("output") == 0) {
    context.err << "sortie export: give a database, a TRIAL index and -o FILE.mcap\n";
    return kExitUsage;
  }
  const std::string db_path = values["db"].as<std::string>();
  const std::string output = values["output"].as<std::string>();
  std::error_code error;
  if (std::filesystem::exists(std::filesystem::symlink_status(output, error)) &&
      values.count("force") == 0) {
    context.err << "sortie export: " << output << " exists; refusing to overwrite it (--force)\n";
    return kExitUsage;
  }
  try {
    TrialDatabase::Options read_only;
    read_only.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase database(db_path, read_only);
    const std::optional<std::int64_t> campaign =
        CampaignToRead(database, values, "export", context.err);
    if (!campaign) return kExitUsage;
    const std::int64_t campaign_id = *campaign;
    const TrialExport result = ExportTrialMcap(database, campaign_id, values["trial"].as<int>());
    if (result.mcap.empty()) {
      context.err << "sortie export: " << result.error << "\n";
      return kExitUsage;
    }
    std::ofstream out(output, std::ios::binary | std::ios::trunc);
    out.write(result.mcap.data(), static_cast<std::streamsize>(result.mcap.size()));
    out.close();
    if (!out) {
      context.err << "sortie export: " << output << ": cannot write\n";
      return kExitUsage;
    }
    context.out << output << ": " << result.mcap.size() << " bytes\n";
    for (const auto& [topic, count] : result.topic_counts) {
      context.out << "  " << topic << " " << count << "\n";
    }
    return kExitOk;
  } catch (const TrialDatabaseError& e) {
    context.err << "sortie export: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace sortie::app
