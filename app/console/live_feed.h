// What the console shows of a running robot besides the state machine: one plain value the trial
// runner (or a hardware run) fills each tick and hands to ConsoleMonitor::PublishFeed. Nothing
// here refers to the simulator, the drivers or the controllers: the runner copies their values in.
// Units are SI; frames are the world frame (x forward, y left, z up), yaw about +z.
#pragma once

#include <string>
#include <vector>

namespace sortie::console {

// One component's health: a verdict and a short human reason ("ok", "lost 0.3 s", "stale").
struct ComponentHealth {
  std::string name;  // "controller", "gripper", "motion_capture", "tracker", "driver:imu"
  bool ok = true;
  std::string detail;
};

struct HealthReport {
  double battery_ratio = 1.0;    // state of charge, 0..1
  double battery_voltage = 0.0;  // V (0: unknown)
  std::string controller;        // the active controller's name and status ("position: ok")
  bool controller_ok = true;
  std::string gripper;  // "open", "closed", "holding", "fault: ..."
  bool gripper_ok = true;
  bool motion_capture_ok = true;
  bool tracker_ok = true;
  std::string tracker;                   // "tracking package 2", "lost"
  std::vector<ComponentHealth> drivers;  // every simulated or hardware driver, in a fixed order
};

struct Pose {
  double x = 0.0, y = 0.0, z = 0.0;  // m
  double yaw = 0.0;                  // rad
};

// A named scalar of the controller's command ("thrust", "roll", ...) with its unit symbol.
struct CommandComponent {
  std::string name;
  double value = 0.0;
  std::string unit;  // "N", "rad", "rad/s", "m/s^2"
};

// An object of the scene, drawn as a box: the robot, a package, a slot of the shelf.
struct SceneObject {
  enum class Kind { kRobot, kPackage, kSlot };
  Kind kind = Kind::kPackage;
  std::string id;  // unique within the scene: "robot", "package_1", "slot_2"
  Pose pose;
  double size_x = 0.1, size_y = 0.1, size_z = 0.1;  // m
  std::string label;                                // drawn beside it ("held", "filled")
};

struct LiveFeed {
  double time = 0.0;  // mission clock, s
  HealthReport health;
  Pose pose;       // estimated
  Pose reference;  // what the controller tracks
  std::vector<CommandComponent> command;
  std::vector<SceneObject> scene;
};

}  // namespace sortie::console
