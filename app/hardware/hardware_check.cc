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

  std::vector<hw::ConfigProblem> problems;
  ReadHardwareConfig(text, source, problems, /*read_devices=*/false);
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
  std::stable_sort(problems.begin(), problems.end(),
                   [](const hw::ConfigProblem& a, const hw::ConfigProblem& b) {
                     return std::tie(a.line, a.column) < std::tie(b.line, b.column);
                   });
  std::vector<std::string> lines;
  for (const hw::ConfigProblem& problem : problems) {
    lines.push_back(FormatConfigProblem(source, problem));
  }
  return lines;
}

}  // namespace sortie::app
