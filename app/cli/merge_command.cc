// `sortie merge OUT.db IN.db...`: joins the shard databases of one campaign (`sortie run --shard
// K/N`) into the new file OUT.db, whose statistics equal those of the campaign run on one machine
// (app/trials/campaign_merge.h; docs/campaigns.md). Inputs that do not belong together, a missing
// or duplicated seed, or an existing OUT.db: a message naming the file and exit 2.
#include <ostream>

#include "app/cli/command_options.h"
#include "app/trials/campaign_merge.h"

namespace sortie::app {

namespace po = boost::program_options;

int MergeCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("output", po::value<std::string>(), "the merged database (a new file)")(
      "inputs", po::value<std::vector<std::string>>()->multitoken(),
      "the shard databases, one campaign each");
  po::positional_options_description positional;
  positional.add("output", 1).add("inputs", -1);
  const auto parsed =
      ParseCommandOptions(context, "merge", "OUT.db IN.db [IN.db...]", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const po::variables_map& values = parsed->values;
  if (values.count("output") == 0 || values.count("inputs") == 0) {
    context.err << "sortie merge: expected OUT.db and at least one IN.db (usage: sortie merge "
                   "OUT.db IN.db [IN.db...])\n";
    return kExitUsage;
  }
  std::vector<std::filesystem::path> inputs;
  for (const std::string& input : values["inputs"].as<std::vector<std::string>>()) {
    inputs.emplace_back(input);
  }
  const std::string output = values["output"].as<std::string>();
  try {
    const MergeReport report = MergeCampaignShards(output, inputs);
    context.out << "merged " << report.inputs << " shard" << (report.inputs == 1 ? "" : "s")
                << " into " << output << ": campaign " << report.campaign_id << ", "
                << report.trials << " trials\n"
                << "statistics: sortie stats " << output << " --campaign " << report.campaign_id
                << "\n";
  } catch (const CampaignMergeError& error) {
    context.err << "sortie merge: " << error.what() << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

}  // namespace sortie::app
