#include "visnav/ros/ros_io.hpp"

#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <algorithm>
#include <deque>

#include "visnav/core/error.hpp"
#include "visnav/ros/messages.hpp"

namespace visnav::ros1 {

namespace {
double wall_now() { return ::ros::WallTime::now().toSec(); }
}  // namespace

struct RosIo::Impl {
  Options options;
  ::ros::NodeHandle nh;
  ::ros::Subscriber image, info, goal_sub;
  message_filters::Subscriber<sensor_msgs::Image> left, right;
  std::optional<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image>> sync;
  ::ros::Publisher cmd_vel, odom, tf, tf_static, markers, view, diagnostics;
  bool tf_static_sent = false;

  std::deque<camera::Frame> queue;
  std::optional<camera::Frame> pending;
  std::optional<sensor_msgs::CameraInfo> first_info;
  cv::Mat goal;
  std::string error;  // from a callback, thrown by the loop: nothing may unwind through roscpp
  std::optional<::ros::Time> origin;  // the first image's stamp: loop time 0
  double t = 0.0, t_last_frame = 0.0, wall_last_frame = 0.0;
  std::int64_t index = 0;

  explicit Impl(const Options& o) : options(o) {
    const int q = std::max(1, o.queue_size);
    if (o.stereo) {
      left.subscribe(nh, "left/image", q);
      right.subscribe(nh, "right/image", q);
      sync.emplace(left, right, std::max(10, q));
      sync->registerCallback(&Impl::on_pair, this);
      info = nh.subscribe("left/camera_info", 10, &Impl::on_info, this);
    } else {
      image = nh.subscribe("image", q, &Impl::on_image, this);
      info = nh.subscribe("camera_info", 10, &Impl::on_info, this);
    }
    goal_sub = nh.subscribe("goal_image", 1, &Impl::on_goal, this);
    // A deep queue: a replay catching up publishes bursts, and a twist dropped is a step lost.
    cmd_vel = nh.advertise<geometry_msgs::Twist>("cmd_vel", 100);
    odom = nh.advertise<nav_msgs::Odometry>("odom", 10);
    tf = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
    tf_static = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    markers = nh.advertise<visualization_msgs::MarkerArray>("visnav/markers", 2);
    view = nh.advertise<sensor_msgs::Image>("visnav/view", 2);
    diagnostics = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  }

  bool interrupted() const { return options.interrupted && options.interrupted(); }
  void rethrow() const {
    if (!error.empty()) throw Error(error);
  }
  std::string image_topics() const {
    return options.stereo ? left.getTopic() + " + " + right.getTopic() : image.getTopic();
  }
  void spin_until(double deadline, const std::function<bool()>& done) {
    while (!done() && error.empty() && wall_now() < deadline && ::ros::ok() && !interrupted())
      ::ros::getGlobalCallbackQueue()->callAvailable(
          ::ros::WallDuration(std::clamp(deadline - wall_now(), 0.0, 0.005)));
  }
  template <class F>
  void guarded(const std::string& where, F&& f) {
    if (!error.empty()) return;
    try {
      f();
    } catch (const std::exception& e) {
      error = where + ": " + e.what();
    }
  }
  void check_size(const sensor_msgs::Image& m) {
    if (first_info)
      check_image_matches(*first_info, static_cast<int>(m.width), static_cast<int>(m.height),
                          info.getTopic());
  }
  /// Seconds since the first image, from the integer stamps (exact for a bag of ours).
  double relative(const ::ros::Time& stamp) {
    if (!origin) origin = stamp;
    return (stamp - *origin).toSec();
  }
  void push(camera::Frame f) {
    queue.push_back(std::move(f));
    while (static_cast<int>(queue.size()) > std::max(1, options.queue_size)) queue.pop_front();
  }
  void on_image(const sensor_msgs::ImageConstPtr& m) {
    guarded(image.getTopic(), [&] {
      check_size(*m);
      camera::Frame f;
      f.image = bgr_image(*m);
      f.stamp = relative(m->header.stamp);
      push(std::move(f));
    });
  }
  void on_pair(const sensor_msgs::ImageConstPtr& l, const sensor_msgs::ImageConstPtr& r) {
    guarded(left.getTopic(), [&] {
      check_size(*l);
      camera::Frame f;
      f.image = bgr_image(*l);
      f.right = bgr_image(*r);
      require(f.right.size() == f.image.size(), "the right image is {}x{}, the left {}x{}",
              f.right.cols, f.right.rows, f.image.cols, f.image.rows);
      f.stamp = relative(l->header.stamp);
      push(std::move(f));
    });
  }
  void on_info(const sensor_msgs::CameraInfoConstPtr& m) {
    if (!options.use_camera_info) return;
    guarded(info.getTopic(), [&] {
      if (!first_info) {
        calibration_of(*m);  // malformed: the error names the field
        first_info = *m;
        return;
      }
      const auto& a = *first_info;
      require(m->width == a.width && m->height == a.height && m->K == a.K && m->D == a.D,
              "camera_info changed while driving (now {}x{}, fx {}; was {}x{}, fx {}): the "
              "system was built for the first",
              m->width, m->height, m->K[0], a.width, a.height, a.K[0]);
    });
  }
  void on_goal(const sensor_msgs::ImageConstPtr& m) {
    guarded(goal_sub.getTopic(), [&] { goal = bgr_image(*m); });
  }
};

RosIo::RosIo(const Options& options) : impl_(std::make_unique<Impl>(options)) {}
RosIo::~RosIo() = default;

void RosIo::wait_for_first(double wait_s) {
  Impl& s = *impl_;
  // A goal image that someone publishes is waited for too: it may arrive after the first frame.
  auto ready = [&s] {
    return !s.queue.empty() && (!s.options.use_camera_info || s.first_info) &&
           (!s.goal.empty() || s.goal_sub.getNumPublishers() == 0);
  };
  s.spin_until(wall_now() + wait_s, ready);
  s.rethrow();
  if (!::ros::ok() || s.interrupted()) return;
  require(!s.queue.empty(), "no image on {} within {} s", s.image_topics(), wait_s);
  require(!s.options.use_camera_info || s.first_info,
          "no camera_info on {} within {} s (_use_camera_info:=false takes the scenario's "
          "calibration)",
          s.info.getTopic(), wait_s);
  if (s.first_info)
    check_image_matches(*s.first_info, s.queue.front().image.cols, s.queue.front().image.rows,
                        s.info.getTopic());
}

double RosIo::clock(double timeout) {
  Impl& s = *impl_;
  s.spin_until(wall_now() + timeout, [&s] { return !s.queue.empty(); });
  s.rethrow();
  if (!s.queue.empty()) {
    s.pending = std::move(s.queue.front());
    s.queue.pop_front();
    s.t = std::max(s.t, s.pending->stamp);
    s.t_last_frame = s.t;
    s.wall_last_frame = wall_now();
  } else if (s.origin) {
    s.t = std::max(s.t, s.t_last_frame + (wall_now() - s.wall_last_frame));
  }
  return s.t;
}

std::optional<camera::Frame> RosIo::grab() {
  Impl& s = *impl_;
  s.rethrow();
  std::optional<camera::Frame> f = std::move(s.pending);
  s.pending.reset();
  if (f) f->index = s.index++;
  return f;
}

bool RosIo::ok() const { return ::ros::ok(); }

std::optional<camera::CameraCalibration> RosIo::calibration() const {
  if (!impl_->first_info) return std::nullopt;
  return calibration_of(*impl_->first_info);
}

cv::Mat RosIo::goal_image() const { return impl_->goal; }

bool RosIo::view_wanted() const { return impl_->view.getNumSubscribers() > 0; }

void RosIo::command(const geometry::Twist2& twist) { impl_->cmd_vel.publish(twist_msg(twist)); }

void RosIo::stop_for(double seconds) {
  const double end = wall_now() + seconds;
  do {
    command({});
    ::ros::WallDuration(0.05).sleep();
  } while (wall_now() < end && ::ros::ok());
}

void RosIo::publish_step(const StepView& step, const StepContext& c) {
  Impl& s = *impl_;
  if (!s.tf_static_sent) {
    s.tf_static_sent = true;
    s.tf_static.publish(camera_tf(c.mount, step.t));
  }
  s.odom.publish(odometry_msg(step.odometry, step.commanded, step.t));
  s.tf.publish(odom_tf(step.odometry, step.t));
  s.markers.publish(feature_markers(step, c.desired, c.intrinsics));
  s.diagnostics.publish(diagnostics_msg(step, c.system));
  if (!step.view.empty()) s.view.publish(image_msg(step.view, step.t, kCameraFrame));
}

}  // namespace visnav::ros1
