#include "tests/layering/include_rules.h"

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>

namespace sortie::layering {
namespace {

// C++20 standard library headers (including the C compatibility headers).
const std::set<std::string, std::less<>>& StandardHeaders() {
  static const std::set<std::string, std::less<>> headers = {"algorithm",
                                                             "any",
                                                             "array",
                                                             "atomic",
                                                             "barrier",
                                                             "bit",
                                                             "bitset",
                                                             "cassert",
                                                             "cctype",
                                                             "cerrno",
                                                             "cfenv",
                                                             "cfloat",
                                                             "charconv",
                                                             "chrono",
                                                             "cinttypes",
                                                             "climits",
                                                             "clocale",
                                                             "cmath",
                                                             "compare",
                                                             "complex",
                                                             "concepts",
                                                             "condition_variable",
                                                             "coroutine",
                                                             "csetjmp",
                                                             "csignal",
                                                             "cstdarg",
                                                             "cstddef",
                                                             "cstdint",
                                                             "cstdio",
                                                             "cstdlib",
                                                             "cstring",
                                                             "ctime",
                                                             "cuchar",
                                                             "cwchar",
                                                             "cwctype",
                                                             "deque",
                                                             "exception",
                                                             "execution",
                                                             "filesystem",
                                                             "format",
                                                             "forward_list",
                                                             "fstream",
                                                             "functional",
                                                             "future",
                                                             "initializer_list",
                                                             "iomanip",
                                                             "ios",
                                                             "iosfwd",
                                                             "iostream",
                                                             "istream",
                                                             "iterator",
                                                             "latch",
                                                             "limits",
                                                             "list",
                                                             "locale",
                                                             "map",
                                                             "memory",
                                                             "memory_resource",
                                                             "mutex",
                                                             "new",
                                                             "numbers",
                                                             "numeric",
                                                             "optional",
                                                             "ostream",
                                                             "queue",
                                                             "random",
                                                             "ranges",
                                                             "ratio",
                                                             "regex",
                                                             "scoped_allocator",
                                                             "semaphore",
                                                             "set",
                                                             "shared_mutex",
                                                             "source_location",
                                                             "span",
                                                             "sstream",
                                                             "stack",
                                                             "stdexcept",
                                                             "stop_token",
                                                             "streambuf",
                                                             "string",
                                                             "string_view",
                                                             "syncstream",
                                                             "system_error",
                                                             "thread",
                                                             "tuple",
                                                             "type_traits",
                                                             "typeindex",
                                                             "typeinfo",
                                                             "unordered_map",
                                                             "unordered_set",
                                                             "utility",
                                                             "valarray",
                                                             "variant",
                                                             "vector",
                                                             "version"};
  return headers;
}

bool StartsWith(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

bool IsEigen(std::string_view header) {
  return StartsWith(header, "Eigen/") || StartsWith(header, "unsupported/Eigen/");
}

bool IsWorldLibrary(std::string_view header) {
  // Bullet (its umbrella headers and module folders), FCL, OctoMap, toml++.
  return StartsWith(header, "btBullet") || StartsWith(header, "BulletCollision/") ||
         StartsWith(header, "BulletDynamics/") || StartsWith(header, "LinearMath/") ||
         StartsWith(header, "fcl/") || StartsWith(header, "octomap/") ||
         StartsWith(header, "toml++/");
}

struct Rule {
  std::string_view component;
  // Quoted includes allowed: a header whose path starts with one of these ("app/robot/"), or
  // equals one of them (a single header of another room, "app/trials/trial_database.h").
  std::vector<std::string_view> project_prefixes;
  bool eigen = false;
  bool world_libraries = false;
  bool any_system = false;  // any <...> header (the OS, sqlite, Boost, nlohmann, OpenSSL)
  std::string_view arrow;
  // <...> headers refused even when any_system allows them (Program_options is app/cli's only).
  std::vector<std::string_view> forbidden_system_prefixes = {};
  // <...> headers allowed although any_system is false (hw/mavlink: Boost.Asio, OpenSSL).
  std::vector<std::string_view> allowed_system_prefixes = {};
  // Quoted prefixes refused although project_prefixes allow them (the real drivers in hw/ never
  // see hw/sim/).
  std::vector<std::string_view> forbidden_project_prefixes = {};
};

// Every component may include base/ (the check header: std only, header-only).
const std::vector<Rule>& Rules() {
  static const std::vector<Rule> rules = {
      {"base", {"base/"}, false, false, false, "base -> std only"},
      {"dsl", {"base/", "dsl/"}, false, false, false, "dsl -> std only"},
      {"controllers", {"base/", "controllers/"}, true, false, false, "controllers -> Eigen"},
      // world/simulation.cc: the SSE control register (xmmintrin.h) flushes subnormals in a step.
      {"world",
       {"base/", "world/"},
       true,
       true,
       false,
       "world -> Eigen, Bullet, FCL, OctoMap",
       {},
       {"xmmintrin.h"}},
      {"hw",
       {"base/", "hw/", "controllers/"},
       true,
       false,
       false,
       "hw -> controllers' types (world only from hw/sim)"},
      {"hw/sim",
       {"base/", "hw/", "controllers/", "world/"},
       true,
       true,
       false,
       "hw/sim -> hw, controllers, world"},
      // The MAVLink driver sees the interfaces of hw/, never hw/sim/ or world/.
      {"hw/mavlink",
       {"base/", "controllers/", "hw/mavlink/", "hw/autopilot.h", "hw/pose_source.h",
        "hw/driver_status.h", "hw/tracker.h"},  // tracker.h: LANDING_TARGET (issue 18)
       true,
       false,
       false,
       "hw/mavlink -> hw's interfaces, controllers, Boost.Asio, OpenSSL, POSIX poll",
       {},
       // poll.h: a receive waits on the socket's descriptor without touching the Asio object
       // that the setpoint sender thread sends on (hw/mavlink/transport.cc).
       {"boost/asio", "openssl/", "poll.h"}},
      // Issue 19: the real arm, gripper and camera drivers (never world/ or hw/sim/).
      {"hw/dynamixel",
       {"base/", "hw/", "controllers/"},
       true,
       false,
       false,
       "hw/dynamixel -> hw, Boost.Asio, POSIX serial/pty, toml++ (not hw/sim)",
       {},
       {"boost/asio", "toml++/", "fcntl.h", "poll.h", "termios.h", "unistd.h"},
       {"hw/sim/"}},
      {"hw/camera",
       {"base/", "hw/", "controllers/"},
       true,
       false,
       false,
       "hw/camera -> hw, OpenCV, toml++ (not hw/sim)",
       {},
       {"opencv2/", "toml++/"},
       {"hw/sim/"}},
      // Inside app/ (DESIGN.md): cli -> all rooms; trials -> robot, behaviours; behaviours ->
      // robot; robot -> nothing in app; stats -> the database's read side. Nothing includes
      // app/cli, and only app/cli sees Boost.Program_options.
      // app/hardware: the hardware session, the hardware trial and `sortie vehicle`'s server
      // (issue 18): a trial flown on drivers, so it sees the rooms a simulated trial sees.
      {"app/hardware",
       {"base/", "dsl/", "controllers/", "world/", "hw/", "app/hardware/", "app/robot/",
        "app/behaviours/", "app/trials/"},
       true,
       true,
       false,
       "app/hardware -> app/trials, app/behaviours, app/robot, dsl, hw, world, controllers"},
      {"app/cli",
       {"base/", "dsl/", "controllers/", "world/", "hw/", "app/cli/", "app/behaviours/",
        "app/robot/", "app/trials/", "app/stats/", "app/hardware/", "app/console/"},
       true,
       true,
       true,
       "app/cli -> every room of app and everything below"},
      {"app/trials",
       {"base/", "dsl/", "controllers/", "world/", "hw/", "app/trials/", "app/behaviours/",
        "app/robot/"},
       true,
       true,
       true,
       "app/trials -> app/behaviours, app/robot and everything below",
       {"boost/program_options"}},
      {"app/behaviours",
       {"base/", "dsl/", "controllers/", "world/", "hw/", "app/behaviours/", "app/robot/"},
       true,
       false,
       false,
       "app/behaviours -> app/robot, dsl, controllers, world, hw"},
      {"app/robot",
       {"base/", "controllers/", "world/", "hw/", "app/robot/"},
       true,
       false,
       false,
       "app/robot -> controllers, world, hw (nothing in app)"},
      {"app/stats",
       {"base/", "app/stats/", "app/trials/trial_database.h", "app/trials/trial_result.h",
        "app/robot/robot_metrics.h"},
       false,
       false,
       false,
       "app/stats -> the trial database's read side",
       {},
       {"boost/math/"}},  // issue 17: binomial intervals (Wilson, Clopper-Pearson)
      // The operator's live console (issue 20): sees the engine's types only; the trial runner
      // fills its LiveFeed, app/cli wires it.
      {"app/console",
       {"base/", "dsl/", "app/console/"},
       false,
       false,
       true,
       "app/console -> dsl (Boost.Beast, nlohmann JSON)",
       {"boost/program_options"}},
      // A file directly in app/ belongs to no room: only the CMake file lives there.
      {"app",
       {},
       false,
       false,
       false,
       "app/ holds rooms only (cli, behaviours, robot, trials, stats)"},
  };
  return rules;
}

}  // namespace

std::string ComponentOf(const std::string& relative_path) {
  // The longest component folder the path lies in ("app/cli" before "app", "hw/sim" before "hw").
  std::string_view best;
  for (const Rule& rule : Rules()) {
    if (StartsWith(relative_path, std::string(rule.component) + "/") &&
        rule.component.size() > best.size()) {
      best = rule.component;
    }
  }
  return std::string(best);
}

bool IncludeAllowed(const std::string& component, const std::string& header, bool quoted,
                    std::string* rule) {
  const auto it = std::find_if(Rules().begin(), Rules().end(),
                               [&](const Rule& r) { return r.component == component; });
  if (it == Rules().end()) return true;
  *rule = std::string(it->arrow);
  if (quoted) {
    if (header.find('/') == std::string::npos) return false;  // always written from the root
    for (std::string_view forbidden : it->forbidden_project_prefixes) {
      if (StartsWith(header, forbidden)) return false;
    }
    return std::any_of(
        it->project_prefixes.begin(), it->project_prefixes.end(), [&](std::string_view allowed) {
          return allowed.back() == '/' ? StartsWith(header, allowed) : header == allowed;
        });
  }
  if (StandardHeaders().count(header) > 0) return true;
  if (it->eigen && IsEigen(header)) return true;
  if (it->world_libraries && IsWorldLibrary(header)) return true;
  for (std::string_view allowed : it->allowed_system_prefixes) {
    if (StartsWith(header, allowed)) return true;
  }
  for (std::string_view forbidden : it->forbidden_system_prefixes) {
    if (StartsWith(header, forbidden)) return false;
  }
  return it->any_system;
}

std::vector<IncludeViolation> CheckSource(const std::string& relative_path,
                                          const std::string& text) {
  static const std::regex include_line(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<IncludeViolation> violations;
  const std::string component = ComponentOf(relative_path);
  if (component.empty()) return violations;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    std::smatch match;
    if (!std::regex_search(line, match, include_line)) continue;
    const bool quoted = match[1] == "\"";
    const std::string header = match[2];
    std::string rule;
    if (!IncludeAllowed(component, header, quoted, &rule)) {
      violations.push_back({relative_path, line_number, header, rule});
    }
  }
  return violations;
}

std::vector<IncludeViolation> CheckTree(const std::filesystem::path& root) {
  std::vector<IncludeViolation> violations;
  for (const char* folder : {"base", "dsl", "controllers", "world", "hw", "app"}) {
    const std::filesystem::path dir = root / folder;
    if (!std::filesystem::exists(dir)) continue;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
      const std::string extension = entry.path().extension().string();
      if (!entry.is_regular_file() || (extension != ".h" && extension != ".cc")) continue;
      std::ifstream in(entry.path());
      std::stringstream text;
      text << in.rdbuf();
      const std::string relative = std::filesystem::relative(entry.path(), root).generic_string();
      for (IncludeViolation& v : CheckSource(relative, text.str())) {
        violations.push_back(std::move(v));
      }
    }
  }
  return violations;
}

}  // namespace sortie::layering
