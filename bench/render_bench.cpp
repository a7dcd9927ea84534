// Renderer throughput: frames per second on one core for a ~200-triangle room scene.
// Goal: >= 1000 frames/s at 320x240 with bilinear filtering (no supersampling, no distortion).
#include <benchmark/benchmark.h>

#include "visnav/geometry/se3.hpp"
#include "visnav/sim/renderer.hpp"

namespace {

using namespace visnav;
using namespace visnav::sim;

/// Room 10 m x 8 m with textured floor and walls, 8 boxes, 2 cylinders and 2 posters.
World make_scene() {
  World w;
  const int grass = w.add_texture(make_grass_texture(1, 256));
  const int brick = w.add_texture(make_brick_texture(2, 256));
  const int feat = w.add_texture(make_feature_texture(3, 512));
  w.add_floor({10, 8}, grass, 1.0);
  w.add_walls({-5, -4}, {5, 4}, 2.5, brick, 1.0);
  for (int k = 0; k < 8; ++k)
    w.add_box({-3.5 + k, (k % 2 ? 2.0 : -2.0), 0.3}, {0.5, 0.6, 0.6}, 0.3 * k, feat);
  w.add_cylinder({2.5, 0.5, 0}, 0.3, 1.2, 16, feat);
  w.add_cylinder({-2.5, -0.5, 0}, 0.3, 1.2, 16, feat);
  w.add_poster({4.95, 0.0, 1.0}, M_PI, 0.4, 0.05, {0, 0, 255});
  w.add_poster({-4.95, 1.0, 1.0}, 0.0, 0.4, 0.05, {255, 0, 0});
  return w;
}

const World& scene() {
  static const World w = make_scene();
  return w;
}

void BM_Render(benchmark::State& state, int width, int height, RenderOptions opt, bool distort,
               bool depth) {
  camera::Intrinsics K{0.8 * width,        0.8 * width, (width - 1) / 2.0,
                       (height - 1) / 2.0, width,       height};
  camera::Distortion D;
  if (distort) D.k = {-0.25, 0.07, 0.0005, -0.0003, 0.0};
  Renderer r(camera::PinholeCamera(K, D), opt);
  Rng rng(7);
  cv::Mat img, dep;
  int k = 0;
  for (auto _ : state) {
    // The camera walks around the room, turning, so the view changes every frame.
    const double a = 0.05 * (k++ % 126);
    const Eigen::Isometry3d pose = geometry::make_isometry(
        geometry::rot_z(a) * geometry::rot_y(0.05) * geometry::body_R_optical(),
        {1.5 * std::cos(a), 1.0 * std::sin(a), 0.4});
    r.render(scene(), pose, img, &rng, depth ? &dep : nullptr);
    benchmark::DoNotOptimize(img.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = scene().triangle_count();
}

RenderOptions opts(bool bilinear, bool mip, int ss = 1, double noise = 0.0) {
  RenderOptions o;
  o.bilinear = bilinear;
  o.mipmaps = mip;
  o.supersample = ss;
  o.noise_sigma = noise;
  return o;
}

BENCHMARK_CAPTURE(BM_Render, 320x240_bilinear, 320, 240, opts(true, false), false, false);
BENCHMARK_CAPTURE(BM_Render, 320x240_nearest, 320, 240, opts(false, false), false, false);
BENCHMARK_CAPTURE(BM_Render, 320x240_trilinear_mip, 320, 240, opts(true, true), false, false);
BENCHMARK_CAPTURE(BM_Render, 320x240_bilinear_depth, 320, 240, opts(true, false), false, true);
BENCHMARK_CAPTURE(BM_Render, 320x240_ss2_mip, 320, 240, opts(true, true, 2), false, false);
BENCHMARK_CAPTURE(BM_Render, 320x240_distortion_mip, 320, 240, opts(true, true), true, false);
BENCHMARK_CAPTURE(BM_Render, 320x240_noise2_mip, 320, 240, opts(true, true, 1, 2.0), false, false);
BENCHMARK_CAPTURE(BM_Render, 640x480_bilinear, 640, 480, opts(true, false), false, false);
BENCHMARK_CAPTURE(BM_Render, 640x480_trilinear_mip, 640, 480, opts(true, true), false, false);
BENCHMARK_CAPTURE(BM_Render, 640x480_ss2_mip, 640, 480, opts(true, true, 2), false, false);
BENCHMARK_CAPTURE(BM_Render, 640x480_distortion_mip, 640, 480, opts(true, true), true, false);

}  // namespace
