#include "app/console/machine_graph.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

extern char** environ;

namespace sortie::console {

std::string RenderDotToSvg(const std::string& dot_text, std::string* error) {
  // The SVG goes to a private temporary file, so that writing DOT to the pipe cannot deadlock
  // against dot's output.
  const char* tmpdir = std::getenv("TMPDIR");
  std::string path = std::string(tmpdir != nullptr && *tmpdir != '\0' ? tmpdir : "/tmp") +
                     "/sortie-console-XXXXXX";
  const int file = mkstemp(path.data());
  if (file < 0) {
    *error = std::string("cannot create a temporary file: ") + std::strerror(errno);
    return "";
  }
  close(file);
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    unlink(path.c_str());
    return "";
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  std::string program = "dot", format = "-Tsvg", flag = "-o";
  char* argv[] = {program.data(), format.data(), flag.data(), path.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "dot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[0]);
  if (spawned != 0) {
    close(pipe_fds[1]);
    unlink(path.c_str());
    *error = std::string("cannot run Graphviz 'dot': ") + std::strerror(spawned);
    return "";
  }
  std::size_t written = 0;
  while (written < dot_text.size()) {
    const ssize_t n = write(pipe_fds[1], dot_text.data() + written, dot_text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    written += static_cast<std::size_t>(n);
  }
  close(pipe_fds[1]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream svg;
  svg << stream.rdbuf();
  unlink(path.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || svg.str().empty()) {
    *error = "Graphviz 'dot' failed";
    return "";
  }
  return svg.str();
}

}  // namespace sortie::console
