#include "visnav/sim/shadow_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "visnav/core/error.hpp"

namespace visnav::sim {

void Sun::validate() const {
  require(std::isfinite(azimuth_deg) && std::isfinite(elevation_deg) && elevation_deg > 0 &&
              elevation_deg <= 90,
          "sun: elevation must be in (0, 90] deg, got {}", elevation_deg);
  require(std::isfinite(ambient) && ambient >= 0 && ambient <= 1,
          "sun: ambient must be in [0, 1], got {}", ambient);
  require(std::isfinite(map_cell_m) && map_cell_m > 0 && std::isfinite(bias_m) && bias_m >= 0,
          "sun: map cell must be > 0 and bias >= 0");
}

Eigen::Vector3d Sun::direction() const {
  const double a = azimuth_deg * M_PI / 180.0, e = elevation_deg * M_PI / 180.0;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

ShadowMap::ShadowMap(const World& world, const Sun& sun) : sun_(sun) {
  sun.validate();
  const Eigen::Vector3d d = sun.direction();
  // Two axes across the rays: horizontal, and the one completing the frame.
  Eigen::Vector3d a1 = Eigen::Vector3d::UnitZ().cross(d);
  if (a1.norm() < 1e-9) a1 = Eigen::Vector3d::UnitX();  // sun at the zenith
  a1.normalize();
  const Eigen::Vector3d a2 = d.cross(a1);
  light_R_world_.row(0) = a1.transpose();
  light_R_world_.row(1) = a2.transpose();
  light_R_world_.row(2) = d.transpose();

  const auto& tris = world.triangles();
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& t : tris)
    for (const auto& p : t.p) {
      const Eigen::Vector2d q = (light_R_world_ * p).head<2>();
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  cell_ = sun.map_cell_m;
  if (tris.empty()) return;
  // At most 4096 cells a side (64 MB): a larger world gets coarser cells.
  cell_ = std::max(cell_, (hi - lo).maxCoeff() / 4096.0);
  origin_ = lo;
  // The ground itself, sampled at cell centres, is off by up to ~0.75 cell across the rays,
  // i.e. 0.75 cell / tan(elevation) towards the sun: a lit point must not shadow itself.
  bias_ = sun.bias_m + 0.75 * cell_ / std::tan(sun.elevation_deg * M_PI / 180.0);
  const int cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_)) + 1;
  const int rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_)) + 1;
  nearest_.create(rows, cols, CV_32F);
  nearest_.setTo(-std::numeric_limits<float>::infinity());
  // Each triangle at the cell centres it covers, keeping the largest height towards the sun.
  for (const auto& t : tris) {
    Eigen::Vector3d v[3];
    for (int k = 0; k < 3; ++k) {
      v[k] = light_R_world_ * t.p[k];
      v[k].head<2>() = (v[k].head<2>() - origin_) / cell_;
    }
    const double area = (v[1].x() - v[0].x()) * (v[2].y() - v[0].y()) -
                        (v[2].x() - v[0].x()) * (v[1].y() - v[0].y());
    if (std::abs(area) < 1e-12) continue;  // seen edge-on from the sun: casts nothing
    const int c0 =
        std::max(0, static_cast<int>(std::floor(std::min({v[0].x(), v[1].x(), v[2].x()}))));
    const int c1 =
        std::min(cols - 1, static_cast<int>(std::ceil(std::max({v[0].x(), v[1].x(), v[2].x()}))));
    const int r0 =
        std::max(0, static_cast<int>(std::floor(std::min({v[0].y(), v[1].y(), v[2].y()}))));
    const int r1 =
        std::min(rows - 1, static_cast<int>(std::ceil(std::max({v[0].y(), v[1].y(), v[2].y()}))));
    for (int r = r0; r <= r1; ++r) {
      float* row = nearest_.ptr<float>(r);
      for (int c = c0; c <= c1; ++c) {
        const double x = c + 0.5, y = r + 0.5;
        // Barycentric weights of the cell centre.
        const double w1 =
            ((x - v[0].x()) * (v[2].y() - v[0].y()) - (v[2].x() - v[0].x()) * (y - v[0].y())) /
            area;
        const double w2 =
            ((v[1].x() - v[0].x()) * (y - v[0].y()) - (x - v[0].x()) * (v[1].y() - v[0].y())) /
            area;
        const double w0 = 1.0 - w1 - w2;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float h = static_cast<float>(w0 * v[0].z() + w1 * v[1].z() + w2 * v[2].z());
        row[c] = std::max(row[c], h);
      }
    }
  }
}

bool ShadowMap::lit(const Eigen::Vector3d& world_point) const {
  if (nearest_.empty()) return true;
  const Eigen::Vector3d q = light_R_world_ * world_point;
  const int c = static_cast<int>(std::floor((q.x() - origin_.x()) / cell_));
  const int r = static_cast<int>(std::floor((q.y() - origin_.y()) / cell_));
  if (r < 0 || c < 0 || r >= nearest_.rows || c >= nearest_.cols) return true;
  return q.z() + bias_ >= nearest_.at<float>(r, c);
}

}  // namespace visnav::sim
