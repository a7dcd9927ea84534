#pragma once
// A camera image with its time stamp, and the interface every image source implements
// (simulated camera, device, video file, image folder).
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>

namespace visnav::camera {

struct Frame {
  cv::Mat image;          ///< BGR 8-bit (or grey for mono sources)
  double stamp = 0.0;     ///< capture time, seconds
  std::int64_t index = 0; ///< frame counter of the source
  /// Stereo sources: the right image of the rectified pair (`image` is the left); empty for mono.
  cv::Mat right;
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// The next frame, or std::nullopt when none is available (end of file, device error).
  virtual std::optional<Frame> grab() = 0;
};

}  // namespace visnav::camera
