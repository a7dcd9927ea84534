#pragma once
// A scenario file picks every part of a run: world, robot, camera, perception, controller and run
// settings. Parsing is strict (unknown keys are errors with file, line and nearest valid key).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/core/config.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/camera_mount.hpp"
#include "visnav/robot/diff_drive.hpp"
#include "visnav/robot/odometry.hpp"
#include "visnav/robot/safety_filter.hpp"
#include "visnav/sim/outdoor_scene.hpp"

namespace visnav::app {

struct PosterConfig {
  Eigen::Vector3d centre{3.0, 0.0, 0.3};  ///< centre of the coloured square, world frame
  double yaw = M_PI;                      ///< direction the poster faces (its normal), radians
  double side_m = 0.2;                    ///< side of the coloured square
  double border_m = 0.05;                 ///< white border around it
  std::array<int, 3> colour_bgr{0, 0, 220};
};

struct BoxConfig {
  Eigen::Vector3d centre{0, 0, 0.25};
  Eigen::Vector3d size{0.5, 0.5, 0.5};
  double yaw = 0.0;
  std::string texture = "random";
};

/// A vertical textured plane (a wall or a panel) facing `yaw`.
struct PlaneConfig {
  Eigen::Vector3d centre{3.0, 0.0, 1.0};
  double yaw = M_PI;  ///< direction the textured side faces
  double width_m = 2.0;
  double height_m = 2.0;
  std::string texture = "random";
  double tile_m = 2.0;  ///< one texture repetition per this many metres
};

struct WorldConfig {
  /// room: floor, walls, posters, boxes, planes (the indoor systems); outdoor: the uneven,
  /// obstacle-strewn terrain of the stereo systems (sim::OutdoorScene, options in `outdoor`).
  std::string type = "room";
  sim::OutdoorSceneOptions outdoor;
  double floor_size_m = 20.0;
  std::string floor_texture = "grass";  ///< grass | checker | random | solid
  double floor_tile_m = 1.0;
  bool walls = true;
  double room_size_m = 8.0;
  double wall_height_m = 2.5;
  std::string wall_texture = "brick";
  std::vector<PosterConfig> posters;
  std::vector<BoxConfig> boxes;
  std::vector<PlaneConfig> planes;
  int texture_seed = 7;
};

struct CameraConfig {
  camera::Intrinsics intrinsics{300.0, 300.0, 159.5, 119.5, 320, 240};
  camera::Distortion distortion;
  robot::CameraMount mount;
  double noise_sigma = 1.0;  ///< Gaussian pixel noise, grey levels
  int supersample = 2;
  int latency_frames = 0;
  bool mipmaps = true;
};

struct PerceptionConfig {
  /// HSV ranges (OpenCV scale: H 0..180), each [h_lo, s_lo, v_lo, h_hi, s_hi, v_hi].
  std::vector<std::array<double, 6>> hsv_ranges{{0, 120, 70, 10, 255, 255},
                                                {170, 120, 70, 180, 255, 255}};
  int min_area_px = 30;
  bool subpixel = true;
};

struct IbvsConfig {
  geometry::Pose2 goal{2.2, 0.0, 0.0};  ///< pose at which the desired image is taken
  double gain_at_zero = 1.2;
  double gain_at_infinity = 0.4;
  double slope_at_zero = 30.0;
  std::string depth = "measured";  ///< measured | apparent_size | desired
  double range_noise_m = 0.005;    ///< range finder noise (measured depth)
  std::string interaction = "current";  ///< current | desired | mean
  double convergence_px = 0.5;
  int convergence_frames = 5;
  /// > 0: turn on the spot until the target's RMS error in u is below this, then servo (not in
  /// the paper; removes the sideways drift of the plain law from large heading offsets).
  double align_first_px = 0.0;
  double stall_time_s = 3.0;  ///< give up when the error stops improving this long (0: never)
};

struct RunConfig {
  double dt = 0.05;
  double max_time = 60.0;
  int seed = 1;
  bool video = true;
  int settle_steps = 10;
  double lost_timeout_s = 1.0;  ///< a run ends as lost after this long without the target
  /// Success also requires the final RMS feature error below this (pixels).
  double success_feature_px = 1.0;
};

struct Scenario {
  std::string name = "default";
  std::string description;
  std::string source;  ///< file it came from, or "<built-in>"
  std::string system = "ibvs-colour";
  RunConfig run;
  WorldConfig world;
  CameraConfig camera;
  robot::DiffDriveParams drive;
  geometry::Pose2 start{0.0, 0.0, 0.0};
  robot::OdometryNoise odometry;
  robot::SafetyFilter::Options safety;
  PerceptionConfig perception;  ///< system ibvs-colour
  IbvsConfig ibvs;              ///< system ibvs-colour
  /// The raw `perception` and `controller` sections, for systems that parse their own
  /// (strictly, in their pipeline's constructor, before anything is written).
  ConfigNode perception_node;
  ConfigNode controller_node;
};

/// The systems `visnav run` knows.
const std::vector<std::string>& known_systems();

/// Parses a scenario (a loaded root node, after --set overrides were applied).
Scenario parse_scenario(const ConfigNode& root);
/// Loads a scenario file (or the built-in default for an empty path) and applies overrides.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);
/// Names and YAML text of the built-in scenarios (embedded copies of scenarios/*.yaml).
const std::vector<std::pair<std::string, std::string>>& builtin_scenarios();

}  // namespace visnav::app
