#include "hw/camera/camera_calibration.h"

#include <cmath>

namespace sortie::hw::camera {

namespace {

CameraCalibration Read(cv::FileStorage& storage, const std::string& path) {
  CameraCalibration calibration;
  cv::Mat matrix;
  if (storage["camera_matrix"].empty()) throw CalibrationError(path + ": missing camera_matrix");
  if (!storage["camera_matrix"].isMap()) {
    throw CalibrationError(path +
                           ": camera_matrix must be an !!opencv-matrix (rows, cols, dt, data)");
  }
  storage["camera_matrix"] >> matrix;
  if (matrix.empty()) throw CalibrationError(path + ": missing camera_matrix");
  if (matrix.rows != 3 || matrix.cols != 3) {
    throw CalibrationError(path + ": camera_matrix must be 3x3, found " +
                           std::to_string(matrix.rows) + "x" + std::to_string(matrix.cols));
  }
  matrix.convertTo(matrix, CV_64F);
  calibration.camera_matrix = cv::Matx33d(matrix);
  const cv::Matx33d& k = calibration.camera_matrix;
  if (!(k(0, 0) > 0.0) || !(k(1, 1) > 0.0) || k(2, 2) != 1.0 || k(1, 0) != 0.0 || k(2, 0) != 0.0 ||
      k(2, 1) != 0.0 || !std::isfinite(k(0, 2)) || !std::isfinite(k(1, 2))) {
    throw CalibrationError(path +
                           ": camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  }
  cv::Mat distortion;
  storage["distortion_coefficients"] >> distortion;
  if (distortion.empty()) throw CalibrationError(path + ": missing distortion_coefficients");
  const int count = static_cast<int>(distortion.total());
  if ((distortion.rows != 1 && distortion.cols != 1) ||
      (count != 4 && count != 5 && count != 8 && count != 12 && count != 14)) {
    throw CalibrationError(path +
                           ": distortion_coefficients must be a vector of 4, 5, 8, 12 or "
                           "14 values, found " +
                           std::to_string(count));
  }
  distortion.reshape(1, 1).convertTo(calibration.distortion, CV_64F);
  int width = 0;
  int height = 0;
  if (!storage["image_width"].empty()) storage["image_width"] >> width;
  if (!storage["image_height"].empty()) storage["image_height"] >> height;
  if (width < 0 || height < 0) throw CalibrationError(path + ": negative image size");
  calibration.image_size = cv::Size(width, height);
  return calibration;
}

}  // namespace

CameraCalibration LoadCalibration(const std::string& path) {
  cv::FileStorage storage;
  try {
    if (!storage.open(path, cv::FileStorage::READ)) {
      throw CalibrationError(path + ": cannot open the calibration file");
    }
    return Read(storage, path);
  } catch (const cv::Exception& error) {
    // OpenCV's parser reports the line of a syntax error in its message.
    throw CalibrationError(path + ": not an OpenCV calibration file: " + error.msg);
  }
}

void SaveCalibration(const CameraCalibration& calibration, const std::string& path) {
  cv::FileStorage storage(path, cv::FileStorage::WRITE);
  if (!storage.isOpened()) throw CalibrationError(path + ": cannot write the calibration file");
  storage << "image_width" << calibration.image_size.width;
  storage << "image_height" << calibration.image_size.height;
  storage << "camera_matrix" << cv::Mat(calibration.camera_matrix);
  storage << "distortion_coefficients" << calibration.distortion;
}

}  // namespace sortie::hw::camera
