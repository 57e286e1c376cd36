// `sortie graph FILE [-o OUT.dot|OUT.svg]`: draw a mission's state machine. DOT goes to stdout
// or OUT.dot; OUT.svg is rendered by Graphviz (`dot -Tsvg`, found on PATH).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/command_options.h"
#include "dsl/dot_export.h"

extern char** environ;

namespace sortie::app {

namespace po = boost::program_options;

namespace {

// Runs `dot -Tsvg` with `dot_text` on its stdin and returns its standard output in `*svg`.
// Returns "" or an error message. dot reads its whole input before it writes: no deadlock.
std::string RenderSvg(const std::string& dot_text, std::string* svg) {
  int in_fds[2], out_fds[2];
  if (pipe(in_fds) != 0) return std::string("pipe: ") + std::strerror(errno);
  if (pipe(out_fds) != 0) {
    close(in_fds[0]);
    close(in_fds[1]);
    return std::string("pipe: ") + std::strerror(errno);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, in_fds[1]);
  posix_spawn_file_actions_addclose(&actions, out_fds[0]);
  std::string program = "dot", format = "-Tsvg";
  char* argv[] = {program.data(), format.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "dot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(in_fds[0]);
  close(out_fds[1]);
  if (spawned != 0) {
    close(in_fds[1]);
    close(out_fds[0]);
    return std::string("cannot run Graphviz 'dot': ") + std::strerror(spawned);
  }
  std::size_t written = 0;
  while (written < dot_text.size()) {
    const ssize_t n = write(in_fds[1], dot_text.data() + written, dot_text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  close(in_fds[1]);
  char buffer[65536];
  for (;;) {
    const ssize_t n = read(out_fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    svg->append(buffer, static_cast<std::size_t>(n));
  }
  close(out_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "Graphviz 'dot' failed";
  return "";
}

}  // namespace

int GraphCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("output,o", po::value<std::string>()->default_value(""),
                        "write OUT.dot (DOT) or OUT.svg (rendered by Graphviz); default: DOT "
                        "on stdout")(
      "robot", po::value<std::string>()->default_value(""),
      "check against this robot's vocabulary instead of the file's `robot`")(
      "force", "overwrite OUT even if sortie did not write it")("file", po::value<std::string>(),
                                                                "mission file");
  po::positional_options_description positional;
  positional.add("file", 1);
  const auto parsed = ParseCommandOptions(context, "graph", "[OPTIONS] FILE [-o OUT.dot|OUT.svg]",
                                          options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  if (parsed->values.count("file") == 0) {
    context.err << "sortie graph: no mission file given\n"
                   "usage: sortie graph [OPTIONS] FILE [-o OUT.dot|OUT.svg]\n";
    return kExitUsage;
  }
  const std::string file = parsed->values["file"].as<std::string>();
  const std::string output = parsed->values["output"].as<std::string>();
  const bool svg = output.size() >= 4 && output.compare(output.size() - 4, 4, ".svg") == 0;
  const bool dot = output.size() >= 4 && output.compare(output.size() - 4, 4, ".dot") == 0;
  if (!output.empty() && !svg && !dot) {
    context.err << "sortie graph: the output must end in .dot or .svg, not '" << output << "'\n";
    return kExitUsage;
  }
  const RobotMissionCheck check =
      CheckMissionForRobot(file, parsed->values["robot"].as<std::string>());
  for (const dsl::Diagnostic& diagnostic : check.result.diagnostics) {
    context.err << dsl::FormatDiagnostic(diagnostic);
  }
  if (check.result.input_unreadable) return kExitUsage;
  if (!check.result.ok()) return kExitFailure;
  const std::string text = dsl::MissionToDot(*check.result.model, *check.vocabulary);
  if (output.empty()) {
    context.out << text;
    return kExitOk;
  }
  // The mark lets a later `graph -o` know the file as its own (WriteOutputFile).
  const bool force = parsed->values.count("force") > 0;
  if (dot) {
    const std::string marked = "// Drawn by `sortie graph` from " + file + "\n" + text;
    return WriteOutputFile(output, marked, force, "graph", context.err) ? kExitOk : kExitUsage;
  }
  std::string svg_text;
  const std::string error = RenderSvg(text, &svg_text);
  if (!error.empty()) {
    context.err << "sortie graph: " << error << "\n";
    return kExitUsage;
  }
  const std::size_t prolog_end = svg_text.starts_with("<?xml") ? svg_text.find('\n') + 1 : 0;
  svg_text.insert(prolog_end, "<!-- Drawn by `sortie graph` from " + file + " -->\n");
  return WriteOutputFile(output, svg_text, force, "graph", context.err) ? kExitOk : kExitUsage;
}

}  // namespace sortie::app
