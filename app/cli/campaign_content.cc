#include "app/cli/campaign_content.h"

#include <stdlib.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace sortie::app {

namespace fs = std::filesystem;

namespace {

std::string Canonical(const std::string& path) {
  std::error_code error;
  fs::path canonical = fs::weakly_canonical(fs::absolute(path), error);
  if (error) canonical = fs::absolute(path).lexically_normal();
  return canonical.string();
}

std::optional<std::string> ReadWhole(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return std::move(text).str();
}

}  // namespace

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
    std::optional<std::string> text = known_text ? known_text : ReadWhole(path);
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
