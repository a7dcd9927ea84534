// The outdoor stereo scene and, on its renderings, the stereo perception chain of "Stereo-Based
// Visual Navigation of Mobile Robots in Unknown Environments": disparity against the renderer's
// ground-truth depth, the local grid against ground-truth occupancy (flat and sloped ground), and
// stereo visual odometry drift on a 50 m sequence. (These live here because only the sim tests
// link the renderer.)
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/sim/stereo_benchmark.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fmt/format.h>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <filesystem>

#include "visnav/camera/calibration.hpp"
#include "visnav/core/stage_clock.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/mapping/ground_plane.hpp"
#include "visnav/mapping/occupancy_grid.hpp"
#include "visnav/vision/point_cloud.hpp"
#include "visnav/vision/stereo.hpp"
#include "visnav/vision/visual_odometry.hpp"

namespace visnav::sim {
namespace {

TEST(OutdoorScene, GroundTruthHelpers) {
  const OutdoorScene s = make_outdoor_scene(local_grid_scene_options(0.1));
  EXPECT_EQ(s.obstacles.size(), 4u);  // 3 + the ball
  EXPECT_TRUE(s.occupied(4.0, -1.5));
  EXPECT_TRUE(s.occupied(5.0, 0.6));
  EXPECT_FALSE(s.occupied(2.0, 0.0));
  EXPECT_NEAR(s.ground_height(10.0, 0.0) - s.ground_height(0.0, 0.0), 1.0, 0.1);
  // Random obstacles respect the corridor.
  OutdoorSceneOptions o;
  o.random_obstacles = 40;
  const OutdoorScene r = make_outdoor_scene(o);
  EXPECT_GE(r.obstacles.size(), 20u);
  for (double x = 0; x < 60; x += 0.25) EXPECT_FALSE(r.occupied(x, r.corridor_y(x), 0.5)) << x;
  // The camera stands at the right height above the (sloped) ground.
  const Eigen::Isometry3d T = camera_pose_on_ground(s, 3.0, 0.0, 0.0, 0.6, 0.0);
  EXPECT_NEAR(T.translation().z() - s.ground_height(3.0, 0.0), 0.6 / std::sqrt(1.01), 0.01);
}

TEST(OutdoorScene, DisparityMatchesGroundTruthDepth) {
  const OutdoorScene scene = make_outdoor_scene(local_grid_scene_options(0.0));
  const RenderedStereoPair p = render_local_grid_pair(scene);
  vision::DisparityOptions o;
  o.max_disparity = 64;
  const vision::DisparityResult d = vision::compute_disparity(p.left, p.right, o);
  const cv::Mat truth = vision::disparity_from_depth(p.depth, p.geometry);
  // Pixels whose true disparity exceeds the search range cannot be matched: leave them out.
  cv::Mat in_range = truth.clone();
  in_range.setTo(std::numeric_limits<float>::infinity(), truth > 63.0f);
  const auto s = vision::evaluate_disparity(d.disparity, in_range, 64, 4);
  std::printf("disparity 640x480/64: density %.3f bad1 %.3f bad2 %.3f mean %.3f median %.3f\n",
              s.density, s.bad1, s.bad2, s.mean_abs_px, s.median_abs_px);
  EXPECT_GT(s.evaluated, 100000);
  EXPECT_GT(s.density, 0.9);
  EXPECT_LT(s.bad2, 0.03);
  EXPECT_LT(s.bad1, 0.05);
  EXPECT_LT(s.median_abs_px, 0.3);

  vision::DisparityOptions wls = o;
  wls.wls_filter = true;
  const auto sw = vision::evaluate_disparity(vision::compute_disparity(p.left, p.right, wls).disparity,
                                             in_range, 64, 4);
  std::printf("disparity + WLS: density %.3f bad1 %.3f bad2 %.3f mean %.3f\n", sw.density, sw.bad1,
              sw.bad2, sw.mean_abs_px);
  EXPECT_GT(sw.density, 0.85);
  EXPECT_LT(sw.bad2, 0.10);

  // Dense (Hirschmueller post-processing) against the plain pipeline and bare OpenCV SGBM (no
  // texture filter), all in this run, every pixel with truth counted (holes as bad). The truth is
  // exact, occlusions included.
  vision::DisparityOptions raw = o;
  raw.min_texture = 0.0;
  vision::DisparityOptions dense = o;
  dense.dense = true;
  const auto rr = vision::compute_disparity(p.left, p.right, raw);
  const auto dr = vision::compute_disparity(p.left, p.right, dense);
  const auto sr = vision::evaluate_disparity(rr.disparity, in_range, 64, 4);
  const auto sd = vision::evaluate_disparity(dr.disparity, in_range, 64, 4);
  const double auc = vision::confidence_auc(dr.disparity, dr.confidence, in_range, 2.0, 64, 4);
  std::printf("bad2 with holes counted bad: OpenCV SGBM %.4f (density %.3f), ours %.4f (%.3f), "
              "dense %.4f (%.3f; bad2 among valid %.4f; %d occluded %d mismatched %d filled); "
              "confidence AUC %.3f\n",
              sr.bad2_all, sr.density, s.bad2_all, s.density, sd.bad2_all, sd.density, sd.bad2,
              dr.occluded, dr.mismatched, dr.filled, auc);
  // Measured: SGBM 0.0275 at 0.989, ours 0.0624 at 0.946, dense 0.0382 at 0.983 (2.2 % bad among
  // valid), AUC 0.838. Bare SGBM stays ahead here: it answers on untextured ground, which the
  // texture filter (there for the sky) removes and dense mode only restores where enclosed.
  EXPECT_GT(sd.density, 0.975);
  EXPECT_GT(s.bad2_all, 0.055);  // control: the plain pipeline fails the next bound
  EXPECT_LT(sd.bad2_all, 0.045);
  EXPECT_LT(sd.bad2, 0.03);
  // The confidence ranks errors: chance is 0.5; demand a margin of 0.25 over it.
  EXPECT_GT(auc, 0.75);
}

std::string describe(const OccupiedScore& s) {
  return fmt::format("tp {} fp {} ({} next to a true cell) fn {} iou {:.3f}", s.true_positive,
                     s.false_positive, s.false_positive_next_to, s.false_negative, s.iou);
}

// The benchmark of sim/stereo_benchmark.hpp (what `visnav bench` reports as grid_iou_flat /
// grid_iou_sloped), and beside it the same grid built other ways to separate the error sources:
// without the column check and from the dense disparity (same plane and thresholds). Measured
// (flat / sloped) in docs/stereo-navigation.md "Maps".
LocalGridBenchmark evaluate_local_grid(double slope) {
  const LocalGridBenchmark b = run_local_grid_benchmark(slope);
  EXPECT_TRUE(b.plane_found);
  const OutdoorScene scene = make_outdoor_scene(local_grid_scene_options(slope));
  const RenderedStereoPair p = render_local_grid_pair(scene);
  const mapping::StereoMappingOptions mapper;
  const mapping::LocalGridOptions& lo = mapper.local_grid;
  const LocalGridTruth truth = local_grid_truth(scene, p, b.plane.camera_T_ground, lo.geometry);
  const cv::Mat plain = vision::compute_disparity(p.left, p.right, mapper.disparity).disparity;
  const auto unchecked = mapping::build_local_grid(vision::disparity_to_cloud(plain, p.geometry),
                                                   b.plane.camera_T_ground, lo);
  vision::DisparityOptions od;
  od.dense = true;
  mapping::LocalGrid dense;
  vision::PointCloud cloud;
  mapping::build_local_grid(vision::compute_disparity(p.left, p.right, od).disparity, p.geometry,
                            {}, b.plane.camera_T_ground, lo, dense, cloud);
  const OccupiedScore no_check = score_local_grid(unchecked.grid.cells, truth);
  std::printf("  occupied cells: estimate %s | no column check %s | true disparity %s | "
              "dense %s\n",
              describe(b.estimate).c_str(), describe(no_check).c_str(),
              describe(b.true_disparity).c_str(),
              describe(score_local_grid(dense.grid.cells, truth)).c_str());
  // Control: the column check must beat the same grid without it.
  EXPECT_GT(b.estimate.iou, no_check.iou + 0.03);
  if (std::getenv("VISNAV_DEBUG_DIR")) {
    const std::string dir = std::getenv("VISNAV_DEBUG_DIR");
    mapping::LocalGrid grid;
    mapping::build_local_grid(plain, p.geometry, {}, b.plane.camera_T_ground, lo, grid, cloud);
    cv::imwrite(dir + "/grid.png", mapping::grid_picture(grid.grid));
    cv::imwrite(dir + "/truth.png", mapping::grid_picture({lo.geometry, truth.occupancy}));
    cv::imwrite(dir + "/seen.png", truth.seen);
    cv::imwrite(dir + "/left.png", p.left);
    cv::imwrite(dir + "/disp.png", vision::colourise_disparity(plain, 64));
    cv::imwrite(dir + "/true_disp.png", vision::colourise_disparity(p.true_disparity(), 64));
  }
  std::printf("local grid slope %.2f: occupied IoU %.3f free IoU %.3f, plane height err %.3f m, "
              "tilt err %.2f deg, %d occupied %d free cells, %d isolated removed\n",
              slope, b.estimate.iou, b.estimate.free_iou, b.plane_height_error_m,
              b.plane_tilt_error_rad * 180 / M_PI, b.occupied_cells, b.free_cells,
              b.removed_isolated);
  return b;
}

TEST(OutdoorScene, LocalGridMatchesGroundTruthOnFlatGround) {
  const LocalGridBenchmark e = evaluate_local_grid(0.0);
  EXPECT_GT(e.estimate.iou, 0.44);  // measured 0.477 (0.404 without the column check)
  EXPECT_GT(e.estimate.free_iou, 0.4);
  EXPECT_LT(e.plane_height_error_m, 0.03);
  EXPECT_LT(e.plane_tilt_error_rad, 0.02);
}

TEST(OutdoorScene, LocalGridMatchesGroundTruthOnSlopedGround) {
  const LocalGridBenchmark e = evaluate_local_grid(0.12);  // ~6.8 degrees
  EXPECT_GT(e.estimate.iou, 0.47);  // measured 0.510 (0.459 without the column check)
  EXPECT_GT(e.estimate.free_iou, 0.4);
  EXPECT_LT(e.plane_height_error_m, 0.03);
  EXPECT_LT(e.plane_tilt_error_rad, 0.02);
}

struct DriftResult {
  double length = 0.0, final_error = 0.0, max_error = 0.0, yaw_error_deg = 0.0;
  int failed_steps = 0;
  double cpu_ms_per_frame = 0.0;  ///< of process(), thread CPU time
};

// Runs stereo VO over a rendered drive along the scene's corridor and compares with the truth.
// The VO drives' scene: 60 random obstacles beside a winding corridor.
OutdoorScene vo_scene(std::uint64_t seed) {
  OutdoorSceneOptions so;
  so.seed = seed;
  so.random_obstacles = 60;
  so.corridor_amplitude_m = 2.0;
  so.ball = false;
  return make_outdoor_scene(so);
}

StereoSequenceOptions vo_sequence_options(int frames) {
  StereoSequenceOptions q;
  q.frames = frames;
  q.width = 640;  // at 320x240 the same drive drifts ~3 %: too few well-localised corners
  q.height = 480;
  q.focal_px = 400.0;
  return q;
}

// Each option set runs on the same rendered images; process() is timed in thread CPU time.
std::vector<DriftResult> run_vo_variants(int frames, double step_m,
                                         const std::vector<vision::VisualOdometryOptions>& variants) {
  const OutdoorScene scene = vo_scene(OutdoorSceneOptions{}.seed);
  StereoSequenceOptions q = vo_sequence_options(frames);
  q.step_m = step_m;
  const StereoSequence seq = plan_stereo_sequence(scene, q);
  RenderOptions ro;
  ro.noise_sigma = q.noise_sigma;
  Renderer renderer(camera::PinholeCamera(seq.intrinsics), ro);
  Rng rng(q.seed);
  std::vector<vision::StereoVisualOdometry> odos;
  for (vision::VisualOdometryOptions vo : variants) {
    vo.geometry = {seq.intrinsics.fx, seq.baseline_m, seq.intrinsics.cx, seq.intrinsics.cy};
    odos.emplace_back(vo);
  }
  cv::Mat left, right;
  std::vector<DriftResult> out(variants.size());
  for (std::size_t k = 0; k < seq.world_T_left.size(); ++k) {
    render_stereo_pair(renderer, scene.world, seq.world_T_left[k], seq.baseline_m, left, right,
                       nullptr, &rng);
    for (std::size_t v = 0; v < odos.size(); ++v) {
      DriftResult& r = out[v];
      r.length = seq.length_m;
      const double t0 = core::thread_cpu_ms();
      const auto& st = odos[v].process(left, right);
      r.cpu_ms_per_frame += (core::thread_cpu_ms() - t0) / static_cast<double>(frames);
      if (k > 0 && !st.ok) ++r.failed_steps;
      if (std::getenv("VISNAV_DEBUG_VO") && (k % 20 == 0 || !st.ok))
        std::printf("  [%zu] frame %zu: features %d matches %d inliers %d rms %.3f ok %d\n", v, k,
                    st.features, st.matches, st.inliers, st.rms_px, st.ok);
      const Eigen::Isometry3d est = seq.world_T_left[0] * odos[v].pose();
      const double e = (est.translation() - seq.world_T_left[k].translation()).norm();
      r.max_error = std::max(r.max_error, e);
      if (k + 1 == seq.world_T_left.size()) {
        r.final_error = e;
        const Eigen::Matrix3d dR = est.rotation().transpose() * seq.world_T_left[k].rotation();
        r.yaw_error_deg = Eigen::AngleAxisd(dR).angle() * 180.0 / M_PI;
      }
    }
  }
  for (const DriftResult& r : out)
    std::printf("VO over %.1f m (%d frames): final error %.3f m (%.2f %%), max %.3f m, rotation "
                "error %.2f deg, %d failed steps, %.1f ms CPU per frame\n",
                r.length, frames, r.final_error, 100 * r.final_error / r.length, r.max_error,
                r.yaw_error_deg, r.failed_steps, r.cpu_ms_per_frame);
  return out;
}

DriftResult run_vo_sequence(int frames, double step_m) {
  return run_vo_variants(frames, step_m, {vision::VisualOdometryOptions{}}).front();
}

TEST(OutdoorScene, StereoOdometryDriftOn50mSequence) {
  const DriftResult r = run_vo_sequence(201, 0.25);
  EXPECT_GT(r.length, 49.0);
  EXPECT_EQ(r.failed_steps, 0);
  EXPECT_LE(r.final_error, 0.02 * r.length);
  EXPECT_LE(r.max_error, 0.02 * r.length);
  // Measured 0.114 m (0.23 %) final, 0.135 m max and 0.26 deg rotation error with the
  // constant-velocity seed (0.218 m, 0.44 % and 0.59 deg with RANSAC on every step); the rotation
  // bound leaves a wide margin, as the 2 % position bounds do.
  EXPECT_LT(r.yaw_error_deg, 2.0);
}

struct NeesResult {
  double mean = 0.0, lo = 0.0, hi = 0.0;
  int seeded = 0, steps = 0, failed = 0;
};

// Monte-Carlo consistency of the VO covariance: `runs` short drives (each its own random scene,
// start and image noise), the NEES of the final 3-dof pose against the truth, for each of the
// option sets (all on the same images).
std::vector<NeesResult> vo_nees(int runs, int frames,
                                const std::vector<vision::VisualOdometryOptions>& variants,
                                int first_seed = 200) {
  std::vector<NeesResult> out(variants.size());
  for (int m = 0; m < runs; ++m) {
    const OutdoorScene scene = vo_scene(static_cast<std::uint64_t>(first_seed + m));
    StereoSequenceOptions q = vo_sequence_options(frames);
    q.seed = static_cast<std::uint64_t>(10 * first_seed + m);
    const StereoSequence seq = plan_stereo_sequence(scene, q);
    RenderOptions ro;
    ro.noise_sigma = q.noise_sigma;
    Renderer renderer(camera::PinholeCamera(seq.intrinsics), ro);
    Rng rng(q.seed);
    std::vector<vision::StereoVisualOdometry> odos;
    for (vision::VisualOdometryOptions vo : variants) {
      vo.geometry = {seq.intrinsics.fx, seq.baseline_m, seq.intrinsics.cx, seq.intrinsics.cy};
      odos.emplace_back(vo);
    }
    cv::Mat left, right;
    for (std::size_t k = 0; k < seq.world_T_left.size(); ++k) {
      render_stereo_pair(renderer, scene.world, seq.world_T_left[k], seq.baseline_m, left, right,
                         nullptr, &rng);
      for (std::size_t v = 0; v < odos.size(); ++v) {
        const auto& st = odos[v].process(left, right);
        if (k == 0) continue;
        ++out[v].steps;
        out[v].seeded += st.seeded;
        out[v].failed += !st.ok;
      }
    }
    const Eigen::Isometry3d truth = seq.world_T_left[0].inverse() * seq.world_T_left.back();
    for (std::size_t v = 0; v < odos.size(); ++v)
      out[v].mean +=
          vision::planar_pose_nees(odos[v].pose(), truth, odos[v].pose_covariance()) / runs;
  }
  for (auto& r : out) {
    // The mean of `runs` NEES values of 3 dof is chi2(3 runs) / runs.
    r.lo = chi_square_quantile(0.025, 3.0 * runs) / runs;
    r.hi = chi_square_quantile(0.975, 3.0 * runs) / runs;
  }
  return out;
}

TEST(OutdoorScene, StereoOdometryCovarianceIsConsistent) {
  // pixel_sigma_px (0.75) was set on seeds 100..111; these runs (200..215) are disjoint.
  const int runs = 16;
  vision::VisualOdometryOptions old;
  old.pixel_sigma_px = 0.5;  // control: the former noise figure makes the covariance too small
  const auto n = vo_nees(runs, 6, {vision::VisualOdometryOptions{}, old});
  const NeesResult& r = n[0];
  std::printf("VO NEES (3 dof, %d runs of 5 steps): mean %.2f, 95 %% interval [%.2f, %.2f]; "
              "with 0.5 px: %.2f; %d of %d steps seeded, %d failed\n",
              runs, r.mean, r.lo, r.hi, n[1].mean, r.seeded, r.steps, r.failed);
  EXPECT_GT(n[1].mean, r.hi);
  EXPECT_EQ(r.failed, 0);
  EXPECT_GT(r.mean, r.lo);
  EXPECT_LT(r.mean, r.hi);
  EXPECT_GT(r.seeded, r.steps / 2);  // the constant-velocity seed is used
}

TEST(OutdoorScene, StereoOdometryRejectsIllConditionedSteps) {
  vision::VisualOdometryOptions vo;
  vo.max_condition = 1.5;  // no real information matrix is this well conditioned
  const auto n = vo_nees(1, 3, {vo, vision::VisualOdometryOptions{}});
  EXPECT_EQ(n[0].failed, n[0].steps);
  EXPECT_EQ(n[1].failed, 0);  // control
}

// The paper's estimator (trifocal transfer, ISPKF, RANSAC on three features) beside ours on the
// same rendered drive; docs/stereo-navigation.md, "Trifocal tensors and the ISPKF".
TEST(OutdoorScene, TrifocalIspkfOdometryBesideReprojection) {
  vision::VisualOdometryOptions tri;
  tri.estimator = vision::MotionEstimator::kTrifocalIspkf;
  const auto d = run_vo_variants(61, 0.25, {vision::VisualOdometryOptions{}, tri});
  std::printf("drift over %.1f m: reprojection %.2f %% (%.1f ms/frame), trifocal ISPKF %.2f %% "
              "(%.1f ms/frame)\n",
              d[0].length, 100 * d[0].final_error / d[0].length, d[0].cpu_ms_per_frame,
              100 * d[1].final_error / d[1].length, d[1].cpu_ms_per_frame);
  EXPECT_GT(d[1].length, 14.0);
  EXPECT_EQ(d[1].failed_steps, 0);
  EXPECT_LE(d[1].final_error, 0.03 * d[1].length);
  EXPECT_LE(d[1].max_error, 0.03 * d[1].length);
  EXPECT_LT(d[1].yaw_error_deg, 2.0);
  // Its covariance on the NEES runs of StereoOdometryCovarianceIsConsistent (fewer of them).
  const int runs = 8;
  const auto n = vo_nees(runs, 6, {tri, vision::VisualOdometryOptions{}});
  std::printf("NEES (3 dof, %d runs of 5 steps): trifocal ISPKF %.2f, reprojection %.2f; 95 %% "
              "interval [%.2f, %.2f]; %d trifocal steps failed\n",
              runs, n[0].mean, n[1].mean, n[0].lo, n[0].hi, n[0].failed);
  EXPECT_EQ(n[0].failed, 0);
  EXPECT_GT(n[0].mean, 0.3 * n[0].lo);  // loose: 8 runs, and the pixel noise was tuned for ours
  EXPECT_LT(n[0].mean, 3.0 * n[0].hi);
}

// The measurement of docs/stereo-navigation.md's table: both estimators on the 50 m drive of
// StereoOdometryDriftOn50mSequence (about a minute; run with --gtest_also_run_disabled_tests).
TEST(OutdoorScene, DISABLED_TrifocalIspkfOdometryOn50mSequence) {
  vision::VisualOdometryOptions tri;
  tri.estimator = vision::MotionEstimator::kTrifocalIspkf;
  const auto d = run_vo_variants(201, 0.25, {vision::VisualOdometryOptions{}, tri});
  EXPECT_EQ(d[1].failed_steps, 0);
  EXPECT_LE(d[1].final_error, 0.03 * d[1].length);
}

}  // namespace
}  // namespace visnav::sim
