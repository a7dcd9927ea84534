// `visnav stereo LEFT RIGHT [--calib FILE | --focal F --baseline B] [--max-disparity N]
//  [--out DIR] [--json]`, `visnav stereo --sequence DIR ...` (odometry + mapping over a folder of
// pairs) and `visnav stereo --render-sequence DIR [--frames N]` (writes a rendered sequence).
#include "visnav/vision/stereo.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "command.hpp"
#include "visnav/camera/calibration.hpp"
#include "visnav/core/error.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/vision/point_cloud.hpp"
#include "visnav/vision/two_view_report.hpp"

namespace visnav::cli {
namespace {

namespace fs = std::filesystem;

struct StereoArgs {
  std::string left, right, calib, out, sequence, render_sequence;
  double focal = 0.0, baseline = 0.0, cx = -1.0, cy = -1.0;
  int max_disparity = 64;
  int frames = 200;
  bool wls = false;
  bool plain = false;
  bool right_pass = false;
  bool json = false;
};

cv::Mat read_image(const std::string& path) { return vision::read_colour_image(path); }

// Geometry from --calib / --focal+--baseline; rectification only for a stereo calibration.
struct Setup {
  std::optional<vision::StereoGeometry> geometry;
  std::optional<camera::StereoRectification> rect;
};

Setup make_setup(const StereoArgs& a, cv::Size size) {
  Setup s;
  require(a.calib.empty() || a.focal == 0.0, "give either --calib or --focal/--baseline, not both");
  if (!a.calib.empty()) {
    if (camera::is_stereo_calibration_file(a.calib)) {
      const camera::StereoCalibration rig = camera::read_stereo_calibration(a.calib);
      require(rig.left.intrinsics.width == size.width && rig.left.intrinsics.height == size.height,
              "{}: calibration is for {}x{} images, these are {}x{}", a.calib,
              rig.left.intrinsics.width, rig.left.intrinsics.height, size.width, size.height);
      s.rect = camera::rectify_stereo(rig);
      s.geometry = vision::StereoGeometry{s.rect->rectified.fx, s.rect->baseline_m,
                                          s.rect->rectified.cx, s.rect->rectified.cy};
    } else {
      // A single-camera calibration: the pair is taken as already rectified; needs --baseline.
      const camera::CameraCalibration c = camera::read_calibration(a.calib);
      require(a.baseline > 0.0, "{}: a single-camera calibration needs --baseline B (metres)",
              a.calib);
      s.geometry =
          vision::StereoGeometry{c.intrinsics.fx, a.baseline, c.intrinsics.cx, c.intrinsics.cy};
    }
  } else if (a.focal != 0.0 || a.baseline != 0.0) {
    require(a.focal > 0.0 && a.baseline > 0.0, "--focal and --baseline must both be > 0");
    s.geometry =
        vision::StereoGeometry{a.focal, a.baseline, a.cx >= 0 ? a.cx : 0.5 * (size.width - 1),
                               a.cy >= 0 ? a.cy : 0.5 * (size.height - 1)};
  }
  if (s.geometry) s.geometry->validate();
  return s;
}

/// The pair rectified with the setup's rectification, if it has one.
void rectify_in_place(const Setup& s, cv::Mat& left, cv::Mat& right) {
  if (!s.rect) return;
  cv::Mat l2, r2;
  camera::rectify_pair(*s.rect, left, right, l2, r2);
  left = l2;
  right = r2;
}

/// With the rig's geometry: the point cloud, the ground plane and the local grid of a disparity
/// map, into `j` (and their files into `a.out`).
void add_geometry_results(const StereoArgs& a, const Setup& s, const vision::DisparityResult& d,
                          const cv::Mat& left, nlohmann::json& j, std::vector<std::string>& files) {
  const vision::PointCloud cloud = vision::disparity_to_cloud(d.disparity, *s.geometry, {}, left);
  Rng rng(1);
  const auto plane = mapping::fit_ground_plane(cloud, {}, rng);
  j["points"] = cloud.size();
  j["focal_px"] = s.geometry->focal_px;
  j["baseline_m"] = s.geometry->baseline_m;
  j["ground"] = {{"found", plane.found},
                 {"normal", {plane.normal.x(), plane.normal.y(), plane.normal.z()}},
                 {"camera_height_m", plane.camera_height_m},
                 {"inlier_fraction", plane.inlier_fraction}};
  if (!a.out.empty()) {
    vision::write_ply(a.out + "/cloud.ply", cloud);
    files.push_back("cloud.ply");
  }
  if (plane.found) {
    mapping::LocalGrid grid;
    vision::PointCloud grid_cloud;
    mapping::build_local_grid(d.disparity, *s.geometry, {}, plane.camera_T_ground, {}, grid,
                              grid_cloud);
    j["grid"] = {{"occupied", grid.grid.count(mapping::kOccupied)},
                 {"free", grid.grid.count(mapping::kFree)},
                 {"unknown", grid.grid.count(mapping::kUnknown)},
                 {"resolution_m", grid.grid.geometry.resolution_m}};
    if (!a.out.empty()) {
      cv::imwrite(a.out + "/grid.png", mapping::grid_picture(grid.grid));
      files.push_back("grid.png");
    }
  }
}

int single_pair(const StereoArgs& a) {
  require(!a.left.empty() && !a.right.empty(),
          "stereo: give LEFT and RIGHT images (or --sequence)");
  cv::Mat left = read_image(a.left), right = read_image(a.right);
  require(left.size() == right.size(), "stereo: {} is {}x{} but {} is {}x{}", a.left, left.cols,
          left.rows, a.right, right.cols, right.rows);
  for (const auto& [img, path] : {std::pair{&left, &a.left}, std::pair{&right, &a.right}}) {
    double lo = 0.0, hi = 0.0;
    cv::minMaxLoc(img->reshape(1), &lo, &hi);
    require(hi > lo, "stereo: {} is uniform (every pixel {}): nothing to match", *path, lo);
  }
  const Setup s = make_setup(a, left.size());
  rectify_in_place(s, left, right);
  vision::DisparityOptions o;
  o.max_disparity = a.max_disparity;
  o.wls_filter = a.wls;
  o.dense = !a.plain && !a.wls;
  o.right_from_left = !a.right_pass;
  const auto t0 = SteadyClock::now();
  const vision::DisparityResult d = vision::compute_disparity(left, right, o);
  nlohmann::json j = {{"width", left.cols},
                      {"height", left.rows},
                      {"max_disparity", a.max_disparity},
                      {"density", d.density},
                      {"dense", o.dense},
                      {"occluded", d.occluded},
                      {"mismatched", d.mismatched},
                      {"filled", d.filled},
                      {"disparity_ms", ms_since(t0)},
                      {"rectified", s.rect.has_value()}};
  std::vector<std::string> files;
  if (!a.out.empty()) {
    std::error_code ec;
    fs::create_directories(a.out, ec);
    require(!ec, "{}: cannot create directory", a.out);
    vision::write_pfm(a.out + "/disparity.pfm", d.disparity);
    vision::write_pfm(a.out + "/confidence.pfm", d.confidence);
    cv::imwrite(a.out + "/disparity.png",
                vision::colourise_disparity(d.disparity, a.max_disparity));
    files = {"disparity.pfm", "confidence.pfm", "disparity.png"};
  }
  if (s.geometry) add_geometry_results(a, s, d, left, j, files);
  j["files"] = files;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("disparity {}x{}: density {:.3f}, {:.1f} ms\n", left.cols, left.rows,
                             d.density, j["disparity_ms"].get<double>());
    if (j.contains("grid"))
      std::cout << fmt::format("  local grid: {} occupied, {} free cells\n",
                               j["grid"]["occupied"].get<int>(), j["grid"]["free"].get<int>());
    if (!a.out.empty()) std::cout << "  wrote " << a.out << "/\n";
  }
  return 0;
}

std::vector<std::string> list_frames(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) == 0 && (n.ends_with(".png") || n.ends_with(".jpg")))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// poses.csv of a rendered sequence (frame, x, y, z, qw, qx, qy, qz of world_T_left); empty if
/// the file is absent.
std::vector<Eigen::Isometry3d> read_true_poses(const std::string& path) {
  std::vector<Eigen::Isometry3d> truth;
  std::ifstream gt(path);
  std::string line;
  if (!gt || !std::getline(gt, line)) return truth;
  while (std::getline(gt, line)) {
    double v[8];
    require(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3],
                        &v[4], &v[5], &v[6], &v[7]) == 8,
            "{}: line {} is not frame,x,y,z,qw,qx,qy,qz", path, truth.size() + 2);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(v[4], v[5], v[6], v[7]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    truth.push_back(T);
  }
  return truth;
}

/// The mapped sequence's trajectory.csv, global_map.png and metrics.json (`j`) in `out`.
void write_sequence_outputs(const std::string& out, const mapping::StereoMapper& mapper,
                            const mapping::Grid& map, nlohmann::json& j) {
  const auto& traj = mapper.trajectory();
  std::error_code ec;
  fs::create_directories(out, ec);
  require(!ec, "{}: cannot create directory", out);
  std::ofstream t(out + "/trajectory.csv");
  t << "frame,x,y,z,yaw\n";
  for (std::size_t k = 0; k < traj.size(); ++k) {
    // Heading of the optical axis (z) on the world ground plane.
    const Eigen::Vector3d z = traj[k].rotation().col(2);
    t << fmt::format("{},{:.4f},{:.4f},{:.4f},{:.5f}\n", mapper.trajectory_frames()[k],
                     traj[k].translation().x(), traj[k].translation().y(),
                     traj[k].translation().z(), std::atan2(z.y(), z.x()));
  }
  cv::imwrite(out + "/global_map.png", mapping::grid_picture(map, 1));
  std::ofstream(out + "/metrics.json") << j.dump(2) << "\n";
  j["files"] = {"trajectory.csv", "global_map.png", "metrics.json"};
}

int sequence(const StereoArgs& a) {
  std::error_code ec;
  require(fs::is_directory(a.sequence, ec), "{}: no such directory", a.sequence);
  const auto lefts = list_frames(a.sequence, "left_");
  const auto rights = list_frames(a.sequence, "right_");
  require(!lefts.empty(), "{}: no left_*.png images", a.sequence);
  require(lefts.size() == rights.size(), "{}: {} left but {} right images", a.sequence,
          lefts.size(), rights.size());
  StereoArgs b = a;
  if (b.calib.empty() && b.focal == 0.0 && fs::exists(a.sequence + "/calib.yml"))
    b.calib = a.sequence + "/calib.yml";
  const cv::Mat first = read_image(lefts[0]);
  const Setup s = make_setup(b, first.size());
  require(s.geometry.has_value(),
          "stereo --sequence: needs the geometry (calib.yml in the folder, --calib or "
          "--focal/--baseline)");
  mapping::StereoMappingOptions mo;
  mo.geometry = *s.geometry;
  mo.disparity.max_disparity = a.max_disparity;
  mapping::StereoMapper mapper(mo);
  mapping::StereoMappingTimings total;
  cv::Mat left, right;
  bool started = false;  // the first pair the mapper did not hold back
  for (std::size_t k = 0; k < lefts.size(); ++k) {
    left = read_image(lefts[k]);
    right = read_image(rights[k]);
    require(left.size() == first.size() && right.size() == first.size(),
            "{}: frame {} differs in size from the first", a.sequence, k);
    rectify_in_place(s, left, right);
    const mapping::StereoMappingStep& st =
        mapper.step(left, right, std::numeric_limits<double>::quiet_NaN(),
                    static_cast<std::int64_t>(k));
    if (!started && !st.refused()) {
      require(st.ok, "{}: no ground plane in frame {}, the first mapped", a.sequence, k);
      started = true;
    }
    total += st.ms;
  }
  const auto& traj = mapper.trajectory();
  double length = 0.0;
  for (std::size_t k = 1; k < traj.size(); ++k)
    length += (traj[k].translation() - traj[k - 1].translation()).norm();
  const double n = static_cast<double>(lefts.size());
  nlohmann::json j = {{"frames", lefts.size()},
                      {"failed_steps", mapper.odometry_failures()},
                      {"path_length_m", length},
                      {"vo_ms_mean", total.odometry_ms / n},
                      {"mapping_ms_mean", (total.total_ms() - total.odometry_ms) / n},
                      {"stage_ms_mean",
                       {{"odometry", total.odometry_ms / n},
                        {"disparity", total.disparity_ms / n},
                        {"cloud", total.cloud_ms / n},
                        {"ground_plane", total.ground_ms / n},
                        {"local_grid", total.local_grid_ms / n},
                        {"fusion", total.fusion_ms / n}}}};
  const mapping::Grid map = mapper.classified_map();
  j["map"] = {{"occupied", map.count(mapping::kOccupied)},
              {"free", map.count(mapping::kFree)},
              {"resolution_m", map.geometry.resolution_m}};
  // Ground truth of a rendered sequence (poses.csv): drift of the relative motion.
  // Each mapped pair against the truth of its own frame (the first pair is held back).
  const std::vector<Eigen::Isometry3d> all_truth = read_true_poses(a.sequence + "/poses.csv");
  if (all_truth.size() == lefts.size() && traj.size() > 1) {
    std::vector<Eigen::Isometry3d> truth;
    for (const std::int64_t k : mapper.trajectory_frames())
      truth.push_back(all_truth[static_cast<std::size_t>(k)]);
    const mapping::DriftResult d = mapping::evaluate_drift(traj, truth);
    j["truth"] = {{"length_m", d.path_length_m},
                  {"final_error_m", d.final_error_m},
                  {"drift_percent", d.drift_percent},
                  {"heading_error_deg", d.final_heading_error_deg}};
  }
  if (!a.out.empty()) write_sequence_outputs(a.out, mapper, map, j);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format(
        "{} frames, path {:.2f} m, {} failed VO steps, VO {:.1f} ms/frame, "
        "mapping {:.1f} ms/frame\n",
        lefts.size(), length, mapper.odometry_failures(), j["vo_ms_mean"].get<double>(),
        j["mapping_ms_mean"].get<double>());
    if (j.contains("truth"))
      std::cout << fmt::format("  drift vs truth: {:.3f} m over {:.2f} m ({:.2f} %)\n",
                               j["truth"]["final_error_m"].get<double>(),
                               j["truth"]["length_m"].get<double>(),
                               j["truth"]["drift_percent"].get<double>());
  }
  return 0;
}

int render_sequence(const StereoArgs& a) {
  require(a.frames >= 2 && a.frames <= 100000, "--frames must be >= 2, got {}", a.frames);
  const sim::OutdoorScene scene = sim::make_outdoor_scene(sim::reference_outdoor_scene_options());
  sim::StereoSequenceOptions q;
  q.frames = a.frames;
  q.width = 640;
  q.height = 480;
  q.focal_px = 400.0;
  const auto seq = sim::write_stereo_sequence(a.render_sequence, scene, q);
  nlohmann::json j = {{"frames", a.frames}, {"dir", a.render_sequence}, {"length_m", seq.length_m}};
  if (a.json)
    std::cout << j.dump(2) << "\n";
  else
    std::cout << fmt::format("wrote {} stereo pairs ({:.1f} m) to {}\n", a.frames, seq.length_m,
                             a.render_sequence);
  return 0;
}

const bool registered = register_command(32, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<StereoArgs>();
  auto* sub = app.add_subcommand("stereo",
                                 "Disparity, point cloud, local grid; odometry and "
                                 "mapping over a sequence");
  sub->add_option("left", a->left, "Left image");
  sub->add_option("right", a->right, "Right image");
  sub->add_option("--calib", a->calib,
                  "Stereo calibration (calibrate-stereo --out) or camera file");
  sub->add_option("--focal", a->focal, "Rectified focal length (pixels)");
  sub->add_option("--baseline", a->baseline, "Baseline (metres)");
  sub->add_option("--cx", a->cx, "Principal point x (default: image centre)");
  sub->add_option("--cy", a->cy, "Principal point y (default: image centre)");
  sub->add_option("--max-disparity", a->max_disparity, "Disparity search range (pixels)");
  sub->add_flag("--wls", a->wls, "Edge-aware WLS post-filter (instead of the dense one)");
  sub->add_flag("--plain", a->plain,
                "SGBM + texture filter only, no dense post-processing (holes stay holes)");
  sub->add_flag("--right-pass", a->right_pass,
                "Dense: the left-right check against a second SGBM pass on the swapped pair "
                "(default: the right view from the left map, about half the time)");
  sub->add_option("--out", a->out, "Output folder");
  sub->add_option("--sequence", a->sequence, "Folder of left_*.png / right_*.png pairs");
  sub->add_option("--render-sequence", a->render_sequence,
                  "Render a 640x480 outdoor sequence into this folder");
  sub->add_option("--frames", a->frames, "Frames for --render-sequence (0.25 m apart)");
  sub->add_flag("--json", a->json, "Print JSON");
  return [a] {
    if (!a->render_sequence.empty()) return render_sequence(*a);
    if (!a->sequence.empty()) return sequence(*a);
    return single_pair(*a);
  };
});

}  // namespace
}  // namespace visnav::cli
