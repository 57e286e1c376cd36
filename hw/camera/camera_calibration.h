// A camera's intrinsic calibration, read from the standard OpenCV calibration file that
// opencv's calibration tools write (cv::FileStorage, YAML or XML): `camera_matrix` (3x3) and
// `distortion_coefficients` (1xN or Nx1, N in 4, 5, 8, 12, 14), optionally `image_width` and
// `image_height` in pixels.
#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace sortie::hw::camera {

struct CameraCalibration {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // fx 0 cx; 0 fy cy; 0 0 1 (pixels)
  cv::Mat distortion;                              // CV_64F row vector, may be empty
  cv::Size image_size;                             // (0, 0) when the file does not say
};

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws CalibrationError naming the file and the missing or malformed entry.
CameraCalibration LoadCalibration(const std::string& path);
// Writes `calibration` in the same format (used by tests and by `sortie` tooling).
void SaveCalibration(const CameraCalibration& calibration, const std::string& path);

}  // namespace sortie::hw::camera
