// Configuration of the onboard camera and its marker tracker: the [camera] table of the hardware
// file (robot.toml). Keys, units and defaults are listed in docs/hardware_arm_camera.md. Parsing
// opens neither the device nor the calibration file, and reports every problem with its line.
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>
#include "hw/config_problem.h"

#include "hw/camera/aruco_detector.h"
#include "hw/camera/aruco_tracker.h"

namespace sortie::hw::camera {

using ConfigProblem = hw::ConfigProblem;  // hw/config_problem.h

struct CameraConfig {
  std::string source = "/dev/video0";  // anything cv::VideoCapture opens
  int width = 0;                       // requested capture size, 0: the device's default
  int height = 0;
  std::string calibration = "camera.yaml";  // OpenCV calibration file (relative to the TOML)
  ArucoDetectorConfig detector;
  ArucoTrackerConfig tracker;
};

// A `source` of digits only names a device index ("0", "2"): true with `index` set. Any other
// source (a device path, a file, a pipeline) is not an index: true with `index` empty. Digits
// that are no int (beyond 2147483647): false with the reason in `error`.
bool ParseCameraDeviceIndex(std::string_view source, std::optional<int>* index, std::string* error);

// Reads [camera] (absent: defaults) adding one problem per bad or unknown key.
CameraConfig ParseCameraConfig(const toml::table& root, std::vector<ConfigProblem>& problems);
CameraConfig ParseCameraConfig(std::string_view text, std::vector<ConfigProblem>& problems);

}  // namespace sortie::hw::camera
