// `visnav bench` section "epipolar": the per-frame image-to-command step of the epipolar homing
// ("Nonholonomic epipolar visual servoing") over a rendered approach sequence, SIFT every frame,
// SIFT + KLT tracking (synchronous re-detection every 10 frames), SIFT + KLT with the detection
// in a worker (the default scenario's settings) and ORB every frame. Medians per frame of wall
// and process CPU time, and the control thread's CPU time (median, p99: what the loop waits
// for); quick mode: 320x240 only, 8 frames half way along the path. Section
// "epipolar_calibration": the homing runs with a wrong principal point and focal length.
#include <nlohmann/json.hpp>

#include "../../bench/epipolar_sequence.hpp"
#include "bench_section.hpp"
#include "visnav/runtime/run_scenario.hpp"

namespace visnav::cli {
namespace {

nlohmann::json run_epipolar_bench(bool quick) {
  nlohmann::json out;
  const std::vector<int> widths = quick ? std::vector<int>{320} : std::vector<int>{320, 640};
  const int frames = quick ? 8 : 20;
  struct M {
    const char* name;
    const char* features;
    bench_epipolar::Mode mode;
  };
  using bench_epipolar::Mode;
  const M modes[] = {{"sift_every_frame", "sift", Mode::kEveryFrame},
                     {"sift_klt", "sift", Mode::kTrackingSync},
                     {"sift_klt_worker", "sift", Mode::kTrackingWorker},
                     {"orb_every_frame", "orb", Mode::kEveryFrame}};
  for (int w : widths) {
    const std::string res = fmt::format("{}x{}", w, w * 3 / 4);
    const bench_epipolar::Sequence s = quick ? bench_epipolar::make_sequence(w, frames, {0.5})
                                             : bench_epipolar::make_sequence(w, frames);
    for (const M& m : modes) {
      const bench_epipolar::Times t =
          bench_epipolar::run_sequence(s, vision::parse_feature_type(m.features), m.mode, 10);
      const double cpu = bench_epipolar::median(t.cpu_ms);
      const double mean_cpu = bench_epipolar::mean(t.cpu_ms);
      out[res][m.name] = {{"frames", s.frames.size()},
                          {"detections", t.detections},
                          {"median_wall_ms", bench_epipolar::median(t.wall_ms)},
                          {"median_cpu_ms", cpu},
                          {"mean_cpu_ms", mean_cpu},
                          {"control_cpu_ms_median", bench_epipolar::median(t.control_cpu_ms)},
                          {"control_cpu_ms_p99", percentile(t.control_cpu_ms, 99)},
                          {"cpu_hz_median", cpu > 0 ? 1000.0 / cpu : 0.0},
                          {"cpu_hz_mean", mean_cpu > 0 ? 1000.0 / mean_cpu : 0.0},
                          {"median_matches", bench_epipolar::median(t.matches)},
                          {"median_inliers", bench_epipolar::median(t.inliers)}};
    }
  }
  return out;
}

/// Homing with a wrong camera model (issue 15: "calibration errors that do not become position
/// errors"): the built-in principal-point (+20 px) and focal scenarios, one run each.
nlohmann::json run_calibration_bench(bool) {
  nlohmann::json out;
  for (const char* name : {"epipolar-homing-principal-point", "epipolar-homing-focal"}) {
    const runtime::Scenario s = runtime::load_scenario(name, {"run.video=false"});
    runtime::RunScenarioOptions o;
    o.write_outputs = false;
    const nlohmann::json m = runtime::run_scenario(s, o).metrics;
    const nlohmann::json& f = m["final"];
    out[name] = {{"status", m["status"]},
                 {"success", m["success"]},
                 {"position_error_m", f["position_error_m"]},
                 {"forward_m", f["goal_frame"]["forward_m"]},
                 {"left_m", f["goal_frame"]["left_m"]},
                 {"heading_error_deg", f["heading_error_deg"]}};
  }
  return out;
}

const bool registered = register_bench_section("epipolar", run_epipolar_bench) &&
                        register_bench_section("epipolar_calibration", run_calibration_bench);

}  // namespace
}  // namespace visnav::cli
