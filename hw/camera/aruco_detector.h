// ArUco marker detection (OpenCV contrib's cv::aruco, 4.6) with each marker's pose from its four
// corners: solvePnPGeneric with the IPPE_SQUARE solver (both of its solutions, the lower-error one
// first) on the undistorted corners' square model, the
// same model as cv::aruco::estimatePoseSingleMarkers (marker frame at the centre, x right, y up,
// z out of the printed face toward the camera; corners in aruco's order top-left, top-right,
// bottom-right, bottom-left).
//
// Poses are in the camera's optical frame (hw/tracker.h: z along the view, x right, y down),
// metres and radians.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <opencv2/aruco.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hw/camera/camera_calibration.h"
#include "hw/tracker.h"

namespace sortie::hw::camera {

struct MarkerObservation {
  int id = 0;
  Eigen::Isometry3d pose_in_camera = Eigen::Isometry3d::Identity();  // the lower-error solution
  std::array<cv::Point2f, 4> corners;                                // pixels, aruco order
  double reprojection_error_px = 0.0;                                // RMS over the four corners
  // IPPE_SQUARE's other solution (the mirror tilt about the viewing ray) where it passes the same
  // checks: the tracker resolves the ambiguity over frames (hw/tracker.h, MarkerSighting).
  std::optional<MarkerPoseSolution> mirror;

  MarkerSighting Sighting() const { return {id, {pose_in_camera, reprojection_error_px}, mirror}; }
};

struct ArucoDetectorConfig {
  std::string dictionary = "DICT_4X4_50";  // a cv::aruco predefined dictionary's name
  double marker_length_m = 0.10;           // side of the black square
  // A pose whose corners reproject worse than this is dropped (a misdetection or a warped view).
  double max_reprojection_error_px = 2.0;
};

// The cv::aruco predefined dictionary with that name (DICT_4X4_50 ... DICT_ARUCO_ORIGINAL,
// DICT_APRILTAG_16h5 ...); -1 when unknown.
int DictionaryByName(const std::string& name);

class ArucoDetector {
 public:
  // Throws std::invalid_argument for an unknown dictionary or a non-positive marker length.
  ArucoDetector(ArucoDetectorConfig config, CameraCalibration calibration);

  // Markers in a BGR or grey image, ascending id (the first detection of a repeated id).
  std::vector<MarkerObservation> Detect(const cv::Mat& image) const;

  const CameraCalibration& calibration() const { return calibration_; }
  const ArucoDetectorConfig& config() const { return config_; }
  const cv::Ptr<cv::aruco::Dictionary>& dictionary() const { return dictionary_; }

 private:
  ArucoDetectorConfig config_;
  CameraCalibration calibration_;
  cv::Ptr<cv::aruco::Dictionary> dictionary_;
  cv::Ptr<cv::aruco::DetectorParameters> parameters_;
};

}  // namespace sortie::hw::camera
