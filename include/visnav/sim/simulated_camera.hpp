#pragma once
// Simulated cameras: render the world from the current true camera pose, with optional frame
// latency, behind the same interfaces as real devices (camera/frame.hpp).
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "visnav/camera/frame.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/world.hpp"

namespace visnav::sim {

/// grab() renders the view at the current true pose (moving meshes at the clock's time) and
/// returns the frame rendered latency_frames grabs earlier (stamped with the time it was
/// rendered). Until that many frames exist it returns the oldest one (the first), so the source
/// never runs dry. The world must outlive the camera.
class SimulatedCamera : public camera::CameraSource {
 public:
  SimulatedCamera(const World& world, Renderer renderer,
                  std::function<Eigen::Isometry3d()> world_T_camera, std::function<double()> clock,
                  int latency_frames = 0, Rng rng = Rng(1));

  std::optional<camera::Frame> grab() override;

  const Renderer& renderer() const { return renderer_; }
  int latency_frames() const { return latency_; }
  /// Ground truth: the camera pose at which the last returned frame was rendered.
  const Eigen::Isometry3d& last_pose() const { return last_pose_; }

 private:
  struct Slot {
    camera::Frame frame;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  };

  const World& world_;
  Renderer renderer_;
  std::function<Eigen::Isometry3d()> world_T_camera_;
  std::function<double()> clock_;
  int latency_;
  Rng rng_;
  std::vector<Slot> ring_;  // latency_ + 1 slots, reused (no per-frame allocation)
  std::int64_t count_ = 0;
  Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
};

/// A rectified stereo pair behind the loop's mono seam: grab() renders, from the true pose of the
/// left camera, a Frame whose `image` is the left view and `right` the right view (the right
/// camera sits baseline_m along the left camera's optical x axis, same orientation and
/// intrinsics; sim::render_stereo_pair). Optionally also renders the left depth (CV_32F z, +inf
/// where nothing is hit) for ground truth. The world must outlive the camera.
class SimulatedStereoCamera : public camera::CameraSource {
 public:
  SimulatedStereoCamera(const World& world, Renderer renderer,
                        std::function<Eigen::Isometry3d()> world_T_left,
                        std::function<double()> clock, double baseline_m,
                        bool render_left_depth = false, Rng rng = Rng(1));

  std::optional<camera::Frame> grab() override;

  const Renderer& renderer() const { return renderer_; }
  double baseline() const { return baseline_; }
  /// left_T_right: the right camera's pose in the left optical frame.
  Eigen::Isometry3d left_T_right() const;
  /// Depth of the last left image (empty unless render_left_depth).
  const cv::Mat& left_depth() const { return left_depth_; }
  /// Ground truth: world_T_left at which the last frame was rendered.
  const Eigen::Isometry3d& last_pose() const { return last_pose_; }

 private:
  const World& world_;
  Renderer renderer_;
  std::function<Eigen::Isometry3d()> world_T_left_;
  std::function<double()> clock_;
  double baseline_;
  bool render_depth_;
  Rng rng_;
  std::int64_t count_ = 0;
  camera::Frame frame_;  // buffers reused while no returned Frame shares them
  cv::Mat left_depth_;
  Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
};

}  // namespace visnav::sim
