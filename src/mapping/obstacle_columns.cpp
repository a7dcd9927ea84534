#include "visnav/mapping/obstacle_columns.hpp"

#include <algorithm>
#include <opencv2/core.hpp>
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

void reject_column_outliers(const cv::Mat& disparity, const vision::StereoGeometry& g,
                            const Eigen::Isometry3d& camera_T_ground, const ObstacleColumnOptions& o,
                            cv::Mat& out, ObstacleColumnStats* stats) {
  g.validate();
  o.validate();
  require(disparity.type() == CV_32F, "obstacle columns: disparity must be CV_32F");
  require(camera_T_ground.matrix().allFinite(), "obstacle columns: ground pose not finite");
  // Columns are walked as rows of the transpose (contiguous memory). The buffers are kept per
  // thread: on a VM, first-touch page faults of fresh 1 MB buffers cost more than the work.
  thread_local cv::Mat columns, out_columns;
  cv::transpose(disparity, columns);
  columns.copyTo(out_columns);
  ObstacleColumnStats st;
  // Pixel (x, y) at disparity d is the camera point Z r, r = ((x - cu) / f, (y - cv) / f, 1),
  // Z = f b / d. In the ground frame its height is Z (R r).z + t.z and its horizontal range from
  // the camera's foot Z |(R r).xy|: both linear in Z = f b / d.
  const Eigen::Isometry3d ground_T_camera = camera_T_ground.inverse();
  const Eigen::Matrix3d R = ground_T_camera.linear();
  const double h0 = ground_T_camera.translation().z();
  const double fb = g.focal_px * g.baseline_m;
  // r(x, y) = R (xn, yn, 1) is affine in y: r(x, 0) + y R.col(1) / f, walked down each column.
  const Eigen::Vector3d r_step = R.col(1) / g.focal_px;
  auto ray_top = [&](int x) {
    return Eigen::Vector3d(R * Eigen::Vector3d((x - g.cu) / g.focal_px, -g.cv / g.focal_px, 1.0));
  };
  auto valid = [](float d) { return d > 0.0f && std::isfinite(d); };
  std::vector<int> rows;
  std::vector<double> ranges, sorted;
  float* out_col = nullptr;
  auto close_run = [&]() {
    const int n = static_cast<int>(rows.size());
    if (n == 0) return;
    if (n < o.min_run_rows) {
      for (int y : rows) out_col[y] = 0.0f;
      st.removed_pixels += n;
    } else {
      sorted = ranges;
      auto mid = sorted.begin() + n / 2;
      std::nth_element(sorted.begin(), mid, sorted.end());
      for (int i = 0; i < n; ++i)
        if (std::abs(ranges[i] - *mid) > o.max_range_error_m) {
          out_col[rows[i]] = 0.0f;
          ++st.removed_pixels;
        }
      ++st.runs;
    }
    rows.clear();
    ranges.clear();
  };
  for (int x = 0; x < disparity.cols; ++x) {
    const float* col = columns.ptr<float>(x);
    out_col = out_columns.ptr<float>(x);
    int gap = 0;
    const Eigen::Vector3d top = ray_top(x);
    double rx = top.x(), ry = top.y(), rz = top.z();
    for (int y = 0; y < disparity.rows; ++y, rx += r_step.x(), ry += r_step.y(), rz += r_step.z()) {
      const float d = col[y];
      if (!valid(d)) {  // no disparity: bridged up to max_gap_rows
        if (++gap > o.max_gap_rows) close_run();
        continue;
      }
      gap = 0;
      const double Z = fb / d;
      const double h = Z * rz + h0;
      if (h < o.min_height_m || h > o.max_height_m) {
        close_run();
        continue;
      }
      if (!rows.empty() && std::abs(d - col[rows.back()]) > o.max_step_px) close_run();
      rows.push_back(y);
      ranges.push_back(Z * std::sqrt(rx * rx + ry * ry));
    }
    close_run();
  }
  if (stats) *stats = st;
  cv::transpose(out_columns, out);
}

cv::Mat reject_column_outliers(const cv::Mat& disparity, const vision::StereoGeometry& geometry,
                               const Eigen::Isometry3d& camera_T_ground,
                               const ObstacleColumnOptions& options, ObstacleColumnStats* stats) {
  cv::Mat out;
  reject_column_outliers(disparity, geometry, camera_T_ground, options, out, stats);
  return out;
}

}  // namespace visnav::mapping
