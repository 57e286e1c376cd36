#include "hw/camera/aruco_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <utility>

namespace sortie::hw::camera {

int DictionaryByName(const std::string& name) {
  static const std::pair<const char*, int> kNames[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
      {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
  };
  for (const auto& [known, value] : kNames) {
    if (name == known) return value;
  }
  return -1;
}

ArucoDetector::ArucoDetector(ArucoDetectorConfig config, CameraCalibration calibration)
    : config_(std::move(config)), calibration_(std::move(calibration)) {
  const int dictionary = DictionaryByName(config_.dictionary);
  if (dictionary < 0) throw std::invalid_argument("unknown ArUco dictionary " + config_.dictionary);
  if (!(config_.marker_length_m > 0.0)) {
    throw std::invalid_argument("the marker length must be positive");
  }
  dictionary_ = cv::aruco::getPredefinedDictionary(dictionary);
  parameters_ = cv::aruco::DetectorParameters::create();
  parameters_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
}

std::vector<MarkerObservation> ArucoDetector::Detect(const cv::Mat& image) const {
  std::vector<MarkerObservation> observations;
  if (image.empty()) return observations;
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, dictionary_, corners, ids, parameters_);

  const double half = config_.marker_length_m / 2.0;
  const std::vector<cv::Point3d> model = {
      {-half, half, 0.0}, {half, half, 0.0}, {half, -half, 0.0}, {-half, -half, 0.0}};
  const cv::Mat camera_matrix(calibration_.camera_matrix);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const bool repeated = std::any_of(observations.begin(), observations.end(),
                                      [&](const MarkerObservation& o) { return o.id == ids[i]; });
    if (repeated || corners[i].size() != 4) continue;
    const std::vector<cv::Point2d> image_points(corners[i].begin(), corners[i].end());
    std::vector<cv::Mat> rvecs;
    std::vector<cv::Mat> tvecs;
    cv::solvePnPGeneric(model, image_points, camera_matrix, calibration_.distortion, rvecs, tvecs,
                        false, cv::SOLVEPNP_IPPE_SQUARE);
    std::vector<MarkerPoseSolution> solutions;
    for (std::size_t s = 0; s < rvecs.size() && s < tvecs.size(); ++s) {
      const cv::Vec3d rvec(rvecs[s]);
      const cv::Vec3d tvec(tvecs[s]);
      if (!(tvec[2] > 0.0)) continue;  // behind the camera: a degenerate solution
      std::vector<cv::Point2d> reprojected;
      cv::projectPoints(model, rvec, tvec, camera_matrix, calibration_.distortion, reprojected);
      double squared = 0.0;
      for (int c = 0; c < 4; ++c) {
        const cv::Point2d d =
            reprojected[static_cast<std::size_t>(c)] - image_points[static_cast<std::size_t>(c)];
        squared += d.dot(d);
      }
      const double rms = std::sqrt(squared / 4.0);
      if (!(rms <= config_.max_reprojection_error_px)) continue;
      cv::Matx33d rotation;
      cv::Rodrigues(rvec, rotation);
      Eigen::Matrix3d r;
      cv::cv2eigen(rotation, r);
      MarkerPoseSolution solution;
      solution.pose_in_camera.linear() = r;
      solution.pose_in_camera.translation() = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
      solution.rms_error_px = rms;
      solutions.push_back(solution);
    }
    if (solutions.empty()) continue;
    std::sort(solutions.begin(), solutions.end(),
              [](const MarkerPoseSolution& a, const MarkerPoseSolution& b) {
                return a.rms_error_px < b.rms_error_px;
              });
    MarkerObservation observation;
    observation.id = ids[i];
    observation.pose_in_camera = solutions[0].pose_in_camera;
    observation.reprojection_error_px = solutions[0].rms_error_px;
    if (solutions.size() > 1) observation.mirror = solutions[1];
    for (int c = 0; c < 4; ++c)
      observation.corners[static_cast<std::size_t>(c)] = corners[i][static_cast<std::size_t>(c)];
    observations.push_back(observation);
  }
  std::sort(observations.begin(), observations.end(),
            [](const MarkerObservation& a, const MarkerObservation& b) { return a.id < b.id; });
  return observations;
}

}  // namespace sortie::hw::camera
