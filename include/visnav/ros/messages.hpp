#pragma once
// Compiled as C++17 with the files that include it (see step_view.hpp).
// visnav's values as ROS 1 messages and back: images, CameraInfo, the command twist, odometry,
// tf, the features as markers and the loop's health as diagnostics. One place for the frames of
// REP 103/105: `odom` (the world, in simulation: odometry starts at the true start pose),
// `base_link` (x forward, y left, z up) and `camera_optical_frame` (z forward, x right, y down).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "visnav/camera/calibration_io.hpp"
#include "visnav/camera/frame.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/camera_mount.hpp"
#include "visnav/ros/step_view.hpp"

namespace visnav::ros1 {

inline constexpr const char* kOdomFrame = "odom";
inline constexpr const char* kBaseFrame = "base_link";
inline constexpr const char* kCameraFrame = "camera_optical_frame";

/// Loop seconds as a ROS stamp. ROS stamps must be positive (rosbag refuses time 0), so loop
/// time t is stamped kEpochS + t; bag_frame_stamp() and the node undo it by taking stamps
/// relative to the first frame.
inline constexpr double kEpochS = 1000.0;
::ros::Time stamp_of(double t);

/// A BGR (or grey) 8-bit image as sensor_msgs/Image (bgr8 / mono8).
sensor_msgs::Image image_msg(const cv::Mat& image, double t, const std::string& frame_id);
/// Any 8-bit colour or grey encoding cv_bridge knows (bgr8, rgb8, mono8, bgra8, ...) as BGR.
/// visnav::Error naming the encoding when it is not one (16-bit depth, float, bayer...).
cv::Mat bgr_image(const sensor_msgs::Image& msg);

/// The calibration as CameraInfo: K, D (plumb_bob, or rational_polynomial when k4..k6 are
/// set), R = I and P = [K | 0].
sensor_msgs::CameraInfo camera_info_msg(const camera::CameraCalibration& calibration, double t,
                                        const std::string& frame_id = kCameraFrame);
/// The calibration a CameraInfo describes. visnav::Error naming the field for a zero or
/// non-finite size or focal length, a principal point outside the image, an unknown distortion
/// model or a D of the wrong length.
camera::CameraCalibration calibration_of(const sensor_msgs::CameraInfo& info);
/// visnav::Error when an image's size is not its CameraInfo's ("camera_info says 640x480, the
/// image is 320x240").
void check_image_matches(const sensor_msgs::CameraInfo& info, int width, int height,
                         const std::string& where);

geometry_msgs::Twist twist_msg(const geometry::Twist2& twist);
/// The robot's pose and twist as nav_msgs/Odometry (odom -> base_link).
nav_msgs::Odometry odometry_msg(const geometry::Pose2& pose, const geometry::Twist2& twist,
                                double t);
geometry_msgs::PoseStamped pose_msg(const geometry::Pose2& pose, double t,
                                    const std::string& frame_id = kOdomFrame);
/// tf: odom -> base_link at the pose.
tf2_msgs::TFMessage odom_tf(const geometry::Pose2& pose, double t);
/// tf_static: base_link -> camera_optical_frame from the mount.
tf2_msgs::TFMessage camera_tf(const robot::CameraMount& mount, double t);

/// The image quantities of one step as markers in the camera's optical frame, each pixel on its
/// ray at its measured depth (1 m when none): the observed features (green), the desired ones
/// (red) and, for epipolar homing, the current epipole (blue). DELETEALL first, so each array
/// replaces the last in rviz.
visualization_msgs::MarkerArray feature_markers(const StepView& step,
                                                const std::vector<Eigen::Vector2d>& desired,
                                                const camera::Intrinsics& intrinsics);
/// The loop's health: the controller's phase and status, the perception's status and counts
/// (matches, inliers, tracks: its diagnostics), the stage times (ms), the watchdog. Level OK,
/// WARN while the target is lost, ERROR while the watchdog holds the robot.
diagnostic_msgs::DiagnosticArray diagnostics_msg(const StepView& step, const std::string& system);

}  // namespace visnav::ros1
