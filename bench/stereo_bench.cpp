// The stereo mapping system (mapping::StereoMapper) at 640x480 with 64 disparities on the rendered
// reference sequence: whole steps, and its stage clocks reported as counters, beside OpenCV's own
// disparity step (raw StereoSGBM::compute). `visnav bench` has the same stages as a section.
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/vision/stereo.hpp"

namespace {

using namespace visnav;

struct Data {
  std::vector<cv::Mat> left, right;
  mapping::StereoMappingOptions options;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    sim::RenderedStereoSequence rendered = sim::render_reference_stereo_sequence(20);
    const sim::StereoSequence& seq = rendered.sequence;
    out.left = std::move(rendered.left);
    out.right = std::move(rendered.right);
    out.options.geometry = {seq.intrinsics.fx, seq.baseline_m, seq.intrinsics.cx,
                            seq.intrinsics.cy};
    return out;
  }();
  return d;
}

// One StereoMapper step per iteration, cycling through the sequence (a new mapper when it wraps,
// so odometry always sees consecutive frames). Counters: mean stage times, ms.
void BM_StereoMapperStep(benchmark::State& s) {
  const Data& d = data();  // render outside the timed loop
  auto mapper = std::make_unique<mapping::StereoMapper>(d.options);
  mapping::StereoMappingTimings sum;
  std::size_t k = 0;
  for (auto _ : s) {
    sum += mapper->step(d.left[k], d.right[k]).ms;
    if (++k == d.left.size()) {
      s.PauseTiming();
      k = 0;
      mapper = std::make_unique<mapping::StereoMapper>(d.options);
      s.ResumeTiming();
    }
  }
  const double n = static_cast<double>(s.iterations());
  s.counters["odometry_ms"] = sum.odometry_ms / n;
  s.counters["disparity_ms"] = sum.disparity_ms / n;
  s.counters["cloud_ms"] = sum.cloud_ms / n;
  s.counters["ground_ms"] = sum.ground_ms / n;
  s.counters["local_grid_ms"] = sum.local_grid_ms / n;
  s.counters["fusion_ms"] = sum.fusion_ms / n;
}
BENCHMARK(BM_StereoMapperStep)->Unit(benchmark::kMillisecond);

// Bare OpenCV SGBM with our default parameters, on the first pair in grey.
struct RawSgbm {
  cv::Mat l, r, d;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 64, 5, 200, 800, 1, 31, 10, 100, 2,
                                                        cv::StereoSGBM::MODE_SGBM_3WAY);
  RawSgbm() {
    cv::cvtColor(data().left[0], l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(data().right[0], r, cv::COLOR_BGR2GRAY);
  }
  void compute() { sgbm->compute(l, r, d); }
};

void BM_OpenCvSgbmRaw(benchmark::State& s) {
  RawSgbm raw;
  for (auto _ : s) raw.compute();
}
BENCHMARK(BM_OpenCvSgbmRaw)->Unit(benchmark::kMillisecond);

// Our disparity (plain: SGBM + texture filter; dense: + Hirschmueller post-processing) against
// bare OpenCV SGBM, interleaved in the same iterations so that the ratios see the same machine
// load. Counters: mean ms of each and the ratios to SGBM.
void BM_DisparityVsSgbm(benchmark::State& s) {
  RawSgbm raw;
  const cv::Mat &l = raw.l, &r = raw.r;
  vision::DisparityOptions o;
  vision::StereoMatcher plain(o);
  o.dense = true;
  vision::StereoMatcher dense(o);
  double t_sgbm = 0.0, t_plain = 0.0, t_dense = 0.0;
  auto ms = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
        .count();
  };
  for (auto _ : s) {
    t_sgbm += ms([&] { raw.compute(); });
    t_plain += ms([&] { benchmark::DoNotOptimize(plain.compute(l, r).density); });
    t_dense += ms([&] { benchmark::DoNotOptimize(dense.compute(l, r).density); });
  }
  const double n = static_cast<double>(s.iterations());
  s.counters["sgbm_ms"] = t_sgbm / n;
  s.counters["plain_ms"] = t_plain / n;
  s.counters["dense_ms"] = t_dense / n;
  s.counters["plain_over_sgbm"] = t_plain / t_sgbm;
  s.counters["dense_over_sgbm"] = t_dense / t_sgbm;
}
BENCHMARK(BM_DisparityVsSgbm)->Unit(benchmark::kMillisecond);

}  // namespace
