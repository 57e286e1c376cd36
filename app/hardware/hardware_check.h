// `sortie check --hardware robot.toml` (issue 19): every problem of a hardware file, in file
// order, opening nothing (no endpoint, no serial port, no camera, no calibration file). Every
// table reports every problem: the autopilot, geofence and arming tables
// (app/hardware/hardware_config.h), [arm], [gripper] (hw/dynamixel/dynamixel_config.h) and
// [camera] (hw/camera/camera_config.h, when sortie is built with OpenCV).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sortie::app {

// "FILE:LINE:COLUMN: message" (or "FILE: message" where there is no place), sorted by line;
// empty when the file is good.
std::vector<std::string> CheckHardwareFile(const std::filesystem::path& path);

}  // namespace sortie::app
