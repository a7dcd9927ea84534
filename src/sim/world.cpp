#include "visnav/sim/world.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::sim {

namespace {

void push_quad(const std::array<Eigen::Vector3d, 4>& c, int texture, const Eigen::Vector2d& rep,
               std::vector<Triangle>& out) {
  const std::array<Eigen::Vector2d, 4> uv = {Eigen::Vector2d(0, 0), Eigen::Vector2d(rep.x(), 0),
                                             Eigen::Vector2d(rep.x(), rep.y()),
                                             Eigen::Vector2d(0, rep.y())};
  out.push_back({{c[0], c[1], c[2]}, {uv[0], uv[1], uv[2]}, texture, 0});
  out.push_back({{c[0], c[2], c[3]}, {uv[0], uv[2], uv[3]}, texture, 0});
}

std::array<Eigen::Vector3d, 4> plane_corners(const Eigen::Vector3d& centre,
                                             const Eigen::Vector3d& normal,
                                             const Eigen::Vector3d& up, double width,
                                             double height) {
  require(std::isfinite(width) && std::isfinite(height) && width > 0 && height > 0,
          "plane size {} x {} m must be positive", width, height);
  require(normal.allFinite() && normal.norm() > 1e-12, "plane normal must be non-zero");
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d u = up - up.dot(n) * n;
  require(u.norm() > 1e-9 * std::max(1.0, up.norm()),
          "plane 'up' direction must not be parallel to its normal");
  u.normalize();
  const Eigen::Vector3d r = u.cross(n);  // viewer's right when looking at the front (along -n)
  const Eigen::Vector3d hw = 0.5 * width * r, hh = 0.5 * height * u;
  return {centre - hw + hh, centre + hw + hh, centre + hw - hh, centre - hw - hh};
}

void check_tile(double tile_m) {
  require(std::isfinite(tile_m) && tile_m > 0, "texture tile size {} m must be positive", tile_m);
}

}  // namespace

Eigen::Vector3d Motion::offset(double t) const {
  const double tau = std::clamp(t, start_s, std::max(start_s, stop_s)) - start_s;
  Eigen::Vector2d d = velocity * tau;
  if (period_s > 0) d += amplitude * std::sin(2 * M_PI * tau / period_s);
  return {d.x(), d.y(), 0.0};
}

void Motion::validate() const {
  require(velocity.allFinite() && amplitude.allFinite(),
          "motion velocity/amplitude must be finite");
  require(std::isfinite(start_s) && !std::isnan(stop_s), "motion start_s/stop_s must be finite");
  require(stop_s > start_s, "motion stop_s {} must be after start_s {}", stop_s, start_s);
  require(std::isfinite(period_s) && period_s >= 0, "motion period_s {} must be >= 0", period_s);
  require(amplitude.isZero(0.0) || period_s > 0,
          "motion with a sinusoid amplitude needs period_s > 0");
}

std::array<Eigen::Vector3d, 4> Poster::corners_at(double t) const {
  std::array<Eigen::Vector3d, 4> c = corners;
  if (motion.moving())
    for (auto& p : c) p += motion.offset(t);
  return c;
}

void World::set_motion(int mesh, const Motion& motion) {
  mesh_triangle_count(mesh);  // checks the id
  motion.validate();
  std::erase_if(motions_, [&](const auto& m) { return m.first == mesh; });
  if (motion.moving()) motions_.emplace_back(mesh, motion);
}

Eigen::Vector3d World::mesh_offset(int mesh, double t) const {
  for (const auto& [id, m] : motions_)
    if (id == mesh) return m.offset(t);
  return Eigen::Vector3d::Zero();
}

int World::add_texture(Texture texture) {
  require(!texture.levels.empty() && texture.levels[0].type() == CV_8UC3,
          "texture must hold a BGR CV_8UC3 image (use Texture::from_image)");
  textures_.push_back(std::move(texture));
  return static_cast<int>(textures_.size()) - 1;
}

const Texture& World::texture(int index) const {
  check_texture(index);
  return textures_[index];
}

void World::check_texture(int texture) const {
  require(texture >= 0 && texture < static_cast<int>(textures_.size()),
          "texture index {} out of range (world has {} textures)", texture, textures_.size());
}

int World::mesh_triangle_count(int mesh) const {
  require(mesh >= 0 && mesh < mesh_count(), "mesh id {} out of range (world has {} meshes)", mesh,
          mesh_count());
  return meshes_[mesh].triangle_count;
}

int World::add_triangles(const std::vector<Triangle>& triangles) {
  const int id = mesh_count();
  meshes_.push_back({triangle_count(), static_cast<int>(triangles.size())});
  for (Triangle t : triangles) {
    check_texture(t.texture);
    for (const auto& p : t.p) require(p.allFinite(), "triangle vertex is not finite");
    for (const auto& uv : t.uv) require(uv.allFinite(), "triangle uv is not finite");
    t.mesh = id;
    triangles_.push_back(t);
  }
  return id;
}

int World::add_quad(const std::array<Eigen::Vector3d, 4>& corners, int texture,
                    const Eigen::Vector2d& uv_repeat) {
  std::vector<Triangle> tris;
  push_quad(corners, texture, uv_repeat, tris);
  return add_triangles(tris);
}

int World::add_plane(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                     const Eigen::Vector3d& up, double width, double height, int texture,
                     const Eigen::Vector2d& uv_repeat) {
  return add_quad(plane_corners(centre, normal, up, width, height), texture, uv_repeat);
}

int World::add_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw,
                   int texture, double tile_m) {
  require(size.allFinite() && (size.array() > 0).all(), "box size ({}, {}, {}) must be positive",
          size.x(), size.y(), size.z());
  if (tile_m != 0.0) check_tile(tile_m);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = 0.5 * size;
  struct Face {
    Eigen::Vector3d n, up;
    double w, hgt, offset;
  };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  const Face faces[6] = {{X, Z, size.y(), size.z(), h.x()}, {-X, Z, size.y(), size.z(), h.x()},
                         {Y, Z, size.x(), size.z(), h.y()}, {-Y, Z, size.x(), size.z(), h.y()},
                         {Z, X, size.y(), size.x(), h.z()}, {-Z, X, size.y(), size.x(), h.z()}};
  std::vector<Triangle> tris;
  for (const Face& f : faces) {
    const Eigen::Vector3d n = R * f.n;
    const auto c = plane_corners(centre + f.offset * n, n, R * f.up, f.w, f.hgt);
    const Eigen::Vector2d rep =
        tile_m > 0 ? Eigen::Vector2d(f.w / tile_m, f.hgt / tile_m) : Eigen::Vector2d(1, 1);
    push_quad(c, texture, rep, tris);
  }
  return add_triangles(tris);
}

Poster World::add_poster(const Eigen::Vector3d& centre, double facing_yaw, double side_m,
                         double border_m, const cv::Vec3b& colour_bgr, const Motion& motion) {
  require(std::isfinite(side_m) && side_m > 0, "poster side {} m must be positive", side_m);
  require(std::isfinite(border_m) && border_m >= 0, "poster border {} m must be >= 0", border_m);
  require(centre.allFinite() && std::isfinite(facing_yaw), "poster pose must be finite");
  motion.validate();
  constexpr int kSquarePx = 128;
  const int border_px =
      static_cast<int>(std::min(4096.0, std::round(kSquarePx * border_m / side_m)));
  Poster poster;
  poster.centre = centre;
  poster.normal = Eigen::Vector3d(std::cos(facing_yaw), std::sin(facing_yaw), 0.0);
  poster.colour = colour_bgr;
  poster.side_m = side_m;
  poster.border_m = side_m * border_px / kSquarePx;
  const int tex = add_texture(make_poster_texture(colour_bgr, kSquarePx, border_px));
  const double total = side_m + 2 * poster.border_m;
  poster.mesh =
      add_plane(centre, poster.normal, Eigen::Vector3d::UnitZ(), total, total, tex, {1.0, 1.0});
  poster.corners = plane_corners(centre, poster.normal, Eigen::Vector3d::UnitZ(), side_m, side_m);
  set_motion(poster.mesh, motion);
  poster.motion = motion;
  posters_.push_back(poster);
  return poster;
}

int World::add_floor(const Eigen::Vector2d& size, int texture, double tile_m,
                     const Eigen::Vector2d& centre_xy) {
  check_tile(tile_m);
  return add_plane({centre_xy.x(), centre_xy.y(), 0.0}, Eigen::Vector3d::UnitZ(),
                   Eigen::Vector3d::UnitX(), size.y(), size.x(), texture, size.reverse() / tile_m);
}

int World::add_walls(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, double height,
                     int texture, double tile_m) {
  check_tile(tile_m);
  require(min_xy.allFinite() && max_xy.allFinite() && (max_xy.array() > min_xy.array()).all(),
          "room corners ({}, {}) .. ({}, {}) do not span a rectangle", min_xy.x(), min_xy.y(),
          max_xy.x(), max_xy.y());
  require(std::isfinite(height) && height > 0, "wall height {} m must be positive", height);
  const Eigen::Vector2d c = 0.5 * (min_xy + max_xy), len = max_xy - min_xy;
  const double zc = 0.5 * height;
  const Eigen::Vector3d Z = Eigen::Vector3d::UnitZ();
  std::vector<Triangle> tris;
  auto wall = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& n, double w) {
    push_quad(plane_corners(centre, n, Z, w, height), texture, {w / tile_m, height / tile_m}, tris);
  };
  wall({min_xy.x(), c.y(), zc}, Eigen::Vector3d::UnitX(), len.y());
  wall({max_xy.x(), c.y(), zc}, -Eigen::Vector3d::UnitX(), len.y());
  wall({c.x(), min_xy.y(), zc}, Eigen::Vector3d::UnitY(), len.x());
  wall({c.x(), max_xy.y(), zc}, -Eigen::Vector3d::UnitY(), len.x());
  return add_triangles(tris);
}

int World::add_cylinder(const Eigen::Vector3d& base_centre, double radius, double height,
                        int segments, int texture) {
  require(std::isfinite(radius) && radius > 0 && std::isfinite(height) && height > 0,
          "cylinder radius {} m and height {} m must be positive", radius, height);
  require(segments >= 3 && segments <= 4096, "cylinder needs 3..4096 segments (got {})", segments);
  require(base_centre.allFinite(), "cylinder centre must be finite");
  const Eigen::Vector3d up(0, 0, height);
  const Eigen::Vector3d top = base_centre + up;
  std::vector<Triangle> tris;
  for (int k = 0; k < segments; ++k) {
    const double a0 = 2 * M_PI * k / segments, a1 = 2 * M_PI * (k + 1) / segments;
    const Eigen::Vector3d r0(radius * std::cos(a0), radius * std::sin(a0), 0);
    const Eigen::Vector3d r1(radius * std::cos(a1), radius * std::sin(a1), 0);
    const double u0 = static_cast<double>(k) / segments, u1 = static_cast<double>(k + 1) / segments;
    const Eigen::Vector3d tl = top + r0, tr = top + r1, br = base_centre + r1,
                          bl = base_centre + r0;
    tris.push_back({{tl, tr, br},
                    {Eigen::Vector2d(u0, 0), Eigen::Vector2d(u1, 0), Eigen::Vector2d(u1, 1)},
                    texture,
                    0});
    tris.push_back({{tl, br, bl},
                    {Eigen::Vector2d(u0, 0), Eigen::Vector2d(u1, 1), Eigen::Vector2d(u0, 1)},
                    texture,
                    0});
    tris.push_back({{top, top + r0, top + r1},
                    {Eigen::Vector2d(0.5, 0.5),
                     Eigen::Vector2d(0.5 + 0.5 * std::cos(a0), 0.5 + 0.5 * std::sin(a0)),
                     Eigen::Vector2d(0.5 + 0.5 * std::cos(a1), 0.5 + 0.5 * std::sin(a1))},
                    texture,
                    0});
  }
  return add_triangles(tris);
}

int World::add_landmark(const Eigen::Vector3d& position) {
  require(position.allFinite(), "landmark position must be finite");
  const int id = static_cast<int>(landmarks_.size());
  landmarks_.push_back({position, id});
  return id;
}

}  // namespace visnav::sim
