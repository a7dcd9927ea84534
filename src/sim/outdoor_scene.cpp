#include "visnav/sim/outdoor_scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/camera/calibration.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::sim {
namespace {

// Red ball texture: saturated red with darker mottling (so stereo finds some texture on it while
// hue-based detection still sees red).
Texture make_ball_texture(std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat img(64, 128, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double s = 0.6 + 0.4 * rng.uniform();
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(20 * s), cv::saturate_cast<uchar>(20 * s),
                    cv::saturate_cast<uchar>(230 * s));
    }
  return Texture::from_image(img, Wrap::kRepeat);
}

// Outdoor ground: the grass texture with multi-scale grain (pebbles, soil) on top, so that the
// ground has texture at every scale from a few millimetres up, as real terrain does; stereo
// matching on the smooth grass texture alone is poorly conditioned.
Texture make_ground_texture(std::uint64_t seed, int size_px) {
  cv::Mat img = make_grass_texture(seed, size_px).levels[0].clone();
  cv::Mat grain(img.size(), CV_32F, cv::Scalar(0));
  cv::RNG rng(seed);
  const double sigmas[] = {0.8, 2.5, 7.0};
  const double weights[] = {0.45, 0.35, 0.25};
  for (int k = 0; k < 3; ++k) {
    cv::Mat n(img.size(), CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(n, n, cv::Size(0, 0), sigmas[k], sigmas[k], cv::BORDER_REFLECT);
    cv::Scalar mean, stddev;
    cv::meanStdDev(n, mean, stddev);
    grain += n * (weights[k] / std::max(stddev[0], 1e-9));
  }
  for (int y = 0; y < img.rows; ++y) {
    auto* p = img.ptr<cv::Vec3b>(y);
    const float* g = grain.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      const double m = std::clamp(1.0 + 0.35 * g[x], 0.3, 1.8);
      for (int c = 0; c < 3; ++c) p[x][c] = cv::saturate_cast<std::uint8_t>(p[x][c] * m);
    }
  }
  return Texture::from_image(img, Wrap::kRepeat);
}

void add_sphere(World& world, const Eigen::Vector3d& c, double r, int texture) {
  const int nu = 24, nv = 12;
  std::vector<Triangle> tris;
  auto pt = [&](int i, int j) {
    const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
    return Eigen::Vector3d(c + r * Eigen::Vector3d(std::sin(th) * std::cos(ph),
                                                   std::sin(th) * std::sin(ph), std::cos(th)));
  };
  auto uv = [&](int i, int j) {
    return Eigen::Vector2d(static_cast<double>(i) / nu, static_cast<double>(j) / nv);
  };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      tris.push_back({{pt(i, j), pt(i + 1, j), pt(i + 1, j + 1)},
                      {uv(i, j), uv(i + 1, j), uv(i + 1, j + 1)},
                      texture,
                      0});
      tris.push_back({{pt(i, j), pt(i + 1, j + 1), pt(i, j + 1)},
                      {uv(i, j), uv(i + 1, j + 1), uv(i, j + 1)},
                      texture,
                      0});
    }
  world.add_triangles(tris);
}

}  // namespace

bool OutdoorObstacle::contains(double x, double y, double margin) const {
  const double dx = x - centre.x(), dy = y - centre.y();
  if (kind == Kind::kBox) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    return std::abs(lx) <= 0.5 * size.x() + margin && std::abs(ly) <= 0.5 * size.y() + margin;
  }
  return std::hypot(dx, dy) <= radius + margin;
}

double OutdoorScene::ground_height(double x, double y) const {
  const double a = options.roughness_m;
  return options.slope * x + a * (0.6 * std::sin(0.9 * x + 0.3) * std::cos(0.7 * y) +
                                  0.4 * std::sin(0.37 * x - 0.5 * y));
}

bool OutdoorScene::occupied(double x, double y, double margin) const {
  for (const auto& o : obstacles)
    if (o.contains(x, y, margin)) return true;
  return false;
}

double OutdoorScene::corridor_y(double x) const {
  return options.corridor_amplitude_m * std::sin(2 * M_PI * x / options.corridor_period_m);
}

namespace {

struct SceneTextures {
  int grass, bricks, features, ball;
};

// Ground: a heightfield mesh.
void add_ground(OutdoorScene& scene, int grass) {
  const OutdoorSceneOptions& o = scene.options;
  const int nx = static_cast<int>(std::ceil((o.max_xy.x() - o.min_xy.x()) / o.ground_cell_m));
  const int ny = static_cast<int>(std::ceil((o.max_xy.y() - o.min_xy.y()) / o.ground_cell_m));
  std::vector<Triangle> ground;
  ground.reserve(static_cast<std::size_t>(2 * nx * ny));
  auto vtx = [&](int i, int j) {
    const double x = o.min_xy.x() + i * o.ground_cell_m, y = o.min_xy.y() + j * o.ground_cell_m;
    return Eigen::Vector3d(x, y, scene.ground_height(x, y));
  };
  auto tuv = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(p.x() / o.texture_tile_m, p.y() / o.texture_tile_m);
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const auto a = vtx(i, j), b = vtx(i + 1, j), c = vtx(i + 1, j + 1), d = vtx(i, j + 1);
      ground.push_back({{a, b, c}, {tuv(a), tuv(b), tuv(c)}, grass, 0});
      ground.push_back({{a, c, d}, {tuv(a), tuv(c), tuv(d)}, grass, 0});
    }
  scene.world.add_triangles(ground);
}

// The given obstacles and the random ones, placed off the corridor and apart from the others.
std::vector<OutdoorObstacle> place_obstacles(const OutdoorScene& scene, Rng& rng) {
  const OutdoorSceneOptions& o = scene.options;
  std::vector<OutdoorObstacle> all = o.obstacles;
  for (int k = 0, tries = 0; k < o.random_obstacles && tries < 100 * (o.random_obstacles + 1);
       ++tries) {
    OutdoorObstacle ob;
    ob.kind = rng.uniform() < 0.5 ? OutdoorObstacle::Kind::kBox : OutdoorObstacle::Kind::kCylinder;
    ob.centre = {rng.uniform(o.min_xy.x() + 2, o.max_xy.x() - 2),
                 rng.uniform(o.min_xy.y() + 2, o.max_xy.y() - 2)};
    ob.size = {rng.uniform(0.4, 1.5), rng.uniform(0.4, 1.5)};
    ob.yaw = rng.uniform(-M_PI, M_PI);
    ob.radius = rng.uniform(0.2, 0.6);
    ob.height = rng.uniform(0.5, 1.8);
    const double extent = ob.kind == OutdoorObstacle::Kind::kBox ? 0.5 * ob.size.norm() : ob.radius;
    if (o.corridor_half_width_m > 0.0 && std::abs(ob.centre.y() - scene.corridor_y(ob.centre.x())) <
                                             o.corridor_half_width_m + extent)
      continue;
    bool overlap = false;
    for (const auto& other : all)
      if ((other.centre - ob.centre).norm() < extent + 1.2) overlap = true;
    if (overlap) continue;
    all.push_back(ob);
    ++k;
  }
  return all;
}

void add_obstacle(OutdoorScene& scene, const OutdoorObstacle& ob, const SceneTextures& tex,
                  Rng& rng) {
  const OutdoorSceneOptions& o = scene.options;
  World& w = scene.world;
  const double z0 = scene.ground_height(ob.centre.x(), ob.centre.y());
  // Sink the base below the lowest ground point of the footprint so nothing floats on a slope.
  const double r = ob.kind == OutdoorObstacle::Kind::kBox ? 0.5 * ob.size.norm() : ob.radius;
  const double sink = std::abs(o.slope) * r + 2.0 * o.roughness_m + 0.02;
  if (ob.kind == OutdoorObstacle::Kind::kBox) {
    const double h = ob.height + sink;
    w.add_box(Eigen::Vector3d(ob.centre.x(), ob.centre.y(), z0 + ob.height - 0.5 * h),
              Eigen::Vector3d(ob.size.x(), ob.size.y(), h), ob.yaw,
              rng.uniform() < 0.5 ? tex.bricks : tex.features, 0.5);
  } else if (ob.kind == OutdoorObstacle::Kind::kCylinder) {
    w.add_cylinder(Eigen::Vector3d(ob.centre.x(), ob.centre.y(), z0 - sink), ob.radius,
                   ob.height + sink, 24, tex.features);
  } else {
    add_sphere(w, Eigen::Vector3d(ob.centre.x(), ob.centre.y(), z0 + ob.radius), ob.radius,
               tex.ball);
  }
}

OutdoorObstacle add_ball(OutdoorScene& scene, int ball_tex) {
  OutdoorObstacle ball;
  ball.kind = OutdoorObstacle::Kind::kBall;
  ball.centre = scene.options.ball_xy;
  ball.radius = 0.25;
  ball.height = 0.5;
  const double z0 = scene.ground_height(ball.centre.x(), ball.centre.y());
  add_sphere(scene.world, Eigen::Vector3d(ball.centre.x(), ball.centre.y(), z0 + ball.radius),
             ball.radius, ball_tex);
  return ball;
}

}  // namespace

OutdoorScene make_outdoor_scene(const OutdoorSceneOptions& o) {
  require((o.max_xy - o.min_xy).minCoeff() > 0.0, "outdoor scene: empty ground extent");
  require(o.ground_cell_m > 0.0 && o.texture_tile_m > 0.0 && o.random_obstacles >= 0,
          "outdoor scene: ground cell, texture tile must be > 0 and obstacle count >= 0");
  OutdoorScene scene;
  scene.options = o;
  World& w = scene.world;
  Rng rng(o.seed);
  SceneTextures tex;
  tex.grass = w.add_texture(make_ground_texture(o.seed * 31 + 1, 1024));
  tex.bricks = w.add_texture(make_brick_texture(o.seed * 31 + 2, 256));
  tex.features = w.add_texture(make_feature_texture(o.seed * 31 + 3, 256));
  tex.ball = w.add_texture(make_ball_texture(o.seed * 31 + 4));
  add_ground(scene, tex.grass);
  std::vector<OutdoorObstacle> all = place_obstacles(scene, rng);
  for (auto& ob : all) add_obstacle(scene, ob, tex, rng);
  if (o.ball) all.push_back(add_ball(scene, tex.ball));
  scene.obstacles = std::move(all);
  return scene;
}

void render_stereo_pair(Renderer& renderer, const World& world,
                        const Eigen::Isometry3d& world_T_left, double baseline_m, cv::Mat& left,
                        cv::Mat& right, cv::Mat* depth, Rng* noise) {
  require(baseline_m > 0.0, "stereo: baseline must be > 0, got {}", baseline_m);
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  left_T_right.translation() = Eigen::Vector3d(baseline_m, 0.0, 0.0);
  renderer.render(world, world_T_left, left, noise, depth);
  renderer.render(world, world_T_left * left_T_right, right, noise, nullptr);
}

Eigen::Isometry3d camera_pose_on_ground(const OutdoorScene& scene, double x, double y, double yaw,
                                        double height_m, double pitch_rad) {
  const double e = 0.05;
  const double gx = (scene.ground_height(x + e, y) - scene.ground_height(x - e, y)) / (2 * e);
  const double gy = (scene.ground_height(x, y + e) - scene.ground_height(x, y - e)) / (2 * e);
  const Eigen::Vector3d up = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
  const Eigen::Vector3d heading(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d fwd = (heading - heading.dot(up) * up).normalized();
  Eigen::Matrix3d R;
  R.col(0) = fwd;
  R.col(1) = up.cross(fwd);
  R.col(2) = up;
  const Eigen::Isometry3d world_T_base =
      geometry::make_isometry(R, Eigen::Vector3d(x, y, scene.ground_height(x, y)));
  const Eigen::Isometry3d base_T_cam = geometry::make_isometry(
      geometry::rot_y(pitch_rad) * geometry::body_R_optical(), Eigen::Vector3d(0, 0, height_m));
  return world_T_base * base_T_cam;
}

StereoSequence plan_stereo_sequence(const OutdoorScene& scene, const StereoSequenceOptions& o) {
  require(o.frames >= 2 && o.step_m > 0.0, "stereo sequence: need >= 2 frames and step > 0");
  StereoSequence seq;
  seq.intrinsics = camera::Intrinsics{o.focal_px,           o.focal_px, 0.5 * (o.width - 1),
                                      0.5 * (o.height - 1), o.width,    o.height};
  seq.intrinsics.validate();
  seq.baseline_m = o.baseline_m;
  // Walk along the corridor with arc-length steps of step_m.
  double x = 0.0;
  for (int k = 0; k < o.frames; ++k) {
    const double y = scene.corridor_y(x);
    const double dy = (scene.corridor_y(x + 0.01) - scene.corridor_y(x - 0.01)) / 0.02;
    const double yaw = std::atan(dy);
    seq.world_T_left.push_back(
        camera_pose_on_ground(scene, x, y, yaw, o.camera_height_m, o.pitch_rad));
    if (k > 0)
      seq.length_m += (seq.world_T_left[static_cast<std::size_t>(k)].translation() -
                       seq.world_T_left[static_cast<std::size_t>(k - 1)].translation())
                          .norm();
    x += o.step_m * std::cos(yaw);
  }
  return seq;
}

StereoSequence write_stereo_sequence(const std::string& dir, const OutdoorScene& scene,
                                     const StereoSequenceOptions& o) {
  StereoSequence seq = plan_stereo_sequence(scene, o);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  require(!ec, "{}: cannot create directory ({})", dir, ec.message());
  RenderOptions ro;
  ro.noise_sigma = o.noise_sigma;
  Renderer renderer(camera::PinholeCamera(seq.intrinsics), ro);
  Rng rng(o.seed);
  cv::Mat left, right;
  std::ofstream poses(dir + "/poses.csv");
  require(static_cast<bool>(poses), "{}/poses.csv: cannot write", dir);
  poses << "frame,x,y,z,qw,qx,qy,qz\n";
  for (std::size_t k = 0; k < seq.world_T_left.size(); ++k) {
    render_stereo_pair(renderer, scene.world, seq.world_T_left[k], o.baseline_m, left, right,
                       nullptr, &rng);
    char name[32];
    std::snprintf(name, sizeof(name), "%04zu.png", k);
    require(cv::imwrite(dir + "/left_" + name, left) && cv::imwrite(dir + "/right_" + name, right),
            "{}: cannot write images", dir);
    const auto& T = seq.world_T_left[k];
    const Eigen::Quaterniond q(T.rotation());
    poses << fmt::format("{},{:.6f},{:.6f},{:.6f},{:.8f},{:.8f},{:.8f},{:.8f}\n", k,
                         T.translation().x(), T.translation().y(), T.translation().z(), q.w(),
                         q.x(), q.y(), q.z());
  }
  camera::StereoCalibration rig;
  rig.left.intrinsics = rig.right.intrinsics = seq.intrinsics;
  rig.T = Eigen::Vector3d(-o.baseline_m, 0.0, 0.0);  // OpenCV: right_t_left
  camera::write_stereo_calibration(dir + "/calib.yml", rig, camera::rectify_stereo(rig));
  return seq;
}

OutdoorSceneOptions reference_outdoor_scene_options() {
  OutdoorSceneOptions so;
  so.random_obstacles = 60;
  so.corridor_amplitude_m = 2.0;
  return so;
}

RenderedStereoSequence render_reference_stereo_sequence(int frames) {
  const OutdoorScene scene = make_outdoor_scene(reference_outdoor_scene_options());
  StereoSequenceOptions q;
  q.width = 640;
  q.height = 480;
  q.focal_px = 400.0;
  q.frames = frames;
  RenderedStereoSequence out;
  out.sequence = plan_stereo_sequence(scene, q);
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  Renderer renderer(camera::PinholeCamera(out.sequence.intrinsics), ro);
  Rng rng(3);
  for (const auto& T : out.sequence.world_T_left) {
    cv::Mat l, r;
    render_stereo_pair(renderer, scene.world, T, out.sequence.baseline_m, l, r, nullptr, &rng);
    out.left.push_back(l);
    out.right.push_back(r);
  }
  return out;
}

}  // namespace visnav::sim
