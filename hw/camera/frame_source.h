// Where camera frames come from: a V4L2 device or any source cv::VideoCapture opens (a video
// file, an image sequence "frame_%04d.png", a GStreamer pipeline), or frames a test synthesises.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace sortie::hw::camera {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame into `frame`; false when none is available (device gone, end of file).
  virtual bool Grab(cv::Mat& frame) = 0;
};

// A cv::VideoCapture: `source` is a device path (/dev/video0), a device index ("0"), or anything
// else VideoCapture opens. Throws std::runtime_error naming the source when it does not open, or
// when it is digits that are no device index (ParseCameraDeviceIndex).
class VideoCaptureSource final : public FrameSource {
 public:
  VideoCaptureSource(const std::string& source, int width = 0, int height = 0);
  bool Grab(cv::Mat& frame) override;

 private:
  cv::VideoCapture capture_;
};

}  // namespace sortie::hw::camera
