#include "hw/camera/frame_source.h"

#include <stdexcept>

#include "hw/camera/camera_config.h"

namespace sortie::hw::camera {

VideoCaptureSource::VideoCaptureSource(const std::string& source, int width, int height) {
  std::optional<int> index;
  std::string error;
  if (!ParseCameraDeviceIndex(source, &index, &error)) {
    throw std::runtime_error("camera source " + source + ": " + error);
  }
  const bool opened = index ? capture_.open(*index) : capture_.open(source);
  if (!opened) throw std::runtime_error("cannot open camera source " + source);
  if (width > 0) capture_.set(cv::CAP_PROP_FRAME_WIDTH, width);
  if (height > 0) capture_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
}

bool VideoCaptureSource::Grab(cv::Mat& frame) { return capture_.read(frame) && !frame.empty(); }

}  // namespace sortie::hw::camera
