#pragma once
// The navigation loop of "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (sections 4-5): on the global map that stereo builds, choose the next frontier
// (planning/frontiers), plan a safe path to it (A* with clearance), smooth it (B-spline), time it,
// and track it by backstepping (eq. (8)); stop when the searched object is seen in both images.
// The robot's pose is the stereo visual odometry's (the map's own frame), never the truth.
//
// Observations carry an ExplorationStep payload (the mapping step and the object detection);
// the controller reads the global map (classified, in the mapping step's world frame) from the
// function it was built with (the stereo mapper's in the system; a synthetic one in tests).
#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "visnav/control/backstepping.hpp"
#include "visnav/control/controller.hpp"
#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/mapping/stereo_perception.hpp"
#include "visnav/planning/frontiers.hpp"
#include "visnav/planning/path_smoothing.hpp"
#include "visnav/vision/object_search.hpp"

namespace visnav::control {

/// What perception gives the exploration controller per frame.
using mapping::ExplorationStep;  // (mapping/stereo_perception.hpp)

enum class ExplorationPhase {
  kStarting,
  kPlanning,
  kTracking,
  kLookingAround,  ///< no frontier to go to: turn a full circle, replanning, before giving up
  kApproaching,    ///< the object was seen far away: drive nearer to locate it well
  kViewpoint,      ///< seen by one camera only: drive off the line of sight, then face it
  kFound,
  kExplored,
  kStuck
};
std::string_view to_string(ExplorationPhase p);

struct ExplorationOptions {
  planning::CostmapOptions costmap{0.45, 3.0, true};
  planning::AStarOptions planner{1.0, 0.0};
  planning::FrontierOptions frontiers;
  planning::SmoothingOptions smoothing;
  planning::SpeedProfileOptions speed{0.3, 0.3, 0.15};
  BacksteppingGains gains;
  /// The search area in the map frame (the ground under the camera at the start: x forward,
  /// y left): cells outside are treated as walls, so exploration ends when it is covered.
  Eigen::Vector2d area_min{-2.0, -8.0}, area_max{14.0, 8.0};
  double replan_period_s = 3.0;  ///< the map grows: replan this often along a path
  double start_turn_s = 0.0;     ///< turn on the spot this long first (look around); 0: no
  double start_turn_omega = 0.4;
  int found_frames = 2;  ///< consecutive stereo detections that end the search
  /// A detection farther than this is not trusted for the position (the disparity of a far ball
  /// is a few pixels): the robot first drives to approach_standoff_m before the object.
  double max_found_range_m = 5.0;
  double approach_standoff_m = 3.0;
  /// The standoff point unreachable: drive to the reachable point of the line of sight nearest
  /// to it, if that is at least this far (else explore on). The standoff point itself is driven
  /// to at any distance.
  double min_approach_m = 1.0;
  /// The object seen in the left image on this many frames in a row without the pair's
  /// confirmation (none in the right image, or a pair partly hidden in one view): an obstacle's
  /// edge beside the line of sight hides it from one camera, and driving along that line keeps
  /// the view. So the robot drives to a viewpoint off the line and faces it (0: never).
  int viewpoint_frames = 3;
  /// The viewpoint: the robot's bearing from the rough estimate (StereoObject's
  /// left_position_camera) turned by this, first towards the side that clears the occluder (the
  /// robot's left when the right view lost more; the other side next), viewpoint_range_m from it.
  double viewpoint_angle_deg = 35.0;
  double viewpoint_range_m = 3.0;
  double viewpoint_max_range_m = 9.0;  ///< one-camera sightings farther than this are ignored
  double viewpoint_wait_s = 2.0;       ///< facing it at the viewpoint: wait this long for stereo
  int viewpoint_tries = 4;             ///< viewpoint goals at most, all sightings together
  /// A viewpoint whose path is longer than this times the straight distance (+1 m) is a detour
  /// (round the object or an obstacle, facing away from it): another is preferred.
  double viewpoint_max_detour = 2.0;
  double max_tracking_error_m = 0.6;  ///< further off the reference: replan from here
  /// Unknown cells this near an occupied cell are planned as occupied: the unseen flanks and
  /// back of an obstacle seen from one side (0: unknown cells are planned as free).
  double unseen_obstacle_depth_m = 0.5;
  /// The robot's footprint: set free on the map where it stands (it is there, whatever the
  /// noise says), and the collision radius of the system's metrics.
  double robot_radius_m = 0.25;
  void validate() const;
};

class ExplorationController : public Controller {
 public:
  using MapSource = std::function<mapping::Grid()>;
  /// robot_T_camera: the camera mount (base to left optical frame).
  ExplorationController(MapSource map, const Eigen::Isometry3d& robot_T_camera,
                        ExplorationOptions options = {});
  ControlOutput step(const vision::Observation& observation, const estimation::Estimate& estimate,
                     double t) override;

  /// The object's centre in the map frame once found.
  const std::optional<Eigen::Vector3d>& object_in_map() const { return object_; }
  /// The robot's base poses in the map frame (from the visual odometry), one per valid frame.
  const std::vector<geometry::Pose2>& poses() const { return poses_; }
  /// Every planned (smoothed) path, with the time it was planned.
  const std::vector<std::pair<double, std::vector<geometry::Pose2>>>& plans() const {
    return plans_;
  }
  /// Frontier goals in the order chosen; blacklisted ones.
  const std::vector<Eigen::Vector2d>& goals() const { return goals_; }
  /// Viewpoint goals chosen for one-camera sightings, in order.
  const std::vector<Eigen::Vector2d>& viewpoint_goals() const { return viewpoint_goals_; }
  const std::vector<Eigen::Vector2d>& blacklist() const { return explorer_.blacklist(); }
  /// The map as last planned on (fenced by the area).
  const mapping::Grid& planning_map() const { return grid_; }
  ExplorationPhase phase() const { return phase_; }
  /// The last frontier choice (why the others were skipped).
  const planning::FrontierChoice& last_choice() const { return last_choice_; }

 private:
  bool replan(double t, const geometry::Pose2& pose);
  /// The unknown cells of `map` planned as occupied (CV_8U mask; unseen_obstacle_depth_m).
  cv::Mat unseen_obstacle_cells(const mapping::Grid& map) const;
  /// The cells within the clearance of the robot's path so far (CV_8U mask).
  cv::Mat driven_cells(const mapping::GridGeometry& geometry) const;
  /// A path to approach_goal_ (at any distance), or to the reachable point of the line to it
  /// nearest to it (approach_goal_ becomes that point); false: none min_approach_m or more away.
  bool plan_approach(double t, const geometry::Pose2& pose);
  ControlOutput look_around(double t, const geometry::Pose2& pose);
  /// Counts the frames the object is seen near enough (true: found), or sets the approach goal
  /// (approach_now) when it is seen too far, or a viewpoint (also approach_now) when it is seen
  /// by one camera only.
  bool sight_object(const ExplorationStep& step, const geometry::Pose2& pose, bool& approach_now);
  /// A left-only sighting's viewpoint request (viewpoint_frames of them in a row).
  bool sight_in_one_view(const ExplorationStep& step, const geometry::Pose2& pose);
  /// A path to a viewpoint of viewpoint_ (this side first, no long detour preferred); false: none
  /// reachable on either side.
  bool plan_viewpoint(double t, const geometry::Pose2& pose);
  /// At the viewpoint: turn to the estimate, wait for stereo, then the other side or explore on.
  ControlOutput face_object(double t, const geometry::Pose2& pose);
  /// Whether to replan: a new approach, no or an old path, or too far off its reference.
  bool needs_plan(double t, const geometry::Pose2& pose, bool approach_now);
  /// Tracks the path (or turns towards it first).
  ControlOutput follow_path(double t, const geometry::Pose2& pose);

  MapSource map_;
  Eigen::Isometry3d camera_T_robot_;
  ExplorationOptions options_;
  planning::FrontierExplorer explorer_;
  ExplorationPhase phase_ = ExplorationPhase::kStarting;
  mapping::Grid grid_;
  planning::Costmap costmap_;
  std::optional<planning::TimedPath> path_;
  double path_start_ = 0.0, last_plan_ = -1e9, start_time_ = -1.0;
  int detections_ = 0;
  double looked_rad_ = 0.0, look_theta_ = 0.0;           ///< turned so far while looking around
  ExplorationPhase give_up_ = ExplorationPhase::kStuck;  ///< the verdict if the turn finds nothing
  std::optional<Eigen::Vector3d> object_;
  std::optional<Eigen::Vector2d> approach_goal_;
  /// A one-camera sighting being viewed from off its line of sight.
  struct Viewpoint {
    Eigen::Vector2d object;        ///< the rough estimate (map frame)
    Eigen::Vector2d from;          ///< unit vector, object to the robot when it was seen
    int side = 1;                  ///< +1: the robot's left of that line, -1: its right
    int sides_left = 2;            ///< this side and the other
    std::optional<Eigen::Vector2d> goal;
    bool facing = false;           ///< arrived: turning to it, then waiting
    double aligned_at = -1.0;      ///< when it faced the estimate (-1: not yet)
  };
  std::optional<Viewpoint> viewpoint_;
  int left_only_ = 0;  ///< frames in a row seen by one camera only
  std::vector<Eigen::Vector2d> viewpoint_goals_;
  planning::GridPlanner approach_planner_;
  std::vector<geometry::Pose2> poses_;
  std::vector<std::pair<double, std::vector<geometry::Pose2>>> plans_;
  std::vector<Eigen::Vector2d> goals_;
  planning::FrontierChoice last_choice_;
};

}  // namespace visnav::control
