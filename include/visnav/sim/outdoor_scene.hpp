#pragma once
// An outdoor-like world for the stereo navigation system of "Stereo-Based Visual Navigation of
// Mobile Robots in Unknown Environments": textured, gently uneven and optionally sloped ground,
// boxes and cylinders as obstacles and a red ball (the searched object), with the ground truth the
// tests need (ground height, occupancy), a rectified stereo renderer and a sequence writer.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::sim {

struct OutdoorObstacle {
  enum class Kind { kBox, kCylinder, kBall };
  Kind kind = Kind::kBox;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< footprint centre, world x y
  Eigen::Vector2d size = Eigen::Vector2d(1, 1);      ///< box footprint (x, y) before yaw
  double yaw = 0.0;                                  ///< box yaw about z
  double radius = 0.5;                               ///< cylinder / ball radius
  double height = 1.0;                               ///< height above the ground at centre
  /// True if the world point (x, y) lies inside the footprint (grown by margin metres).
  bool contains(double x, double y, double margin = 0.0) const;
};

struct OutdoorSceneOptions {
  std::uint64_t seed = 7;
  Eigen::Vector2d min_xy{-10.0, -15.0};  ///< ground extent
  Eigen::Vector2d max_xy{70.0, 15.0};
  double slope = 0.0;          ///< ground rises by `slope` metres per metre along +x
  double roughness_m = 0.03;   ///< amplitude of the smooth undulations
  double ground_cell_m = 0.5;  ///< ground mesh resolution
  double texture_tile_m = 2.0;
  int random_obstacles = 30;   ///< boxes and cylinders placed at random...
  double corridor_half_width_m = 1.5;  ///< ...outside |y - corridor(x)| < this (0: anywhere)
  double corridor_amplitude_m = 0.0;   ///< corridor(x) = amplitude sin(2 pi x / period)
  double corridor_period_m = 40.0;
  std::vector<OutdoorObstacle> obstacles;  ///< placed in addition (heights above local ground)
  bool ball = true;                        ///< red ball of radius 0.25 m at ball_xy
  Eigen::Vector2d ball_xy{6.0, 1.0};
  Sun sun{};  ///< the renderer's lighting of this scene (off by default: no shadows)
};

struct OutdoorScene {
  World world;
  OutdoorSceneOptions options;
  std::vector<OutdoorObstacle> obstacles;  ///< all of them, including the ball

  /// Ground height z at (x, y) (the mesh is piecewise linear; this is the smooth function it
  /// samples, exact at mesh vertices, within roughness * (cell / wavelength)^2 elsewhere).
  double ground_height(double x, double y) const;
  /// Ground-truth occupancy: inside an obstacle footprint (grown by margin).
  bool occupied(double x, double y, double margin = 0.0) const;
  /// The corridor centre line y(x) kept free of random obstacles.
  double corridor_y(double x) const;
};

OutdoorScene make_outdoor_scene(const OutdoorSceneOptions& options = {});

/// Renders a rectified pair: the right camera sits baseline_m along the left optical x axis.
/// depth (optional) receives the left optical depth (+inf where nothing is hit).
void render_stereo_pair(Renderer& renderer, const World& world,
                        const Eigen::Isometry3d& world_T_left, double baseline_m, cv::Mat& left,
                        cv::Mat& right, cv::Mat* depth = nullptr, Rng* noise = nullptr);

/// World pose of the left optical frame for a robot at (x, y, yaw) standing on the scene's
/// ground: base on the ground surface (pitched/rolled with the local slope), camera height_m
/// above it, pitched down by pitch_rad.
Eigen::Isometry3d camera_pose_on_ground(const OutdoorScene& scene, double x, double y, double yaw,
                                        double height_m, double pitch_rad);

struct StereoSequenceOptions {
  int width = 320;
  int height = 240;
  double focal_px = 200.0;
  double baseline_m = 0.12;
  double camera_height_m = 0.6;
  double pitch_rad = 0.12;
  int frames = 200;
  double step_m = 0.25;  ///< distance between frames along the corridor
  double noise_sigma = 1.0;
  std::uint64_t seed = 3;
};

struct StereoSequence {
  std::vector<Eigen::Isometry3d> world_T_left;  ///< ground truth per frame
  camera::Intrinsics intrinsics;
  double baseline_m = 0.0;
  double length_m = 0.0;  ///< distance travelled by the camera
};

/// The camera poses of a drive along the scene's corridor (without rendering).
StereoSequence plan_stereo_sequence(const OutdoorScene& scene,
                                    const StereoSequenceOptions& options);

/// A rendered stereo sequence with its plan.
struct RenderedStereoSequence {
  StereoSequence sequence;
  std::vector<cv::Mat> left, right;
};

/// The scene of the reference sequence (and of `visnav stereo --render-sequence`): 60 obstacles
/// along a winding corridor (amplitude 2 m).
OutdoorSceneOptions reference_outdoor_scene_options();

/// The benchmarks' reference sequence: 60 obstacles along a winding corridor, 640x480,
/// f = 400 px, pixel noise 1 grey level, fixed seeds (the same images in every benchmark).
RenderedStereoSequence render_reference_stereo_sequence(int frames);

/// Renders the sequence into dir: left_0000.png, right_0000.png, ..., calib.yml (a stereo
/// calibration readable by camera::read_stereo_calibration), poses.csv (frame, x, y, z, qw, qx,
/// qy, qz of world_T_left). Creates dir.
StereoSequence write_stereo_sequence(const std::string& dir, const OutdoorScene& scene,
                                     const StereoSequenceOptions& options);

}  // namespace visnav::sim
