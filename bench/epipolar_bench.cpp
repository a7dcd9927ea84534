// Per-frame image-to-command step of the epipolar homing ("Nonholonomic epipolar visual
// servoing"): features of the current image, matching against the reference features computed
// once (or KLT tracking of the matched points between detections), MAPSAC F + H + GRIC +
// epipoles + scale/rotation, and the controller, at 320x240 and 640x480, over a rendered
// approach sequence (bench/epipolar_sequence.hpp). One iteration = the whole sequence; the
// counters are per-frame medians (wall and process CPU time, ms) and the rate they allow.
#include <benchmark/benchmark.h>

#include "epipolar_sequence.hpp"

namespace {

using namespace visnav;

void BM_EpipolarSequence(benchmark::State& st, int width, const std::string& features,
                         bench_epipolar::Mode mode) {
  const bench_epipolar::Sequence s = bench_epipolar::make_sequence(width, 20);
  bench_epipolar::Times t;
  for (auto _ : st)
    t = bench_epipolar::run_sequence(s, vision::parse_feature_type(features), mode, 10);
  const double cpu = bench_epipolar::median(t.cpu_ms);
  st.counters["median_wall_ms"] = bench_epipolar::median(t.wall_ms);
  st.counters["median_cpu_ms"] = cpu;
  st.counters["mean_cpu_ms"] = bench_epipolar::mean(t.cpu_ms);
  st.counters["control_cpu_ms_median"] = bench_epipolar::median(t.control_cpu_ms);
  st.counters["control_cpu_ms_p99"] = percentile(t.control_cpu_ms, 99);
  st.counters["cpu_hz_median"] = cpu > 0 ? 1000.0 / cpu : 0.0;
  st.counters["cpu_hz_mean"] = 1000.0 / bench_epipolar::mean(t.cpu_ms);
  st.counters["matches"] = bench_epipolar::median(t.matches);
  st.counters["inliers"] = bench_epipolar::median(t.inliers);
  st.counters["detections"] = t.detections;
  st.counters["frames"] = static_cast<double>(s.frames.size());
}

#define VISNAV_EPIPOLAR_BENCH(name, width, features, mode)                         \
  BENCHMARK_CAPTURE(BM_EpipolarSequence, name, width, std::string(features), mode) \
      ->Unit(benchmark::kMillisecond)                                                  \
      ->Iterations(1)

using bench_epipolar::Mode;
VISNAV_EPIPOLAR_BENCH(sift_every_frame_320x240, 320, "sift", Mode::kEveryFrame);
VISNAV_EPIPOLAR_BENCH(sift_klt_320x240, 320, "sift", Mode::kTrackingSync);
VISNAV_EPIPOLAR_BENCH(sift_klt_worker_320x240, 320, "sift", Mode::kTrackingWorker);
VISNAV_EPIPOLAR_BENCH(orb_every_frame_320x240, 320, "orb", Mode::kEveryFrame);
VISNAV_EPIPOLAR_BENCH(sift_every_frame_640x480, 640, "sift", Mode::kEveryFrame);
VISNAV_EPIPOLAR_BENCH(sift_klt_640x480, 640, "sift", Mode::kTrackingSync);
VISNAV_EPIPOLAR_BENCH(sift_klt_worker_640x480, 640, "sift", Mode::kTrackingWorker);
VISNAV_EPIPOLAR_BENCH(orb_every_frame_640x480, 640, "orb", Mode::kEveryFrame);

}  // namespace
