#include "app/hardware/hardware_check.h"

#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <tuple>

#include "app/hardware/hardware_config.h"
#include "hw/config_problem.h"
#include "hw/dynamixel/dynamixel_config.h"
#ifdef SORTIE_HAVE_CAMERA
#include "hw/camera/camera_config.h"
#endif

namespace sortie::app {

std::vector<std::string> CheckHardwareFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return {source + ": cannot read the hardware configuration"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& error) {
    std::ostringstream out;
    out << source << ":" << error.source().begin.line << ":" << error.source().begin.column << ": "
        << error.description();
    return {out.str()};
  }

  struct Located {
    int line = 0, column = 0;
    std::string text;
  };
  std::vector<Located> found;
  try {
    ParseHardwareConfig(text, source, /*read_devices=*/false);
  } catch (const HardwareConfigError& error) {
    // "FILE:LINE:COLUMN: ..." or "FILE: ...": the place for sorting.
    const std::string message = error.what();
    Located located{0, 0, message};
    std::istringstream place(message.substr(source.size()));
    char colon = 0;
    if (place >> colon && colon == ':' && place >> located.line >> colon >> located.column) {
    } else {
      located.line = located.column = 0;
    }
    found.push_back(located);
  }
  std::vector<hw::ConfigProblem> problems;
  hw::dynamixel::ParseArmGripperConfig(root, problems);
#ifdef SORTIE_HAVE_CAMERA
  hw::camera::ParseCameraConfig(root, problems);
#else
  if (root.contains("camera")) {
    problems.push_back({root.get("camera")->source().begin.line,
                        root.get("camera")->source().begin.column,
                        "camera: this sortie was built without OpenCV (libopencv-contrib-dev): "
                        "[camera] cannot be checked or flown"});
  }
#endif
  for (const hw::ConfigProblem& problem : problems) {
    std::ostringstream out;
    out << source;
    if (problem.line > 0) out << ":" << problem.line << ":" << problem.column;
    out << ": " << problem.message;
    found.push_back({problem.line, problem.column, out.str()});
  }
  std::stable_sort(found.begin(), found.end(), [](const Located& a, const Located& b) {
    return std::tie(a.line, a.column) < std::tie(b.line, b.column);
  });
  std::vector<std::string> lines;
  for (const Located& located : found) lines.push_back(located.text);
  return lines;
}

}  // namespace sortie::app
