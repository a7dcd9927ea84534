#include "visnav/sim/stereo_benchmark.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/core/rng.hpp"

namespace visnav::sim {

OutdoorSceneOptions local_grid_scene_options(double slope) {
  OutdoorSceneOptions o;
  o.slope = slope;
  o.random_obstacles = 0;
  OutdoorObstacle box;
  box.kind = OutdoorObstacle::Kind::kBox;
  box.centre = {4.0, -1.5};
  box.size = {1.0, 0.8};
  box.yaw = 0.3;
  box.height = 0.8;
  o.obstacles.push_back(box);
  box.centre = {6.5, 2.0};
  box.size = {0.6, 1.4};
  box.yaw = -0.2;
  box.height = 1.2;
  o.obstacles.push_back(box);
  OutdoorObstacle cyl;
  cyl.kind = OutdoorObstacle::Kind::kCylinder;
  cyl.centre = {8.0, -0.3};
  cyl.radius = 0.4;
  cyl.height = 1.5;
  o.obstacles.push_back(cyl);
  o.ball_xy = {5.0, 0.6};
  return o;
}

RenderedStereoPair render_benchmark_pair(const OutdoorScene& scene,
                                         const Eigen::Isometry3d& world_T_left) {
  constexpr int kWidth = 640, kHeight = 480;
  constexpr double kFocal = 400.0, kBaseline = 0.12;
  RenderedStereoPair p;
  p.intrinsics =
      camera::Intrinsics{kFocal, kFocal, 0.5 * (kWidth - 1), 0.5 * (kHeight - 1), kWidth, kHeight};
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  Renderer renderer(camera::PinholeCamera(p.intrinsics), ro);
  Rng rng(5);
  p.world_T_left = world_T_left;
  render_stereo_pair(renderer, scene.world, p.world_T_left, kBaseline, p.left, p.right, &p.depth,
                     &rng);
  p.geometry = {kFocal, kBaseline, p.intrinsics.cx, p.intrinsics.cy};
  return p;
}

RenderedStereoPair render_local_grid_pair(const OutdoorScene& scene) {
  return render_benchmark_pair(scene, camera_pose_on_ground(scene, 0.0, 0.0, 0.0, 0.6, 0.15));
}

LocalGridTruth local_grid_truth(const OutdoorScene& scene, const RenderedStereoPair& pair,
                                const Eigen::Isometry3d& camera_T_ground,
                                const mapping::GridGeometry& g) {
  LocalGridTruth t;
  t.geometry = g;
  t.occupancy.create(g.rows, g.cols, CV_8U);
  t.seen = cv::Mat::zeros(g.rows, g.cols, CV_8U);
  const Eigen::Isometry3d world_T_ground = pair.world_T_left * camera_T_ground;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2d cc = g.cell_centre(r, c);
      const Eigen::Vector3d w = world_T_ground * Eigen::Vector3d(cc.x(), cc.y(), 0.0);
      t.occupancy.at<std::uint8_t>(r, c) =
          scene.occupied(w.x(), w.y(), 0.5 * g.resolution_m) ? mapping::kOccupied : mapping::kFree;
    }
  const vision::PointCloud true_cloud =
      vision::disparity_to_cloud(pair.true_disparity(), pair.geometry);
  const Eigen::Isometry3d ground_T_camera = camera_T_ground.inverse();
  for (const auto& pt : true_cloud.points) {
    const Eigen::Vector3d q = ground_T_camera * pt.cast<double>();
    int r = 0, c = 0;
    if (g.cell_of(q.head<2>(), r, c)) t.seen.at<std::uint8_t>(r, c) = 255;
  }
  return t;
}

OccupiedScore score_local_grid(const cv::Mat& cells, const LocalGridTruth& t) {
  const mapping::GridGeometry& g = t.geometry;
  OccupiedScore s;
  const auto occupied = [&](int r, int c) {
    return t.occupancy.at<std::uint8_t>(r, c) == mapping::kOccupied;
  };
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      if (!t.seen.at<std::uint8_t>(r, c)) continue;
      const bool a = cells.at<std::uint8_t>(r, c) == mapping::kOccupied, b = occupied(r, c);
      s.true_positive += a && b;
      s.false_negative += !a && b;
      if (!a || b) continue;
      ++s.false_positive;
      bool next = false;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          next |= rr >= 0 && cc >= 0 && rr < g.rows && cc < g.cols && occupied(rr, cc);
        }
      s.false_positive_next_to += next;
    }
  s.iou = mapping::occupied_iou(cells, t.occupancy, t.seen);
  s.free_iou = mapping::free_iou(cells, t.occupancy, t.seen);
  return s;
}

LocalGridBenchmark run_local_grid_benchmark(double slope, const vision::DisparityOptions& disparity,
                                            const mapping::LocalGridOptions& grid) {
  const OutdoorScene scene = make_outdoor_scene(local_grid_scene_options(slope));
  const RenderedStereoPair p = render_local_grid_pair(scene);
  const cv::Mat d = vision::compute_disparity(p.left, p.right, disparity).disparity;
  LocalGridBenchmark b;
  Rng rng(11);
  b.plane = mapping::fit_ground_plane(vision::disparity_to_cloud(d, p.geometry), {}, rng);
  b.plane_found = b.plane.found;
  if (!b.plane_found) return b;
  mapping::LocalGrid local;
  vision::PointCloud cloud;
  mapping::build_local_grid(d, p.geometry, {}, b.plane.camera_T_ground, grid, local, cloud);
  const LocalGridTruth truth = local_grid_truth(scene, p, b.plane.camera_T_ground, grid.geometry);
  b.estimate = score_local_grid(local.grid.cells, truth);
  b.occupied_cells = local.grid.count(mapping::kOccupied);
  b.free_cells = local.grid.count(mapping::kFree);
  b.removed_isolated = local.removed_isolated;
  // The ceiling: the true disparity through the same plane and thresholds (no column check:
  // the true cloud has no outliers to remove).
  const mapping::LocalGrid ideal = mapping::build_local_grid(
      vision::disparity_to_cloud(p.true_disparity(), p.geometry), b.plane.camera_T_ground, grid);
  b.true_disparity = score_local_grid(ideal.grid.cells, truth);
  // The plane against the truth.
  const Eigen::Vector3d cam = p.world_T_left.translation();
  const double true_h =
      (cam.z() - scene.ground_height(cam.x(), cam.y())) / std::sqrt(1 + slope * slope);
  b.plane_height_error_m = std::abs(b.plane.camera_height_m - true_h);
  const Eigen::Vector3d up_world = p.world_T_left.rotation() * b.plane.normal;
  const Eigen::Vector3d true_up = Eigen::Vector3d(-slope, 0, 1).normalized();
  b.plane_tilt_error_rad = std::acos(std::clamp(up_world.dot(true_up), -1.0, 1.0));
  return b;
}

}  // namespace visnav::sim
