#include "visnav/ros/messages.hpp"

#include <cv_bridge/cv_bridge.h>
#include <fmt/format.h>
#include <sensor_msgs/image_encodings.h>

#include <Eigen/Geometry>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::ros1 {

::ros::Time stamp_of(double t) {
  require(std::isfinite(t) && t > -kEpochS, "ROS stamp: loop time {} s is not representable", t);
  // Epoch + duration: t's nanoseconds come out exact (1000.05 as a double would not).
  return ::ros::Time(kEpochS) + ::ros::Duration(t);
}

namespace {

std_msgs::Header header(double t, const std::string& frame_id) {
  std_msgs::Header h;
  h.stamp = stamp_of(t);
  h.frame_id = frame_id;
  return h;
}

geometry_msgs::Quaternion yaw_quaternion(double theta) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(theta / 2);
  q.w = std::cos(theta / 2);
  return q;
}

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child,
                                          const Eigen::Isometry3d& T, double t) {
  geometry_msgs::TransformStamped ts;
  ts.header = header(t, parent);
  ts.child_frame_id = child;
  const Eigen::Quaterniond q(T.rotation());
  ts.transform.translation.x = T.translation().x();
  ts.transform.translation.y = T.translation().y();
  ts.transform.translation.z = T.translation().z();
  ts.transform.rotation.x = q.x();
  ts.transform.rotation.y = q.y();
  ts.transform.rotation.z = q.z();
  ts.transform.rotation.w = q.w();
  return ts;
}

}  // namespace

sensor_msgs::Image image_msg(const cv::Mat& image, double t, const std::string& frame_id) {
  require(image.depth() == CV_8U && (image.channels() == 3 || image.channels() == 1),
          "ROS image: expected an 8-bit BGR or grey image, got {} channels of depth {}",
          image.channels(), image.depth());
  cv_bridge::CvImage cv(header(t, frame_id),
                        image.channels() == 3 ? sensor_msgs::image_encodings::BGR8
                                              : sensor_msgs::image_encodings::MONO8,
                        image);
  sensor_msgs::Image msg;
  cv.toImageMsg(msg);
  return msg;
}

cv::Mat bgr_image(const sensor_msgs::Image& msg) {
  namespace enc = sensor_msgs::image_encodings;
  const std::string& e = msg.encoding;
  const bool eight_bit_colour_or_grey =
      e == enc::BGR8 || e == enc::RGB8 || e == enc::BGRA8 || e == enc::RGBA8 || e == enc::MONO8;
  require(eight_bit_colour_or_grey,
          "image encoding '{}' is not supported: expected bgr8, rgb8, bgra8, rgba8 or mono8", e);
  require(msg.width > 0 && msg.height > 0, "image is empty ({}x{})", msg.width, msg.height);
  const std::size_t min_step = msg.width * static_cast<std::size_t>(enc::numChannels(e));
  require(
      msg.step >= min_step && msg.data.size() >= msg.step * static_cast<std::size_t>(msg.height),
      "image {}x{} {}: step {} and {} bytes of data do not hold it", msg.width, msg.height, e,
      msg.step, msg.data.size());
  try {
    return cv_bridge::toCvCopy(msg, enc::BGR8)->image;
  } catch (const cv_bridge::Exception& ex) {
    fail("image {}x{} {}: {}", msg.width, msg.height, e, ex.what());
  }
}

sensor_msgs::CameraInfo camera_info_msg(const camera::CameraCalibration& c, double t,
                                        const std::string& frame_id) {
  const camera::Intrinsics& k = c.intrinsics;
  sensor_msgs::CameraInfo info;
  info.header = header(t, frame_id);
  info.width = static_cast<std::uint32_t>(k.width);
  info.height = static_cast<std::uint32_t>(k.height);
  info.distortion_model = "plumb_bob";
  info.D.assign(c.distortion.k.begin(), c.distortion.k.end());
  info.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  return info;
}

camera::CameraCalibration calibration_of(const sensor_msgs::CameraInfo& info) {
  const std::vector<double> K(info.K.begin(), info.K.end());
  require(K[0] != 0.0 || K[4] != 0.0,
          "camera_info: K is zero (an uncalibrated camera): calibrate it (visnav calibrate) or "
          "give the scenario's calibration (use_camera_info: false)");
  // Drivers of uncalibrated or already rectified cameras send no D: no distortion.
  std::vector<double> D(info.D.begin(), info.D.end());
  std::string model = info.distortion_model;
  if (D.empty()) {
    D.assign(5, 0.0);
    if (model.empty()) model = "plumb_bob";
  }
  return camera::calibration_from_camera_info(
      "camera_info", K, D, model, static_cast<int>(info.width), static_cast<int>(info.height));
}

void check_image_matches(const sensor_msgs::CameraInfo& info, int width, int height,
                         const std::string& where) {
  require(static_cast<int>(info.width) == width && static_cast<int>(info.height) == height,
          "{}: camera_info says {}x{}, the image is {}x{}", where, info.width, info.height, width,
          height);
}

geometry_msgs::Twist twist_msg(const geometry::Twist2& twist) {
  geometry_msgs::Twist m;
  m.linear.x = twist.v;
  m.angular.z = twist.omega;
  return m;
}

nav_msgs::Odometry odometry_msg(const geometry::Pose2& pose, const geometry::Twist2& twist,
                                double t) {
  nav_msgs::Odometry m;
  m.header = header(t, kOdomFrame);
  m.child_frame_id = kBaseFrame;
  m.pose.pose = pose_msg(pose, t).pose;
  m.twist.twist = twist_msg(twist);
  return m;
}

geometry_msgs::PoseStamped pose_msg(const geometry::Pose2& pose, double t,
                                    const std::string& frame_id) {
  geometry_msgs::PoseStamped m;
  m.header = header(t, frame_id);
  m.pose.position.x = pose.x;
  m.pose.position.y = pose.y;
  m.pose.orientation = yaw_quaternion(pose.theta);
  return m;
}

tf2_msgs::TFMessage odom_tf(const geometry::Pose2& pose, double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pose.x, pose.y, 0);
  T.linear() = Eigen::AngleAxisd(pose.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tf2_msgs::TFMessage m;
  m.transforms.push_back(transform(kOdomFrame, kBaseFrame, T, t));
  return m;
}

tf2_msgs::TFMessage camera_tf(const robot::CameraMount& mount, double t) {
  tf2_msgs::TFMessage m;
  m.transforms.push_back(transform(kBaseFrame, kCameraFrame, mount.robot_T_camera(), t));
  return m;
}

namespace {

visualization_msgs::Marker points_marker(const std::string& ns, int id, double t,
                                         const std::vector<Eigen::Vector2d>& pixels,
                                         const std::vector<double>& depths,
                                         const camera::Intrinsics& k, float r, float g, float b) {
  visualization_msgs::Marker m;
  m.header = header(t, kCameraFrame);
  m.ns = ns;
  m.id = id;
  m.type = visualization_msgs::Marker::SPHERE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1;
  m.scale.x = m.scale.y = m.scale.z = 0.02;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const double z =
        i < depths.size() && std::isfinite(depths[i]) && depths[i] > 0 ? depths[i] : 1.0;
    if (!pixels[i].allFinite()) continue;
    geometry_msgs::Point p;
    p.x = (pixels[i].x() - k.cx) / k.fx * z;
    p.y = (pixels[i].y() - k.cy) / k.fy * z;
    p.z = z;
    m.points.push_back(p);
  }
  return m;
}

}  // namespace

visualization_msgs::MarkerArray feature_markers(const StepView& step,
                                                const std::vector<Eigen::Vector2d>& desired,
                                                const camera::Intrinsics& k) {
  visualization_msgs::MarkerArray a;
  visualization_msgs::Marker clear;
  clear.header = header(step.t, kCameraFrame);
  clear.action = visualization_msgs::Marker::DELETEALL;
  a.markers.push_back(clear);
  if (!desired.empty())
    a.markers.push_back(points_marker("desired", 0, step.t, desired, {}, k, 1, 0, 0));
  if (!step.points.empty())
    a.markers.push_back(points_marker("features", 1, step.t, step.points, step.depths, k, 0, 1, 0));
  if (step.epipole_u)
    a.markers.push_back(points_marker("epipole", 2, step.t,
                                      {Eigen::Vector2d(*step.epipole_u, k.cy)}, {}, k, 0, 0, 1));
  return a;
}

diagnostic_msgs::DiagnosticArray diagnostics_msg(const StepView& step, const std::string& system) {
  diagnostic_msgs::DiagnosticArray a;
  a.header = header(step.t, "");
  diagnostic_msgs::DiagnosticStatus s;
  s.name = "visnav: " + system;
  s.hardware_id = "camera";
  s.level = step.watchdog             ? diagnostic_msgs::DiagnosticStatus::ERROR
            : !step.observation_valid ? diagnostic_msgs::DiagnosticStatus::WARN
                                      : diagnostic_msgs::DiagnosticStatus::OK;
  s.message = step.watchdog ? "watchdog: no fresh frame, robot stopped"
                            : fmt::format("{} ({})", step.phase, step.perception_status);
  auto add = [&s](const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    s.values.push_back(kv);
  };
  add("phase", step.phase);
  add("status", step.status);
  add("perception", step.perception_status);
  add("frame_arrived", step.frame ? "true" : "false");
  for (const auto& [name, value] : step.perception_diagnostics)
    add(name, fmt::format("{:.6g}", value));
  for (const auto& [name, value] : step.control_diagnostics)
    add("control." + name, fmt::format("{:.6g}", value));
  for (const auto& [stage, ms] : step.stage_ms) add("ms." + stage, fmt::format("{:.3f}", ms));
  a.status.push_back(s);
  return a;
}

}  // namespace visnav::ros1
