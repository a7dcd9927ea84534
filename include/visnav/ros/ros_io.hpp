#pragma once
// The node's ROS side (C++17, see step_view.hpp): the subscriptions, the frame-driven clock and
// the publishers, behind an interface without ROS types so the C++20 loop (node.cpp) can use it.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "visnav/camera/calibration_io.hpp"
#include "visnav/camera/frame.hpp"
#include "visnav/robot/camera_mount.hpp"
#include "visnav/ros/step_view.hpp"

namespace visnav::ros1 {

struct RosIoOptions {
  bool use_camera_info = true;
  int queue_size = 1;
  bool stereo = false;
  /// Asked while waiting for images: true stops the wait (an interruption).
  std::function<bool()> interrupted;
};

/// Subscribes image + camera_info (or left/image + right/image + left/camera_info, paired by
/// message_filters) and goal_image; advertises cmd_vel, odom, /tf, /tf_static, visnav/markers,
/// visnav/view and /diagnostics. ros::init must have been called. Errors in callbacks (an image
/// of another size than camera_info's, a camera_info that changes, an unsupported encoding) are
/// thrown, as visnav::Error, by the next wait_for_first(), clock() or grab().
class RosIo : public camera::CameraSource {
 public:
  using Options = RosIoOptions;
  explicit RosIo(const Options& options);
  ~RosIo() override;

  /// Waits up to wait_s for the first image (and camera_info when used); visnav::Error naming
  /// the topic when none came, or when camera_info is malformed or of another size.
  void wait_for_first(double wait_s);
  /// Waits up to `timeout` for the next image and returns the step's loop time: the image's
  /// stamp relative to the first image's, or, without one, the last loop time plus the wall
  /// time since; never decreasing.
  double clock(double timeout);
  /// The image clock() waited for; std::nullopt when none came.
  std::optional<camera::Frame> grab() override;
  /// False once ROS is shutting down.
  bool ok() const;

  /// The calibration of the first camera_info, if one came (and is used).
  std::optional<camera::CameraCalibration> calibration() const;
  /// The last image on goal_image, or empty.
  cv::Mat goal_image() const;
  /// Someone subscribes to visnav/view (the annotated view is worth drawing).
  bool view_wanted() const;

  void command(const geometry::Twist2& twist);
  /// Zero twists every 50 ms for `seconds`: a stop that also reaches subscribers still
  /// connecting (an error right after start-up).
  void stop_for(double seconds);
  struct StepContext {
    std::string system;
    std::vector<Eigen::Vector2d> desired;
    camera::Intrinsics intrinsics;
    robot::CameraMount mount;
  };
  void publish_step(const StepView& step, const StepContext& context);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace visnav::ros1
