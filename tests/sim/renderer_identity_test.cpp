// The renderer's output, bit for bit, against hashes recorded from the renderer before its speed
// work (issue 15): every documented result in docs/ was produced with these images, so an
// optimisation must not change a single pixel (colour or depth) for any option set.
//
// How the hashes were produced: this test's own code, run on main at 25c1b92 (the renderer before
// the render-speed branch), Release build (-O3, x86-64 baseline), printing each case's hash.
// A failing case prints the new hash; only re-record if the image change is intended and every
// dependent doc result has been re-measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "../../bench/render_room.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::sim {
namespace {

using camera::Distortion;
using camera::Intrinsics;
using camera::PinholeCamera;

/// FNV-1a over the bytes of a continuous or non-continuous matrix (row by row).
std::uint64_t fnv1a(const cv::Mat& m, std::uint64_t h) {
  const std::size_t row_bytes = m.cols * m.elemSize();
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* p = m.ptr<std::uint8_t>(y);
    for (std::size_t i = 0; i < row_bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  return h;
}

Eigen::Isometry3d camera_pose(const Eigen::Vector3d& pos, double yaw, double pitch) {
  return geometry::make_isometry(
      geometry::rot_z(yaw) * geometry::rot_y(pitch) * geometry::body_R_optical(), pos);
}

/// The world of scenarios/default.yaml as runtime::build_world makes it (texture seeds from 7).
World default_scenario_world() {
  World w;
  w.add_floor({60, 60}, w.add_texture(make_grass_texture(7)), 2.0);
  struct P {
    Eigen::Vector3d c;
    double yaw_deg, wm, hm, tile;
  };
  const P planes[] = {{{4.0, -1.3, 1.0}, 180, 2.4, 2.0, 2.4},
                      {{6.5, 1.9, 1.2}, 200, 3.0, 2.4, 3.0},
                      {{9.0, -3.2, 1.5}, 165, 4.0, 3.0, 4.0},
                      {{12.0, 3.8, 1.8}, 190, 5.0, 3.6, 5.0},
                      {{16.0, -0.5, 2.5}, 180, 12.0, 5.0, 6.0}};
  std::uint64_t seed = 8;
  for (const P& p : planes) {
    const double yaw = p.yaw_deg * M_PI / 180.0;
    w.add_plane(p.c, {std::cos(yaw), std::sin(yaw), 0.0}, Eigen::Vector3d::UnitZ(), p.wm, p.hm,
                w.add_texture(make_feature_texture(seed++)), {p.wm / p.tile, p.hm / p.tile});
  }
  return w;
}

/// Non-power-of-two textures (repeat and clamp wrapping), a clamped board and moving posters.
World odd_world() {
  World w;
  w.add_floor({12, 12}, w.add_texture(make_feature_texture(21, 300)), 1.3);
  w.add_walls({-3, -3}, {3, 3}, 2.0, w.add_texture(make_brick_texture(22, 200)), 0.7);
  w.add_plane({2.0, 0.4, 0.8}, {-1, -0.2, 0}, Eigen::Vector3d::UnitZ(), 0.8, 0.6,
              w.add_texture(make_checkerboard_texture(10, 7, 32, 32)));
  Motion m;
  m.velocity = {0.0, 0.1};
  m.amplitude = {0.2, 0.0};
  m.period_s = 8.0;
  w.add_poster({2.5, -0.6, 1.0}, M_PI, 0.3, 0.04, {0, 0, 255}, m);
  w.add_poster({-2.9, 0.5, 1.2}, 0.0, 0.5, 0.05, {0, 200, 0});
  w.add_box({1.0, -1.0, 0.3}, {0.4, 0.4, 0.6}, 0.4, w.add_texture(make_feature_texture(23, 96)));
  return w;
}

struct Frame {
  Eigen::Isometry3d pose;
  double time_s = 0.0;
};

struct OptionSet {
  std::string name;
  RenderOptions options;
  bool distort = false;
  bool depth = false;
};

std::vector<OptionSet> option_sets() {
  std::vector<OptionSet> s;
  auto add = [&](std::string name, bool bilinear, bool mip, int ss, double noise, bool distort,
                 bool depth) {
    RenderOptions o;
    o.bilinear = bilinear;
    o.mipmaps = mip;
    o.supersample = ss;
    o.noise_sigma = noise;
    s.push_back({std::move(name), o, distort, depth});
  };
  add("bilinear", true, false, 1, 0.0, false, false);
  add("nearest", false, false, 1, 0.0, false, false);
  add("nearest_mip", false, true, 1, 0.0, false, false);
  add("trilinear", true, true, 1, 0.0, false, false);
  add("bilinear_depth", true, false, 1, 0.0, false, true);
  add("ss2_mip_noise", true, true, 2, 1.0, false, false);
  add("ss3_depth", true, true, 3, 0.0, false, true);
  add("distortion_mip_depth", true, true, 1, 0.0, true, true);
  add("distortion_ss2_bilinear", true, false, 2, 0.0, true, false);
  return s;
}

std::uint64_t render_hash(const World& world, const Intrinsics& K, const OptionSet& set,
                          const std::vector<Frame>& frames) {
  Distortion D;
  if (set.distort) D.k = {-0.25, 0.07, 0.0005, -0.0003, 0.0};
  Renderer r(PinholeCamera(K, D), set.options);
  Rng rng(11);
  cv::Mat img, depth;
  std::uint64_t h = 14695981039346656037ull;
  for (const Frame& f : frames) {
    r.render(world, f.pose, img, &rng, set.depth ? &depth : nullptr, f.time_s);
    h = fnv1a(img, h);
    if (set.depth) h = fnv1a(depth, h);
  }
  return h;
}

struct Scene {
  std::string name;
  World world;
  Intrinsics K;
  std::vector<Frame> frames;
};

std::vector<Scene> scenes() {
  std::vector<Scene> s;
  {
    Scene room{"room", bench_render::make_room(), bench_render::room_intrinsics(320, 240), {}};
    for (int k : {0, 17, 40, 77, 111}) room.frames.push_back({bench_render::walk_pose(k)});
    // Close to a box and a wall: triangles cut by the near plane.
    room.frames.push_back({camera_pose({-3.5, -1.3, 0.35}, -M_PI / 2, 0.1)});
    room.frames.push_back({camera_pose({4.7, 0.2, 1.0}, 0.3, 0.0)});
    s.push_back(std::move(room));
  }
  {
    Scene d{"default", default_scenario_world(), {300.0, 300.0, 159.5, 119.5, 320, 240}, {}};
    d.frames.push_back({camera_pose({-10.0, 2.0, 0.5}, -5 * M_PI / 180, 0.0)});
    d.frames.push_back({camera_pose({-4.0, 0.8, 0.5}, 0.2, 0.0)});
    d.frames.push_back({camera_pose({0.0, 0.0, 0.5}, 0.0, 0.0)});
    s.push_back(std::move(d));
  }
  {
    // Odd size and an off-centre principal point; the poster moves between frames.
    Scene o{"odd", odd_world(), {150.0, 152.0, 84.3, 62.9, 173, 131}, {}};
    o.frames.push_back({camera_pose({0.0, 0.0, 1.0}, 0.0, 0.05), 0.0});
    o.frames.push_back({camera_pose({0.0, 0.0, 1.0}, 0.0, 0.05), 2.0});
    o.frames.push_back({camera_pose({0.5, 0.5, 1.6}, -0.4, 0.5), 3.5});
    o.frames.push_back({camera_pose({1.6, 0.3, 0.8}, 0.1, 0.0), 1.0});
    s.push_back(std::move(o));
  }
  return s;
}

struct Expected {
  const char* scene;
  const char* options;
  std::uint64_t hash;
};

// Recorded on main at 25c1b92 (see the file comment).
constexpr Expected kExpected[] = {
    {"room", "bilinear", 0xcc98ec0c08b1daf5ull},
    {"room", "nearest", 0x3f610c8d63b5cddbull},
    {"room", "nearest_mip", 0x3926b76a108805d0ull},
    {"room", "trilinear", 0x5219a3d8ddef7d9full},
    {"room", "bilinear_depth", 0x4c835dd49eee1f49ull},
    {"room", "ss2_mip_noise", 0x3f9aee0b19240f23ull},
    {"room", "ss3_depth", 0x77e20b5782a6398eull},
    {"room", "distortion_mip_depth", 0x53899d6662a4e14dull},
    {"room", "distortion_ss2_bilinear", 0x4b13747bfd781b37ull},
    {"default", "bilinear", 0x07577a01eca9ce0dull},
    {"default", "nearest", 0x06b6c5e7d919e37eull},
    {"default", "nearest_mip", 0x1748d830044ed1c8ull},
    {"default", "trilinear", 0x07fe8717906cf4dfull},
    {"default", "bilinear_depth", 0x12e6edb310e6b412ull},
    {"default", "ss2_mip_noise", 0x4edf112dc0ae84bcull},
    {"default", "ss3_depth", 0xa2adaae5f9c76c00ull},
    {"default", "distortion_mip_depth", 0xbbf5b9129136f026ull},
    {"default", "distortion_ss2_bilinear", 0x637aca72c3b85281ull},
    {"odd", "bilinear", 0xb9cbe6fe9ac236c5ull},
    {"odd", "nearest", 0xf239e15ec3c9357cull},
    {"odd", "nearest_mip", 0x05fddcd196a21bb5ull},
    {"odd", "trilinear", 0xc5cf56edba213094ull},
    {"odd", "bilinear_depth", 0x52c4c9a50376c068ull},
    {"odd", "ss2_mip_noise", 0x13ae20b8e3a48621ull},
    {"odd", "ss3_depth", 0x019981af457259feull},
    {"odd", "distortion_mip_depth", 0x6a5de598385ee6e5ull},
    {"odd", "distortion_ss2_bilinear", 0x06006d4644d82ebbull},
};

std::uint64_t expected_hash(const std::string& scene, const std::string& options) {
  for (const Expected& e : kExpected)
    if (scene == e.scene && options == e.options) return e.hash;
  return 0;
}

TEST(RendererIdentity, EveryOptionSetRendersTheRecordedImages) {
  int checked = 0;
  for (const Scene& sc : scenes())
    for (const OptionSet& set : option_sets()) {
      const std::uint64_t h = render_hash(sc.world, sc.K, set, sc.frames);
      const std::uint64_t want = expected_hash(sc.name, set.name);
      if (h != want)  // the line to paste into kExpected when re-recording
        std::printf("    {\"%s\", \"%s\", 0x%016llxull},\n", sc.name.c_str(), set.name.c_str(),
                    static_cast<unsigned long long>(h));
      EXPECT_EQ(h, want) << sc.name << " / " << set.name;
      ++checked;
    }
  EXPECT_EQ(checked, 27);
}

// Control: the hash sees a one-pixel, one-level change (so the test above can fail).
TEST(RendererIdentity, HashSeesASingleChangedPixel) {
  const Scene sc = std::move(scenes().front());
  Renderer r(PinholeCamera(sc.K), RenderOptions{});
  cv::Mat img;
  r.render(sc.world, sc.frames[0].pose, img);
  const std::uint64_t h0 = fnv1a(img, 1);
  img.at<cv::Vec3b>(120, 160)[1] ^= 1;
  EXPECT_NE(fnv1a(img, 1), h0);
}

}  // namespace
}  // namespace visnav::sim
