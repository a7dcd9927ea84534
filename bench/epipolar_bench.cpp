// Per-frame image-to-command step of the epipolar homing ("Nonholonomic epipolar visual
// servoing"): features of the current image, mutual matching against the reference features
// computed once, MAPSAC F + H + GRIC + epipoles + scale/rotation, and the controller, at 320x240
// and 640x480 on one core. Stage times are reported as counters (ms per frame).
#include <benchmark/benchmark.h>

#include <chrono>

#include "visnav/app/build_world.hpp"
#include "visnav/app/epipolar_pipeline.hpp"
#include "visnav/control/epipolar.hpp"
#include "visnav/geometry/se3.hpp"

namespace {

using namespace visnav;

struct Setup {
  cv::Mat goal, current;
  app::EpipolarConfig config;
};

Setup make_setup(int width, const std::string& features) {
  std::vector<std::string> ov{"run.video=false", fmt::format("camera.width={}", width),
                              fmt::format("camera.height={}", width * 3 / 4),
                              fmt::format("camera.fx={}", 300.0 * width / 320),
                              fmt::format("camera.fy={}", 300.0 * width / 320),
                              "perception.features=" + features};
  const app::Scenario s = app::load_scenario("epipolar-homing", ov);  // the built-in copy
  Setup out;
  out.config = app::parse_epipolar_config(s);
  const sim::World w = app::build_world(s.world);
  sim::RenderOptions ro;
  ro.supersample = 1;
  ro.noise_sigma = 1.0;
  sim::Renderer r(camera::PinholeCamera(s.camera.intrinsics), ro);
  const Eigen::Isometry3d rTc = s.camera.mount.robot_T_camera();
  Rng rng(1);
  r.render(w, geometry::to_isometry(out.config.goal) * rTc, out.goal, &rng);
  // A view half way along the baseline, turned a little.
  r.render(w, geometry::to_isometry({-5.0, 1.0, -0.15}) * rTc, out.current, &rng);
  return out;
}

void BM_EpipolarStep(benchmark::State& st, int width, const std::string& features) {
  const Setup s = make_setup(width, features);
  vision::EpipolarImagePerception::Options po;
  po.features = s.config.features;
  po.matching = s.config.matching;
  po.measure = s.config.measure;
  vision::EpipolarImagePerception perception(s.goal, po);
  control::EpipolarController controller(s.config.controller);
  camera::Frame frame;
  frame.image = s.current;
  double feat = 0, match = 0, geo = 0, ctrl = 0, matches = 0;
  double t = 0;
  for (auto _ : st) {
    const vision::Observation obs = perception.process(frame);
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(controller.step(obs, {{}, {}, true}, t));
    ctrl += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    t += 0.1;
    feat += perception.last_features_ms();
    match += perception.last_matching_ms();
    geo += perception.last_geometry_ms();
    matches += vision::from_observation(obs).matches;
  }
  const double n = static_cast<double>(st.iterations());
  st.counters["features_ms"] = feat / n;
  st.counters["matching_ms"] = match / n;
  st.counters["geometry_ms"] = geo / n;
  st.counters["control_ms"] = ctrl / n;
  st.counters["matches"] = matches / n;
  st.counters["ref_features"] = perception.reference_feature_count();
}

BENCHMARK_CAPTURE(BM_EpipolarStep, sift_320x240, 320, std::string("sift"))
    ->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_EpipolarStep, sift_640x480, 640, std::string("sift"))
    ->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_EpipolarStep, orb_320x240, 320, std::string("orb"))
    ->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_EpipolarStep, orb_640x480, 640, std::string("orb"))
    ->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace
