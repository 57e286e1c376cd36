// Campaign shards and their merge (issue 22; users' documentation in docs/campaigns.md).
//
// `sortie run --shard K/N` writes the whole campaign's record (the seed range and trial count of
// the single-machine campaign) and the trials of slice K (ShardTrials, app/trials/campaign.h) into
// its own database, and records the shard in the table `campaign_shards`. `sortie merge OUT IN...`
// joins N such databases into a new file OUT that holds the same rows as one database that ran
// every trial, so that its statistics are those of the single-machine campaign, bit for bit (only
// `campaigns.created` and `trials.wall_time` say when and how fast a trial ran).
//
// The merge refuses (CampaignMergeError; the command exits 2) unless the inputs belong together:
//   - each input is a sortie trial database holding exactly one campaign, all with the same
//     schema (sqlite_schema text and user_version);
//   - their campaign rows are equal in every column except `id` and `created`, compared column by
//     column whatever columns the schema has (mission content, world, faults, engine, controller,
//     version, and whatever a later schema adds);
//   - every other table keyed by campaign but not by trial (e.g. a campaign's imported files),
//     and every table keyed by neither (e.g. content-addressed files) except `meta`, holds equal
//     rows (columns `id`, `campaign_id`, `created` aside);
//   - recorded shards have one N, no K twice, and hold only their slice's trials;
//   - every trial index 0..T-1 of the campaign is in exactly one input (no seed missing or
//     duplicated), with the campaign's seed for that index.
// OUT must not exist: the merge writes a temporary file beside it and links it into place only
// when complete, so it never overwrites a file (not even one created while it ran) and leaves no
// partial OUT behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/trials/campaign.h"

namespace sortie::app {

// Inputs that do not belong together, an existing output, an unreadable file: what() names the
// file and the reason.
class CampaignMergeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Records in the database at `path` that its campaign `campaign_id` is `shard` (creating the table
// campaign_shards if the file has none). Throws CampaignMergeError.
void RecordCampaignShard(const std::filesystem::path& path, std::int64_t campaign_id,
                         const CampaignShard& shard);
// The shard recorded for the campaign, if any. Throws CampaignMergeError.
std::optional<CampaignShard> ReadCampaignShard(const std::filesystem::path& path,
                                               std::int64_t campaign_id);

struct MergeReport {
  std::int64_t campaign_id = 0;  // in OUT: the first input's campaign id
  int trials = 0;                // == the campaign's trial count
  int inputs = 0;
};

// Merges the shards `inputs` (at least one) into the new file `output`. Throws
// CampaignMergeError; on a throw, `output` does not exist (unless it existed before, untouched).
MergeReport MergeCampaignShards(const std::filesystem::path& output,
                                const std::vector<std::filesystem::path>& inputs);

}  // namespace sortie::app
