// `sortie replay DB [TRIAL]`: runs stored trials again from the database alone and compares them
// with what was stored, bit for bit (app/cli/trial_replay.h). Exit 0 when every replay is
// identical, 1 when one diverges, 2 for bad input or a trial that cannot be replayed.
#include <charconv>
#include <ostream>

#include "app/cli/campaign_option.h"
#include "app/cli/command_options.h"
#include "app/cli/console_watcher.h"
#include "app/cli/trial_replay.h"
#include "app/trials/trial_database.h"

namespace sortie::app {

namespace po = boost::program_options;

int ReplayCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("db", po::value<std::string>(), "trial database file")(
      "trial", po::value<int>(), "trial index within the campaign (0-based)")(
      "campaign", po::value<std::int64_t>(), "campaign id (default: the latest)")(
      "all", "replay every stored trial of the campaign")(
      "monitor", po::value<std::string>(),
      "serve the live console on [ADDR:]PORT while replaying (docs/console.md)")(
      "realtime", po::value<double>()->implicit_value(1.0),
      "pace the replay against the wall clock, FACTOR times real time (default 1)");
  po::positional_options_description positional;
  positional.add("db", 1).add("trial", 1);
  const auto parsed = ParseCommandOptions(context, "replay", "DB [TRIAL] [--campaign ID] [--all]",
                                          options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const po::variables_map& values = parsed->values;
  if (values.count("db") == 0 || (values.count("trial") == 0) == (values.count("all") == 0)) {
    context.err << "sortie replay: give a database and either a TRIAL index or --all\n";
    return kExitUsage;
  }
  const std::string db_path = values["db"].as<std::string>();
  ReplayOptions replay_options;
  replay_options.progress = &context.err;
  if (values.count("realtime")) {
    replay_options.realtime_factor = values["realtime"].as<double>();
    if (!(replay_options.realtime_factor > 0.0) || replay_options.realtime_factor > 1000.0) {
      context.err << "sortie replay: --realtime FACTOR must be in (0, 1000], got "
                  << replay_options.realtime_factor << "\n";
      return kExitUsage;
    }
  }
  if (values.count("monitor")) {
    std::string error;
    const auto address = ParseMonitorAddress(values["monitor"].as<std::string>(), &error);
    if (!address) {
      context.err << "sortie replay: " << error << "\n";
      return kExitUsage;
    }
    replay_options.make_watcher = [&context, address = *address](
                                      const dsl::MissionModel& model,
                                      const dsl::Vocabulary& vocabulary) {
      return std::unique_ptr<TrialWatcher>(
          std::make_unique<ConsoleWatcher>(address, model, vocabulary, context.out, context.err));
    };
  }
  try {
    TrialDatabase::Options read_only;
    read_only.mode = TrialDatabase::Mode::kReadOnly;
    const TrialDatabase database(db_path, read_only);
    for (const std::string& missing : database.MissingFeatures()) {
      context.err << "sortie replay: " << db_path << " (schema " << database.schema_version()
                  << ") lacks " << missing << "\n";
    }
    const std::optional<std::int64_t> campaign =
        CampaignToRead(database, values, "replay", context.err);
    if (!campaign) return kExitUsage;
    const std::int64_t campaign_id = *campaign;
    std::vector<int> trials;
    if (values.count("all")) {
      trials = database.FinishedTrials(campaign_id);
    } else {
      trials.push_back(values["trial"].as<int>());
    }
    int diverged = 0;
    for (const int trial : trials) {
      const ReplayReport report = ReplayStoredTrial(database, campaign_id, trial, replay_options);
      context.out << "campaign " << campaign_id << " trial " << trial << ": ";
      if (!report.runnable) {
        context.out << "cannot replay\n";
        // What differs from the recording is what most likely stops it: say it first.
        for (const std::string& mismatch : report.mismatches) {
          context.out << "  mismatch: " << mismatch << "\n";
        }
        context.err << "sortie replay: " << report.problem << "\n";
        return kExitUsage;
      }
      for (const std::string& mismatch : report.mismatches) {
        context.out << "\n  mismatch: " << mismatch;
      }
      if (!report.mismatches.empty()) context.out << "\n  ";
      if (report.identical) {
        context.out << "identical (" << report.trace_records << " trace records, " << report.samples
                    << " samples)\n";
      } else {
        ++diverged;
        context.out << "DIVERGES at " << report.divergence << "\n";
      }
      if (!report.mismatches.empty()) ++diverged;
    }
    return diverged == 0 ? kExitOk : kExitFailure;
  } catch (const TrialDatabaseError& error) {
    context.err << "sortie replay: " << error.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace sortie::app
