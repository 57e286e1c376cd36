// ArUco marker pose on synthesised frames: a marker rendered by cv::aruco::drawMarker, warped
// into a 640x480 image by the homography of a known pose and known intrinsics
// (cv::warpPerspective), then blurred and given Gaussian noise from a seeded cv::RNG. The poses
// recovered by ArucoDetector are compared with the truth; the tracker's health and marker ages
// follow hw/tracker.h through occlusion, leaving the view, and a camera that stops.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "hw/camera/aruco_detector.h"
#include "hw/camera/aruco_tracker.h"
#include "hw/camera/camera_calibration.h"
#include "hw/camera/camera_config.h"

namespace sortie::hw::camera {
namespace {

constexpr double kMarkerLength = 0.15;  // m, the black square
constexpr int kWidth = 640;
constexpr int kHeight = 480;

CameraCalibration TestCalibration() {
  CameraCalibration calibration;
  calibration.camera_matrix = cv::Matx33d(600.0, 0.0, 319.5, 0.0, 600.0, 239.5, 0.0, 0.0, 1.0);
  calibration.distortion = cv::Mat::zeros(1, 5, CV_64F);
  calibration.image_size = cv::Size(kWidth, kHeight);
  return calibration;
}

struct RenderOptions {
  double noise_sigma = 3.0;  // grey levels
  double blur_sigma = 0.8;   // px
  std::uint64_t seed = 1;
  bool occlude_half = false;  // a grey bar over the marker's left half
};

// The marker pose in the camera frame: at `position`, rotated by `tilt_rad` about its x axis and
// `yaw_rad` about its normal, facing the camera (marker z toward the camera).
Eigen::Isometry3d MarkerPose(const Eigen::Vector3d& position, double tilt_rad, double yaw_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Facing the camera: marker z = -camera z, marker y = -camera y (upright in the image).
  const Eigen::Matrix3d facing =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.linear() = facing * Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ());
  pose.translation() = position;
  return pose;
}

// Renders marker `id` at `pose` into a grey image; the marker sits on a white card twice its
// size (the quiet zone a printed marker has).
cv::Mat Render(const cv::Ptr<cv::aruco::Dictionary>& dictionary, int id,
               const Eigen::Isometry3d& pose, const CameraCalibration& calibration,
               const RenderOptions& options) {
  constexpr int kTexture = 400;  // px for the black square (6 cells of 4x4 + border)
  cv::Mat marker;
  cv::aruco::drawMarker(dictionary, id, kTexture, marker, 1);
  cv::Mat card(2 * kTexture, 2 * kTexture, CV_8UC1, cv::Scalar(255));
  marker.copyTo(card(cv::Rect(kTexture / 2, kTexture / 2, kTexture, kTexture)));
  // Card corners in the marker frame (the card's side is two marker lengths) and in its texture.
  const double h = kMarkerLength;  // half the card's side
  const std::vector<cv::Point3d> card_corners = {
      {-h, h, 0.0}, {h, h, 0.0}, {h, -h, 0.0}, {-h, -h, 0.0}};
  const float t = 2.0f * kTexture;
  const std::vector<cv::Point2f> texture_corners = {
      {-0.5f, -0.5f}, {t - 0.5f, -0.5f}, {t - 0.5f, t - 0.5f}, {-0.5f, t - 0.5f}};
  cv::Matx33d rotation;
  cv::eigen2cv(Eigen::Matrix3d(pose.linear()), rotation);
  cv::Vec3d rvec;
  cv::Rodrigues(rotation, rvec);
  const cv::Vec3d tvec(pose.translation().x(), pose.translation().y(), pose.translation().z());
  std::vector<cv::Point2d> projected;
  cv::projectPoints(card_corners, rvec, tvec, cv::Mat(calibration.camera_matrix),
                    calibration.distortion, projected);
  const std::vector<cv::Point2f> image_corners(projected.begin(), projected.end());
  const cv::Mat homography = cv::getPerspectiveTransform(texture_corners, image_corners);
  cv::Mat image(kHeight, kWidth, CV_8UC1, cv::Scalar(110));
  cv::warpPerspective(card, image, homography, image.size(), cv::INTER_AREA,
                      cv::BORDER_TRANSPARENT);
  if (options.occlude_half) {
    const std::vector<cv::Point3d> left = {
        {-h, h, 0.0}, {0.0, h, 0.0}, {0.0, -h, 0.0}, {-h, -h, 0.0}};
    std::vector<cv::Point2d> bar;
    cv::projectPoints(left, rvec, tvec, cv::Mat(calibration.camera_matrix), calibration.distortion,
                      bar);
    std::vector<cv::Point> polygon;
    for (const cv::Point2d& p : bar) polygon.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::fillConvexPoly(image, polygon, cv::Scalar(90));
  }
  if (options.blur_sigma > 0.0) cv::GaussianBlur(image, image, cv::Size(0, 0), options.blur_sigma);
  cv::Mat noise(image.size(), CV_16SC1);
  cv::RNG rng(options.seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma);
  cv::Mat noisy;
  image.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(image, CV_8UC1);  // saturates to 0..255
  return image;
}

double AngleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

class ArucoTest : public ::testing::Test {
 protected:
  ArucoTest() : detector_({"DICT_4X4_50", kMarkerLength, 2.0}, TestCalibration()) {}
  ArucoDetector detector_;
};

TEST_F(ArucoTest, RecoversAFrontalMarkerPoseAtOneMetreWithinAMillimetreScaleTolerance) {
  const Eigen::Isometry3d truth = MarkerPose({0.05, -0.03, 1.0}, 0.0, 0.0);
  const cv::Mat image = Render(detector_.dictionary(), 7, truth, TestCalibration(), {});
  const std::vector<MarkerObservation> found = detector_.Detect(image);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 7);
  EXPECT_LT((found[0].pose_in_camera.translation() - truth.translation()).norm(), 0.01);
  // A frontal square constrains its tilt weakly: a few degrees.
  EXPECT_LT(AngleBetween(found[0].pose_in_camera, truth), 4.0 * M_PI / 180.0);
  EXPECT_LT(found[0].reprojection_error_px, 0.5);
  // The marker's z axis points back at the camera (hw/tracker.h: z out of the marker).
  EXPECT_LT(found[0].pose_in_camera.linear().col(2).z(), -0.95);
}

// Position and angle error against distance (the accuracy table in docs/hardware_arm_camera.md):
// per distance, 12 poses (tilts 0..45 deg about x, yaws -29..29 deg with the marker off-centre),
// noise sigma 3 grey levels and blur sigma 0.8 px, at 640x480, f = 600 px, a 15 cm marker.
// Prints the table; the tolerances are about twice the errors measured up to 2 m.
TEST_F(ArucoTest, PoseErrorGrowsWithDistanceWithinTheStatedTolerances) {
  struct Row {
    double distance;
    double max_position_error;  // m; negative: reported, not bounded
    double max_angle_error;     // rad
  };
  // Beyond 2 m the 15 cm marker spans under 45 px and the planar pose ambiguity of a small
  // square (two tilts that fit the corners almost equally) flips some views' orientation: those
  // rows are measured and printed, with detection required but no bound on the error.
  const Row rows[] = {{0.5, 0.005, 2.0 * M_PI / 180},
                      {1.0, 0.012, 2.0 * M_PI / 180},
                      {1.5, 0.020, 3.0 * M_PI / 180},
                      {2.0, 0.030, 3.0 * M_PI / 180},
                      {2.5, -1.0, -1.0},
                      {3.0, -1.0, -1.0}};
  const double tilts[] = {0.0, 0.35, 0.6, 0.78};
  const double yaws[] = {-0.5, 0.0, 0.5};
  std::printf(
      "distance_m  detected  pos_err_mean_mm  pos_err_max_mm  ang_err_mean_deg  ang_err_max_deg\n");
  std::uint64_t seed = 1;
  for (const Row& row : rows) {
    double position_sum = 0.0, position_max = 0.0, angle_sum = 0.0, angle_max = 0.0;
    int detected = 0, total = 0;
    for (double tilt : tilts) {
      for (double yaw : yaws) {
        const double offset = 0.12 * row.distance * (yaw > 0 ? 1 : (yaw < 0 ? -1 : 0));
        const Eigen::Isometry3d truth =
            MarkerPose({offset, 0.05 * row.distance, row.distance}, tilt, yaw);
        RenderOptions options;
        options.seed = seed++;
        const std::vector<MarkerObservation> found =
            detector_.Detect(Render(detector_.dictionary(), 3, truth, TestCalibration(), options));
        ++total;
        if (found.size() != 1 || found[0].id != 3) continue;
        ++detected;
        const double position =
            (found[0].pose_in_camera.translation() - truth.translation()).norm();
        const double angle = AngleBetween(found[0].pose_in_camera, truth);
        position_sum += position;
        angle_sum += angle;
        position_max = std::max(position_max, position);
        angle_max = std::max(angle_max, angle);
      }
    }
    std::printf("%10.1f  %5d/%-2d  %15.1f  %14.1f  %16.2f  %15.2f\n", row.distance, detected, total,
                1000 * position_sum / std::max(detected, 1), 1000 * position_max,
                angle_sum / std::max(detected, 1) * 180 / M_PI, angle_max * 180 / M_PI);
    EXPECT_EQ(detected, total) << "at " << row.distance << " m";
    if (row.max_position_error > 0.0) {
      EXPECT_LT(position_max, row.max_position_error) << "at " << row.distance << " m";
      EXPECT_LT(angle_max, row.max_angle_error) << "at " << row.distance << " m";
    }
  }
}

// The planar ambiguity on rendered frames: a 15 cm marker at 3 m (30 px wide), tilted 0.15 rad,
// in 60 frames with fresh image noise. Each frame's lower-error pose is the mirror in a good
// share of them (about 0.3 rad off); the tracker that weighs the two fits over frames
// (corner_noise_px) reports the mirror in a few frames at most.
TEST_F(ArucoTest, TheTrackerResolvesTheMirrorPoseOfAnAmbiguousViewOverFrames) {
  const Eigen::Isometry3d truth = MarkerPose({0.1, 0.05, 3.0}, 0.15, 0.2);
  ArucoTrackerConfig weighing;
  weighing.corner_noise_px = 0.5;
  ArucoTrackerConfig lower_error;
  lower_error.corner_noise_px = 0.0;
  ArucoTracker weighed(weighing, detector_);
  ArucoTracker unweighed(lower_error, detector_);
  int ambiguous = 0, weighed_wrong = 0, unweighed_wrong = 0;
  for (int frame = 0; frame < 60; ++frame) {
    RenderOptions options;
    options.seed = 100 + static_cast<std::uint64_t>(frame);
    const cv::Mat image = Render(detector_.dictionary(), 4, truth, TestCalibration(), options);
    const std::vector<MarkerObservation> found = detector_.Detect(image);
    ASSERT_EQ(found.size(), 1u);
    if (found[0].mirror) ++ambiguous;
    const double t = frame / 30.0;
    weighed.ProcessFrame(image, t);
    unweighed.ProcessFrame(image, t);
    auto wrong = [&](const ArucoTracker& tracker) {
      const TrackerOutput output = tracker.Output();  // Find points into it
      const TrackedMarker* seen = output.Find(4);
      return seen == nullptr || AngleBetween(seen->pose_in_camera, truth) > 0.2;
    };
    if (frame >= 5 && wrong(weighed)) ++weighed_wrong;
    if (wrong(unweighed)) ++unweighed_wrong;
  }
  std::printf("ambiguous %d/60, lower-error wrong %d, weighed wrong %d (after frame 5)\n",
              ambiguous, unweighed_wrong, weighed_wrong);
  EXPECT_GE(ambiguous, 50);
  // Measured: 26 of 60 against 2 of 55 (the fits differ little at 30 px, so the evidence is slow).
  EXPECT_GE(unweighed_wrong, 15);
  EXPECT_LE(weighed_wrong, unweighed_wrong / 5);
}

TEST_F(ArucoTest, AHalfOccludedMarkerIsNotDetected) {
  RenderOptions options;
  options.occlude_half = true;
  const cv::Mat image = Render(detector_.dictionary(), 7, MarkerPose({0.0, 0.0, 1.0}, 0.2, 0.1),
                               TestCalibration(), options);
  EXPECT_TRUE(detector_.Detect(image).empty());
}

TEST_F(ArucoTest, TrackerAgesAnOccludedOrOutOfViewMarkerThenDropsItAndTurnsUnhealthyWithoutFrames) {
  ArucoTrackerConfig config;
  config.frame_timeout_s = 0.5;
  config.forget_after_s = 1.0;
  ArucoTracker tracker(config, detector_);
  EXPECT_FALSE(tracker.Output().healthy);  // no frame yet
  const CameraCalibration calibration = TestCalibration();
  const Eigen::Isometry3d truth = MarkerPose({0.0, 0.0, 1.2}, 0.3, 0.0);
  tracker.ProcessFrame(Render(detector_.dictionary(), 5, truth, calibration, {}), 0.0);
  TrackerOutput output = tracker.Output();
  ASSERT_TRUE(output.healthy);
  ASSERT_NE(output.Find(5), nullptr);
  EXPECT_EQ(output.Find(5)->age_s, 0.0);
  EXPECT_LT((output.Find(5)->pose_in_camera.translation() - truth.translation()).norm(), 0.02);

  // Occluded for 0.6 s: healthy (frames arrive), the marker ages.
  RenderOptions occluded;
  occluded.occlude_half = true;
  for (int i = 1; i <= 6; ++i) {
    tracker.ProcessFrame(Render(detector_.dictionary(), 5, truth, calibration, occluded), 0.1 * i);
  }
  output = tracker.Output();
  EXPECT_TRUE(output.healthy);
  ASSERT_NE(output.Find(5), nullptr);
  EXPECT_NEAR(output.Find(5)->age_s, 0.6, 1e-9);

  // Out of view (beside the image) until 1.2 s: the marker is dropped, the mission is blind.
  const Eigen::Isometry3d beside = MarkerPose({2.0, 0.0, 1.2}, 0.0, 0.0);
  for (int i = 7; i <= 12; ++i) {
    tracker.ProcessFrame(Render(detector_.dictionary(), 5, beside, calibration, {}), 0.1 * i);
  }
  output = tracker.Output();
  EXPECT_TRUE(output.healthy);
  EXPECT_EQ(output.Find(5), nullptr);
  EXPECT_TRUE(output.markers.empty());

  // Back in view: found again with age 0.
  tracker.ProcessFrame(Render(detector_.dictionary(), 5, truth, calibration, {}), 1.3);
  ASSERT_TRUE(tracker.Output().Has(5));

  // The camera delivers empty frames, then nothing: unhealthy after the frame timeout.
  tracker.ProcessFrame(cv::Mat(), 1.6);
  EXPECT_TRUE(tracker.Output().healthy);
  tracker.SetTime(1.81);
  EXPECT_FALSE(tracker.Output().healthy);
  EXPECT_EQ(tracker.Status().health, DriverHealth::kNotResponding);
  EXPECT_EQ(tracker.Status().last_update_s, 1.3);
}

TEST_F(ArucoTest, VideoCaptureSourceReadsAnImageSequenceThroughTheTracker) {
  const std::filesystem::path dir = std::filesystem::path(SORTIE_BINARY_DIR) / "aruco_sequence";
  std::filesystem::create_directories(dir);
  const CameraCalibration calibration = TestCalibration();
  for (int i = 0; i < 3; ++i) {
    const cv::Mat image = Render(detector_.dictionary(), 9,
                                 MarkerPose({0.0, 0.0, 0.8 + 0.1 * i}, 0.2, 0.0), calibration, {});
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%04d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), image));
  }
  VideoCaptureSource source((dir / "frame_%04d.png").string());
  ArucoTracker tracker({}, detector_);
  int frames = 0;
  while (frames < 10 && tracker.PollSource(source, 0.1 * frames)) ++frames;
  EXPECT_EQ(frames, 3);
  const TrackerOutput output = tracker.Output();
  ASSERT_NE(output.Find(9), nullptr);
  EXPECT_NEAR(output.Find(9)->pose_in_camera.translation().z(), 1.0, 0.02);
  EXPECT_THROW(VideoCaptureSource((dir / "missing_%04d.png").string()), std::runtime_error);
}

TEST(CameraCalibrationTest, ReadsTheStandardOpenCvCalibrationFileAndNamesWhatIsMissing) {
  const std::filesystem::path dir = std::filesystem::path(SORTIE_BINARY_DIR) / "calibration_test";
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "camera.yaml").string();
  {
    std::ofstream out(good);
    out << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
           "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
           "   data: [ 612.5, 0., 320.1, 0., 611.0, 241.7, 0., 0., 1. ]\n"
           "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
           "   data: [ -0.12, 0.05, 0.001, -0.002, 0. ]\n";
  }
  const CameraCalibration calibration = LoadCalibration(good);
  EXPECT_EQ(calibration.camera_matrix(0, 0), 612.5);
  EXPECT_EQ(calibration.camera_matrix(1, 2), 241.7);
  EXPECT_EQ(calibration.distortion.at<double>(0, 0), -0.12);
  EXPECT_EQ(calibration.distortion.total(), 5u);
  EXPECT_EQ(calibration.image_size, cv::Size(640, 480));

  const std::string missing = (dir / "no_distortion.yaml").string();
  {
    std::ofstream out(missing);
    out << "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
           "   data: [ 600., 0., 320., 0., 600., 240., 0., 0., 1. ]\n";
  }
  try {
    LoadCalibration(missing);
    FAIL() << "expected a CalibrationError";
  } catch (const CalibrationError& error) {
    EXPECT_NE(std::string(error.what()).find("missing distortion_coefficients"), std::string::npos);
  }
  EXPECT_THROW(LoadCalibration((dir / "absent.yaml").string()), CalibrationError);
  const std::string garbage = (dir / "garbage.yaml").string();
  {
    std::ofstream out(garbage);
    out << "%YAML:1.0\n---\ncamera_matrix: [ 1, 2\n";
  }
  EXPECT_THROW(LoadCalibration(garbage), CalibrationError);
  const std::string wrong_type = (dir / "wrong_type.yaml").string();
  {
    std::ofstream out(wrong_type);
    out << "%YAML:1.0\n---\ncamera_matrix: \"600 0 320\"\ndistortion_coefficients: 3\n";
  }
  EXPECT_THROW(LoadCalibration(wrong_type), CalibrationError);
}

TEST(CameraConfigTest, ParsesTheCameraTableAndReportsEveryProblemWithItsLine) {
  std::vector<ConfigProblem> problems;
  const CameraConfig config = ParseCameraConfig(
      "[camera]\n"
      "source = \"/dev/video2\"\n"
      "calibration = \"flea3.yaml\"\n"
      "dictionary = \"DICT_6X6_250\"\n"
      "marker_length_m = 0.12\n"
      "camera_in_body_xyz_m = [0.1, 0.0, -0.05]\n"
      "camera_in_body_rpy_rad = [0.0, 0.0, 0.0]\n",
      problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(config.source, "/dev/video2");
  EXPECT_EQ(config.detector.dictionary, "DICT_6X6_250");
  EXPECT_EQ(config.detector.marker_length_m, 0.12);
  EXPECT_EQ(config.tracker.camera_in_body.translation(), Eigen::Vector3d(0.1, 0.0, -0.05));

  problems.clear();
  ParseCameraConfig(
      "[camera]\n"
      "dictionary = \"DICT_9X9\"\n"
      "marker_length_m = -1\n"
      "frame_timeout_s = \"fast\"\n"
      "camera_in_body_xyz_m = [0.1, 0.0]\n"
      "lens = \"wide\"\n",
      problems);
  ASSERT_EQ(problems.size(), 5u);
  EXPECT_EQ(problems[0].line, 2);
  EXPECT_NE(problems[0].message.find("camera.dictionary: unknown ArUco dictionary"),
            std::string::npos);
  EXPECT_EQ(problems[1].line, 3);
  EXPECT_NE(problems[1].message.find("camera.marker_length_m"), std::string::npos);
  EXPECT_EQ(problems[2].line, 4);
  EXPECT_EQ(problems[3].line, 5);
  EXPECT_EQ(problems[4].line, 6);
  EXPECT_NE(problems[4].message.find("camera.lens: unknown key"), std::string::npos);
}

// A source of digits is a device index: one beyond int used to throw std::out_of_range from
// std::stoi when the camera opened (not a config problem, not a runtime_error naming it).
TEST(CameraConfigTest, ADeviceIndexBeyondIntIsAProblemWithItsLineAndNoCrashWhenOpened) {
  std::optional<int> index;
  std::string error;
  EXPECT_TRUE(ParseCameraDeviceIndex("2", &index, &error));
  EXPECT_EQ(index, 2);
  EXPECT_TRUE(ParseCameraDeviceIndex("/dev/video2", &index, &error));
  EXPECT_FALSE(index.has_value());
  EXPECT_FALSE(ParseCameraDeviceIndex("99999999999999999999", &index, &error));

  std::vector<ConfigProblem> problems;
  ParseCameraConfig("[camera]\nwidth = 640\nsource = \"99999999999999999999\"\nheight = 480\n",
                    problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].line, 3);
  EXPECT_EQ(problems[0].message,
            "camera.source: device index \"99999999999999999999\" is out of range "
            "(0..2147483647)");

  try {
    VideoCaptureSource source("99999999999999999999");
    FAIL() << "a device index beyond int opened";
  } catch (const std::runtime_error& opened) {
    EXPECT_NE(std::string(opened.what()).find("camera source 99999999999999999999: device index"),
              std::string::npos)
        << opened.what();
  }
}

TEST(CameraConfigTest, TheDocumentedExampleParsesWithoutProblems) {
  std::ifstream in(std::string(SORTIE_SOURCE_DIR) + "/docs/hardware_arm_camera.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::size_t begin = doc.find("```toml\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  std::vector<ConfigProblem> problems;
  const CameraConfig config =
      ParseCameraConfig(std::string_view(doc).substr(begin + 8, end - begin - 8), problems);
  for (const ConfigProblem& problem : problems)
    ADD_FAILURE() << problem.line << ": " << problem.message;
  EXPECT_EQ(config.detector.dictionary, "DICT_4X4_50");
  EXPECT_EQ(config.width, 640);
}

}  // namespace
}  // namespace sortie::hw::camera
