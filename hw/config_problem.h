// One problem in a hardware file (robot.toml), as every reader of its tables reports it: the
// DYNAMIXEL arm and gripper (hw/dynamixel/dynamixel_config.h), the camera
// (hw/camera/camera_config.h) and the autopilot's (app/hardware/hardware_config.h), so that
// `sortie check --hardware` lists them all in one form, "FILE:LINE:COLUMN: message".
#pragma once

#include <string>

namespace sortie::hw {

struct ConfigProblem {
  int line = 0;  // 1-based; 0 when the key is missing (no place to point at)
  int column = 0;
  std::string message;  // names the key: "arm.shoulder.id: expected an integer in 0..252, ..."
};

}  // namespace sortie::hw
