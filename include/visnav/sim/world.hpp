#pragma once
// The simulated world: textured triangle meshes (what the renderer draws) and point landmarks
// (ground truth for feature-based methods). World frame: REP-103, z up, the floor is z = 0.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "visnav/sim/texture.hpp"

namespace visnav::sim {

struct Triangle {
  std::array<Eigen::Vector3d, 3> p;   ///< world points
  std::array<Eigen::Vector2d, 3> uv;  ///< texture coordinates (see texture.hpp)
  int texture = 0;                    ///< index into World::textures()
  int mesh = 0;                       ///< mesh it belongs to
};

struct Landmark {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  int id = 0;
};

struct Mesh {
  int first_triangle = 0;
  int triangle_count = 0;
};

/// Rigid translation of a mesh over time (a moving target), in the world's horizontal plane:
/// from start_s it moves at constant `velocity` plus amplitude * sin(2 pi (t - start_s) /
/// period_s), until stop_s, then stays where it is. offset(t) is the displacement from the pose
/// the mesh was built at (zero before start_s).
struct Motion {
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();   ///< m/s
  Eigen::Vector2d amplitude = Eigen::Vector2d::Zero();  ///< m
  double period_s = 0.0;                                ///< > 0 when amplitude is non-zero
  double start_s = 0.0;
  double stop_s = std::numeric_limits<double>::infinity();
  bool moving() const { return !velocity.isZero(0.0) || !amplitude.isZero(0.0); }
  Eigen::Vector3d offset(double t) const;
  /// Throws visnav::Error for non-finite values, a sinusoid without a positive period or
  /// stop_s <= start_s.
  void validate() const;
};

/// A vertical square colour target on a white border.
struct Poster {
  int mesh = -1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< faces the viewer (horizontal)
  /// The coloured square's corners in the world: top-left, top-right, bottom-right,
  /// bottom-left as seen by a viewer in front of the poster.
  std::array<Eigen::Vector3d, 4> corners;
  cv::Vec3b colour{0, 0, 255};
  double side_m = 0.0;
  double border_m = 0.0;  ///< actual border (rounded to a whole number of texels)
  Motion motion;          ///< how it moves; `centre` and `corners` are its pose at t = 0
  /// The corners at time t (the rendered ones: corners + motion.offset(t)).
  std::array<Eigen::Vector3d, 4> corners_at(double t) const;
};

/// A directional light (the sun) for the renderer's lighting model: a surface point the sun sees
/// keeps its texture's colour (the textures are the lit albedo); one whose path to the sun is
/// blocked by the world's triangles is scaled by `ambient` (the sky's light alone). Off by
/// default: without it every image is as before.
struct Sun {
  bool shadows = false;
  double azimuth_deg = 135.0;   ///< direction towards the sun, from +x towards +y
  double elevation_deg = 30.0;  ///< above the horizon
  double ambient = 0.45;        ///< brightness in shadow, a fraction of the lit one
  double map_cell_m = 0.04;     ///< shadow map resolution (across the sun's rays)
  double bias_m = 0.06;         ///< a point this near the nearest occluder is lit (no acne)
  void validate() const;
  /// Unit vector from the scene towards the sun (world frame).
  Eigen::Vector3d direction() const;
};

class World {
 public:
  /// Adds a texture; returns its index for the builders below.
  int add_texture(Texture texture);
  const Texture& texture(int index) const;
  const std::vector<Texture>& textures() const { return textures_; }

  /// A textured triangle soup as one mesh; returns the mesh id.
  int add_triangles(const std::vector<Triangle>& triangles);
  /// Quad with corners in order top-left, top-right, bottom-right, bottom-left (as seen from the
  /// side the texture reads correctly); uv runs 0..uv_repeat along (corner1 - corner0) and
  /// (corner3 - corner0). Returns the mesh id.
  int add_quad(const std::array<Eigen::Vector3d, 4>& corners, int texture,
               const Eigen::Vector2d& uv_repeat = {1.0, 1.0});
  /// Rectangle of width x height metres centred at `centre`, its front facing `normal`, the
  /// texture's up along `up` (orthogonalised against the normal).
  int add_plane(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                const Eigen::Vector3d& up, double width, double height, int texture,
                const Eigen::Vector2d& uv_repeat = {1.0, 1.0});
  /// Box of size (x, y, z) metres centred at `centre`, rotated by yaw about z; all six faces
  /// carry the whole texture (tile_m > 0: repeat the texture every tile_m metres instead).
  int add_box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw, int texture,
              double tile_m = 0.0);
  /// Vertical poster whose front faces the horizontal direction at facing_yaw (radians from
  /// world x); `centre` is the centre of the coloured square of side side_m; the white border is
  /// border_m wide (rounded to the texture's texel grid). Adds its own texture; the returned
  /// Poster (also kept in posters()) holds the true corner positions.
  /// A moving poster (`motion`) is rendered at its pose at the frame's time.
  Poster add_poster(const Eigen::Vector3d& centre, double facing_yaw, double side_m,
                    double border_m, const cv::Vec3b& colour_bgr, const Motion& motion = {});
  /// Floor z = 0 of size (x, y) metres centred at `centre_xy`, texture tiled every tile_m.
  int add_floor(const Eigen::Vector2d& size, int texture, double tile_m,
                const Eigen::Vector2d& centre_xy = {0.0, 0.0});
  /// The four inward-facing walls of the rectangular room [min_xy, max_xy], height metres high,
  /// texture tiled every tile_m metres. Returns one mesh id for the four walls.
  int add_walls(const Eigen::Vector2d& min_xy, const Eigen::Vector2d& max_xy, double height,
                int texture, double tile_m);
  /// Vertical cylinder standing on `base_centre` (side and top cap); the texture wraps once
  /// around the side.
  int add_cylinder(const Eigen::Vector3d& base_centre, double radius, double height, int segments,
                   int texture);

  /// Point landmark; returns its id (0, 1, 2, ... in order of addition).
  int add_landmark(const Eigen::Vector3d& position);

  const std::vector<Triangle>& triangles() const { return triangles_; }
  const std::vector<Mesh>& meshes() const { return meshes_; }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  const std::vector<Poster>& posters() const { return posters_; }
  int triangle_count() const { return static_cast<int>(triangles_.size()); }
  int mesh_count() const { return static_cast<int>(meshes_.size()); }
  int mesh_triangle_count(int mesh) const;
  /// Makes mesh `mesh` move (see Motion; validated).
  void set_motion(int mesh, const Motion& motion);
  /// True when some mesh moves (the renderer then offsets those meshes by their motion).
  bool has_motion() const { return !motions_.empty(); }
  /// Displacement of mesh `mesh` at time t (zero for a static mesh).
  Eigen::Vector3d mesh_offset(int mesh, double t) const;

 private:
  void check_texture(int texture) const;

  std::vector<Texture> textures_;
  std::vector<Triangle> triangles_;
  std::vector<Mesh> meshes_;
  std::vector<Landmark> landmarks_;
  std::vector<Poster> posters_;
  std::vector<std::pair<int, Motion>> motions_;  // moving meshes only (few)
};

}  // namespace visnav::sim
