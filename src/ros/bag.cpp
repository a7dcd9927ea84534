#include "visnav/ros/bag.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <thread>

#include "visnav/core/error.hpp"
#include "visnav/ros/messages.hpp"

namespace visnav::ros1 {

namespace {

constexpr const char* kMonoImage = "/camera/image_raw";
constexpr const char* kLeftImage = "/stereo/left/image_raw";
constexpr const char* kGoalImage = "/visnav/goal_image";

/// ".../image_raw" -> ".../<leaf>" (the topic's namespace, ROS camera-driver style).
std::string sibling_topic(const std::string& image_topic, const std::string& leaf) {
  const auto slash = image_topic.rfind('/');
  return (slash == std::string::npos ? std::string() : image_topic.substr(0, slash + 1)) + leaf;
}

/// ".../left/<name>" -> ".../right/<name>"; empty when the topic is not a left camera's.
std::string right_topic_of(const std::string& left) {
  const std::string key = "/left/";
  const auto at = left.rfind(key);
  if (at == std::string::npos) return {};
  return left.substr(0, at) + "/right/" + left.substr(at + key.size());
}

/// The world's targets as flat coloured boxes in `odom`.
visualization_msgs::MarkerArray world_markers(const std::vector<BagTarget>& targets, double t) {
  visualization_msgs::MarkerArray a;
  int id = 0;
  for (const BagTarget& target : targets) {
    visualization_msgs::Marker m;
    m.header.stamp = stamp_of(t);
    m.header.frame_id = kOdomFrame;
    m.ns = "targets";
    m.id = id++;
    m.type = visualization_msgs::Marker::CUBE;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = target.centre.x();
    m.pose.position.y = target.centre.y();
    m.pose.position.z = target.centre.z();
    m.pose.orientation.z = std::sin(target.yaw / 2);
    m.pose.orientation.w = std::cos(target.yaw / 2);
    m.scale.x = 0.01;  // thin along its normal
    m.scale.y = m.scale.z = target.side_m;
    m.color.b = target.colour_bgr[0] / 255.0f;
    m.color.g = target.colour_bgr[1] / 255.0f;
    m.color.r = target.colour_bgr[2] / 255.0f;
    m.color.a = 1;
    a.markers.push_back(m);
  }
  return a;
}

}  // namespace

// ---- BagRecorder -----------------------------------------------------------------------------

BagRecorder::BagRecorder(const std::string& path, Options options)
    : options_(std::move(options)), bag_(std::make_unique<rosbag::Bag>()) {
  try {
    bag_->open(path, rosbag::bagmode::Write);
    bag_->setCompression(rosbag::compression::LZ4);  // rendered images: ~3x smaller, fast
  } catch (const std::exception& e) {
    fail("--bag {}: cannot be written: {}", path, e.what());
  }
}

BagRecorder::~BagRecorder() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() reports when called directly
  }
}

void BagRecorder::close() {
  if (bag_ && bag_->isOpen()) bag_->close();
}

void BagRecorder::record(const StepView& step) {
  const double t = step.t;
  const ::ros::Time stamp = stamp_of(t);
  if (first_) {
    first_ = false;
    bag_->write("/tf_static", stamp, camera_tf(options_.mount, t));
    if (!options_.goal_image.empty())
      bag_->write(kGoalImage, stamp, image_msg(options_.goal_image, t, kCameraFrame));
    if (!options_.targets.empty())
      bag_->write("/visnav/world", stamp, world_markers(options_.targets, t));
  }
  if (step.frame) {
    const camera::Frame& f = *step.frame;
    // The frame's own stamp: its capture time (older than t under simulated latency).
    const ::ros::Time fstamp = stamp_of(f.stamp);
    const bool stereo = !f.right.empty();
    const std::string image_topic = stereo ? kLeftImage : kMonoImage;
    bag_->write(image_topic, fstamp, image_msg(f.image, f.stamp, kCameraFrame));
    bag_->write(sibling_topic(image_topic, "camera_info"), fstamp,
                camera_info_msg(options_.camera, f.stamp));
    if (stereo)
      bag_->write(right_topic_of(image_topic), fstamp, image_msg(f.right, f.stamp, kCameraFrame));
  }
  if (!step.view.empty()) bag_->write("/visnav/view", stamp, image_msg(step.view, t, kCameraFrame));
  bag_->write("/cmd_vel", stamp, twist_msg(step.commanded));
  bag_->write("/odom", stamp, odometry_msg(step.odometry, step.commanded, t));
  bag_->write("/tf", stamp, odom_tf(step.odometry, t));
  if (step.true_pose) bag_->write("/visnav/true_pose", stamp, pose_msg(*step.true_pose, t));
  bag_->write("/visnav/markers", stamp,
              feature_markers(step, options_.desired_pixels, options_.camera.intrinsics));
  bag_->write("/diagnostics", stamp, diagnostics_msg(step, options_.system));
}

// ---- BagCamera -------------------------------------------------------------------------------

struct BagCamera::Cursor {
  rosbag::View::iterator it;
  cv::Mat right;  ///< a right image read before its left
  ::ros::Time right_stamp;
};

BagCamera::BagCamera(const std::string& path, Options options)
    : path_(path), options_(std::move(options)), bag_(std::make_unique<rosbag::Bag>()) {
  std::error_code ec;
  require(std::filesystem::is_regular_file(path, ec), "bag '{}': no such file", path);
  try {
    bag_->open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    fail("bag '{}' cannot be read as a ROS bag: {}", path, e.what());
  }
  std::set<std::string> images;
  {
    rosbag::View all(*bag_);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      if (c->datatype == "sensor_msgs/Image" && c->topic != kGoalImage &&
          c->topic != "/visnav/view")
        images.insert(c->topic);
  }
  auto list = [&images] {
    std::string s;
    for (const auto& t : images) s += (s.empty() ? "" : ", ") + t;
    return s.empty() ? std::string("none") : s;
  };
  topic_ = options_.topic;
  if (topic_.empty()) {
    if (images.count(kMonoImage))
      topic_ = kMonoImage;
    else if (images.count(kLeftImage))
      topic_ = kLeftImage;
    else if (images.size() == 1)
      topic_ = *images.begin();
    else
      fail("bag '{}': which image topic? name one (bag:{}:TOPIC); its image topics: {}", path, path,
           list());
  }
  require(images.count(topic_) == 1, "bag '{}' has no image topic '{}'; its image topics: {}", path,
          topic_, list());
  const std::string right = right_topic_of(topic_);
  if (!right.empty() && images.count(right)) right_topic_ = right;

  const std::string info_topic = sibling_topic(topic_, "camera_info");
  rosbag::View infos(*bag_, rosbag::TopicQuery(std::vector<std::string>{info_topic}));
  for (const rosbag::MessageInstance& m : infos) {
    const auto info = m.instantiate<sensor_msgs::CameraInfo>();
    if (!info) continue;
    try {
      calibration_ = calibration_of(*info);
    } catch (const Error& e) {
      fail("bag '{}', {}: {}", path, info_topic, e.what());
    }
    break;
  }
  rosbag::View goal(*bag_, rosbag::TopicQuery(std::vector<std::string>{kGoalImage}));
  for (const rosbag::MessageInstance& m : goal)
    if (const auto img = m.instantiate<sensor_msgs::Image>()) {
      goal_ = bgr_image(*img);
      break;
    }

  // The first image's stamp is loop time 0; /odom is kept on that clock.
  {
    rosbag::View first(*bag_, rosbag::TopicQuery(std::vector<std::string>{topic_}));
    for (const rosbag::MessageInstance& m : first)
      if (const auto img = m.instantiate<sensor_msgs::Image>()) {
        first_stamp_ = img->header.stamp;
        break;
      }
  }
  rosbag::View odom(*bag_, rosbag::TopicQuery(std::vector<std::string>{"/odom"}));
  for (const rosbag::MessageInstance& m : odom)
    if (const auto o = m.instantiate<nav_msgs::Odometry>()) {
      const auto& q = o->pose.pose.orientation;
      const double theta = std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
      odometry_.emplace_back(
          (o->header.stamp - first_stamp_).toSec(),
          geometry::Pose2{o->pose.pose.position.x, o->pose.pose.position.y, theta});
    }
  std::stable_sort(odometry_.begin(), odometry_.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });

  std::vector<std::string> topics{topic_};
  if (!right_topic_.empty()) topics.push_back(right_topic_);
  view_ = std::make_unique<rosbag::View>(*bag_, rosbag::TopicQuery(topics));
  count_ = rosbag::View(*bag_, rosbag::TopicQuery(std::vector<std::string>{topic_})).size();
  cursor_ = std::make_unique<Cursor>();
  cursor_->it = view_->begin();
}

BagCamera::~BagCamera() = default;

std::optional<camera::Frame> BagCamera::grab() {
  std::optional<camera::Frame> frame;
  ::ros::Time left_stamp;
  Cursor& c = *cursor_;
  for (; c.it != view_->end(); ++c.it) {
    const rosbag::MessageInstance& m = *c.it;
    const auto img = m.instantiate<sensor_msgs::Image>();
    if (!img) continue;
    const bool left = m.getTopic() == topic_;
    if (left && frame) break;  // the next image: for the next grab
    const std::string where = fmt::format("bag '{}', {} #{}", path_, m.getTopic(), index_);
    cv::Mat image;
    try {
      image = bgr_image(*img);
    } catch (const Error& e) {
      fail("{}: {}", where, e.what());
    }
    const ::ros::Time stamp = img->header.stamp;
    if (!left) {  // a right image: of this frame, or (same-time order is free) of the next
      if (frame && stamp == left_stamp) {
        frame->right = image;
        ++c.it;
        break;
      }
      c.right = image;
      c.right_stamp = stamp;
      continue;
    }
    if (calibration_)
      require(image.cols == calibration_->intrinsics.width &&
                  image.rows == calibration_->intrinsics.height,
              "{}: the image is {}x{}, its camera_info says {}x{}", where, image.cols, image.rows,
              calibration_->intrinsics.width, calibration_->intrinsics.height);
    frame.emplace();
    frame->image = image;
    left_stamp = stamp;
    const bool have_right = !c.right.empty() && c.right_stamp == stamp;
    if (have_right) frame->right = c.right;
    if (right_topic_.empty() || have_right) {
      ++c.it;
      break;
    }
  }
  if (!frame) return std::nullopt;
  frame->stamp = (left_stamp - first_stamp_).toSec();  // integer nanoseconds: exact
  last_stamp_ = frame->stamp;
  frame->index = index_++;
  if (options_.realtime) {
    using clock = std::chrono::steady_clock;
    const double now = std::chrono::duration<double>(clock::now().time_since_epoch()).count();
    if (!wall_start_) wall_start_ = now;
    const double due = *wall_start_ + frame->stamp;
    if (due > now) std::this_thread::sleep_for(std::chrono::duration<double>(due - now));
  }
  return frame;
}

std::optional<geometry::Pose2> BagCamera::odometry() const {
  if (index_ == 0) return std::nullopt;
  const auto after = std::upper_bound(
      odometry_.begin(), odometry_.end(), last_stamp_ + 1e-9,
      [](double t, const std::pair<double, geometry::Pose2>& o) { return t < o.first; });
  if (after == odometry_.begin()) return std::nullopt;
  return std::prev(after)->second;
}

}  // namespace visnav::ros1
