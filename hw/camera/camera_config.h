// Configuration of the onboard camera and its marker tracker: the [camera] table of the hardware
// file (robot.toml). Keys, units and defaults are listed in docs/hardware_arm_camera.md. Parsing
// opens neither the device nor the calibration file, and reports every problem with its line.
#pragma once

#include <toml++/toml.h>
#include <string>
#include <string_view>
#include <vector>

#include "hw/camera/aruco_detector.h"
#include "hw/camera/aruco_tracker.h"

namespace sortie::hw::camera {

struct ConfigProblem {
  int line = 0;  // 1-based; 0 when a key is missing
  int column = 0;
  std::string message;  // names the key: "camera.marker_length_m: expected ..."
};

struct CameraConfig {
  std::string source = "/dev/video0";  // anything cv::VideoCapture opens
  int width = 0;                       // requested capture size, 0: the device's default
  int height = 0;
  std::string calibration = "camera.yaml";  // OpenCV calibration file (relative to the TOML)
  ArucoDetectorConfig detector;
  ArucoTrackerConfig tracker;
};

// Reads [camera] (absent: defaults) adding one problem per bad or unknown key.
CameraConfig ParseCameraConfig(const toml::table& root, std::vector<ConfigProblem>& problems);
CameraConfig ParseCameraConfig(std::string_view text, std::vector<ConfigProblem>& problems);

}  // namespace sortie::hw::camera
