#include "visnav/sim/simulated_camera.hpp"

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/sim/outdoor_scene.hpp"

namespace visnav::sim {

namespace {

/// The Mat to render into: reuse the slot's buffer unless a returned Frame still shares it.
cv::Mat& writable(cv::Mat& m) {
  if (m.u && m.u->refcount > 1) m = cv::Mat();
  return m;
}

}  // namespace

SimulatedCamera::SimulatedCamera(const World& world, Renderer renderer,
                                 std::function<Eigen::Isometry3d()> world_T_camera,
                                 std::function<double()> clock, int latency_frames, Rng rng)
    : world_(world),
      renderer_(std::move(renderer)),
      world_T_camera_(std::move(world_T_camera)),
      clock_(std::move(clock)),
      latency_(latency_frames),
      rng_(rng) {
  require(latency_frames >= 0 && latency_frames <= 1000,
          "simulated camera latency {} frames out of range 0..1000", latency_frames);
  require(static_cast<bool>(world_T_camera_) && static_cast<bool>(clock_),
          "simulated camera needs a pose function and a clock");
  ring_.resize(static_cast<std::size_t>(latency_) + 1);
}

std::optional<camera::Frame> SimulatedCamera::grab() {
  const std::size_t n = ring_.size();
  Slot& slot = ring_[static_cast<std::size_t>(count_) % n];
  slot.pose = world_T_camera_();
  slot.frame.stamp = clock_();
  slot.frame.index = count_;
  renderer_.render(world_, slot.pose, writable(slot.frame.image), &rng_, nullptr,
                   slot.frame.stamp);
  ++count_;
  // The frame rendered latency_ grabs ago, or the first one while the pipe fills.
  const std::int64_t want = std::max<std::int64_t>(0, count_ - 1 - latency_);
  const Slot& out = ring_[static_cast<std::size_t>(want) % n];
  last_pose_ = out.pose;
  return out.frame;
}

SimulatedStereoCamera::SimulatedStereoCamera(const World& world, Renderer renderer,
                                             std::function<Eigen::Isometry3d()> world_T_left,
                                             std::function<double()> clock, double baseline_m,
                                             bool render_left_depth, Rng rng)
    : world_(world),
      renderer_(std::move(renderer)),
      world_T_left_(std::move(world_T_left)),
      clock_(std::move(clock)),
      baseline_(baseline_m),
      render_depth_(render_left_depth),
      rng_(rng) {
  require(std::isfinite(baseline_m) && baseline_m > 0, "stereo baseline {} m must be positive",
          baseline_m);
  require(static_cast<bool>(world_T_left_) && static_cast<bool>(clock_),
          "simulated stereo camera needs a pose function and a clock");
}

Eigen::Isometry3d SimulatedStereoCamera::left_T_right() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(baseline_, 0.0, 0.0);
  return T;
}

std::optional<camera::Frame> SimulatedStereoCamera::grab() {
  last_pose_ = world_T_left_();
  frame_.stamp = clock_();
  frame_.index = count_++;
  render_stereo_pair(renderer_, world_, last_pose_, baseline_, writable(frame_.image),
                     writable(frame_.right), render_depth_ ? &writable(left_depth_) : nullptr,
                     &rng_);
  return frame_;
}

}  // namespace visnav::sim
