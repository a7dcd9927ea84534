#include "visnav/vision/point_cloud.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "visnav/core/error.hpp"

namespace visnav::vision {

void PointCloudOptions::validate() const {
  require(min_depth_m >= 0.0 && max_depth_m > min_depth_m,
          "point cloud: need 0 <= min depth < max depth, got {} and {}", min_depth_m, max_depth_m);
  require(stride >= 1, "point cloud: stride must be >= 1, got {}", stride);
}

void disparity_to_cloud(const cv::Mat& disparity, const StereoGeometry& g,
                        const PointCloudOptions& o, PointCloud& cloud, const cv::Mat& colour) {
  g.validate();
  o.validate();
  require(disparity.type() == CV_32F, "point cloud: disparity must be CV_32F");
  const bool with_colour = !colour.empty();
  if (with_colour)
    require(colour.type() == CV_8UC3 && colour.size() == disparity.size(),
            "point cloud: colour image must be BGR 8-bit of the disparity's size");
  cloud.clear();
  const float fb = static_cast<float>(g.focal_px * g.baseline_m);
  const float inv_f = static_cast<float>(1.0 / g.focal_px);
  // Depth limits as disparity limits: d in [fb / max, fb / min].
  const float d_min = fb / static_cast<float>(o.max_depth_m);
  const float d_max = o.min_depth_m > 0.0 ? fb / static_cast<float>(o.min_depth_m)
                                          : std::numeric_limits<float>::infinity();
  const float cu = static_cast<float>(g.cu), cv = static_cast<float>(g.cv);
  for (int y = 0; y < disparity.rows; y += o.stride) {
    const float* d = disparity.ptr<float>(y);
    const float yn = (static_cast<float>(y) - cv) * inv_f;
    for (int x = 0; x < disparity.cols; x += o.stride) {
      const float di = d[x];
      if (!(di >= d_min && di <= d_max)) continue;  // also rejects +inf and NaN
      const float Z = fb / di;  // eq. (1)
      cloud.points.emplace_back(Z * (static_cast<float>(x) - cu) * inv_f, Z * yn, Z);
      if (with_colour) cloud.colours.push_back(colour.at<cv::Vec3b>(y, x));
    }
  }
}

PointCloud disparity_to_cloud(const cv::Mat& disparity, const StereoGeometry& geometry,
                              const PointCloudOptions& options, const cv::Mat& colour) {
  PointCloud c;
  disparity_to_cloud(disparity, geometry, options, c, colour);
  return c;
}

void write_ply(const std::string& path, const PointCloud& cloud) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  require(f != nullptr, "{}: cannot write", path);
  const bool colour = cloud.colours.size() == cloud.points.size() && !cloud.points.empty();
  std::fprintf(f.get(), "ply\nformat ascii 1.0\nelement vertex %zu\n", cloud.points.size());
  std::fprintf(f.get(), "property float x\nproperty float y\nproperty float z\n");
  if (colour)
    std::fprintf(f.get(), "property uchar red\nproperty uchar green\nproperty uchar blue\n");
  std::fprintf(f.get(), "end_header\n");
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& p = cloud.points[i];
    if (colour) {
      const auto& c = cloud.colours[i];
      std::fprintf(f.get(), "%.4f %.4f %.4f %d %d %d\n", p.x(), p.y(), p.z(), c[2], c[1], c[0]);
    } else {
      std::fprintf(f.get(), "%.4f %.4f %.4f\n", p.x(), p.y(), p.z());
    }
  }
  require(std::ferror(f.get()) == 0, "{}: write failed", path);
}

}  // namespace visnav::vision
