// The renderer's sun (sim/shadow_map.hpp): a box on a grey floor under a low sun darkens the
// floor behind it to the ambient fraction and leaves the rest as it was; without shadows the
// image is the unlit one, bit for bit.
#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/shadow_map.hpp"

namespace visnav::sim {
namespace {

const cv::Vec3b kGrey{120, 140, 160};

// A 10 m grey floor and a 0.5 m cube 3 m ahead of the origin.
World box_world() {
  World w;
  w.add_floor({10, 10}, w.add_texture(make_solid_texture(kGrey)), 1.0);
  w.add_box({3.0, 0.0, 0.25}, {0.5, 0.5, 0.5}, 0.0,
            w.add_texture(make_solid_texture(cv::Vec3b(40, 180, 60))), 1.0);
  return w;
}

// The sun behind the box as seen from the origin (azimuth 0 = towards +x), 30 deg up: the box's
// shadow lies on the floor between the box and the camera, x in [3 - 0.25 - 0.5 / tan 30, 2.75].
Sun low_sun() {
  Sun s;
  s.shadows = true;
  s.azimuth_deg = 0.0;
  s.elevation_deg = 30.0;
  s.ambient = 0.45;
  return s;
}

// The camera 1 m up at the origin looking along +x, pitched down 0.3 rad.
Eigen::Isometry3d camera() {
  return geometry::make_isometry(geometry::rot_y(0.3) * geometry::body_R_optical(),
                                 Eigen::Vector3d(0.0, 0.0, 1.0));
}

// The pixel where the floor point (x, y, 0) appears.
cv::Point pixel_of(const camera::PinholeCamera& cam, double x, double y) {
  const Eigen::Vector3d p = camera().inverse() * Eigen::Vector3d(x, y, 0.0);
  const Eigen::Vector2d uv = cam.project(p);
  return {static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))};
}

TEST(Shadows, TheFloorInABoxsShadowIsDarkerThanTheSameFloorLit) {
  const camera::PinholeCamera cam(camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240});
  const World world = box_world();
  RenderOptions lit_options;
  lit_options.sun = low_sun();
  Renderer unlit(cam), lit(cam, lit_options);
  cv::Mat plain, shaded;
  unlit.render(world, camera(), plain);
  lit.render(world, camera(), shaded);
  // In the shadow (x 2.2 m, between the box and the camera): ambient x grey.
  const cv::Point in_shadow = pixel_of(cam, 2.2, 0.0);
  ASSERT_EQ(plain.at<cv::Vec3b>(in_shadow), kGrey);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(shaded.at<cv::Vec3b>(in_shadow)[c], 0.45 * kGrey[c], 1.0) << c;
  // Beside the shadow (1 m to the side) and before it (x 1.5 m): lit, unchanged.
  for (const cv::Point p : {pixel_of(cam, 2.2, 1.0), pixel_of(cam, 1.5, 0.0)})
    EXPECT_EQ(shaded.at<cv::Vec3b>(p), kGrey) << p;
  // The box's face towards the camera looks away from the sun: in its own shadow.
  const Eigen::Vector2d face = cam.project(camera().inverse() * Eigen::Vector3d(2.75, 0.0, 0.25));
  const cv::Point f(static_cast<int>(face.x()), static_cast<int>(face.y()));
  EXPECT_LT(shaded.at<cv::Vec3b>(f)[1], plain.at<cv::Vec3b>(f)[1]);
  // Where the shadow map says so: shadowed just behind the box from the sun, lit beside it.
  const ShadowMap map(world, low_sun());
  EXPECT_FALSE(map.lit({2.2, 0.0, 0.0}));
  EXPECT_TRUE(map.lit({2.2, 1.0, 0.0}));
  EXPECT_TRUE(map.lit({3.6, 0.0, 0.0}));  // on the sun's side of the box
}

TEST(Shadows, OffRendersTheUnlitImageExactly) {
  const camera::PinholeCamera cam(camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240});
  const World world = box_world();
  RenderOptions off;
  off.sun = low_sun();
  off.sun.shadows = false;
  off.supersample = 2;
  RenderOptions plain_options;
  plain_options.supersample = 2;
  Renderer a(cam, plain_options), b(cam, off);
  cv::Mat ia, ib;
  a.render(world, camera(), ia);
  b.render(world, camera(), ib);
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
}

TEST(Shadows, BadSunIsAnError) {
  const camera::PinholeCamera cam(camera::Intrinsics{300, 300, 159.5, 119.5, 320, 240});
  RenderOptions o;
  o.sun = low_sun();
  o.sun.elevation_deg = 0.0;
  EXPECT_THROW(Renderer(cam, o), Error);
  o.sun.elevation_deg = 30.0;
  o.sun.ambient = 1.5;
  EXPECT_THROW(Renderer(cam, o), Error);
}

}  // namespace
}  // namespace visnav::sim
