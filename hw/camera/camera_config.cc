#include "hw/camera/camera_config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace sortie::hw::camera {
namespace {

void Add(std::vector<ConfigProblem>& problems, const toml::node& node, const std::string& key,
         const std::string& message) {
  problems.push_back({static_cast<int>(node.source().begin.line),
                      static_cast<int>(node.source().begin.column),
                      "camera." + key + ": " + message});
}

bool ReadNumber(const toml::node& node, double min, double max, double& out) {
  const auto value = node.value<double>();
  if (!value || !std::isfinite(*value) || *value < min || *value > max) return false;
  out = *value;
  return true;
}

bool ReadVector3(const toml::node& node, Eigen::Vector3d& out) {
  const toml::array* array = node.as_array();
  if (array == nullptr || array->size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    const auto value = array->get(static_cast<std::size_t>(i))->value<double>();
    if (!value || !std::isfinite(*value)) return false;
    out[i] = *value;
  }
  return true;
}

}  // namespace

bool ParseCameraDeviceIndex(std::string_view source, std::optional<int>* index,
                            std::string* error) {
  index->reset();
  const bool digits = !source.empty() && std::all_of(source.begin(), source.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
  if (!digits) return true;
  int value = 0;
  const auto [end, status] = std::from_chars(source.data(), source.data() + source.size(), value);
  if (status != std::errc() || end != source.data() + source.size()) {
    *error = "device index \"" + std::string(source) + "\" is out of range (0.." +
             std::to_string(std::numeric_limits<int>::max()) + ")";
    return false;
  }
  *index = value;
  return true;
}

CameraConfig ParseCameraConfig(const toml::table& root, std::vector<ConfigProblem>& problems) {
  CameraConfig config;
  const toml::node* camera_node = root.get("camera");
  if (camera_node == nullptr) return config;
  if (!camera_node->is_table()) {
    problems.push_back({static_cast<int>(camera_node->source().begin.line),
                        static_cast<int>(camera_node->source().begin.column),
                        "camera: expected a table"});
    return config;
  }
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  for (const auto& [key_view, node] : *camera_node->as_table()) {
    const std::string key(key_view.str());
    const auto number = [&](double min, double max, double& out) {
      if (!ReadNumber(node, min, max, out)) {
        std::ostringstream message;
        message << "expected a number in [" << min << ", " << max << "]";
        Add(problems, node, key, message.str());
      }
    };
    const auto string = [&](std::string& out) {
      const auto value = node.value_exact<std::string>();
      if (!value || value->empty()) {
        Add(problems, node, key, "expected a non-empty string");
      } else {
        out = *value;
      }
    };
    const auto size = [&](int& out) {
      const auto value = node.value_exact<long long>();
      if (!value || *value < 0 || *value > 10000) {
        Add(problems, node, key, "expected an integer in 0..10000 (pixels)");
      } else {
        out = static_cast<int>(*value);
      }
    };
    if (key == "source") {
      string(config.source);
      std::optional<int> index;
      std::string error;
      if (!ParseCameraDeviceIndex(config.source, &index, &error)) Add(problems, node, key, error);
    } else if (key == "width") {
      size(config.width);
    } else if (key == "height") {
      size(config.height);
    } else if (key == "calibration") {
      string(config.calibration);
    } else if (key == "dictionary") {
      string(config.detector.dictionary);
      if (DictionaryByName(config.detector.dictionary) < 0) {
        Add(problems, node, key,
            "unknown ArUco dictionary \"" + config.detector.dictionary +
                "\" (e.g. DICT_4X4_50, DICT_6X6_250, DICT_ARUCO_ORIGINAL)");
      }
    } else if (key == "marker_length_m") {
      number(0.005, 2.0, config.detector.marker_length_m);
    } else if (key == "max_reprojection_error_px") {
      number(0.01, 50.0, config.detector.max_reprojection_error_px);
    } else if (key == "frame_timeout_s") {
      number(0.001, 60.0, config.tracker.frame_timeout_s);
    } else if (key == "forget_after_s") {
      number(0.0, 600.0, config.tracker.forget_after_s);
    } else if (key == "corner_noise_px") {
      number(0.0, 10.0, config.tracker.corner_noise_px);
    } else if (key == "camera_in_body_xyz_m") {
      if (!ReadVector3(node, xyz)) Add(problems, node, key, "expected [x, y, z] in m");
    } else if (key == "camera_in_body_rpy_rad") {
      if (!ReadVector3(node, rpy)) Add(problems, node, key, "expected [roll, pitch, yaw] in rad");
    } else {
      Add(problems, node, key, "unknown key");
    }
  }
  if (config.width > 0 && config.height == 0) {
    problems.push_back({static_cast<int>(camera_node->source().begin.line), 0,
                        "camera.height: needed when camera.width is given"});
  }
  // Optical frame in the body frame: R = Rz(yaw) Ry(pitch) Rx(roll), then the translation.
  config.tracker.camera_in_body = Eigen::Isometry3d::Identity();
  config.tracker.camera_in_body.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                            Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                            Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                               .toRotationMatrix();
  config.tracker.camera_in_body.translation() = xyz;
  // toml++ iterates keys in name order: report in file order.
  std::stable_sort(problems.begin(), problems.end(),
                   [](const ConfigProblem& a, const ConfigProblem& b) { return a.line < b.line; });
  return config;
}

CameraConfig ParseCameraConfig(std::string_view text, std::vector<ConfigProblem>& problems) {
  toml::table root;
  try {
    root = toml::parse(text);
  } catch (const toml::parse_error& error) {
    problems.push_back({static_cast<int>(error.source().begin.line),
                        static_cast<int>(error.source().begin.column),
                        std::string("TOML syntax: ") + std::string(error.description())});
    return {};
  }
  return ParseCameraConfig(root, problems);
}

}  // namespace sortie::hw::camera
