// `visnav bench` section "stereo": per-frame stage timings of the stereo pipeline at 640x480 with
// 64 disparities (disparity, cloud, ground plane, local grid, fusion, odometry), beside OpenCV's
// own step where there is one (raw StereoSGBM::compute, reprojectImageTo3D). Medians.
#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_section.hpp"
#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/vision/point_cloud.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/visual_odometry.hpp"

namespace visnav::cli {
namespace {

double median_ms(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

nlohmann::json stereo_section(bool quick) {
  const sim::RenderedStereoSequence rendered =
      sim::render_reference_stereo_sequence(quick ? 6 : 30);
  const sim::StereoSequence& seq = rendered.sequence;
  const std::vector<cv::Mat>& lefts = rendered.left;
  const std::vector<cv::Mat>& rights = rendered.right;
  const vision::StereoGeometry g{seq.intrinsics.fx, seq.baseline_m, seq.intrinsics.cx,
                                 seq.intrinsics.cy};
  const int reps = quick ? 3 : 15;
  nlohmann::json out;
  out["resolution"] = "640x480";
  out["max_disparity"] = 64;

  vision::DisparityOptions dopt;
  vision::StereoMatcher matcher(dopt);
  cv::Mat grey_l, grey_r, raw;
  cv::cvtColor(lefts[0], grey_l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(rights[0], grey_r, cv::COLOR_BGR2GRAY);
  auto sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 31, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  out["disparity_ms"] = median_ms(reps, [&] { matcher.compute(lefts[0], rights[0]); });
  out["opencv_sgbm_raw_ms"] = median_ms(reps, [&] { sgbm->compute(grey_l, grey_r, raw); });
  const cv::Mat disp = matcher.compute(lefts[0], rights[0]).disparity.clone();

  vision::PointCloud cloud;
  out["cloud_ms"] = median_ms(reps, [&] { vision::disparity_to_cloud(disp, g, {}, cloud); });
  cv::Mat Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -g.cu, 0, 1, 0, -g.cv, 0, 0, 0, g.focal_px, 0,
               0, 1.0 / g.baseline_m, 0);
  cv::Mat xyz, disp_cv = disp.clone();
  disp_cv.setTo(0.0f, disp_cv == std::numeric_limits<float>::infinity());
  out["opencv_reproject_ms"] =
      median_ms(reps, [&] { cv::reprojectImageTo3D(disp_cv, xyz, Q, true); });
  out["points"] = cloud.size();

  Rng prng(1);
  mapping::GroundPlaneResult plane;
  out["ground_plane_ms"] =
      median_ms(reps, [&] { plane = mapping::fit_ground_plane(cloud, {}, prng); });
  mapping::LocalGrid local;
  out["local_grid_ms"] =
      median_ms(reps, [&] { mapping::build_local_grid(cloud, plane.camera_T_ground, {}, local); });
  mapping::LogOddsGrid global;
  out["fusion_ms"] = median_ms(reps, [&] { global.fuse(local.grid, {3.0, 1.0, 0.4}); });

  vision::VisualOdometryOptions vo;
  vo.geometry = g;
  std::vector<double> vo_t;
  for (int round = 0; round < (quick ? 1 : 3); ++round) {
    vision::StereoVisualOdometry odo(vo);
    for (std::size_t k = 0; k < lefts.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      odo.process(lefts[k], rights[k]);
      if (k > 0)
        vo_t.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
    }
  }
  std::sort(vo_t.begin(), vo_t.end());
  out["odometry_ms"] = vo_t[vo_t.size() / 2];
  const double pipeline = out["disparity_ms"].get<double>() + out["cloud_ms"].get<double>() +
                          out["ground_plane_ms"].get<double>() +
                          out["local_grid_ms"].get<double>() + out["fusion_ms"].get<double>() +
                          out["odometry_ms"].get<double>();
  out["pipeline_ms"] = pipeline;
  out["pipeline_hz"] = 1000.0 / pipeline;
  out["odometry_hz"] = 1000.0 / out["odometry_ms"].get<double>();
  return out;
}

const bool registered = register_bench_section("stereo", stereo_section);

}  // namespace
}  // namespace visnav::cli
