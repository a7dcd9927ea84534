// `visnav bench [--json] [--quick]`: renderer frame rates, the loop's per-stage timings on the
// default scenario, and every registered section (two-view, ...), all measured in this process,
// then issue 15's goals with each measured value's ratio to its goal.
#include <chrono>
#include <iostream>

#include "../../bench/render_room.hpp"
#include <algorithm>

#include "bench_section.hpp"
#include "visnav/core/error.hpp"
#include "command.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/runtime/run_scenario.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::cli {
namespace {

/// Median frames per second over `rounds` rounds of `frames` renders (camera pose per frame), by
/// the wall clock and by the thread's CPU time (the renderer is single-threaded; on a shared
/// machine the CPU rate is the one that measures the code).
struct Fps {
  double wall = 0.0, cpu = 0.0;
};
template <class PoseOfFrame>
Fps median_fps(sim::Renderer& renderer, const sim::World& world, PoseOfFrame pose, bool quick) {
  cv::Mat img;
  std::vector<double> wall, cpu;
  const int rounds = quick ? 3 : 7, frames = quick ? 20 : 200;
  for (int r = 0, k = 0; r < rounds; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_ms();
    for (int i = 0; i < frames; ++i) renderer.render(world, pose(k++), img);
    cpu.push_back(1000.0 * frames / std::max(thread_cpu_ms() - c0, 1e-6));
    wall.push_back(frames /
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return {median(wall), median(cpu)};
}

/// Renderer frame rates on the default scenario's world (fixed start view) and on the
/// renderer benchmark's 206-triangle room (walking camera: issue 15's goal is >= 1000 fps at
/// 320x240, bilinear).
nlohmann::json renderer_section(bool quick) {
  const runtime::Scenario s = runtime::load_scenario("", {});
  const sim::World world = runtime::build_world(s.world);
  const sim::World room = bench_render::make_room();
  nlohmann::json out;
  out["triangles"] = world.triangle_count();
  out["room"]["triangles"] = room.triangle_count();
  for (const auto& [w, h, mip] : {std::tuple{320, 240, false}, std::tuple{320, 240, true},
                                  std::tuple{640, 480, false}, std::tuple{640, 480, true}}) {
    sim::RenderOptions ro;  // bilinear, no supersampling, no noise; trilinear mipmaps or not
    ro.mipmaps = mip;
    const std::string key = fmt::format("fps_{}x{}{}", w, h, mip ? "_mipmaps" : "_bilinear");
    sim::Renderer renderer(camera::PinholeCamera(s.camera.intrinsics.scaled(w, h)), ro);
    const Eigen::Isometry3d world_T_camera =
        geometry::to_isometry(s.start) * s.camera.mount.robot_T_camera();
    const Fps fixed = median_fps(
        renderer, world, [&](int) { return world_T_camera; }, quick);
    out[key] = fixed.wall;
    out["cpu_" + key] = fixed.cpu;
    sim::Renderer room_renderer(camera::PinholeCamera(bench_render::room_intrinsics(w, h)), ro);
    const Fps walk = median_fps(room_renderer, room, bench_render::walk_pose, quick);
    out["room"][key] = walk.wall;
    out["room"]["cpu_" + key] = walk.cpu;
  }
  return out;
}

/// The default scenario's loop as `visnav run` runs it (the same StageClock and metrics), at
/// 320x240 and (full mode) 640x480: the perception goals read its perceive stage.
nlohmann::json loop_section(bool quick) {
  nlohmann::json out;
  const std::vector<std::vector<std::string>> sizes =
      quick ? std::vector<std::vector<std::string>>{{}}
            : std::vector<std::vector<std::string>>{
                  {}, {"camera.width=640", "camera.height=480", "camera.fx=600", "camera.fy=600"}};
  for (const auto& size : sizes) {
    std::vector<std::string> overrides{"run.video=false"};
    if (quick) overrides.push_back("run.max_time=8");
    overrides.insert(overrides.end(), size.begin(), size.end());
    const runtime::Scenario s = runtime::load_scenario("", overrides);
    runtime::RunScenarioOptions o;
    o.write_outputs = false;
    const auto r = runtime::run_scenario(s, o);
    out[fmt::format("{}x{}", s.camera.intrinsics.width, s.camera.intrinsics.height)] = {
        {"scenario", s.name},
        {"steps", r.metrics["steps"]},
        {"success", r.metrics["success"]},
        {"timing", r.metrics["timing"]}};
  }
  return out;
}

const bool registered_sections = register_bench_section("renderer", renderer_section) &&
                                 register_bench_section("loop", loop_section);

struct BenchArgs {
  bool json = false;
  bool quick = false;
  std::vector<std::string> only;
};

int bench_command(const BenchArgs& a) {
  for (const auto& name : a.only) {
    const auto& sections = bench_registry();
    std::string known;
    for (const auto& s : sections) known += (known.empty() ? "" : ", ") + s.name;
    require(std::any_of(sections.begin(), sections.end(),
                        [&](const auto& s) { return s.name == name; }),
            "bench: no section '{}' (known: {})", name, known);
  }
  nlohmann::json out = nlohmann::json::object();
  for (const auto& section : bench_registry()) {
    if (!a.only.empty() && std::find(a.only.begin(), a.only.end(), section.name) == a.only.end())
      continue;
    if (!a.json) std::cout << "bench: " << section.name << " ..." << std::flush;
    out[section.name] = section.run(a.quick);
    if (!a.json) std::cout << "\r" << section.name << ": " << out[section.name].dump(2) << "\n";
  }
  out["goals"] = bench_goals(out);
  out["quick"] = a.quick;
  if (a.json)
    std::cout << out.dump(2) << "\n";
  else
    print_goals(out["goals"]);
  return 0;
}

const bool registered = register_command(90, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<BenchArgs>();
  auto* sub = app.add_subcommand("bench", "Measure the renderer, the loop and the pipelines");
  sub->add_flag("--json", a->json, "Print one JSON object");
  sub->add_flag("--quick", a->quick, "Short measurement (for smoke tests)");
  sub->add_option("--only", a->only,
                  "Only these sections (repeatable; their goals, the others' are null)");
  return [a] { return bench_command(*a); };
});

}  // namespace
}  // namespace visnav::cli
