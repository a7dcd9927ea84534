#include "visnav/runtime/build_world.hpp"

#include "visnav/core/error.hpp"

namespace visnav::runtime {

namespace {

int texture_by_name(sim::World& world, const std::string& name, std::uint64_t seed) {
  if (name == "grass") return world.add_texture(sim::make_grass_texture(seed));
  if (name == "brick") return world.add_texture(sim::make_brick_texture(seed));
  if (name == "random") return world.add_texture(sim::make_feature_texture(seed));
  if (name == "checker")
    return world.add_texture(sim::make_checkerboard_texture(
        2, 2, 32, 0, {60, 60, 60}, {200, 200, 200}, {}, sim::Wrap::kRepeat));
  if (name == "solid") return world.add_texture(sim::make_solid_texture({150, 140, 130}));
  fail("unknown texture '{}'", name);
}

}  // namespace

sim::World build_world(const WorldConfig& c) {
  sim::World world;
  std::uint64_t seed = static_cast<std::uint64_t>(c.texture_seed);
  const int floor = texture_by_name(world, c.floor_texture, seed++);
  world.add_floor({c.floor_size_m, c.floor_size_m}, floor, c.floor_tile_m);
  if (c.walls) {
    const int wall = texture_by_name(world, c.wall_texture, seed++);
    const double h = 0.5 * c.room_size_m;
    world.add_walls({-h, -h}, {h, h}, c.wall_height_m, wall, 1.0);
  }
  for (const auto& b : c.boxes)
    world.add_box(b.centre, b.size, b.yaw, texture_by_name(world, b.texture, seed++), 0.5);
  for (const auto& p : c.planes) {
    const Eigen::Vector3d normal(std::cos(p.yaw), std::sin(p.yaw), 0.0);
    world.add_plane(p.centre, normal, Eigen::Vector3d::UnitZ(), p.width_m, p.height_m,
                    texture_by_name(world, p.texture, seed++),
                    {p.width_m / p.tile_m, p.height_m / p.tile_m});
  }
  for (const auto& p : c.posters)
    world.add_poster(p.centre, p.yaw, p.side_m, p.border_m,
                     cv::Vec3b(p.colour_bgr[0], p.colour_bgr[1], p.colour_bgr[2]), p.motion);
  return world;
}

sim::RenderOptions render_options(const CameraConfig& camera) {
  sim::RenderOptions ro;
  ro.supersample = camera.supersample;
  ro.noise_sigma = camera.noise_sigma;
  ro.mipmaps = camera.mipmaps;
  return ro;
}

}  // namespace visnav::runtime
