#pragma once
// CPU rasteriser for the simulator: z-buffered, near-plane clipped, perspective-correct textured
// triangles with bilinear filtering and per-pixel trilinear mipmapping, optional supersampling,
// lens distortion (so that a world point lands exactly where PinholeCamera::project puts it) and
// Gaussian pixel noise. Pixel (0, 0) is the centre of the top-left pixel; the rasteriser samples
// pixel centres exactly.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::sim {

class ShadowMap;

struct RenderOptions {
  int supersample = 1;       ///< render at k x k samples per pixel and area-average (1..8)
  double noise_sigma = 0.0;  ///< Gaussian pixel noise (grey levels), drawn from the passed Rng
  bool bilinear = true;      ///< bilinear texture filtering (false: nearest texel)
  bool mipmaps = true;       ///< per-pixel mip level from the uv derivatives (trilinear)
  cv::Vec3b background{235, 206, 135};  ///< BGR where nothing is hit (sky blue)
  double near_m = 0.05;                 ///< near clipping plane (optical z)
  double far_m = 200.0;                 ///< nothing beyond this z is drawn
  /// Lighting: with sun.shadows, surfaces the sun cannot see are darkened to sun.ambient
  /// (sim/shadow_map.hpp, built once per world; moving meshes cast their shadow at t = 0).
  Sun sun{};
};

class Renderer {
 public:
  /// Throws visnav::Error for bad options (supersample outside 1..8, negative noise, near/far).
  explicit Renderer(const camera::PinholeCamera& camera, RenderOptions options = {});
  /// Copies get their own frame buffers (cv::Mat copies would share them).
  Renderer(const Renderer& other);
  Renderer& operator=(const Renderer& other);
  Renderer(Renderer&&) = default;
  Renderer& operator=(Renderer&&) = default;

  /// Renders the world seen from world_T_camera (optical frame -> world) into bgr_out (CV_8UC3,
  /// camera size; reallocated only if its size/type differ). Noise is added when
  /// options.noise_sigma > 0 and noise_rng is given. depth_out (optional) receives CV_32F optical
  /// z per pixel, +inf where nothing was hit (with supersampling: from the mean 1/z of the pixel's
  /// samples, exact for planes; with distortion: nearest sample of the undistorted raster).
  /// Moving meshes (World::set_motion) are drawn at their pose at time_s.
  void render(const World& world, const Eigen::Isometry3d& world_T_camera, cv::Mat& bgr_out,
              Rng* noise_rng = nullptr, cv::Mat* depth_out = nullptr, double time_s = 0.0);

  const camera::PinholeCamera& camera() const { return camera_; }
  const RenderOptions& options() const { return options_; }
  /// The undistorted pinhole camera the rasteriser draws with (supersampled, and widened to cover
  /// the distorted image's field of view).
  const camera::Intrinsics& raster_intrinsics() const { return raster_K_; }

 private:
  void rasterise(const World& world, const Eigen::Isometry3d& world_T_camera, double time_s,
                 cv::Mat& colour);
  /// Triangles into camera coordinates (cam_pts_); those not wholly outside the frustum into
  /// order_, front to back.
  void cull_triangles(const World& world, const Eigen::Isometry3d& world_T_camera, double time_s);
  /// Clips order_'s triangles at the near plane and rasterises them into colour and inv_z_.
  void draw_triangles(const World& world, cv::Mat& colour);
  /// Darkens the raster pixels (colour, inv_z_) that lie in a cast shadow of `world`.
  void shade_shadows(const World& world, const Eigen::Isometry3d& world_T_camera, cv::Mat& colour);

  camera::PinholeCamera camera_;
  RenderOptions options_;
  camera::Intrinsics hi_K_;      // camera at supersampled resolution (with the camera's distortion)
  camera::Intrinsics raster_K_;  // undistorted raster camera
  bool distorted_ = false;
  float inv_far_ = 0.0f;

  // Buffers kept across frames (no per-frame allocation once sizes are set).
  cv::Mat colour_;                   // raster colour
  cv::Mat inv_z_;                    // raster 1/z (CV_32F); inv_far_ where nothing was hit
  cv::Mat map_xy_;                   // CV_32FC2 hi-res distorted pixel -> raster pixel
  cv::Mat map_fixed1_, map_fixed2_;  // the same in OpenCV's fixed-point format (fast colour remap)
  cv::Mat hi_colour_, hi_inv_z_;     // hi-res distorted image
  cv::Mat noise_;
  std::vector<Eigen::Vector3d> cam_pts_;
  std::vector<Eigen::Vector3d> mesh_tr_;  // per mesh: camera_T_world translation incl. its motion
  std::vector<std::pair<float, int>> order_;
  // The shadow map of the last world lit (shared by copies: it is never changed once built).
  std::shared_ptr<const ShadowMap> shadows_;
  const World* shadow_world_ = nullptr;
  std::size_t shadow_triangles_ = 0;
};

}  // namespace visnav::sim
