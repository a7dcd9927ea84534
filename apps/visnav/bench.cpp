// `visnav bench [--json] [--quick]`: renderer frame rates, the loop's per-stage timings on the
// default scenario, and every registered section (two-view, ...), all measured in this process.
#include <chrono>
#include <iostream>

#include "bench_section.hpp"
#include "command.hpp"
#include "visnav/app/build_world.hpp"
#include "visnav/app/run_scenario.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::cli {
namespace {

/// Median frames per second of the renderer on the default scenario's world.
nlohmann::json renderer_section(bool quick) {
  const app::Scenario s = app::load_scenario("", {});
  const sim::World world = app::build_world(s.world);
  nlohmann::json out;
  out["triangles"] = world.triangle_count();
  for (const auto& [w, h, mip] : {std::tuple{320, 240, false}, std::tuple{320, 240, true},
                                  std::tuple{640, 480, false}, std::tuple{640, 480, true}}) {
    const camera::Intrinsics K = s.camera.intrinsics.scaled(w, h);
    sim::RenderOptions ro;  // bilinear, no supersampling, no noise; trilinear mipmaps or not
    ro.mipmaps = mip;
    sim::Renderer renderer(camera::PinholeCamera(K), ro);
    cv::Mat img;
    const Eigen::Isometry3d world_T_camera =
        geometry::to_isometry(s.start) * s.camera.mount.robot_T_camera();
    std::vector<double> fps;
    const int rounds = quick ? 3 : 7, frames = quick ? 20 : 200;
    for (int r = 0; r < rounds; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < frames; ++i) renderer.render(world, world_T_camera, img);
      const double s_el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      fps.push_back(frames / s_el);
    }
    std::sort(fps.begin(), fps.end());
    out[fmt::format("fps_{}x{}{}", w, h, mip ? "_mipmaps" : "_bilinear")] = fps[fps.size() / 2];
  }
  return out;
}

nlohmann::json loop_section(bool quick) {
  std::vector<std::string> overrides{"run.video=false"};
  if (quick) overrides.push_back("run.max_time=2");
  const app::Scenario s = app::load_scenario("", overrides);
  app::RunScenarioOptions o;
  o.write_outputs = false;
  const auto r = app::run_scenario(s, o);
  return {{"scenario", s.name}, {"steps", r.metrics["steps"]}, {"timing", r.metrics["timing"]}};
}

const bool registered_sections = register_bench_section("renderer", renderer_section) &&
                                 register_bench_section("loop", loop_section);

int bench_command(bool json, bool quick) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& section : bench_registry()) {
    if (!json) std::cout << "bench: " << section.name << " ..." << std::flush;
    out[section.name] = section.run(quick);
    if (!json) std::cout << "\r" << section.name << ": " << out[section.name].dump(2) << "\n";
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}

const bool registered = register_command(90, [](CLI::App& app) -> Runner {
  auto json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand("bench", "Measure the renderer, the loop and the pipelines");
  sub->add_flag("--json", *json, "Print one JSON object");
  sub->add_flag("--quick", *quick, "Short measurement (for smoke tests)");
  return [json, quick] { return bench_command(*json, *quick); };
});

}  // namespace
}  // namespace visnav::cli
