#pragma once
// A scenario file picks every part of a run: world, robot, camera, perception, controller and run
// settings. Parsing is strict (unknown keys are errors with file, line and nearest valid key).
#include <Eigen/Core>
#include <any>
#include <array>
#include <string>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/control/backstepping.hpp"
#include "visnav/core/config.hpp"
#include "visnav/core/config_table.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/planning/path_smoothing.hpp"
#include "visnav/robot/camera_mount.hpp"
#include "visnav/robot/diff_drive.hpp"
#include "visnav/robot/odometry.hpp"
#include "visnav/robot/safety_filter.hpp"
#include "visnav/sim/faults.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::runtime {

struct PosterConfig {
  Eigen::Vector3d centre{3.0, 0.0, 0.3};  ///< centre of the coloured square, world frame
  double yaw = M_PI;                      ///< direction the poster faces (its normal), radians
  double side_m = 0.2;                    ///< side of the coloured square
  double border_m = 0.05;                 ///< white border around it
  std::array<int, 3> colour_bgr{0, 0, 220};
  /// `motion: {velocity: [vx, vy], amplitude: [ax, ay], period_s, start_s, stop_s}` (a moving
  /// target; default static). `centre` is its pose at t = 0.
  sim::Motion motion;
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

struct RunConfig {
  double dt = 0.05;
  double max_time = 60.0;
  int seed = 1;
  bool video = true;
  int settle_steps = 10;
  double lost_timeout_s = 1.0;  ///< a run ends as lost after this long without the target
  /// Save every camera frame losslessly into the run folder's frames/ (with the goal image),
  /// for `visnav drive` replays.
  bool save_frames = false;
};

/// What a run must reach to succeed, judged on the simulator's truth (section `success:`; each
/// system checks those that apply to it, and gives its own defaults in SystemInfo::success).
struct SuccessLimits {
  double position_m = 0.05;  ///< servoing: the true final position within this of the goal...
  double heading_deg = 2.0;  ///< ...and the true final heading within this
  double object_m = 0.5;     ///< exploration: the reported object within this of the true one
  double min_occupied_iou = 0.3;   ///< mapping: the map's occupied cells against the true map
  double max_drift_percent = 2.0;  ///< mapping: the visual odometry's final drift
};

/// The starts a user of the system would try (section `sweep:`): `visnav sweep` draws from this
/// domain when no --domain is given, and `starts` of them when no --starts is given.
struct SweepDefaults {
  std::array<double, 2> x{0, 0}, y{0, 0}, theta_deg{0, 0};  ///< world frame; m, m, deg
  bool has_domain = false;  ///< false: the scenario's start +-1 m, +-10 deg
  /// `face: [x, y]`: theta_deg is relative to the heading that faces this point (a user stands
  /// anywhere, looking at the target).
  std::array<double, 2> face{0, 0};
  bool facing = false;
  int starts = 100;
  std::string why;  ///< why these are the starts a user would try (shown in the sweep's summary)
};

struct Scenario {
  std::string name = "default";
  std::string description;
  std::string source;  ///< file it came from, or "<built-in>"
  std::string system = "ibvs-colour";
  RunConfig run;
  SuccessLimits success;
  SweepDefaults sweep;
  WorldConfig world;
  CameraConfig camera;
  robot::DiffDriveParams drive;
  geometry::Pose2 start{0.0, 0.0, 0.0};
  robot::OdometryNoise odometry;
  robot::SafetyFilter::Options safety;
  /// Injected faults (`faults:`): SimulatedPlatform applies the camera's and the robot's to
  /// every system, the matching stages the outlier matches (SimulatedPlatform::match_outliers).
  /// Wheel slip is `robot.odometry.slip_left/right`.
  sim::Faults faults;
  /// The raw `perception` and `controller` sections: each system parses its own, strictly
  /// (SystemInfo::parse, called by parse_scenario before anything is written).
  ConfigNode perception_node;
  ConfigNode controller_node;
  /// What the system's parser made of them (its own config type; see runtime::system_config<T>).
  std::any config;
};

// Keys every system may use in its own sections (ConfigTable::section, keys_of).
/// A pose {x, y, theta_deg}.
const ConfigTable<geometry::Pose2>& pose_keys();
/// A planned-path follower's speed profile: max_v, max_accel, max_lateral_accel.
const ConfigTable<planning::SpeedProfileOptions>& speed_profile_keys();
/// Its backstepping tracker: zeta, g.
const ConfigTable<control::BacksteppingGains>& backstepping_keys();
/// A camera mount {position, pitch_deg, yaw_deg}.
const ConfigTable<robot::CameraMount>& mount_keys();

/// A list of at least two [x, y] waypoints (finite). For systems' parsers.
std::vector<Eigen::Vector2d> parse_waypoints(const ConfigNode& list);
/// Its JSON Schema (for a ConfigTable::custom key read with parse_waypoints).
const nlohmann::ordered_json& waypoints_schema();

/// The JSON Schema (draft 2020-12) of a scenario file of `system`, or of any system when empty
/// (its perception and controller then chosen by the value of `system`). From the same tables as
/// the parser: each key with its type, range, unit, default and doc.
nlohmann::ordered_json scenario_schema(const std::string& system = "");
/// The key reference (docs/scenario-keys.md): a table per common section, then each system's
/// perception and controller, from the same schema.
std::string scenario_keys_markdown();

/// Parses a scenario (a loaded root node, after --set overrides were applied).
Scenario parse_scenario(const ConfigNode& root);
/// The YAML of a scenario file or built-in (the default for an empty path) with the overrides
/// applied, before parsing (e.g. to write out a scenario that reproduces a run).
ConfigNode load_scenario_node(const std::string& path, const std::vector<std::string>& overrides);
/// Loads a scenario file (or the built-in default for an empty path) and applies overrides.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);
/// Names and YAML text of the built-in scenarios (embedded copies of scenarios/*.yaml).
const std::vector<std::pair<std::string, std::string>>& builtin_scenarios();

}  // namespace visnav::runtime
