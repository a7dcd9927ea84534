#include "visnav/control/exploration.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::control {

using geometry::Pose2;

std::string_view to_string(ExplorationPhase p) {
  switch (p) {
    case ExplorationPhase::kStarting:
      return "starting";
    case ExplorationPhase::kPlanning:
      return "planning";
    case ExplorationPhase::kTracking:
      return "tracking";
    case ExplorationPhase::kLookingAround:
      return "looking around";
    case ExplorationPhase::kApproaching:
      return "approaching";
    case ExplorationPhase::kViewpoint:
      return "viewpoint";
    case ExplorationPhase::kFound:
      return "found";
    case ExplorationPhase::kExplored:
      return "explored";
    case ExplorationPhase::kStuck:
      return "stuck";
  }
  return "?";
}

void ExplorationOptions::validate() const {
  costmap.validate();
  planner.validate();
  frontiers.validate();
  smoothing.validate();
  speed.validate();
  gains.validate();
  require(area_min.allFinite() && area_max.allFinite() && (area_max - area_min).minCoeff() > 1.0,
          "exploration: the search area must be at least 1 m each way");
  require(std::isfinite(replan_period_s) && replan_period_s > 0,
          "exploration: replan period must be > 0");
  require(std::isfinite(start_turn_s) && start_turn_s >= 0, "exploration: start turn must be >= 0");
  require(std::isfinite(start_turn_omega), "exploration: start turn rate must be finite");
  require(found_frames >= 1, "exploration: found_frames must be >= 1");
  require(std::isfinite(max_found_range_m) && max_found_range_m > 0 &&
              std::isfinite(approach_standoff_m) && approach_standoff_m >= 0 &&
              approach_standoff_m < max_found_range_m,
          "exploration: need 0 <= approach standoff < max found range");
  require(std::isfinite(min_approach_m) && min_approach_m > 0,
          "exploration: min approach must be > 0");
  require(viewpoint_frames >= 0 && viewpoint_tries >= 0,
          "exploration: viewpoint frames and tries must be >= 0");
  require(std::isfinite(viewpoint_angle_deg) && viewpoint_angle_deg > 0 &&
              viewpoint_angle_deg < 180,
          "exploration: viewpoint angle must be in (0, 180) deg");
  require(std::isfinite(viewpoint_range_m) && viewpoint_range_m > 0.5 &&
              std::isfinite(viewpoint_max_range_m) && viewpoint_max_range_m > 0 &&
              std::isfinite(viewpoint_wait_s) && viewpoint_wait_s >= 0 &&
              std::isfinite(viewpoint_max_detour) && viewpoint_max_detour >= 1,
          "exploration: need viewpoint range > 0.5 m, max range > 0, wait >= 0, detour >= 1");
  require(std::isfinite(robot_radius_m) && robot_radius_m > 0,
          "exploration: robot radius must be > 0");
  require(std::isfinite(max_tracking_error_m) && max_tracking_error_m > 0,
          "exploration: max tracking error must be > 0");
  require(std::isfinite(unseen_obstacle_depth_m) && unseen_obstacle_depth_m >= 0,
          "exploration: unseen obstacle depth must be >= 0");
}

ExplorationController::ExplorationController(MapSource map, const Eigen::Isometry3d& robot_T_camera,
                                             ExplorationOptions options)
    : map_(std::move(map)),
      camera_T_robot_(robot_T_camera.inverse()),
      options_(options),
      explorer_(options.frontiers, options.planner),
      approach_planner_(options.planner) {
  options_.validate();
}

cv::Mat ExplorationController::unseen_obstacle_cells(const mapping::Grid& map) const {
  // An obstacle seen from one side leaves its flanks and back unknown, and unknown cells are
  // traversable (frontier goals lie next to them): a path can run along that unseen side while
  // the camera looks ahead, and the robot's body sweeps into the obstacle. So unknown cells
  // within unseen_obstacle_depth_m of an occupied one are planned as occupied.
  const int k = static_cast<int>(
      std::ceil(options_.unseen_obstacle_depth_m / map.geometry.resolution_m));
  cv::Mat grown;
  if (k <= 0) return cv::Mat::zeros(map.cells.size(), CV_8U);
  cv::dilate(map.cells == mapping::kOccupied, grown,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * k + 1, 2 * k + 1}));
  return grown & (map.cells == mapping::kUnknown);
}

cv::Mat ExplorationController::driven_cells(const mapping::GridGeometry& g) const {
  // The robot has driven there, so the unknown cells within the clearance of its trail hide no
  // unseen obstacle side: planned as occupied, they would close the way it came by (a path
  // through the unknown beside an obstacle whose unseen band, once it is seen, spans that way)
  // and leave it stuck.
  cv::Mat trail(g.rows, g.cols, CV_8U, cv::Scalar(0));
  const int radius = static_cast<int>(std::ceil(options_.costmap.clearance_m / g.resolution_m));
  Eigen::Vector2d last(1e18, 1e18);
  for (const Pose2& p : poses_) {
    if ((Eigen::Vector2d(p.x, p.y) - last).norm() < g.resolution_m) continue;
    last = {p.x, p.y};
    int r = 0, c = 0;
    if (g.cell_of(last, r, c)) cv::circle(trail, {c, r}, radius, cv::Scalar(1), cv::FILLED);
  }
  return trail;
}

bool ExplorationController::replan(double t, const Pose2& pose) {
  grid_ = map_();
  const mapping::GridGeometry& g = grid_.geometry;
  cv::Mat unseen = unseen_obstacle_cells(grid_);  // before the fence: walls do not grow
  unseen.setTo(0, driven_cells(g));
  // The fence: outside the search area is a wall.
  cv::Mat inside(grid_.cells.size(), CV_8U, cv::Scalar(0));
  const int c0 = std::clamp(
      static_cast<int>(std::floor((options_.area_min.x() - g.origin.x()) / g.resolution_m)), 0,
      g.cols);
  const int c1 = std::clamp(
      static_cast<int>(std::ceil((options_.area_max.x() - g.origin.x()) / g.resolution_m)), 0,
      g.cols);
  const int r0 = std::clamp(
      static_cast<int>(std::floor((options_.area_min.y() - g.origin.y()) / g.resolution_m)), 0,
      g.rows);
  const int r1 = std::clamp(
      static_cast<int>(std::ceil((options_.area_max.y() - g.origin.y()) / g.resolution_m)), 0,
      g.rows);
  inside(cv::Rect(c0, r0, c1 - c0, r1 - r0)).setTo(1);
  grid_.cells.setTo(mapping::kOccupied, inside == 0);
  // The robot stands where it is: its footprint is free whatever the noise says.
  int rr = 0, rc = 0;
  const bool on_map = g.cell_of({pose.x, pose.y}, rr, rc);
  const int radius = static_cast<int>(std::ceil(options_.robot_radius_m / g.resolution_m));
  if (on_map) cv::circle(grid_.cells, {rc, rr}, radius, cv::Scalar(mapping::kFree), cv::FILLED);
  // Planned on, not mapped: the frontiers and the explored area stay as seen.
  mapping::Grid planned;
  planned.geometry = g;
  planned.cells = grid_.cells.clone();
  planned.cells.setTo(mapping::kOccupied, unseen & (grid_.cells == mapping::kUnknown));
  costmap_ = planning::build_costmap(planned, options_.costmap);
  // Inside the clearance band (it was pushed there, or the map moved an obstacle nearer): let it
  // drive out rather than declare the start blocked.
  if (on_map && !costmap_.allowed(rr, rc)) {
    const int band = static_cast<int>(std::ceil(options_.costmap.clearance_m / g.resolution_m));
    cv::Mat disc(costmap_.cost.size(), CV_8U, cv::Scalar(0));
    cv::circle(disc, {rc, rr}, band, cv::Scalar(1), cv::FILLED);
    costmap_.cost.setTo(252, (disc != 0) & (planned.cells != mapping::kOccupied));
  }
  if (viewpoint_ && !viewpoint_->facing) {
    last_plan_ = t;
    if (plan_viewpoint(t, pose)) return true;
    viewpoint_.reset();  // no viewpoint reachable on either side: back to the frontiers
  }
  if (approach_goal_) {
    last_plan_ = t;
    if (plan_approach(t, pose)) return true;
    approach_goal_.reset();  // cannot get nearer: back to the frontiers
  }
  last_choice_ = explorer_.update(t, grid_, costmap_, {pose.x, pose.y});
  const planning::FrontierChoice& choice = last_choice_;
  last_plan_ = t;
  if (choice.status != planning::FrontierStatus::kChosen) {
    // Frontiers left only where no cell may be driven to (beside the unseen side of obstacles,
    // within the clearance): explored. Stuck: there are goals, but A* reaches none of them.
    const std::vector<planning::Frontier> left =
        planning::find_frontiers(grid_, costmap_, options_.frontiers);
    const bool explored =
        std::none_of(left.begin(), left.end(), [](const planning::Frontier& f) { return f.has_goal; });
    give_up_ = explored ? ExplorationPhase::kExplored : ExplorationPhase::kStuck;
    path_.reset();
    return false;
  }
  if (goals_.empty() || (goals_.back() - choice.frontier.goal).norm() > 1e-9) {
    goals_.push_back(choice.frontier.goal);
  }
  const planning::SmoothPath smooth =
      planning::smooth_path(costmap_, choice.path, options_.smoothing);
  if (smooth.samples.size() < 2) {
    path_.reset();
    return true;  // the goal is under the robot: the explorer drops it next time
  }
  path_.emplace(smooth, options_.speed);
  path_start_ = t;
  plans_.emplace_back(t, smooth.samples);
  return true;
}

bool ExplorationController::plan_approach(double t, const Pose2& pose) {
  // The standoff point of a far sighting is often not a cell A* may end on: its depth is metres
  // off (a few pixels of disparity), so it falls inside an obstacle's clearance, on its unseen
  // side or outside the search area. Then the nearest reachable point of the line of sight to it
  // is driven to instead, if it brings the robot at least min_approach_m nearer; the object,
  // seen again from there, gives a better estimate and the next approach.
  const Eigen::Vector2d robot(pose.x, pose.y);
  const Eigen::Vector2d line = *approach_goal_ - robot;
  const double length = line.norm();
  const double step = costmap_.geometry.resolution_m;
  // The standoff point itself at any distance (an approach nearly there goes on); the points
  // before it only if they bring the robot min_approach_m nearer.
  for (double along = length; along > 1e-6 && (along == length || along >= options_.min_approach_m);
       along -= step) {
    const Eigen::Vector2d goal = robot + (along / length) * line;
    const planning::GridPath path = approach_planner_.plan(costmap_, robot, goal);
    if (path.status == planning::PlanStatus::kGoalBlocked) continue;
    // Not connected (a full search): give up rather than search again from every cell.
    if (path.status != planning::PlanStatus::kFound || path.points.size() < 2) return false;
    approach_goal_ = goal;
    const planning::SmoothPath smooth = planning::smooth_path(costmap_, path, options_.smoothing);
    path_.emplace(smooth, options_.speed);
    path_start_ = t;
    plans_.emplace_back(t, smooth.samples);
    return true;
  }
  return false;
}

bool ExplorationController::plan_viewpoint(double t, const Pose2& pose) {
  Viewpoint& v = *viewpoint_;
  const Eigen::Vector2d robot(pose.x, pose.y);
  auto drive = [&](const Eigen::Vector2d& goal, const planning::GridPath& path) {
    v.goal = goal;
    const planning::SmoothPath smooth = planning::smooth_path(costmap_, path, options_.smoothing);
    if (path.points.size() < 2 || smooth.samples.size() < 2) {
      path_.reset();
      v.facing = true;  // already there
      return;
    }
    path_.emplace(smooth, options_.speed);
    path_start_ = t;
    plans_.emplace_back(t, smooth.samples);
  };
  if (v.goal) {  // a replan on the way
    const planning::GridPath path = approach_planner_.plan(costmap_, robot, *v.goal);
    if (path.status == planning::PlanStatus::kFound) {
      drive(*v.goal, path);
      return true;
    }
    v.goal.reset();
  }
  // The nominal point may be an obstacle's or out of reach: turned further, then less, nearer or
  // farther, on this side, then on the other. The first that A* reaches without a long detour
  // (round the object or an obstacle, facing away from it all the way) is taken; else the one
  // with the shortest path.
  const double base = geometry::deg2rad(options_.viewpoint_angle_deg);
  const double r = options_.viewpoint_range_m;
  struct Candidate {
    Eigen::Vector2d goal;
    planning::GridPath path;
    int side, sides_left;
  };
  std::optional<Candidate> best;
  bool direct = false;
  for (int sides = v.sides_left, side = v.side; sides > 0 && !direct; --sides, side = -side)
    for (const double scale : {1.0, 1.4, 0.7, 1.8})
      for (const double range : {r, r + 0.5, r - 0.5}) {
        if (direct) break;
        // Counter-clockwise about the object moves the robot to its right: side +1 is -angle.
        const Eigen::Vector2d goal =
            v.object + range * (Eigen::Rotation2Dd(-side * scale * base) * v.from);
        planning::GridPath path = approach_planner_.plan(costmap_, robot, goal);
        if (path.status != planning::PlanStatus::kFound) continue;
        direct = path.length_m <= options_.viewpoint_max_detour * (goal - robot).norm() + 1.0;
        if (direct || !best || path.length_m < best->path.length_m)
          best = Candidate{goal, std::move(path), side, sides};
      }
  if (!best) return false;
  v.side = best->side;
  v.sides_left = best->sides_left;
  viewpoint_goals_.push_back(best->goal);
  drive(best->goal, best->path);
  return true;
}

ControlOutput ExplorationController::face_object(double t, const Pose2& pose) {
  Viewpoint& v = *viewpoint_;
  phase_ = ExplorationPhase::kViewpoint;
  ControlOutput out;
  out.phase = to_string(phase_);
  // Both cameras towards the estimate: from off the old line of sight the occluder's edge no
  // longer lies between the right camera and the ball.
  const Eigen::Vector2d d = v.object - Eigen::Vector2d(pose.x, pose.y);
  const double error = geometry::wrap_angle(std::atan2(d.y(), d.x()) - pose.theta);
  if (v.aligned_at < 0) {
    if (std::abs(error) > 0.08) {
      const double w = std::abs(options_.start_turn_omega);
      out.twist = {0.0, std::clamp(2.0 * error, -w, w)};
      return out;
    }
    v.aligned_at = t;
  }
  if (t - v.aligned_at < options_.viewpoint_wait_s) return out;  // still, looking at it
  // Not confirmed from here: the other side, or explore on (the next step plans).
  path_.reset();
  if (--v.sides_left > 0 &&
      viewpoint_goals_.size() < static_cast<std::size_t>(options_.viewpoint_tries)) {
    v.side = -v.side;
    v.goal.reset();
    v.facing = false;
    v.aligned_at = -1.0;
  } else {
    viewpoint_.reset();
  }
  return out;
}

namespace {

ControlOutput phase_output(ExplorationPhase phase, Status status) {
  ControlOutput out;
  out.phase = to_string(phase);
  out.status = status;
  return out;
}

}  // namespace

ControlOutput ExplorationController::step(const vision::Observation& observation,
                                          const estimation::Estimate& /*estimate*/, double t) {
  switch (phase_) {
    case ExplorationPhase::kFound:
      return phase_output(phase_, Status::kConverged);
    case ExplorationPhase::kExplored:
    case ExplorationPhase::kStuck:
      return phase_output(phase_, Status::kFailed);
    default:
      break;
  }
  const ExplorationStep* step = observation.payload_as<ExplorationStep>();
  if (!observation.valid || step == nullptr || !step->mapping.ok) {
    // No map frame yet, or a frame without the pair: wait.
    return phase_output(phase_, Status::kRunning);
  }
  const Pose2 pose = mapping::planar_pose(step->mapping.world_T_camera * camera_T_robot_);
  poses_.push_back(pose);
  bool approach_now = false;
  if (sight_object(*step, pose, approach_now)) return phase_output(phase_, Status::kConverged);
  if (start_time_ < 0) start_time_ = t;
  if (t - start_time_ < options_.start_turn_s) {
    ControlOutput out = phase_output(phase_, Status::kRunning);
    out.twist = {0.0, options_.start_turn_omega};
    return out;
  }
  const bool need = needs_plan(t, pose, approach_now);
  if (viewpoint_ && viewpoint_->facing) return face_object(t, pose);
  if (phase_ == ExplorationPhase::kLookingAround) return look_around(t, pose);
  if (need) {
    phase_ = ExplorationPhase::kPlanning;
    if (!replan(t, pose)) {
      // Nothing to go to from here (the map is young, or what is left is out of sight): look
      // around first; exploration ends only when a full turn shows nothing new.
      phase_ = ExplorationPhase::kLookingAround;
      looked_rad_ = 0.0;
      look_theta_ = pose.theta;
      return look_around(t, pose);
    }
    if (!path_) return phase_output(phase_, Status::kRunning);
  }
  return follow_path(t, pose);
}

bool ExplorationController::sight_object(const ExplorationStep& step, const Pose2& pose,
                                         bool& approach_now) {
  if (!step.object.found) {
    detections_ = 0;
    approach_now = sight_in_one_view(step, pose);
    return false;
  }
  left_only_ = 0;
  const Eigen::Vector3d in_map = step.mapping.world_T_camera * step.object.position_camera;
  const Eigen::Vector2d to_object = in_map.head<2>() - Eigen::Vector2d(pose.x, pose.y);
  if (to_object.norm() > options_.max_found_range_m) {
    // Too far to trust the disparity: go nearer (once per sighting), keep exploring otherwise.
    detections_ = 0;
    if (!approach_goal_ && !viewpoint_) {  // a viewpoint under way sees it nearer
      approach_goal_ = in_map.head<2>() - options_.approach_standoff_m * to_object.normalized();
      approach_now = true;
    }
  } else if (++detections_ >= options_.found_frames) {
    object_ = step.mapping.world_T_camera * step.object.position_camera;
    phase_ = ExplorationPhase::kFound;
    return true;
  }
  return false;
}

bool ExplorationController::sight_in_one_view(const ExplorationStep& step, const Pose2& pose) {
  const vision::StereoObject& o = step.object;
  const std::string_view why = o.reason;
  const bool one_view = o.left.found && o.left_position_camera.z() > 0 &&
                        (why == "not in right" || why == "partly hidden in one view");
  const Eigen::Vector3d in_map = step.mapping.world_T_camera * o.left_position_camera;
  const Eigen::Vector2d from = Eigen::Vector2d(pose.x, pose.y) - in_map.head<2>();
  if (!one_view || from.norm() > options_.viewpoint_max_range_m || from.norm() < 1e-6) {
    left_only_ = 0;
    return false;
  }
  if (++left_only_ < options_.viewpoint_frames || options_.viewpoint_frames == 0 || viewpoint_ ||
      viewpoint_goals_.size() >= static_cast<std::size_t>(options_.viewpoint_tries)) {
    return false;
  }
  Viewpoint v;
  v.object = in_map.head<2>();
  v.from = from.normalized();
  // An occluder that hides the ball from the right camera (0.12 m to the right) but not from the
  // left one lies right of the left camera's line of sight: the robot's left clears it. The left
  // view smaller (it lost more): the reverse.
  v.side = (!o.right.found || o.left.area_px >= o.right.area_px) ? 1 : -1;
  viewpoint_ = v;
  approach_goal_.reset();  // an approach along the same line keeps the same view
  return true;
}

bool ExplorationController::needs_plan(double t, const Pose2& pose, bool approach_now) {
  if (viewpoint_ && !viewpoint_->facing && path_ && !approach_now &&
      t - path_start_ > path_->duration()) {
    viewpoint_->facing = true;  // arrived: face it (step)
  }
  if (approach_goal_ && path_ && !approach_now && t - path_start_ > path_->duration()) {
    approach_goal_.reset();  // arrived (and still not near enough to see it): explore on
  }
  bool need = approach_now || !path_ || t - last_plan_ >= options_.replan_period_s ||
              t - path_start_ > path_->duration();
  if (!need) {
    const planning::ReferenceState ref = path_->at(t - path_start_);
    need = geometry::position_distance(ref.pose, pose) > options_.max_tracking_error_m;
  }
  return need;
}

ControlOutput ExplorationController::follow_path(double t, const Pose2& pose) {
  ControlOutput out;
  phase_ = viewpoint_        ? ExplorationPhase::kViewpoint
           : approach_goal_ ? ExplorationPhase::kApproaching
                            : ExplorationPhase::kTracking;
  planning::ReferenceState ref = path_->at(t - path_start_);
  // Facing away from the path (a goal behind): turn on the spot first, holding the reference.
  const double heading_error = geometry::wrap_angle(ref.pose.theta - pose.theta);
  if (ref.s < 0.05 && std::abs(heading_error) > 0.8) {
    path_start_ = t;
    out.twist = {0.0, std::copysign(options_.start_turn_omega, heading_error)};
  } else {
    const BacksteppingCommand cmd = backstepping_command(pose, ref, options_.gains);
    out.twist = cmd.twist;
    out.diagnostics = {{"e_x", cmd.error.x()},
                       {"e_y", cmd.error.y()},
                       {"e_theta", cmd.error.z()},
                       {"v_ref", ref.v}};
  }
  out.phase = to_string(phase_);
  return out;
}

ControlOutput ExplorationController::look_around(double t, const Pose2& pose) {
  ControlOutput out;
  looked_rad_ += std::abs(geometry::wrap_angle(pose.theta - look_theta_));
  look_theta_ = pose.theta;
  if (t - last_plan_ >= 1.0 && replan(t, pose) && path_) {
    phase_ = ExplorationPhase::kTracking;
    out.phase = to_string(phase_);
    return out;  // the next step tracks the new path
  }
  if (looked_rad_ >= 2.0 * M_PI) {
    phase_ = give_up_;
    out.phase = to_string(phase_);
    out.status = Status::kFailed;
    return out;
  }
  out.twist = {0.0, options_.start_turn_omega};
  out.phase = to_string(phase_);
  return out;
}

}  // namespace visnav::control
