// Stereo pipeline stages at 640x480 with 64 disparities on a rendered outdoor pair, beside
// OpenCV's own step (raw StereoSGBM::compute). `visnav bench` has the same stages as a section.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/vision/point_cloud.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/visual_odometry.hpp"

namespace {

using namespace visnav;

struct Data {
  std::vector<cv::Mat> left, right;
  vision::StereoGeometry geometry;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    sim::RenderedStereoSequence rendered = sim::render_reference_stereo_sequence(20);
    const sim::StereoSequence& seq = rendered.sequence;
    out.left = std::move(rendered.left);
    out.right = std::move(rendered.right);
    out.geometry = {seq.intrinsics.fx, seq.baseline_m, seq.intrinsics.cx, seq.intrinsics.cy};
    return out;
  }();
  return d;
}

void BM_Disparity(benchmark::State& s) {
  vision::StereoMatcher m;
  data();  // render outside the timed loop
  for (auto _ : s) benchmark::DoNotOptimize(m.compute(data().left[0], data().right[0]).density);
}
BENCHMARK(BM_Disparity)->Unit(benchmark::kMillisecond);

void BM_OpenCvSgbmRaw(benchmark::State& s) {
  cv::Mat l, r, d;
  cv::cvtColor(data().left[0], l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(data().right[0], r, cv::COLOR_BGR2GRAY);
  auto sgbm = cv::StereoSGBM::create(0, 64, 5, 200, 800, 1, 31, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM_3WAY);
  for (auto _ : s) sgbm->compute(l, r, d);
}
BENCHMARK(BM_OpenCvSgbmRaw)->Unit(benchmark::kMillisecond);

void BM_CloudGroundGrid(benchmark::State& s) {
  const cv::Mat disp = vision::compute_disparity(data().left[0], data().right[0]).disparity;
  vision::PointCloud cloud;
  mapping::LocalGrid grid;
  Rng rng(1);
  for (auto _ : s) {
    vision::disparity_to_cloud(disp, data().geometry, {}, cloud);
    const auto plane = mapping::fit_ground_plane(cloud, {}, rng);
    mapping::build_local_grid(cloud, plane.camera_T_ground, {}, grid);
  }
}
BENCHMARK(BM_CloudGroundGrid)->Unit(benchmark::kMillisecond);

void BM_Odometry(benchmark::State& s) {
  vision::VisualOdometryOptions o;
  o.geometry = data().geometry;
  vision::StereoVisualOdometry vo(o);
  std::size_t k = 0;
  for (auto _ : s) {
    vo.process(data().left[k % data().left.size()], data().right[k % data().left.size()]);
    if (++k % data().left.size() == 0) vo.reset();
  }
}
BENCHMARK(BM_Odometry)->Unit(benchmark::kMillisecond);

}  // namespace
