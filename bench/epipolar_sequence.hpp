#pragma once
// A rendered approach sequence for timing the epipolar homing's image-to-command step
// ("Nonholonomic epipolar visual servoing"): the goal image and frames along the homing path
// from the paper's start (-10 m, 2 m, -5 deg in our frames) to the goal, at the loop's pace
// (0.3 m/s at 10 Hz = 3 cm per frame), in three segments (far, half way, last metre). Shared by
// bench/epipolar_bench.cpp and the `visnav bench` section "epipolar".
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "systems/epipolar_homing/epipolar_homing.hpp"
#include "visnav/control/epipolar.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/runtime/build_world.hpp"

namespace visnav::bench_epipolar {

struct Sequence {
  cv::Mat goal;
  std::vector<cv::Mat> frames;
  std::vector<bool> segment_start;  ///< tracks are reset here (a jump along the path)
  systems::EpipolarConfig config;
};

/// `segments`: where each segment starts, as fractions of the path.
inline Sequence make_sequence(int width, int frames_per_segment,
                              const std::vector<double>& segments = {0.0, 0.5, 0.9}) {
  std::vector<std::string> ov{"run.video=false", fmt::format("camera.width={}", width),
                              fmt::format("camera.height={}", width * 3 / 4),
                              fmt::format("camera.fx={}", 300.0 * width / 320),
                              fmt::format("camera.fy={}", 300.0 * width / 320)};
  const runtime::Scenario s = runtime::load_scenario("epipolar-homing", ov);  // the built-in copy
  Sequence out;
  out.config = systems::parse_epipolar_config(s);
  const sim::World w = runtime::build_world(s.world);
  sim::RenderOptions ro;
  ro.supersample = 1;
  ro.noise_sigma = s.camera.noise_sigma;
  sim::Renderer r(camera::PinholeCamera(s.camera.intrinsics), ro);
  const Eigen::Isometry3d rTc = s.camera.mount.robot_T_camera();
  Rng rng(1);
  r.render(w, geometry::to_isometry(out.config.goal) * rTc, out.goal, &rng);
  // Straight from the start to the goal, heading blended from -5 deg to 0 with a slow
  // +-3 deg weave (the controller's steering), 3 cm per frame.
  const Eigen::Vector2d start(-10.0, 2.0);
  const double length = start.norm(), step = 0.03;
  for (double f0 : segments) {
    for (int i = 0; i < frames_per_segment; ++i) {
      const double a = std::min(1.0, f0 + i * step / length);
      const Eigen::Vector2d p = (1.0 - a) * start;
      const double theta = geometry::deg2rad(-5.0 * (1.0 - a) + 3.0 * std::sin(0.15 * i));
      cv::Mat img;
      r.render(w, geometry::to_isometry({p.x(), p.y(), theta}) * rTc, img, &rng);
      out.frames.push_back(img);
      out.segment_start.push_back(i == 0);
    }
  }
  return out;
}

/// Process CPU time (all threads) in milliseconds.
inline double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Times {
  /// cpu_ms: the process (all threads); control_cpu_ms: the calling (control) thread only.
  std::vector<double> wall_ms, cpu_ms, control_cpu_ms, matches, inliers;
  int detections = 0;
};

/// How the current points are found: detection + matching every frame, KLT tracking between
/// synchronous re-detections every `redetect_every` frames, or KLT with the detection in a
/// worker (the scenario's tracking settings, latency and all).
enum class Mode { kEveryFrame, kTrackingSync, kTrackingWorker };

/// Runs perception + controller over the sequence, one image-to-command step per frame.
inline Times run_sequence(const Sequence& s, vision::FeatureType features, Mode mode,
                          int redetect_every = 10) {
  vision::EpipolarImagePerception::Options po;
  po.features = s.config.features;
  po.features.type = features;
  po.matching = s.config.matching;
  po.measure = s.config.measure;
  po.tracking = s.config.tracking;
  po.tracking.enabled = mode != Mode::kEveryFrame;
  po.tracking.asynchronous = mode == Mode::kTrackingWorker;
  if (mode == Mode::kTrackingSync) po.tracking.redetect_every = redetect_every;
  const bool tracking = mode != Mode::kEveryFrame;
  vision::EpipolarImagePerception perception(s.goal, po);
  control::EpipolarController controller(s.config.controller);
  Times out;
  camera::Frame frame;
  double t = 0;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    if (s.segment_start[i]) perception.reset_tracks();
    frame.image = s.frames[i];
    frame.stamp = t;
    frame.index = static_cast<std::int64_t>(i);
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_ms(), k0 = thread_cpu_ms();
    const vision::Observation obs = perception.process(frame);
    const auto cmd = controller.step(obs, {{}, {}, true}, t);
    const double c1 = cpu_ms(), k1 = thread_cpu_ms();
    out.control_cpu_ms.push_back(k1 - k0);
    const auto w1 = std::chrono::steady_clock::now();
    (void)cmd;
    t += 0.1;
    out.wall_ms.push_back(std::chrono::duration<double, std::milli>(w1 - w0).count());
    out.cpu_ms.push_back(c1 - c0);
    const auto* e = obs.payload_as<vision::EpipolarObservation>();
    out.matches.push_back(e ? e->matches : 0);
    out.inliers.push_back(e ? e->inliers : 0);
    if (!tracking || perception.last_detected()) ++out.detections;
  }
  return out;
}

using visnav::median;

inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace visnav::bench_epipolar
