#include "visnav/vision/image_quality.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "visnav/core/error.hpp"

namespace visnav::vision {

double laplacian_sharpness(const cv::Mat& image) {
  require(
      !image.empty() && image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3),
      "sharpness: need an 8-bit grey or BGR image");
  cv::Mat grey, lap;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  cv::Laplacian(grey, lap, CV_32F);
  cv::Scalar mean_lap, sd_lap;
  cv::meanStdDev(lap, mean_lap, sd_lap);
  const double mean_grey = cv::mean(grey)[0];
  return mean_grey > 0.0 ? sd_lap[0] * sd_lap[0] / (mean_grey * mean_grey) : 0.0;
}

void SharpnessGateOptions::validate() const {
  require(window >= 1 && window <= 1000, "sharpness gate: window must be 1..1000, got {}", window);
  require(min_ratio >= 0.0 && min_ratio < 1.0 && max_ratio > 1.0,
          "sharpness gate: need 0 <= min_ratio < 1 < max_ratio, got {} and {}", min_ratio,
          max_ratio);
  require(max_refused >= 1, "sharpness gate: max_refused must be >= 1, got {}", max_refused);
}

SharpnessGate::SharpnessGate(const SharpnessGateOptions& options) : options_(options) {
  options_.validate();
}

bool SharpnessGate::accept(const cv::Mat& image) {
  last_ = laplacian_sharpness(image);
  auto agrees = [&](double reference) {
    return last_ >= options_.min_ratio * reference && last_ <= options_.max_ratio * reference;
  };
  if (accepted_.empty()) {
    // Settling: two frames in a row that agree are both sharp (a fault rarely hits two).
    reference_ = previous_.value_or(0.0);
    const bool ok = previous_ && agrees(*previous_);
    if (ok) accepted_.push_back(*previous_);
    previous_ = last_;
    if (!ok) return false;
    accepted_.push_back(last_);
    return true;
  }
  std::vector<double> v(accepted_.begin(), accepted_.end());
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  reference_ = v[v.size() / 2];
  const bool ok = agrees(reference_);
  if (!ok && ++refused_in_row_ <= options_.max_refused) {
    ++refused_total_;
    return false;
  }
  if (!ok) accepted_.clear();  // refused too long: the scene changed, not the camera
  refused_in_row_ = 0;
  accepted_.push_back(last_);
  while (static_cast<int>(accepted_.size()) > options_.window) accepted_.pop_front();
  return true;
}

}  // namespace visnav::vision
