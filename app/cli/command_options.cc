#include "app/cli/command_options.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <sstream>
#include <vector>

namespace sortie::app {

namespace po = boost::program_options;

namespace {

// A value name for an option whose table gave none ("arg"), by its long name (issue 17: the help
// says `--db FILE`, not `--db arg`).
std::string DefaultValueName(const std::string& long_name) {
  static const std::vector<std::pair<std::string, std::string>> names = {
      {"db", "FILE"},          {"mission", "FILE"},      {"world", "FILE"},
      {"faults", "FILE"},      {"events", "FILE"},       {"hardware", "FILE"},
      {"output", "FILE"},      {"junit", "FILE"},        {"robot", "NAME"},
      {"seed", "N"},           {"trials", "N"},          {"jobs", "N"},
      {"resume", "ID"},        {"campaign", "ID"},       {"compare", "ID"},
      {"max-time", "SECONDS"}, {"controller", "NAME"},   {"monitor", "[ADDR:]PORT"},
      {"realtime", "FACTOR"},  {"engine", "interp|msm"}, {"format", "FORMAT"},
      {"plots", "DIR"},        {"port", "PORT"},         {"address", "ADDR"},
  };
  for (const auto& [name, value] : names) {
    if (name == long_name) return value;
  }
  std::string upper;
  for (const char c : long_name) {
    upper += c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return upper;
}

void PrintUsage(std::ostream& stream, const char* name, const char* usage,
                const po::options_description& options,
                const po::positional_options_description& positional) {
  stream << "usage: sortie " << name << " " << usage << "\n\n"
         << FormatOptionsHelp(DescribeOptions(options, positional));
}

}  // namespace

std::vector<OptionHelp> DescribeOptions(const po::options_description& options,
                                        const po::positional_options_description& positional) {
  std::vector<std::string> hidden;
  const unsigned positions = positional.max_total_count();
  for (unsigned i = 0; i < positions && i < 16; ++i) {
    hidden.push_back(positional.name_for_position(i));
  }
  std::vector<OptionHelp> described;
  for (const auto& option : options.options()) {
    OptionHelp help;
    help.long_name = option->long_name();
    if (std::find(hidden.begin(), hidden.end(), help.long_name) != hidden.end()) continue;
    // format_name() is "-j [ --jobs ]" or "--db".
    const std::string name = option->format_name();
    if (name.size() >= 2 && name[0] == '-' && name[1] != '-') help.short_name = name.substr(0, 2);
    help.description = option->description();
    // semantic()->name() is "", "VAR", "VAR (=default)" or "[=VAR(=implicit)] (=default)".
    std::string value = option->semantic()->name();
    const std::size_t default_at = value.rfind(" (=");
    if (default_at != std::string::npos && value.ends_with(")")) {
      help.default_value = value.substr(default_at + 3, value.size() - default_at - 4);
      value.resize(default_at);
    }
    if (value.starts_with("[=")) {
      help.value_optional = true;
      value = value.substr(2, value.find("(=") - 2);
    }
    help.takes_value = option->semantic()->max_tokens() > 0;
    help.value_name = value == "arg" ? DefaultValueName(help.long_name) : value;
    described.push_back(std::move(help));
  }
  return described;
}

std::string FormatOptionsHelp(const std::vector<OptionHelp>& options) {
  const std::size_t kLeftWidth = 26, kWidth = 100;
  std::ostringstream out;
  out << "options:\n";
  for (const OptionHelp& option : options) {
    std::string left = "  " + (option.short_name.empty() ? "    " : option.short_name + ", ") +
                       "--" + option.long_name;
    if (option.takes_value) {
      left += option.value_optional ? " [" + option.value_name + "]" : " " + option.value_name;
    }
    std::string description = option.description;
    if (!option.default_value.empty() && option.default_value != "\"\"") {
      description += " (default " + option.default_value + ")";
    }
    out << left;
    std::size_t column = left.size();
    if (column + 2 > kLeftWidth) {
      out << "\n";
      column = 0;
    }
    // The description, word-wrapped in the right column.
    std::istringstream words(description);
    std::string word;
    bool line_start = true;
    while (words >> word) {
      if (!line_start && column + 1 + word.size() > kWidth) {
        out << "\n";
        column = 0;
        line_start = true;
      }
      if (line_start) {
        out << std::string(kLeftWidth - std::min(column, kLeftWidth), ' ');
        column = std::max(column, kLeftWidth);
      } else {
        out << ' ';
        ++column;
      }
      out << word;
      column += word.size();
      line_start = false;
    }
    out << "\n";
  }
  return out.str();
}

std::size_t EditDistance(std::string_view a, std::string_view b) {
  // Optimal string alignment: insertions, deletions, substitutions and adjacent transpositions
  // ("stast" is one step from "stats") cost 1 each.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string ClosestName(std::string_view given, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, given.size() / 3) + 1;
  for (const std::string& name : names) {
    // A prefix of 3 or more characters ("--contr" for "--controller") counts as a near miss.
    const std::size_t distance =
        given.size() >= 3 && name.starts_with(given) ? 1 : EditDistance(given, name);
    if (distance < best_distance) {
      best = name;
      best_distance = distance;
    }
  }
  return best;
}

std::optional<ParsedOptions> ParseCommandOptions(
    const CommandContext& context, const char* name, const char* usage,
    po::options_description options, const po::positional_options_description& positional) {
  options.add_options()("help,h", "show this help");
  ParsedOptions parsed;
  try {
    po::store(po::command_line_parser(context.args).options(options).positional(positional).run(),
              parsed.values);
    if (parsed.values.count("help") > 0) {
      parsed.help = true;
      PrintUsage(context.out, name, usage, options, positional);
      return parsed;
    }
    po::notify(parsed.values);
  } catch (const po::error& error) {
    context.err << "sortie " << name << ": " << error.what() << "\n";
    if (const auto* unknown = dynamic_cast<const po::unknown_option*>(&error)) {
      std::vector<std::string> names;
      for (const OptionHelp& option : DescribeOptions(options, positional)) {
        names.push_back("--" + option.long_name);
      }
      const std::string closest = ClosestName(unknown->get_option_name(), names);
      if (!closest.empty()) context.err << "did you mean '" << closest << "'?\n";
    }
    // One line, not the whole option table (issue 17).
    context.err << "usage: sortie " << name << " " << usage << "\n"
                << "'sortie " << name << " --help' lists the options\n";
    return std::nullopt;
  }
  return parsed;
}

bool WriteOutputFile(const std::filesystem::path& path, std::string_view text, bool force,
                     const char* command, std::ostream& err) {
  const auto refuse = [&](const std::string& reason) {
    err << "sortie " << command << ": " << path.string() << ": " << reason << "\n";
    return false;
  };
  struct stat info {};
  mode_t mode = 0;
  if (lstat(path.c_str(), &info) == 0) {
    if (S_ISLNK(info.st_mode)) {
      if (!force) return refuse("a symbolic link; not written through (--force replaces the link)");
    } else if (!S_ISREG(info.st_mode)) {
      return refuse("not a regular file; not written");
    } else {
      mode = info.st_mode & 07777;
      if (info.st_size > 0 && !force) {
        std::string head(kMarkWindow, '\0');
        const int fd = open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
        const ssize_t n = fd < 0 ? -1 : read(fd, head.data(), head.size());
        if (fd >= 0) close(fd);
        head.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
        if (head.find(kWrittenBySortieMark) == std::string::npos) {
          return refuse(
              "exists and was not written by sortie; not overwritten (--force overwrites it)");
        }
      }
    }
  } else if (errno != ENOENT) {
    return refuse(std::strerror(errno));
  }
  const std::filesystem::path parent = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(parent, error)) {
    return refuse("directory " + parent.string() +
                  " does not exist (sortie creates no directories)");
  }
  if (mode == 0) {
    const mode_t mask = umask(0);
    umask(mask);
    mode = 0666 & ~mask;
  }
  std::string temporary = (parent / ("." + path.filename().string() + ".sortie-XXXXXX")).string();
  const int fd = mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0) return refuse(std::string("cannot write: ") + std::strerror(errno));
  bool ok = fchmod(fd, mode) == 0;
  for (std::size_t written = 0; ok && written < text.size();) {
    const ssize_t n = write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) written += static_cast<std::size_t>(n);
  }
  const int saved = errno;
  ok = close(fd) == 0 && ok;
  if (!ok || rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(ok ? errno : saved);
    unlink(temporary.c_str());
    return refuse("cannot write: " + reason);
  }
  return true;
}

int NotBuiltYet(const CommandContext& context, const char* name, const char* issue) {
  context.err << "sortie " << name << ": not built yet (" << issue << ")\n";
  return kExitUsage;
}

void AddEngineOptions(boost::program_options::options_description& options) {
  options.add_options()("engine",
                        boost::program_options::value<std::string>()->default_value("interp"),
                        "state-machine engine: interp (any mission) or msm (the generated "
                        "Boost.MSM machine: compiled in for missions/, else compiled on demand "
                        "with $SORTIE_CXX, $CXX or c++ and cached in $XDG_CACHE_HOME/sortie/msm; "
                        "docs/engine.md)")(
      "events", boost::program_options::value<std::string>(),
      "operator event script: lines like `at 3.5 s Takeoff` or `on enter Hovering "
      "PositionGoal(x: 1 m, y: 0 m, z: 1 m, yaw: 0 rad)` (docs/engine.md)");
}

std::optional<EngineKind> EngineFromOptions(const boost::program_options::variables_map& values,
                                            std::ostream& err, const char* command) {
  const std::string name = values.count("engine") ? values["engine"].as<std::string>() : "interp";
  const auto kind = ParseEngineKind(name);
  if (!kind) {
    err << "sortie " << command << ": unknown engine '" << name << "' (expected interp or msm)\n";
  }
  return kind;
}

void AddSetOption(boost::program_options::options_description& options) {
  options.add_options()(
      "set", po::value<std::vector<std::string>>()->composing(),
      "NAME=VALUE: run with this value of the mission's `param NAME` (repeatable; "
      "e.g. --set approach_height=1.9m)");
}

dsl::CheckOptions CheckOptionsFromSet(const boost::program_options::variables_map& values) {
  dsl::CheckOptions options;
  if (values.count("set") > 0) options.overrides = values["set"].as<std::vector<std::string>>();
  return options;
}

bool HasOverrideErrors(const dsl::CheckResult& result) {
  for (const dsl::Diagnostic& diagnostic : result.diagnostics) {
    if (diagnostic.severity == dsl::Severity::kError && diagnostic.location.file == "--set")
      return true;
  }
  return false;
}

}  // namespace sortie::app
