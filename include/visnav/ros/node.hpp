#pragma once
// The visnav_ros node: a drivable system (visnav systems: drive yes) on ROS 1 images, through
// runtime::drive, i.e. the same perception, controller, safety filter and watchdog as `visnav
// drive`. Topics (relative names, so they remap):
//   in:  image + camera_info (sensor_msgs), or left/image + right/image (stereo: true, paired by
//        message_filters on equal stamps); goal_image (the teach-by-showing goal, latched)
//   out: cmd_vel (geometry_msgs/Twist, after the safety filter), odom (nav_msgs/Odometry: dead
//        reckoning of the commands), /tf (odom -> base_link), /tf_static (base_link ->
//        camera_optical_frame), visnav/markers, visnav/view (the annotated image), /diagnostics
//
// The loop is frame-driven: each step waits for the next image up to frame_timeout (one control
// period, run.dt, by default) and its loop time is the image's stamp (seconds since the first
// image's), so a bag replays with its recorded times. A step without an image runs the loop
// without an observation: the controller commands zero, so cmd_vel is zero within one period of
// the images stopping, and the watchdog holds it there until frames are fresh again.
//
// This header is C++17 (the node's main includes it beside ROS, see step_view.hpp).
#include <functional>
#include <string>
#include <vector>

namespace visnav::ros1 {

struct NodeOptions {
  std::string scenario = "epipolar-homing";  ///< a built-in scenario or a file
  std::vector<std::string> sets;             ///< key.path=value overrides, as `--set`
  std::string goal_image;                    ///< a file; empty: the goal_image topic, if any
  /// Take the intrinsics and distortion from camera_info (frames are then undistorted); false:
  /// the scenario's camera section is the calibration of the images as they arrive.
  bool use_camera_info = true;
  double wait_s = 30.0;          ///< for the first image (and camera_info) before giving up
  double frame_timeout_s = 0.0;  ///< per step; 0: the scenario's run.dt
  /// Subscriber queue. 1: every step takes the newest image (a live camera); a bag replay that
  /// must see every image raises it.
  int queue_size = 1;
  bool stereo = false;
};

struct NodeResult {
  bool converged = false;
  std::string summary;  ///< "converged after 212 steps (212 frames, 0 watchdog stops): converged"
};

/// Runs the node until the system ends (converged, lost, max_time), ROS shuts down or
/// request_stop() is called. ros::init must have been called. visnav::Error for bad
/// parameters, no images within wait_s, a malformed camera_info or one that does not match the
/// images (also mid-run): the robot is sent a zero twist first.
NodeResult run_node(const NodeOptions& options,
                    const std::function<void(const std::string&)>& status = {});

/// Stops the robot and ends run_node at its next step (async-signal-safe, for SIGINT/SIGTERM).
void request_stop();

}  // namespace visnav::ros1
