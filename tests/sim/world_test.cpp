#include "visnav/sim/world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/sim/range_finder.hpp"

namespace visnav::sim {
namespace {

TEST(Texture, SamplesTexelCentresExactlyAndBuildsMipmaps) {
  const Texture t = make_checkerboard_texture(4, 2, 8, 0, {0, 0, 0}, {255, 255, 255});
  ASSERT_EQ(t.width(), 32);
  ASSERT_EQ(t.height(), 16);
  ASSERT_EQ(t.level_count(), 6);  // 32x16 .. 1x1
  EXPECT_EQ(t.width(5), 1);
  // Texel (i, j) centre at ((i + 0.5) / W, (j + 0.5) / H).
  EXPECT_EQ(t.sample(3.5 / 32, 3.5 / 16)[0], 0.0f);
  EXPECT_EQ(t.sample(8.5 / 32, 3.5 / 16)[0], 255.0f);
  // Half way between texel 7 (black) and 8 (white): the edge.
  EXPECT_NEAR(t.sample(8.0 / 32, 3.5 / 16)[0], 127.5f, 0.6f);
  // The coarsest level is the mean.
  EXPECT_NEAR(t.sample(0.5, 0.5, 5)[0], t.mean()[0], 1.0);
  EXPECT_NEAR(t.mean()[0], 127.5, 1e-9);
}

TEST(Texture, RepeatWrapsAndClampHolds) {
  cv::Mat img(1, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  img.at<cv::Vec3b>(0, 3) = {200, 200, 200};
  const Texture rep = Texture::from_image(img, Wrap::kRepeat);
  const Texture cl = Texture::from_image(img, Wrap::kClamp);
  EXPECT_NEAR(rep.sample(1.0, 0.5)[0], 100.0f, 0.6f);     // between texel 3 and texel 0
  EXPECT_NEAR(rep.sample(-0.125, 0.5)[0], 200.0f, 0.6f);  // texel 3 of the previous tile
  EXPECT_NEAR(cl.sample(1.0, 0.5)[0], 200.0f, 0.6f);
  EXPECT_NEAR(cl.sample(-3.0, 0.5)[0], 0.0f, 0.6f);
}

TEST(Texture, ProceduralTexturesAreDeterministicPerSeed) {
  auto same = [](const Texture& a, const Texture& b) {
    return cv::norm(a.levels[0], b.levels[0], cv::NORM_INF) == 0.0;
  };
  EXPECT_TRUE(same(make_feature_texture(1, 128), make_feature_texture(1, 128)));
  EXPECT_FALSE(same(make_feature_texture(1, 128), make_feature_texture(2, 128)));
  EXPECT_TRUE(same(make_brick_texture(1, 64), make_brick_texture(1, 64)));
  EXPECT_FALSE(same(make_brick_texture(1, 64), make_brick_texture(2, 64)));
  EXPECT_TRUE(same(make_grass_texture(1, 64), make_grass_texture(1, 64)));
  EXPECT_FALSE(same(make_grass_texture(1, 64), make_grass_texture(2, 64)));
  EXPECT_THROW(make_feature_texture(1, 4), Error);
  EXPECT_THROW(make_checkerboard_texture(0, 3), Error);
  EXPECT_THROW(make_poster_texture({0, 0, 255}, 0, 4), Error);
  EXPECT_THROW(load_texture("/nonexistent/texture.png"), Error);
  EXPECT_THROW(Texture::from_image(cv::Mat()), Error);
}

TEST(Texture, FeatureTextureIsRichInFeatures) {
  const Texture t = make_feature_texture(11, 512);
  cv::Mat grey;
  cv::cvtColor(t.levels[0], grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> kp;
  cv::ORB::create(2000)->detect(grey, kp);
  EXPECT_GT(kp.size(), 1000u);
  // The grass texture, by contrast, is smooth noise.
  cv::cvtColor(make_grass_texture(11, 512).levels[0], grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> kp_grass;
  cv::ORB::create(2000)->detect(grey, kp_grass);
  EXPECT_LT(kp_grass.size(), kp.size());
}

TEST(World, BuildersCountTrianglesAndKeepMeshes) {
  World w;
  const int tex = w.add_texture(make_solid_texture({1, 2, 3}));
  EXPECT_EQ(w.mesh_triangle_count(w.add_floor({10, 8}, tex, 1.0)), 2);
  EXPECT_EQ(w.mesh_triangle_count(w.add_walls({-5, -4}, {5, 4}, 2.5, tex, 1.0)), 8);
  EXPECT_EQ(w.mesh_triangle_count(w.add_box({1, 1, 0.5}, {1, 1, 1}, 0.3, tex)), 12);
  EXPECT_EQ(w.mesh_triangle_count(w.add_cylinder({0, 0, 0}, 0.3, 1.0, 12, tex)), 36);
  EXPECT_EQ(w.triangle_count(), 58);
  EXPECT_EQ(w.mesh_count(), 4);
  for (const auto& t : w.triangles()) EXPECT_EQ(t.texture, tex);
  // Walls face into the room: the normal of each wall triangle points towards the centre.
  const Mesh walls = w.meshes()[1];
  for (int i = walls.first_triangle; i < walls.first_triangle + walls.triangle_count; ++i) {
    const auto& p = w.triangles()[i].p;
    const Eigen::Vector3d n = (p[2] - p[0]).cross(p[1] - p[0]);  // front: corners clockwise
    const Eigen::Vector3d c = (p[0] + p[1] + p[2]) / 3;
    EXPECT_LT(n.dot(c - Eigen::Vector3d(0, 0, 1.25)), 0.0);
  }
  // Box vertices are at half the size from the centre along the rotated axes.
  const Mesh box = w.meshes()[2];
  for (int i = box.first_triangle; i < box.first_triangle + box.triangle_count; ++i)
    for (const auto& p : w.triangles()[i].p)
      EXPECT_NEAR((p - Eigen::Vector3d(1, 1, 0.5)).norm(), std::sqrt(0.75), 1e-12);
  EXPECT_EQ(w.add_landmark({1, 2, 3}), 0);
  EXPECT_EQ(w.add_landmark({4, 5, 6}), 1);
  EXPECT_EQ(w.landmarks()[1].position, Eigen::Vector3d(4, 5, 6));
}

TEST(World, PosterCornersAreTheColouredSquare) {
  World w;
  const Poster p = w.add_poster({2.0, 0.5, 1.0}, M_PI, 0.3, 0.05, {0, 0, 255});
  ASSERT_EQ(w.posters().size(), 1u);
  EXPECT_EQ(w.mesh_triangle_count(p.mesh), 2);
  EXPECT_NEAR(p.border_m, 0.05, 0.3 / 128);
  EXPECT_TRUE(p.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  // The poster faces -x, so a viewer in front of it (x < 2) looking along +x has their right
  // hand at -y.
  EXPECT_TRUE(p.corners[0].isApprox(Eigen::Vector3d(2.0, 0.65, 1.15)));  // top-left
  EXPECT_TRUE(p.corners[1].isApprox(Eigen::Vector3d(2.0, 0.35, 1.15)));  // top-right
  EXPECT_TRUE(p.corners[2].isApprox(Eigen::Vector3d(2.0, 0.35, 0.85)));  // bottom-right
  EXPECT_TRUE(p.corners[3].isApprox(Eigen::Vector3d(2.0, 0.65, 0.85)));  // bottom-left
  // The texture's coloured square maps exactly onto the corners: uv of corner 0.
  const auto& tri = w.triangles()[w.meshes()[p.mesh].first_triangle];
  const Texture& tex = w.texture(tri.texture);
  const double total = 0.3 + 2 * p.border_m;
  const double u = (tri.p[0] - p.corners[0]).norm() / std::sqrt(2.0) / total;
  const int border_px = (tex.width() - 128) / 2;
  EXPECT_NEAR(u * tex.width(), border_px, 1e-9);
}

TEST(World, MovingPosterPoseAtTime) {
  Motion m;
  m.velocity = {0.1, -0.05};
  m.amplitude = {0.0, 0.2};
  m.period_s = 4.0;
  m.start_s = 1.0;
  m.stop_s = 5.0;
  World w;
  const Poster p = w.add_poster({2.0, 0.5, 1.0}, M_PI, 0.3, 0.05, {0, 0, 255}, m);
  EXPECT_TRUE(w.has_motion());
  // Before start and at start: where it was built.
  EXPECT_EQ(p.corners_at(0.0), p.corners);
  EXPECT_EQ(p.corners_at(1.0), p.corners);
  // One second in: v * 1 s plus a quarter period of the sinusoid (its peak).
  const Eigen::Vector3d d2(0.1, -0.05 + 0.2, 0.0);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(p.corners_at(2.0)[k].isApprox(p.corners[k] + d2));
  EXPECT_TRUE(w.mesh_offset(p.mesh, 2.0).isApprox(d2));
  // After stop_s it stays at the pose of stop_s (4 s of motion, a whole period).
  const Eigen::Vector3d d_end(0.4, -0.2, 0.0);
  EXPECT_TRUE(w.mesh_offset(p.mesh, 5.0).isApprox(d_end, 1e-12));
  EXPECT_TRUE(w.mesh_offset(p.mesh, 50.0).isApprox(d_end, 1e-12));
  EXPECT_LT((p.corners_at(9.0)[2] - (p.corners[2] + d_end)).norm(), 1e-12);
  // A static poster in the same world does not move; nor does any other mesh.
  const Poster q = w.add_poster({2.0, -0.5, 1.0}, M_PI, 0.3, 0.05, {255, 0, 0});
  EXPECT_EQ(q.corners_at(3.0), q.corners);
  EXPECT_EQ(w.mesh_offset(q.mesh, 3.0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(World().has_motion());
  // A zero motion is no motion.
  World s;
  s.add_poster({2.0, 0.5, 1.0}, M_PI, 0.3, 0.05, {0, 0, 255}, Motion{});
  EXPECT_FALSE(s.has_motion());
}

TEST(World, RejectsBadMotion) {
  World w;
  Motion m;
  m.amplitude = {0.1, 0.0};  // a sinusoid without a period
  EXPECT_THROW(w.add_poster({0, 0, 1}, 0, 0.2, 0.05, {0, 0, 255}, m), Error);
  m.period_s = 2.0;
  m.stop_s = -1.0;  // before start
  EXPECT_THROW(w.add_poster({0, 0, 1}, 0, 0.2, 0.05, {0, 0, 255}, m), Error);
  m.stop_s = 3.0;
  m.velocity = {std::nan(""), 0.0};
  EXPECT_THROW(w.add_poster({0, 0, 1}, 0, 0.2, 0.05, {0, 0, 255}, m), Error);
  EXPECT_EQ(w.triangle_count(), 0);                // checked before anything is added
  EXPECT_THROW(w.set_motion(0, Motion{}), Error);  // no such mesh
}

TEST(World, RejectsBadInput) {
  World w;
  const int tex = w.add_texture(make_solid_texture({1, 2, 3}));
  EXPECT_THROW(w.add_plane({0, 0, 0}, {0, 0, 1}, {0, 0, 1}, 1, 1, tex), Error);  // up || normal
  EXPECT_THROW(w.add_plane({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0, 1, tex), Error);
  EXPECT_THROW(w.add_plane({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 1, -1, tex), Error);
  EXPECT_THROW(w.add_plane({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 1, 1, tex + 1), Error);
  EXPECT_THROW(w.add_box({0, 0, 0}, {1, 0, 1}, 0, tex), Error);
  EXPECT_THROW(w.add_floor({10, 10}, tex, 0.0), Error);
  EXPECT_THROW(w.add_walls({0, 0}, {0, 5}, 2, tex, 1), Error);
  EXPECT_THROW(w.add_cylinder({0, 0, 0}, 1, 1, 2, tex), Error);
  EXPECT_THROW(w.add_poster({0, 0, 1}, 0, -0.2, 0.05, {0, 0, 255}), Error);
  EXPECT_THROW(w.add_landmark({std::nan(""), 0, 0}), Error);
  EXPECT_THROW(w.texture(7), Error);
  EXPECT_EQ(w.triangle_count(), 0);
}

TEST(RangeFinder, DistanceToTheFirstSurfaceAlongTheBeam) {
  World w;
  const Poster p = w.add_poster({2.0, 0.0, 0.3}, M_PI, 0.2, 0.05, {0, 0, 255});
  w.add_plane({5.0, 0.0, 0.3}, {-1, 0, 0}, {0, 0, 1}, 4.0, 2.0,
              w.add_texture(make_solid_texture({90, 90, 90})));
  // Straight at the poster from 0.5 m: 1.5 m; beside it the wall at 5 m; behind, nothing.
  EXPECT_NEAR(*cast_ray(w, {0.5, 0.0, 0.3}, {1, 0, 0}), 1.5, 1e-12);
  EXPECT_NEAR(*cast_ray(w, {0.5, 0.02, 0.31}, {2, 0, 0}), 1.5, 1e-12);
  EXPECT_NEAR(*cast_ray(w, {0.5, 0.8, 0.3}, {1, 0, 0}), 4.5, 1e-12);
  EXPECT_FALSE(cast_ray(w, {0.5, 0.0, 0.3}, {-1, 0, 0}).has_value());
  // Oblique: the beam's length, not its x component.
  const double d = *cast_ray(w, {0.5, -0.05, 0.3}, {1.5, 0.1, 0.0});
  EXPECT_NEAR(d, std::hypot(1.5, 0.1), 1e-9);
  EXPECT_THROW(cast_ray(w, {0, 0, 0}, {0, 0, 0}), visnav::Error);
  (void)p;
}

/// A perception that finds four points in every frame whose image is not empty.
class FourPoints : public vision::Perception {
 public:
  vision::Observation process(const camera::Frame& frame) override {
    vision::Observation o;
    o.stamp = frame.stamp;
    o.valid = !frame.image.empty();
    if (o.valid) o.points.assign(4, Eigen::Vector2d(1, 2));
    return o;
  }
};

/// A camera at `origin` whose optical axis points along world `axis_x_sign` * x.
Eigen::Isometry3d camera_facing_x(const Eigen::Vector3d& origin, double axis_x_sign) {
  Eigen::Matrix3d r;
  r.col(2) = Eigen::Vector3d(axis_x_sign, 0, 0);   // optical z: forward
  r.col(0) = Eigen::Vector3d(0, -axis_x_sign, 0);  // optical x: right
  r.col(1) = Eigen::Vector3d(0, 0, -1);            // optical y: down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = origin;
  return t;
}

TEST(RangeFinderPerception, GivesEveryPointTheAxisRange) {
  World w;
  w.add_plane({2.0, 0.0, 0.3}, {-1, 0, 0}, {0, 0, 1}, 4.0, 2.0,
              w.add_texture(make_solid_texture({90, 90, 90})));
  Eigen::Isometry3d pose = camera_facing_x({0.5, 0.0, 0.3}, 1.0);
  RangeFinderPerception p(
      std::make_unique<FourPoints>(), w, [&] { return pose; }, [] { return 0.0; }, /*noise_m=*/0.0,
      Rng(1));
  camera::Frame f;
  f.image = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  vision::Observation o = p.process(f);
  ASSERT_TRUE(o.valid);
  ASSERT_EQ(o.depths.size(), 4u);
  for (double d : o.depths) EXPECT_NEAR(d, 1.5, 1e-12);
  EXPECT_NEAR(*axis_range(w, pose, 0.0), 1.5, 1e-12);
  // Facing away: no echo, so no depths (the controller falls back to the desired ones).
  pose = camera_facing_x({0.5, 0.0, 0.3}, -1.0);
  o = p.process(f);
  EXPECT_TRUE(o.valid);
  EXPECT_TRUE(o.depths.empty());
  // An invalid observation passes through untouched.
  o = p.process(camera::Frame{});
  EXPECT_FALSE(o.valid);
  EXPECT_TRUE(o.depths.empty());
}

TEST(RangeFinderPerception, NoiseIsSeededAndSharedByThePoints) {
  World w;
  w.add_plane({2.0, 0.0, 0.3}, {-1, 0, 0}, {0, 0, 1}, 4.0, 2.0,
              w.add_texture(make_solid_texture({90, 90, 90})));
  const Eigen::Isometry3d pose = camera_facing_x({0.5, 0.0, 0.3}, 1.0);
  auto reading = [&](std::uint64_t seed) {
    RangeFinderPerception p(
        std::make_unique<FourPoints>(), w, [&] { return pose; }, [] { return 0.0; }, 0.01,
        Rng(seed));
    camera::Frame f;
    f.image = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
    return p.process(f).depths;
  };
  const auto a = reading(3), b = reading(3), c = reading(4);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a[0], c[0]);
  EXPECT_NE(a[0], 1.5);
  for (double d : a) EXPECT_EQ(d, a[0]);  // one beam: one reading for every corner
  EXPECT_NEAR(a[0], 1.5, 0.05);
}

}  // namespace
}  // namespace visnav::sim
