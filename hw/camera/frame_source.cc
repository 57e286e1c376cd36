#include "hw/camera/frame_source.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace sortie::hw::camera {

VideoCaptureSource::VideoCaptureSource(const std::string& source, int width, int height) {
  const bool index = !source.empty() && std::all_of(source.begin(), source.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
  const bool opened = index ? capture_.open(std::stoi(source)) : capture_.open(source);
  if (!opened) throw std::runtime_error("cannot open camera source " + source);
  if (width > 0) capture_.set(cv::CAP_PROP_FRAME_WIDTH, width);
  if (height > 0) capture_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
}

bool VideoCaptureSource::Grab(cv::Mat& frame) { return capture_.read(frame) && !frame.empty(); }

}  // namespace sortie::hw::camera
