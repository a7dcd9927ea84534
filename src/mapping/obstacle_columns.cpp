#include "visnav/mapping/obstacle_columns.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "visnav/core/error.hpp"

namespace visnav::mapping {

void ObstacleColumnOptions::validate() const {
  require(std::isfinite(min_height_m) && std::isfinite(max_height_m) && min_height_m > 0.0 &&
              max_height_m > min_height_m,
          "obstacle columns: need 0 < min height < max height, got {} and {}", min_height_m,
          max_height_m);
  require(std::isfinite(max_step_px) && max_step_px > 0.0,
          "obstacle columns: max step must be > 0 px, got {}", max_step_px);
  require(max_gap_rows >= 0 && min_run_rows >= 1,
          "obstacle columns: need max gap >= 0 and min run >= 1 rows");
  require(std::isfinite(max_range_error_m) && max_range_error_m > 0.0,
          "obstacle columns: max range error must be > 0 m, got {}", max_range_error_m);
}

cv::Mat reject_column_outliers(const cv::Mat& disparity, const vision::StereoGeometry& g,
                               const Eigen::Isometry3d& camera_T_ground,
                               const ObstacleColumnOptions& o, ObstacleColumnStats* stats) {
  g.validate();
  o.validate();
  require(disparity.type() == CV_32F, "obstacle columns: disparity must be CV_32F");
  require(camera_T_ground.matrix().allFinite(), "obstacle columns: ground pose not finite");
  cv::Mat out = disparity.clone();
  ObstacleColumnStats st;
  // Pixel (x, y) at disparity d is the camera point Z r, r = ((x - cu) / f, (y - cv) / f, 1),
  // Z = f b / d. In the ground frame its height is Z (R r).z + t.z and its horizontal range from
  // the camera's foot Z |(R r).xy|: both linear in Z = f b / d.
  const Eigen::Isometry3d ground_T_camera = camera_T_ground.inverse();
  const Eigen::Matrix3d R = ground_T_camera.linear();
  const double h0 = ground_T_camera.translation().z();
  const double fb = g.focal_px * g.baseline_m;
  auto ray = [&](int x, int y) {
    const double xn = (x - g.cu) / g.focal_px, yn = (y - g.cv) / g.focal_px;
    return Eigen::Vector3d(R(0, 0) * xn + R(0, 1) * yn + R(0, 2),
                           R(1, 0) * xn + R(1, 1) * yn + R(1, 2),
                           R(2, 0) * xn + R(2, 1) * yn + R(2, 2));
  };
  auto valid = [](float d) { return d > 0.0f && std::isfinite(d); };
  std::vector<int> rows;
  std::vector<double> ranges, sorted;
  auto close_run = [&](int x) {
    const int n = static_cast<int>(rows.size());
    if (n == 0) return;
    if (n < o.min_run_rows) {
      for (int y : rows) out.at<float>(y, x) = 0.0f;
      st.removed_pixels += n;
    } else {
      sorted = ranges;
      auto mid = sorted.begin() + n / 2;
      std::nth_element(sorted.begin(), mid, sorted.end());
      for (int i = 0; i < n; ++i)
        if (std::abs(ranges[i] - *mid) > o.max_range_error_m) {
          out.at<float>(rows[i], x) = 0.0f;
          ++st.removed_pixels;
        }
      ++st.runs;
    }
    rows.clear();
    ranges.clear();
  };
  for (int x = 0; x < disparity.cols; ++x) {
    int gap = 0;
    for (int y = 0; y < disparity.rows; ++y) {
      const float d = disparity.at<float>(y, x);
      if (!valid(d)) {  // no disparity: bridged up to max_gap_rows
        if (++gap > o.max_gap_rows) close_run(x);
        continue;
      }
      gap = 0;
      const Eigen::Vector3d r = ray(x, y);
      const double Z = fb / d;
      const double h = Z * r.z() + h0;
      if (h < o.min_height_m || h > o.max_height_m) {
        close_run(x);
        continue;
      }
      if (!rows.empty() && std::abs(d - disparity.at<float>(rows.back(), x)) > o.max_step_px)
        close_run(x);
      rows.push_back(y);
      ranges.push_back(Z * std::hypot(r.x(), r.y()));
    }
    close_run(x);
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace visnav::mapping
