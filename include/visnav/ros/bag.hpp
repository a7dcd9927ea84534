#pragma once
// ROS bags out of simulated runs and into `visnav drive`.
//
// BagRecorder writes a run as a recorded robot would have it, plus the truth on its own topic:
//   /camera/image_raw, /camera/camera_info            mono systems (sensor_msgs)
//   /stereo/left/image_raw, /stereo/right/image_raw,  stereo systems (rectified pair)
//   /stereo/left/camera_info
//   /cmd_vel                                          the command after the safety filter
//   /odom, /tf, /tf_static                            the robot's odometry, odom -> base_link ->
//                                                     camera_optical_frame
//   /visnav/true_pose                                 the simulator's true pose (PoseStamped)
//   /visnav/markers, /visnav/view, /diagnostics       features, annotated view, loop health
//   /visnav/goal_image                                the teach-by-showing goal, once
//   /visnav/world                                     the simulated targets (MarkerArray), once
// Stamps are loop time + ros1::kEpochS.
//
// BagCamera replays a bag's images (a recorded one or ours) as a camera::CameraSource.
// C++17 (see step_view.hpp).
#include <ros/time.h>  // plain C++, no message headers

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "visnav/camera/calibration_io.hpp"
#include "visnav/camera/frame.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/camera_mount.hpp"
#include "visnav/ros/step_view.hpp"

namespace rosbag {
class Bag;
class View;
}  // namespace rosbag

namespace visnav::ros1 {

/// A square colour target of the simulated world (a poster), for /visnav/world.
struct BagTarget {
  Eigen::Vector3d centre;  ///< world (odom) frame
  double yaw = 0.0;        ///< the direction it faces
  double side_m = 0.2;
  std::array<int, 3> colour_bgr{0, 0, 220};
};

struct BagRecorderOptions {
  std::string system;  ///< named in the diagnostics
  camera::CameraCalibration camera;
  robot::CameraMount mount;
  std::vector<Eigen::Vector2d> desired_pixels;  ///< drawn on the view and as markers
  cv::Mat goal_image;                           ///< written once when not empty
  std::vector<BagTarget> targets;               ///< the world's targets, once (/visnav/world)
};

class BagRecorder {
 public:
  using Options = BagRecorderOptions;
  /// Creates (truncates) the bag; visnav::Error naming the path when it cannot.
  BagRecorder(const std::string& path, Options options);
  ~BagRecorder();
  BagRecorder(const BagRecorder&) = delete;
  BagRecorder& operator=(const BagRecorder&) = delete;

  /// Writes one loop step (its frame if one arrived, the command, odometry, tf, truth, ...).
  void record(const StepView& step);
  /// Closes the bag (also done by the destructor).
  void close();

 private:
  Options options_;
  std::unique_ptr<rosbag::Bag> bag_;
  bool first_ = true;
};

struct BagCameraOptions {
  /// The image topic; empty: /camera/image_raw, else /stereo/left/image_raw, else the bag's only
  /// sensor_msgs/Image topic.
  std::string topic;
  /// Sleep to the recorded spacing between frames (a live-like replay); false: as fast as the
  /// loop asks (deterministic).
  bool realtime = false;
};

/// The images of one topic of a bag in recorded order. Stamps are seconds since the first
/// image's header stamp (so a run recorded by BagRecorder replays with its loop times); indices
/// count from 0. A topic .../left/image_raw is paired with .../right/image_raw of the same stamp
/// (Frame::right). The CameraInfo of the topic's namespace (.../camera_info), if any, and the
/// /visnav/goal_image, if any, are read up front.
class BagCamera : public camera::CameraSource {
 public:
  using Options = BagCameraOptions;
  /// visnav::Error for a missing file, a file that is not a bag, a bag without the topic (naming
  /// the image topics it has), or a malformed CameraInfo.
  explicit BagCamera(const std::string& path, Options options = {});
  ~BagCamera() override;

  /// The next image; std::nullopt after the last. visnav::Error naming the topic and index for
  /// an image of an unsupported encoding or a size other than its CameraInfo's.
  std::optional<camera::Frame> grab() override;

  const std::string& topic() const { return topic_; }
  /// The calibration of the topic's CameraInfo (its first message), if the bag has one.
  const std::optional<camera::CameraCalibration>& calibration() const { return calibration_; }
  /// /visnav/goal_image, or empty.
  const cv::Mat& goal_image() const { return goal_; }
  /// Number of images on the topic.
  std::size_t size() const { return count_; }
  /// The recorded odometry (/odom, nav_msgs/Odometry) at the last grabbed image: the latest
  /// message stamped no later than it; std::nullopt before the first or without /odom.
  std::optional<geometry::Pose2> odometry() const;

 private:
  std::string path_, topic_, right_topic_;
  Options options_;
  std::unique_ptr<rosbag::Bag> bag_;
  std::unique_ptr<rosbag::View> view_;
  struct Cursor;
  std::unique_ptr<Cursor> cursor_;
  std::optional<camera::CameraCalibration> calibration_;
  cv::Mat goal_;
  std::size_t count_ = 0;
  std::int64_t index_ = 0;
  ::ros::Time first_stamp_;
  double last_stamp_ = 0.0;
  std::vector<std::pair<double, geometry::Pose2>> odometry_;  ///< (stamp since the first image)
  std::optional<double> wall_start_;
};

}  // namespace visnav::ros1
