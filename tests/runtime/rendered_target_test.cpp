// The colour square rendered by the simulator is found where projection puts its corners: the
// renderer and the perception agree to well under the 0.5 px the closed loop needs.
#include <gtest/gtest.h>

#include "visnav/geometry/se3.hpp"
#include "visnav/robot/camera_mount.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/vision/colour_target.hpp"

using namespace visnav;

namespace {

struct Case {
  geometry::Pose2 robot;
  int supersample;
  double noise;
};

}  // namespace

TEST(RenderedColourTarget, CornersWithinHalfAPixel) {
  runtime::WorldConfig wc;
  wc.wall_texture = "checker";
  wc.posters.push_back(runtime::PosterConfig{});  // at (3, 0, 0.3) facing -x
  const sim::World world = runtime::build_world(wc);
  const sim::Poster& poster = world.posters().front();
  robot::CameraMount mount;
  mount.position = {0.1, 0.0, 0.3};
  const camera::PinholeCamera cam(camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240});

  double worst = 0.0;
  int cases = 0;
  // The first pose sees a ~21 px square in a ~5 px white frame. (From (2.0, -0.3) the poster is
  // 18 deg left of +x: a heading of -0.3 rad put it 36 deg off the axis, outside the 28 deg
  // half field of view, so that pose looks at it with a heading of 0.1 rad instead.)
  for (const Case& c : {Case{{0.0, 0.0, 0.0}, 2, 1.0}, Case{{1.5, 0.2, 0.15}, 2, 1.0},
                        Case{{2.2, 0.0, 0.0}, 1, 0.0}, Case{{2.0, -0.3, 0.1}, 2, 2.0},
                        Case{{1.0, 0.5, -0.25}, 1, 1.0}}) {
    sim::RenderOptions ro;
    ro.supersample = c.supersample;
    ro.noise_sigma = c.noise;
    sim::Renderer renderer(cam, ro);
    Rng rng(3);
    cv::Mat img;
    const Eigen::Isometry3d world_T_camera =
        geometry::to_isometry(c.robot) * mount.robot_T_camera();
    renderer.render(world, world_T_camera, img, &rng);
    const auto r = vision::detect_colour_target(img);
    ASSERT_TRUE(r.found) << r.status << " robot (" << c.robot.x << ", " << c.robot.y << ", "
                         << c.robot.theta << ")";
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d truth = cam.project(world_T_camera.inverse() * poster.corners[k]);
      const double err = (r.corners[k] - truth).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.5) << "corner " << k << " robot (" << c.robot.x << ", " << c.robot.y << ", "
                          << c.robot.theta << ")";
    }
    ++cases;
  }
  EXPECT_EQ(cases, 5);
  RecordProperty("worst_corner_error_px", std::to_string(worst));
  std::printf("worst corner error over the rendered cases: %.3f px\n", worst);
}
