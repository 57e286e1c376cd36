#include "app/cli/command_options.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

namespace sortie::app {

namespace po = boost::program_options;

namespace {

void PrintUsage(std::ostream& stream, const char* name, const char* usage,
                const po::options_description& options) {
  stream << "usage: sortie " << name << " " << usage << "\n\n" << options;
}

}  // namespace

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
      PrintUsage(context.out, name, usage, options);
      return parsed;
    }
    po::notify(parsed.values);
  } catch (const po::error& error) {
    context.err << "sortie " << name << ": " << error.what() << "\n";
    PrintUsage(context.err, name, usage, options);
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
                        "state-machine engine: interp (any mission) or msm (the Boost.MSM "
                        "machine compiled in for a shipped mission)")(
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

}  // namespace sortie::app
