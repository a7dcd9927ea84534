// `visnav bench` section "stereo": per-frame stage timings of the stereo mapping system at 640x480
// with 64 disparities (mapping::StereoMapper's own stage clocks: odometry, disparity, cloud,
// ground plane, local grid, fusion), beside OpenCV's own step where there is one (raw
// StereoSGBM::compute, reprojectImageTo3D). Medians.
#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_section.hpp"
#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/core/stats.hpp"

namespace visnav::cli {
namespace {

nlohmann::json stereo_section(bool quick) {
  const sim::RenderedStereoSequence rendered =
      sim::render_reference_stereo_sequence(quick ? 6 : 30);
  const sim::StereoSequence& seq = rendered.sequence;
  const std::vector<cv::Mat>& lefts = rendered.left;
  const std::vector<cv::Mat>& rights = rendered.right;
  mapping::StereoMappingOptions mo;
  mo.geometry = {seq.intrinsics.fx, seq.baseline_m, seq.intrinsics.cx, seq.intrinsics.cy};
  const vision::StereoGeometry& g = mo.geometry;
  const int reps = quick ? 3 : 15;
  nlohmann::json out;
  out["resolution"] = "640x480";
  out["max_disparity"] = mo.disparity.max_disparity;

  // The system itself, step by step over the sequence (the first two steps of a round are left
  // out: the first pair is held back by the sharpness gate, the second has no motion).
  std::vector<double> odometry, disparity, cloud, ground, local, fusion, total;
  int points = 0;
  for (int round = 0; round < (quick ? 1 : 3); ++round) {
    mapping::StereoMapper mapper(mo);
    for (std::size_t k = 0; k < lefts.size(); ++k) {
      const mapping::StereoMappingStep& s = mapper.step(lefts[k], rights[k]);
      if (k <= 1) continue;
      odometry.push_back(s.ms.odometry_ms);
      disparity.push_back(s.ms.disparity_ms);
      cloud.push_back(s.ms.cloud_ms);
      ground.push_back(s.ms.ground_ms);
      local.push_back(s.ms.local_grid_ms);
      fusion.push_back(s.ms.fusion_ms);
      total.push_back(s.ms.total_ms());
      points = s.points;
    }
  }
  out["odometry_ms"] = median(odometry);
  out["disparity_ms"] = median(disparity);
  out["cloud_ms"] = median(cloud);
  out["ground_plane_ms"] = median(ground);
  out["local_grid_ms"] = median(local);
  out["fusion_ms"] = median(fusion);
  out["pipeline_ms"] = median(total);
  out["points"] = points;

  // OpenCV's own steps on the first pair, for comparison.
  cv::Mat grey_l, grey_r, raw;
  cv::cvtColor(lefts[0], grey_l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(rights[0], grey_r, cv::COLOR_BGR2GRAY);
  auto sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 31, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  out["opencv_sgbm_raw_ms"] = median_ms(reps, [&] { sgbm->compute(grey_l, grey_r, raw); });
  cv::Mat disp = vision::compute_disparity(lefts[0], rights[0], mo.disparity).disparity;
  cv::Mat Q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -g.cu, 0, 1, 0, -g.cv, 0, 0, 0, g.focal_px, 0,
               0, 1.0 / g.baseline_m, 0);
  cv::Mat xyz;
  disp.setTo(0.0f, disp == std::numeric_limits<float>::infinity());
  out["opencv_reproject_ms"] = median_ms(reps, [&] { cv::reprojectImageTo3D(disp, xyz, Q, true); });

  out["pipeline_hz"] = 1000.0 / out["pipeline_ms"].get<double>();
  out["odometry_hz"] = 1000.0 / out["odometry_ms"].get<double>();
  return out;
}

const bool registered = register_bench_section("stereo", stereo_section);

}  // namespace
}  // namespace visnav::cli
