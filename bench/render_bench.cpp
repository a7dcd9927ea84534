// Renderer throughput: frames per second on one core for the 206-triangle room scene.
// Goal: >= 1000 frames/s at 320x240 with bilinear filtering (no supersampling, no distortion).
#include <benchmark/benchmark.h>

#include "render_room.hpp"
#include "visnav/sim/renderer.hpp"

namespace {

using namespace visnav;
using namespace visnav::sim;

const World& scene() {
  static const World w = bench_render::make_room();
  return w;
}

void BM_Render(benchmark::State& state, int width, int height, RenderOptions opt, bool distort,
               bool depth) {
  const camera::Intrinsics K = bench_render::room_intrinsics(width, height);
  camera::Distortion D;
  if (distort) D.k = {-0.25, 0.07, 0.0005, -0.0003, 0.0};
  Renderer r(camera::PinholeCamera(K, D), opt);
  Rng rng(7);
  cv::Mat img, dep;
  int k = 0;
  for (auto _ : state) {
    r.render(scene(), bench_render::walk_pose(k++), img, &rng, depth ? &dep : nullptr);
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
