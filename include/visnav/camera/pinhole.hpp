#pragma once
// Pinhole camera with the OpenCV distortion model (k1, k2, p1, p2, k3: "plumb_bob").
// Points are in the optical frame: z forward, x right, y down. Pixel (0, 0) is the centre of the
// top-left pixel, as in OpenCV.
#include <Eigen/Core>
#include <array>
#include <optional>

namespace visnav::camera {

struct Intrinsics {
  double fx = 400.0;
  double fy = 400.0;
  double cx = 319.5;
  double cy = 239.5;
  int width = 640;
  int height = 480;

  Eigen::Matrix3d matrix() const;
  /// Throws visnav::Error unless sizes are positive and focal lengths finite and positive.
  void validate() const;
  /// The same camera at another resolution (focal lengths and principal point scaled).
  Intrinsics scaled(int new_width, int new_height) const;
};

/// OpenCV's radial-tangential model: (k1, k2, p1, p2, k3).
struct Distortion {
  std::array<double, 5> k{0, 0, 0, 0, 0};
  bool is_zero() const { return k == std::array<double, 5>{0, 0, 0, 0, 0}; }
};

using Matrix23d = Eigen::Matrix<double, 2, 3>;

class PinholeCamera {
 public:
  PinholeCamera() = default;
  PinholeCamera(const Intrinsics& intrinsics, const Distortion& distortion = {});

  const Intrinsics& intrinsics() const { return K_; }
  const Distortion& distortion() const { return D_; }
  int width() const { return K_.width; }
  int height() const { return K_.height; }

  /// Applies distortion to a normalised point (x, y) = (X/Z, Y/Z); optional 2x2 Jacobian.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn, Eigen::Matrix2d* J = nullptr) const;
  /// Inverts distort() by Gauss-Newton (converges for any physically plausible lens).
  Eigen::Vector2d undistort(const Eigen::Vector2d& xd) const;

  /// Pixel of a point in the optical frame (requires z > 0); optional 2x3 Jacobian d pixel / d p.
  Eigen::Vector2d project(const Eigen::Vector3d& p, Matrix23d* J = nullptr) const;
  /// Pixel of a normalised point (x, y) with distortion; optional 2x2 Jacobian.
  Eigen::Vector2d normalized_to_pixel(const Eigen::Vector2d& xn, Eigen::Matrix2d* J = nullptr) const;
  /// Normalised undistorted coordinates (x, y) of a pixel.
  Eigen::Vector2d pixel_to_normalized(const Eigen::Vector2d& px) const;
  /// Unit-z ray (x, y, 1) through a pixel.
  Eigen::Vector3d unproject(const Eigen::Vector2d& px) const;

  /// Projection that also tells whether the point is in front and inside the image with a
  /// margin (pixels). std::nullopt when behind the camera.
  std::optional<Eigen::Vector2d> project_if_visible(const Eigen::Vector3d& p,
                                                    double margin_px = 0.0) const;
  bool in_image(const Eigen::Vector2d& px, double margin_px = 0.0) const;

  /// Half field of view (radians) of the undistorted image, horizontally and vertically.
  double half_fov_x() const;
  double half_fov_y() const;

 private:
  Intrinsics K_;
  Distortion D_;
};

}  // namespace visnav::camera
