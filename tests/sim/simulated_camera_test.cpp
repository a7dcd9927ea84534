#include "visnav/sim/simulated_camera.hpp"

#include <gtest/gtest.h>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::sim {
namespace {

/// A world whose image encodes the camera's lateral position: a vertical ramp of solid strips.
World strip_world() {
  World w;
  for (int k = 0; k < 20; ++k) {
    const auto c = static_cast<std::uint8_t>(10 * k + 5);
    w.add_plane({3.0, -1.0 + 0.1 * k + 0.05, 0.0}, -Eigen::Vector3d::UnitX(),
                Eigen::Vector3d::UnitZ(), 0.1, 4.0, w.add_texture(make_solid_texture({c, c, c})));
  }
  return w;
}

Eigen::Isometry3d pose_at(double y) {
  return geometry::make_isometry(geometry::body_R_optical(), {0.0, y, 0.0});
}

TEST(SimulatedCamera, RendersMovingMeshesAtTheClockTime) {
  World w;
  Motion m;
  m.velocity = {0.0, 0.5};
  w.add_poster({3.0, 0.0, 0.0}, M_PI, 0.5, 0.0, {0, 0, 255}, m);
  const camera::PinholeCamera cam({60, 60, 15.5, 11.5, 32, 24});
  Renderer renderer(cam);
  double t = 0.0;
  SimulatedCamera sc(w, renderer, [] { return pose_at(0.0); }, [&] { return t; }, 0, Rng(3));
  for (double time : {0.0, 0.4, 1.0}) {
    t = time;
    cv::Mat expect;
    renderer.render(w, pose_at(0.0), expect, nullptr, nullptr, time);
    const auto f = sc.grab();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(cv::norm(f->image, expect, cv::NORM_INF), 0.0) << time;
  }
  cv::Mat at0;
  renderer.render(w, pose_at(0.0), at0);
  EXPECT_GT(cv::norm(at0, sc.grab()->image, cv::NORM_INF), 0.0);  // the poster did move
}

TEST(SimulatedCamera, ReturnsTheFrameRenderedLatencyGrabsAgo) {
  const World w = strip_world();
  const camera::PinholeCamera cam({60, 60, 15.5, 11.5, 32, 24});
  Renderer renderer(cam);
  double t = 0.0, y = -0.5;
  for (int latency : {0, 1, 3}) {
    SimulatedCamera sc(
        w, renderer, [&] { return pose_at(y); }, [&] { return t; }, latency, Rng(3));
    std::vector<cv::Mat> truth;  // what a zero-latency camera sees at each step
    std::vector<camera::Frame> got;
    for (int k = 0; k < 8; ++k) {
      t = 0.1 * k;
      y = -0.5 + 0.1 * k;
      cv::Mat img;
      renderer.render(w, pose_at(y), img);
      truth.push_back(img);
      auto f = sc.grab();
      ASSERT_TRUE(f.has_value());
      got.push_back(*f);
      const int src = std::max(0, k - latency);
      EXPECT_EQ(f->index, src);
      EXPECT_DOUBLE_EQ(f->stamp, 0.1 * src);
      EXPECT_TRUE(sc.last_pose().isApprox(pose_at(-0.5 + 0.1 * src)));
    }
    // Frames returned earlier are not overwritten by later grabs.
    for (int k = 0; k < 8; ++k)
      EXPECT_EQ(cv::norm(got[k].image, truth[std::max(0, k - latency)], cv::NORM_INF), 0.0)
          << "latency " << latency << " grab " << k;
    EXPECT_GT(cv::norm(truth[0], truth[7], cv::NORM_INF), 0.0);  // the view did change
  }
  EXPECT_THROW(SimulatedCamera(
                   w, renderer, [] { return pose_at(0); }, [] { return 0.0; }, -1),
               Error);
}

TEST(SimulatedCamera, NoiseIsSeeded) {
  const World w = strip_world();
  RenderOptions opt;
  opt.noise_sigma = 3.0;
  Renderer renderer(camera::PinholeCamera({60, 60, 15.5, 11.5, 32, 24}), opt);
  auto pose = [] { return pose_at(0.0); };
  auto clock = [] { return 0.0; };
  SimulatedCamera a(w, renderer, pose, clock, 0, Rng(9)), b(w, renderer, pose, clock, 0, Rng(9)),
      c(w, renderer, pose, clock, 0, Rng(10));
  const cv::Mat ia = a.grab()->image, ib = b.grab()->image, ic = c.grab()->image;
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(ia, ic, cv::NORM_INF), 0.0);
}

TEST(SimulatedStereoCamera, RightViewIsShiftedByTheDisparityAndDepthIsGiven) {
  // A fronto-parallel feature-rich wall at 2 m: disparity = f b / Z everywhere.
  World w;
  w.add_plane({2.0, 0, 0}, -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), 6, 6,
              w.add_texture(make_feature_texture(4, 256)), {3, 3});
  const double f = 100.0, b = 0.1, Z = 2.0;  // disparity 5 px
  Renderer renderer(camera::PinholeCamera({f, f, 39.5, 29.5, 80, 60}));
  double t = 1.5;
  SimulatedStereoCamera st(
      w, renderer, [] { return pose_at(0.0); }, [&] { return t; }, b, true);
  EXPECT_TRUE(st.left_T_right().translation().isApprox(Eigen::Vector3d(b, 0, 0)));
  const auto sf = st.grab();
  ASSERT_TRUE(sf.has_value());
  EXPECT_DOUBLE_EQ(sf->stamp, 1.5);
  EXPECT_TRUE(st.last_pose().isApprox(pose_at(0.0)));
  ASSERT_EQ(st.left_depth().size(), cv::Size(80, 60));
  EXPECT_NEAR(st.left_depth().at<float>(30, 40), Z, 1e-4);
  // right(x - d) == left(x) for the integer disparity d = 5.
  const int d = 5;
  const cv::Mat l = sf->image(cv::Rect(d, 0, 80 - d, 60));
  const cv::Mat r = sf->right(cv::Rect(0, 0, 80 - d, 60));
  EXPECT_LE(cv::norm(l, r, cv::NORM_INF), 1.0);
  EXPECT_GT(cv::norm(sf->image, sf->right, cv::NORM_INF), 10.0);
  EXPECT_THROW(SimulatedStereoCamera(
                   w, renderer, [] { return pose_at(0.0); }, [] { return 0.0; }, 0.0),
               Error);
}

}  // namespace
}  // namespace visnav::sim
