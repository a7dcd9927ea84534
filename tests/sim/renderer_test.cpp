#include "visnav/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::sim {
namespace {

using camera::Distortion;
using camera::Intrinsics;
using camera::PinholeCamera;

/// Camera at `pos` looking along the body x axis after yaw (about z) and pitch (about y,
/// positive = looking down).
Eigen::Isometry3d camera_pose(const Eigen::Vector3d& pos, double yaw, double pitch) {
  return geometry::make_isometry(
      geometry::rot_z(yaw) * geometry::rot_y(pitch) * geometry::body_R_optical(), pos);
}

Intrinsics intrinsics(int w, int h, double f) {
  return {f, f, (w - 1) / 2.0 + 3.3, (h - 1) / 2.0 - 2.1, w, h};
}

struct Board {
  World world;
  std::vector<Eigen::Vector3d> inner_corners;  // world positions, 9 x 6
};

/// A 10 x 7 squares board (9 x 6 inner corners) with a white border, seen obliquely.
Board make_board() {
  Board b;
  constexpr int kSq = 10, kSqY = 7, kPx = 32, kBorderPx = 32;
  const int tex = b.world.add_texture(make_checkerboard_texture(kSq, kSqY, kPx, kBorderPx));
  const double sq_m = 0.06;
  const double w = kSq * sq_m + 2 * sq_m, h = kSqY * sq_m + 2 * sq_m;
  const Eigen::Vector3d n =
      geometry::rot_z(M_PI + 0.55) * geometry::rot_y(0.25) * Eigen::Vector3d::UnitX();
  b.world.add_plane({1.1, 0.05, 0.55}, n, Eigen::Vector3d::UnitZ(), w, h, tex);
  const auto& t0 = b.world.triangles()[0];
  const auto& t1 = b.world.triangles()[1];
  const Eigen::Vector3d tl = t0.p[0], tr = t0.p[1], bl = t1.p[2];
  const double tw = kSq * kPx + 2 * kBorderPx, th = kSqY * kPx + 2 * kBorderPx;
  for (int j = 0; j < kSqY - 1; ++j)
    for (int i = 0; i < kSq - 1; ++i) {
      const double u = (kBorderPx + (i + 1) * kPx) / tw, v = (kBorderPx + (j + 1) * kPx) / th;
      b.inner_corners.push_back(tl + u * (tr - tl) + v * (bl - tl));
    }
  return b;
}

struct CornerError {
  bool found = false;
  double max_px = 0.0;         // worst corner
  Eigen::Vector2d mean{0, 0};  // mean (detected - true): a systematic shift
};

/// Detected sub-pixel chessboard corners against the projected truth. `blur_sigma` > 0 blurs the
/// grey image first: cornerSubPix's gradient estimator itself is off by up to ~0.15 px on sharp,
/// exactly area-sampled edges (measured: the same at 8 x 8 supersampling), while a mild optical
/// blur like a real lens's brings it to a few hundredths.
CornerError corner_error(const cv::Mat& bgr, const PinholeCamera& cam,
                         const Eigen::Isometry3d& world_T_camera,
                         const std::vector<Eigen::Vector3d>& truth, double blur_sigma) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  CornerError e;
  std::vector<cv::Point2f> found;
  if (!cv::findChessboardCorners(grey, {9, 6}, found,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return e;
  if (blur_sigma > 0) cv::GaussianBlur(grey, grey, {0, 0}, blur_sigma);
  cv::cornerSubPix(grey, found, {4, 4}, {-1, -1},
                   {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4});
  e.found = true;
  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  for (const auto& X : truth) {
    const Eigen::Vector2d px = cam.project(camera_T_world * X);
    double best = 1e9;
    Eigen::Vector2d d(0, 0);
    for (const auto& f : found) {
      const Eigen::Vector2d di(f.x - px.x(), f.y - px.y());
      if (di.norm() < best) {
        best = di.norm();
        d = di;
      }
    }
    e.max_px = std::max(e.max_px, best);
    e.mean += d / static_cast<double>(truth.size());
  }
  return e;
}

struct CornerCase {
  int width, height, supersample;
  bool distorted;
};

class CheckerboardCorners : public ::testing::TestWithParam<CornerCase> {};

TEST_P(CheckerboardCorners, LandWhereProjectionPutsThem) {
  const CornerCase c = GetParam();
  Distortion d;
  if (c.distorted) d.k = {-0.28, 0.09, 0.0008, -0.0005, 0.0};
  const PinholeCamera cam(intrinsics(c.width, c.height, 0.9 * c.width), d);
  RenderOptions opt;
  opt.supersample = c.supersample;
  Renderer r(cam, opt);
  const Board b = make_board();
  for (const auto& pose :
       {camera_pose({0.0, 0.0, 0.5}, 0.02, -0.03), camera_pose({0.15, -0.12, 0.62}, 0.12, 0.08)}) {
    cv::Mat img;
    r.render(b.world, pose, img);
    ASSERT_EQ(img.size(), cv::Size(c.width, c.height));
    const CornerError sharp = corner_error(img, cam, pose, b.inner_corners, 0.0);
    const CornerError blurred = corner_error(img, cam, pose, b.inner_corners, 1.2);
    ASSERT_TRUE(sharp.found && blurred.found) << "board not detected";
    const std::string what = ::testing::PrintToString(c.width) + "x" +
                             ::testing::PrintToString(c.height) +
                             " ss=" + ::testing::PrintToString(c.supersample) +
                             " distorted=" + ::testing::PrintToString(c.distorted);
    EXPECT_LT(blurred.max_px, 0.1) << what;
    std::printf("%s: max %.3f px (sharp %.3f px), mean shift %.4f px\n", what.c_str(),
                blurred.max_px, sharp.max_px, sharp.mean.norm());
    EXPECT_LT(sharp.max_px, 0.2) << what;
    EXPECT_LT(sharp.mean.norm(), 0.02) << what;  // no systematic offset (e.g. half a pixel)
  }
}

INSTANTIATE_TEST_SUITE_P(
    Renderer, CheckerboardCorners,
    ::testing::Values(CornerCase{320, 240, 1, false}, CornerCase{640, 480, 1, false},
                      CornerCase{320, 240, 2, false}, CornerCase{640, 480, 2, false},
                      CornerCase{320, 240, 1, true}, CornerCase{640, 480, 1, true},
                      CornerCase{320, 240, 2, true}));

TEST(Renderer, DepthEqualsAnalyticPlaneDepth) {
  const PinholeCamera cam(intrinsics(320, 240, 280.0));
  const Board b = make_board();
  const auto& t0 = b.world.triangles()[0];
  const auto& t1 = b.world.triangles()[1];
  for (int ss : {1, 3}) {
    RenderOptions opt;
    opt.supersample = ss;
    Renderer r(cam, opt);
    const Eigen::Isometry3d pose = camera_pose({0.1, -0.05, 0.45}, 0.1, -0.08);
    cv::Mat img, depth;
    r.render(b.world, pose, img, nullptr, &depth);
    ASSERT_EQ(depth.type(), CV_32F);
    ASSERT_EQ(depth.size(), img.size());
    // The board plane in the optical frame.
    const Eigen::Isometry3d c_T_w = pose.inverse();
    const Eigen::Vector3d o = c_T_w * t0.p[0];
    const Eigen::Vector3d ex = c_T_w * t0.p[1] - o, ey = c_T_w * t1.p[2] - o;
    const Eigen::Vector3d n = ex.cross(ey).normalized();
    int inside = 0, outside = 0;
    for (int y = 0; y < 240; ++y)
      for (int x = 0; x < 320; ++x) {
        const Eigen::Vector3d ray = cam.unproject({x, y});
        const double z = n.dot(o) / n.dot(ray);
        const Eigen::Vector3d P = z * ray - o;
        const double u = P.dot(ex) / ex.squaredNorm(), v = P.dot(ey) / ey.squaredNorm();
        const double m = 0.01;  // about 1.5 px of margin around the board's outline
        const float d = depth.at<float>(y, x);
        if (u > m && u < 1 - m && v > m && v < 1 - m) {
          ++inside;
          ASSERT_NEAR(d, z, 2e-5 * z) << "pixel " << x << "," << y << " ss=" << ss;
        } else if (u < -m || u > 1 + m || v < -m || v > 1 + m) {
          ++outside;
          ASSERT_TRUE(std::isinf(d)) << "pixel " << x << "," << y << " ss=" << ss;
        }
      }
    EXPECT_GT(inside, 5000);
    EXPECT_GT(outside, 5000);
  }
}

/// Colour of the first surface hit by a ray in an axis-aligned room [-L, L]^2 x [0, H] with a
/// floor (colour 0), walls at x = +-L (1, 2) and y = +-L (3, 4) and no ceiling (background).
int room_hit(const Eigen::Vector3d& c, const Eigen::Vector3d& d, double L, double H) {
  double best = 1e300;
  int id = -1;
  auto consider = [&](double t, int k) {
    if (t <= 1e-9 || t >= best) return;
    const Eigen::Vector3d p = c + t * d;
    if (p.z() < -1e-9 || p.z() > H + 1e-9 || std::abs(p.x()) > L + 1e-9 ||
        std::abs(p.y()) > L + 1e-9)
      return;
    best = t;
    id = k;
  };
  if (d.z() != 0) consider(-c.z() / d.z(), 0);
  if (d.x() != 0) consider((L - c.x()) / d.x(), 1), consider((-L - c.x()) / d.x(), 2);
  if (d.y() != 0) consider((L - c.y()) / d.y(), 3), consider((-L - c.y()) / d.y(), 4);
  return id;
}

TEST(Renderer, NearPlaneClippingFloorAndWallsAroundTheCamera) {
  // A camera standing on the floor, close to a wall: floor and walls extend far behind it.
  const cv::Vec3b colours[5] = {{90, 90, 90}, {0, 0, 200}, {0, 200, 0}, {200, 0, 0}, {0, 200, 200}};
  const double L = 4.0, H = 2.5;
  World w;
  w.add_floor({2 * L, 2 * L}, w.add_texture(make_solid_texture(colours[0])), 1.0);
  // Wall textures in add_walls order: x = min (id 2), x = max (1), y = min (4), y = max (3).
  const int ids[4] = {2, 1, 4, 3};
  const double wall_x[4] = {-L, L, 0, 0}, wall_y[4] = {0, 0, -L, L};
  const Eigen::Vector3d normals[4] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                      Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
  for (int k = 0; k < 4; ++k)
    w.add_plane({wall_x[k], wall_y[k], H / 2}, normals[k], Eigen::Vector3d::UnitZ(), 2 * L, H,
                w.add_texture(make_solid_texture(colours[ids[k]])));
  const PinholeCamera cam(intrinsics(320, 240, 220.0));
  Renderer r(cam);
  struct View {
    Eigen::Vector3d pos;
    double yaw, pitch;
  };
  for (const View& v : {View{{3.85, 0.3, 0.2}, 0.35, 0.0}, View{{0.0, -3.9, 0.08}, 1.2, 0.4},
                        View{{-3.7, 3.7, 1.0}, 2.3, -0.5}, View{{0, 0, 0.3}, 0.0, 0.0}}) {
    const Eigen::Isometry3d pose = camera_pose(v.pos, v.yaw, v.pitch);
    cv::Mat img;
    r.render(w, pose, img);
    int bad = 0;
    for (int y = 0; y < 240; ++y)
      for (int x = 0; x < 320; ++x) {
        const Eigen::Vector3d d = pose.linear() * cam.unproject({x, y});
        const int id = room_hit(v.pos, d, L, H);
        const cv::Vec3b expect = id < 0 ? r.options().background : colours[id];
        bad += img.at<cv::Vec3b>(y, x) != expect;
      }
    std::printf("clipping view: %d of %d pixels differ from ray casting\n", bad, 320 * 240);
    // Only pixels straddling an edge between two surfaces may differ.
    EXPECT_LT(bad, 100) << "view at " << v.pos.transpose();
  }
}

TEST(Renderer, FloorOnlySceneSplitsAtTheHorizon) {
  World w;
  const cv::Vec3b grey{100, 110, 120};
  w.add_floor({400, 400}, w.add_texture(make_solid_texture(grey)), 2.0);
  const PinholeCamera cam(intrinsics(320, 240, 250.0));
  Renderer r(cam);
  cv::Mat img;
  r.render(w, camera_pose({0, 0, 0.3}, 0.4, 0.0), img);
  const double horizon = cam.intrinsics().cy;
  for (int y = 0; y < 240; ++y) {
    if (std::abs(y - horizon) < 2.0) continue;  // floor edge at 200 m: < 1 px below horizon
    const cv::Vec3b expect = y < horizon ? r.options().background : grey;
    for (int x = 0; x < 320; ++x) ASSERT_EQ(img.at<cv::Vec3b>(y, x), expect) << x << "," << y;
  }
}

World poster_world(const Eigen::Vector3d& centre, const Motion& motion) {
  World w;
  w.add_floor({20, 20}, w.add_texture(make_grass_texture(3)), 1.0);
  w.add_poster(centre, M_PI, 0.3, 0.05, {0, 0, 220}, motion);
  return w;
}

cv::Point2d red_centroid(const cv::Mat& img) {
  cv::Mat mask;
  cv::inRange(img, cv::Scalar(0, 0, 150), cv::Scalar(60, 60, 255), mask);
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(Renderer, MovingPosterIsDrawnAtItsPoseAtTheFrameTime) {
  const PinholeCamera cam(intrinsics(160, 120, 150.0));
  Renderer r(cam, {.supersample = 2});
  const Eigen::Isometry3d pose = camera_pose({0, 0, 1.0}, 0.0, 0.0);
  Motion m;
  m.velocity = {0.0, 0.1};
  m.amplitude = {0.2, 0.0};
  m.period_s = 8.0;
  const World moving = poster_world({2.0, 0.0, 1.0}, m);
  cv::Mat at0, at2, shifted, still;
  r.render(moving, pose, at0, nullptr, nullptr, 0.0);
  r.render(moving, pose, at2, nullptr, nullptr, 2.0);
  // At t = 2 s: 0.2 m along y, and the sinusoid's peak (0.2 m) along x, away from the camera.
  r.render(poster_world({2.2, 0.2, 1.0}, Motion{}), pose, shifted);
  r.render(poster_world({2.0, 0.0, 1.0}, Motion{}), pose, still);
  // At t = 0 the moving poster is where it was built: the same image, bit for bit.
  EXPECT_EQ(cv::norm(at0, still, cv::NORM_INF), 0.0);
  // At t = 2 the image is that of a poster built at the displaced pose (up to the rounding of
  // R (p + d) + t against R p' + t on a few edge pixels).
  cv::Mat diff;
  cv::absdiff(at2, shifted, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_LE(cv::countNonZero(diff > 2), 3);
  const cv::Point2d c0 = red_centroid(at0), c2 = red_centroid(at2), cs = red_centroid(shifted);
  EXPECT_NEAR(c2.x, cs.x, 0.02);
  EXPECT_NEAR(c2.y, cs.y, 0.02);
  // Control: it did move (to the left in the image, +y world is -u), by about f * 0.2 / 2.2.
  EXPECT_LT(c2.x, c0.x - 10.0);
  // A static world ignores the time: bit for bit the same at any t.
  const World fixed = poster_world({2.0, 0.0, 1.0}, Motion{});
  cv::Mat late;
  r.render(fixed, pose, late, nullptr, nullptr, 123.0);
  EXPECT_EQ(cv::norm(late, still, cv::NORM_INF), 0.0);
  EXPECT_THROW(r.render(fixed, pose, late, nullptr, nullptr, std::nan("")), Error);
}

TEST(Renderer, EmptyWorldRendersBackgroundAndInfiniteDepth) {
  const PinholeCamera cam(intrinsics(64, 48, 50.0));
  RenderOptions opt;
  opt.background = {1, 2, 3};
  Renderer r(cam, opt);
  cv::Mat img, depth;
  r.render(World{}, Eigen::Isometry3d::Identity(), img, nullptr, &depth);
  ASSERT_EQ(img.size(), cv::Size(64, 48));
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      ASSERT_EQ(img.at<cv::Vec3b>(y, x), cv::Vec3b(1, 2, 3));
      ASSERT_TRUE(std::isinf(depth.at<float>(y, x)));
    }
}

TEST(Renderer, NoiseIsDeterministicForASeed) {
  World w;
  w.add_plane({2, 0, 0}, -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), 10, 10,
              w.add_texture(make_solid_texture({128, 128, 128})));
  RenderOptions opt;
  opt.noise_sigma = 4.0;
  Renderer r(PinholeCamera(intrinsics(160, 120, 100.0)), opt);
  const Eigen::Isometry3d pose = camera_pose({0, 0, 0}, 0, 0);
  cv::Mat a, b, c, clean;
  Rng r1(5), r2(5), r3(6);
  r.render(w, pose, a, &r1);
  r.render(w, pose, b, &r2);
  r.render(w, pose, c, &r3);
  r.render(w, pose, clean);  // no Rng: no noise
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  cv::Mat diff;
  a.convertTo(diff, CV_32F);
  clean.convertTo(clean, CV_32F);
  diff -= clean;
  cv::Scalar mean, sd;
  cv::meanStdDev(diff.reshape(1), mean, sd);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
  EXPECT_NEAR(sd[0], 4.0, 0.4);  // rounding to integers adds ~1/12 variance
  // The next frame from the same stream differs (fresh noise every frame).
  cv::Mat a2;
  r.render(w, pose, a2, &r1);
  EXPECT_GT(cv::norm(a, a2, cv::NORM_INF), 0.0);
}

TEST(Renderer, MipmapsRemoveAliasingAtDistance) {
  // A fine checkerboard floor (4 cm squares) seen from 0.5 m height: beyond ~8 m a pixel covers
  // many squares. Small camera moves make point sampling flicker; mipmapping averages.
  World w;
  w.add_floor({200, 200},
              w.add_texture(make_checkerboard_texture(2, 2, 8, 0, {0, 0, 0}, {255, 255, 255},
                                                      {0, 0, 0}, Wrap::kRepeat)),
              0.08);
  const PinholeCamera cam(intrinsics(320, 240, 300.0));
  // Rows seeing the floor between 8 m and 30 m.
  const double cy = cam.intrinsics().cy;
  const int row0 = static_cast<int>(std::ceil(cy + 300.0 * 0.5 / 30.0));
  const int row1 = static_cast<int>(std::floor(cy + 300.0 * 0.5 / 8.0));
  const cv::Rect roi(0, row0, 320, row1 - row0 + 1);
  double flicker[2], mean_error[2];
  for (int mip = 0; mip < 2; ++mip) {
    RenderOptions opt;
    opt.mipmaps = mip == 1;
    Renderer r(cam, opt);
    std::vector<cv::Mat> frames;
    double mean_sum = 0.0;
    for (int k = 0; k < 8; ++k) {
      cv::Mat img, grey;
      r.render(w, camera_pose({0.013 * k, 0.007 * k, 0.5}, 0.3, 0.0), img);
      cv::cvtColor(img(roi), grey, cv::COLOR_BGR2GRAY);
      grey.convertTo(grey, CV_32F);
      mean_sum += cv::mean(grey)[0] / 8.0;
      frames.push_back(grey);
    }
    // Mean over pixels of the temporal standard deviation.
    cv::Mat sum = cv::Mat::zeros(roi.size(), CV_32F), sq = sum.clone();
    for (const auto& f : frames) {
      sum += f;
      sq += f.mul(f);
    }
    cv::Mat var = sq / 8.0 - (sum / 8.0).mul(sum / 8.0);
    cv::Mat sd;
    cv::sqrt(cv::max(var, 0.0), sd);
    flicker[mip] = cv::mean(sd)[0];
    mean_error[mip] = std::abs(mean_sum - 127.5);
  }
  EXPECT_LT(mean_error[1], 8.0);
  EXPECT_GT(flicker[0], 40.0);  // point sampling: pixels jump between black and white
  EXPECT_LT(flicker[1], 0.2 * flicker[0]);
  std::printf("flicker without mipmaps %.1f, with %.1f; mean error %.1f / %.1f\n", flicker[0],
              flicker[1], mean_error[0], mean_error[1]);
}

TEST(Renderer, SupersamplingAndDistortionKeepTheImageSize) {
  Distortion d;
  d.k = {-0.2, 0.05, 0, 0, 0};
  for (int ss : {1, 2, 3}) {
    RenderOptions opt;
    opt.supersample = ss;
    Renderer r(PinholeCamera(intrinsics(97, 61, 80.0), d), opt);
    const Board b = make_board();
    cv::Mat img, depth;
    r.render(b.world, camera_pose({0, 0, 0.5}, 0, 0), img, nullptr, &depth);
    EXPECT_EQ(img.size(), cv::Size(97, 61));
    EXPECT_EQ(depth.size(), cv::Size(97, 61));
    EXPECT_GE(r.raster_intrinsics().width, 97 * ss);  // barrel: the raster covers a wider view
  }
}

TEST(Renderer, RejectsBadOptions) {
  const PinholeCamera cam(intrinsics(64, 48, 50.0));
  auto bad = [&](auto edit) {
    RenderOptions o;
    edit(o);
    EXPECT_THROW(Renderer(cam, o), Error);
  };
  bad([](RenderOptions& o) { o.supersample = 0; });
  bad([](RenderOptions& o) { o.supersample = 9; });
  bad([](RenderOptions& o) { o.noise_sigma = -1; });
  bad([](RenderOptions& o) { o.near_m = 0; });
  bad([](RenderOptions& o) { o.far_m = o.near_m; });
  bad([](RenderOptions& o) { o.far_m = std::nan(""); });
  EXPECT_THROW(PinholeCamera(intrinsics(0, 48, 50.0)), Error);
  EXPECT_THROW(PinholeCamera(intrinsics(64, -1, 50.0)), Error);
  Renderer r(cam);
  cv::Mat img;
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_THROW(r.render(World{}, nan_pose, img), Error);
}

}  // namespace
}  // namespace visnav::sim
