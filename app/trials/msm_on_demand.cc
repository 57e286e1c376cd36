#include "app/trials/msm_on_demand.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <system_error>

#include "app/trials/source_hash.h"
#include "app/trials/trial_database.h"
#include "dsl/msm_generator.h"

extern char** environ;

namespace sortie::app {

namespace {

namespace fs = std::filesystem;

std::optional<std::string> Variable(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr) return std::nullopt;
  return std::string(value);
}

bool IsAbsolute(const std::optional<std::string>& value) {
  return value && !value->empty() && fs::path(*value).is_absolute();
}

std::vector<std::string> SplitWords(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == '\n') {
      if (!word.empty()) words.push_back(std::move(word));
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

std::string Quoted(const std::vector<std::string>& command) {
  std::string text;
  for (const std::string& word : command) text += (text.empty() ? "" : " ") + word;
  return "`" + text + "`";
}

// `name` as an executable file: itself when it holds a '/', else the first match on `path`.
std::optional<fs::path> ResolveExecutable(const std::string& name,
                                          const std::optional<std::string>& path,
                                          std::string* why) {
  if (name.find('/') != std::string::npos) {
    if (::access(name.c_str(), X_OK) == 0) return fs::path(name);
    *why = std::strerror(errno);
    return std::nullopt;
  }
  std::string_view dirs = path ? std::string_view(*path) : std::string_view("/usr/bin:/bin");
  while (true) {
    const std::size_t colon = dirs.find(':');
    const std::string dir(dirs.substr(0, colon));
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
    if (colon == std::string_view::npos) break;
    dirs.remove_prefix(colon + 1);
  }
  *why = "not found on PATH";
  return std::nullopt;
}

struct ProcessResult {
  int spawn_error = 0;  // errno of posix_spawn; 0 when the process ran
  int exit_status = -1;
  int signal = 0;
  std::string output;  // stdout + stderr when captured (first 64 KiB)
};

// Runs `argv` (argv[0] an executable path) to completion, its stdout and stderr captured, or
// written to `log` when given.
ProcessResult RunProcess(const fs::path& executable, const std::vector<std::string>& argv,
                         const fs::path* log) {
  ProcessResult result;
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  int pipe_fds[2] = {-1, -1};
  if (log != nullptr) {
    posix_spawn_file_actions_addopen(&actions, 1, log->c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  } else {
    if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
      result.spawn_error = errno;
      posix_spawn_file_actions_destroy(&actions);
      return result;
    }
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  }
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  result.spawn_error =
      posix_spawn(&pid, executable.c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (log == nullptr) {
    ::close(pipe_fds[1]);
    if (result.spawn_error == 0) {
      char buffer[4096];
      while (true) {
        const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        if (result.output.size() < 65536) result.output.append(buffer, static_cast<size_t>(n));
      }
    }
    ::close(pipe_fds[0]);
  }
  if (result.spawn_error != 0) return result;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      result.spawn_error = errno;
      return result;
    }
  }
  if (WIFEXITED(status)) result.exit_status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

std::string Ended(const ProcessResult& result) {
  if (result.signal != 0) {
    return "was killed by signal " + std::to_string(result.signal) +
           (result.signal == 9 ? " (out of memory?)" : "");
  }
  return "exited with status " + std::to_string(result.exit_status);
}

bool WriteFile(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  return static_cast<bool>(out);
}

// The first lines of a compiler log that report errors (all its first lines if none does).
std::string FirstErrors(const fs::path& log) {
  std::ifstream in(log);
  std::vector<std::string> errors, first;
  std::string line;
  while (std::getline(in, line) && errors.size() < 8) {
    if (first.size() < 8) first.push_back(line);
    if (line.find("error") != std::string::npos || line.find("Error") != std::string::npos) {
      errors.push_back(line);
    }
  }
  std::string text;
  for (const std::string& l : errors.empty() ? first : errors) text += "\n  " + l;
  return text.empty() ? "\n  (the compiler wrote nothing)" : text;
}

// The extern "C" functions every on-demand library exports (machine.cc below).
using MachineFactory = const dsl::CompiledMachine* (*)();
using HooksDigest = const char* (*)();
constexpr char kFactorySymbol[] = "sortie_msm_machine";
constexpr char kHooksDigestSymbol[] = "sortie_msm_hooks_sha256";

std::string MachineSource(const dsl::MissionModel& model, std::string_view fingerprint,
                          std::string_view key) {
  return "// Generated by sortie for `--engine msm` (docs/engine.md, \"Machines compiled on "
         "demand\"):\n// mission " +
         model.name + ", fingerprint " + std::string(fingerprint) + ", key " + std::string(key) +
         ". Do not edit: delete this directory instead.\n#include \"machine.h\"\n\n"
         "extern \"C\" __attribute__((visibility(\"default\"))) const "
         "::sortie::dsl::CompiledMachine* " +
         kFactorySymbol + "() {\n  return &::sortie::generated::" + dsl::MsmIdentifier(model.name) +
         "::kMachine;\n}\n\n"
         "extern \"C\" __attribute__((visibility(\"default\"))) const char* " +
         kHooksDigestSymbol + "() {\n  return \"" + Sha256Hex(MsmHooksHeaderText()) + "\";\n}\n";
}

// Opens `library` and checks that it holds the machine of (mission, fingerprint), compiled
// against this binary's hooks header. The handle is never closed: machines live as long as the
// process.
const dsl::CompiledMachine* OpenLibrary(const fs::path& library, const std::string& mission,
                                        const std::string& fingerprint, std::string* error) {
  void* handle = ::dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    *error = "cannot load " + library.string() + ": " + (why ? why : "dlopen failed") +
             "; delete " + library.parent_path().string() + " to compile it again";
    return nullptr;
  }
  auto factory = reinterpret_cast<MachineFactory>(::dlsym(handle, kFactorySymbol));
  auto digest = reinterpret_cast<HooksDigest>(::dlsym(handle, kHooksDigestSymbol));
  const dsl::CompiledMachine* machine = factory ? factory() : nullptr;
  std::string problem;
  if (machine == nullptr || digest == nullptr) {
    problem = "it has no machine (symbols " + std::string(kFactorySymbol) + ", " +
              kHooksDigestSymbol + ")";
  } else if (Sha256Hex(MsmHooksHeaderText()) != digest()) {
    problem = "it was compiled against another dsl/interpreter_hooks.h";
  } else if (mission != machine->mission || fingerprint != machine->fingerprint) {
    problem = "it holds mission '" + std::string(machine->mission) + "' fingerprint " +
              machine->fingerprint + ", not '" + mission + "' " + fingerprint;
  }
  if (!problem.empty()) {
    ::dlclose(handle);
    *error = "the cached library " + library.string() + " is not the one expected: " + problem +
             "; delete " + library.parent_path().string() + " to compile it again";
    return nullptr;
  }
  return machine;
}

struct Loaded {
  std::string mission, fingerprint;
  const dsl::CompiledMachine* machine;
};

// Every library this process loaded, by path; held (with the mutex) while one compiles, so that
// campaign workers wait for one compile instead of starting their own.
std::mutex& LoadMutex() {
  static std::mutex mutex;
  return mutex;
}
std::map<std::string, Loaded>& LoadedLibraries() {
  static std::map<std::string, Loaded> loaded;
  return loaded;
}

// An exclusive flock on `path` while it lives (none when the file system refuses locks: the
// rename onto libmachine.so still keeps half-written files out of reach).
class FileLock {
 public:
  explicit FileLock(const fs::path& path)
      : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ >= 0) {
      while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
      }
    }
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

}  // namespace

MsmEnvironment MsmEnvironment::FromProcess() {
  return {Variable("SORTIE_CXX"), Variable("CXX"), Variable("XDG_CACHE_HOME"), Variable("HOME"),
          Variable("PATH")};
}

std::optional<fs::path> MsmCacheRoot(const MsmEnvironment& environment, std::string* error) {
  // XDG Base Directory Specification: a relative $XDG_CACHE_HOME is invalid and ignored.
  if (IsAbsolute(environment.xdg_cache_home)) {
    return fs::path(*environment.xdg_cache_home) / "sortie" / "msm";
  }
  if (IsAbsolute(environment.home)) return fs::path(*environment.home) / ".cache/sortie/msm";
  if (error) {
    *error =
        "no cache directory for the machine compiled on demand: set XDG_CACHE_HOME or HOME to "
        "an absolute path";
  }
  return std::nullopt;
}

MsmCompiler MsmCompilerFromEnvironment(const MsmEnvironment& environment) {
  if (environment.sortie_cxx && !SplitWords(*environment.sortie_cxx).empty()) {
    return {SplitWords(*environment.sortie_cxx), "SORTIE_CXX"};
  }
  if (environment.cxx && !SplitWords(*environment.cxx).empty()) {
    return {SplitWords(*environment.cxx), "CXX"};
  }
  return {{std::string(MsmDefaultCompiler())}, "default"};
}

std::string MsmLibraryKey(std::string_view mission, std::string_view fingerprint,
                          std::string_view compiler_identity) {
  std::string text = "sortie msm library 1\nversion " SORTIE_VERSION "\nsource ";
  text += SortieSourceHash();
  text += "\nmission ";
  text += mission;
  text += "\nfingerprint ";
  text += fingerprint;
  text += "\ncompiler ";
  text += compiler_identity;
  text += "\nflags";
  for (const std::string& flag : MsmCompileFlags()) text += " " + flag;
  text += "\nhooks\n";
  text += MsmHooksHeaderText();
  return Sha256Hex(text).substr(0, 16);
}

const dsl::CompiledMachine* LoadedOnDemandMachine(std::string_view mission,
                                                  std::string_view fingerprint) {
  std::lock_guard<std::mutex> lock(LoadMutex());
  for (const auto& [path, loaded] : LoadedLibraries()) {
    if (loaded.mission == mission && loaded.fingerprint == fingerprint) return loaded.machine;
  }
  return nullptr;
}

std::optional<OnDemandMachine> LoadOnDemandMachine(const dsl::MissionModel& model,
                                                   const MsmEnvironment& environment,
                                                   std::ostream* progress, std::string* error) {
  std::string ignored;
  if (error == nullptr) error = &ignored;
  const std::optional<fs::path> root = MsmCacheRoot(environment, error);
  if (!root) return std::nullopt;

  // The compiler and its identity (part of the key, so a new compiler means a new library).
  const MsmCompiler compiler = MsmCompilerFromEnvironment(environment);
  const std::string from =
      compiler.origin == "default" ? "the default C++ compiler" : "$" + compiler.origin;
  const std::string set_it =
      " (install g++, or set SORTIE_CXX or CXX to a C++17 compiler; or use --engine interp)";
  std::string why;
  const std::optional<fs::path> executable =
      ResolveExecutable(compiler.command.front(), environment.path, &why);
  if (!executable) {
    *error = "the C++ compiler '" + compiler.command.front() + "' (" + from +
             ") cannot be run: " + why + set_it;
    return std::nullopt;
  }
  std::vector<std::string> version_argv = compiler.command;
  version_argv.push_back("--version");
  const ProcessResult version = RunProcess(*executable, version_argv, nullptr);
  if (version.spawn_error != 0) {
    *error = "the C++ compiler " + executable->string() + " (" + from +
             ") cannot be run: " + std::strerror(version.spawn_error) + set_it;
    return std::nullopt;
  }
  if (version.exit_status != 0) {
    std::string output = version.output.substr(0, 400);
    *error = "the C++ compiler does not work: " + Quoted(version_argv) + " (" + from + ") " +
             Ended(version) + (output.empty() ? "" : ": " + output) + set_it;
    return std::nullopt;
  }
  std::error_code ignore;
  const fs::path canonical = fs::weakly_canonical(*executable, ignore);
  std::string identity = canonical.string();
  for (std::size_t i = 1; i < compiler.command.size(); ++i) identity += " " + compiler.command[i];
  identity += "\n" + version.output;

  const std::string fingerprint = dsl::ModelFingerprint(model);
  const std::string key = MsmLibraryKey(model.name, fingerprint, identity);
  const fs::path dir = *root / fingerprint / key;
  const fs::path library = dir / "libmachine.so";

  std::lock_guard<std::mutex> process_lock(LoadMutex());
  if (auto it = LoadedLibraries().find(library.string()); it != LoadedLibraries().end()) {
    return OnDemandMachine{it->second.machine, library, false, 0.0};
  }
  std::error_code made;
  fs::create_directories(dir / "include" / "dsl", made);
  if (made) {
    *error = "cannot create the cache directory " + dir.string() + ": " + made.message();
    return std::nullopt;
  }
  FileLock file_lock(dir / "lock");
  OnDemandMachine result;
  result.library = library;
  if (!fs::exists(library)) {
    const fs::path log = dir / "compile.log";
    const fs::path temporary = dir / ("libmachine.so.tmp" + std::to_string(::getpid()));
    dsl::MsmGeneratorOptions options;
    options.source_path = model.name + " (compiled on demand)";
    if (!WriteFile(dir / "include/dsl/interpreter_hooks.h", MsmHooksHeaderText()) ||
        !WriteFile(dir / "machine.h", dsl::GenerateMsmHeader(model, options)) ||
        !WriteFile(dir / "machine.cc", MachineSource(model, fingerprint, key))) {
      *error = "cannot write the generated machine into " + dir.string();
      return std::nullopt;
    }
    std::vector<std::string> argv = compiler.command;
    for (const std::string& flag : MsmCompileFlags()) argv.push_back(flag);
    for (const std::string& arg : {std::string("-I"), (dir / "include").string(), std::string("-o"),
                                   temporary.string(), (dir / "machine.cc").string()}) {
      argv.push_back(arg);
    }
    if (progress) {
      *progress << "sortie: compiling the Boost.MSM machine of mission '" << model.name
                << "' (fingerprint " << fingerprint << ", none compiled in) with "
                << compiler.command.front() << " into " << dir.string()
                << " (once; this takes up to a minute)\n"
                << std::flush;
    }
    const auto start = std::chrono::steady_clock::now();
    const ProcessResult compile = RunProcess(*executable, argv, &log);
    result.compile_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (compile.spawn_error != 0 || compile.exit_status != 0) {
      fs::remove(temporary, ignore);
      *error = "compiling the Boost.MSM machine of mission '" + model.name + "' failed: " +
               Quoted({compiler.command.front(), "...", (dir / "machine.cc").string()}) + " " +
               (compile.spawn_error != 0
                    ? std::string("could not start: ") + std::strerror(compile.spawn_error)
                    : Ended(compile)) +
               "; the compiler's first errors:" + FirstErrors(log) + "\nfull log: " + log.string();
      return std::nullopt;
    }
    fs::rename(temporary, library, made);
    if (made) {
      fs::remove(temporary, ignore);
      *error = "cannot move the compiled machine onto " + library.string() + ": " + made.message();
      return std::nullopt;
    }
    result.compiled = true;
    if (progress) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%.1f", result.compile_seconds);
      *progress << "sortie: compiled in " << seconds << " s; later runs load " << library.string()
                << "\n"
                << std::flush;
    }
  }
  result.machine = OpenLibrary(library, model.name, fingerprint, error);
  if (result.machine == nullptr) return std::nullopt;
  LoadedLibraries()[library.string()] = Loaded{model.name, fingerprint, result.machine};
  return result;
}

}  // namespace sortie::app
