// The stereo mapping system on the benchmarks' rendered outdoor sequence (640x480, f = 400 px,
// 0.25 m steps along a winding corridor through 60 obstacles): drift against the true poses and
// the global map against the scene's true occupancy, with control cases that must score worse.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/mapping/stereo_mapping.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/sim/outdoor_truth.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::sim {
namespace {

struct Mapped {
  mapping::DriftResult drift;
  mapping::MapQuality quality, shifted, blank;
  int failures = 0;
};

const Mapped& mapped() {
  static const Mapped m = [] {
    constexpr int kFrames = 40;  // 10 m
    const RenderedStereoSequence seq = render_reference_stereo_sequence(kFrames);
    mapping::StereoMappingOptions o;
    const camera::Intrinsics& K = seq.sequence.intrinsics;
    o.geometry = {K.fx, seq.sequence.baseline_m, K.cx, K.cy};
    mapping::StereoMapper mapper(o);
    for (int k = 0; k < kFrames; ++k) mapper.step(seq.left[k], seq.right[k]);
    Mapped out;
    out.failures = mapper.odometry_failures();
    std::vector<Eigen::Isometry3d> truth;
    for (const auto k : mapper.trajectory_frames())
      truth.push_back(seq.sequence.world_T_left[static_cast<std::size_t>(k)]);
    out.drift = mapping::evaluate_drift(mapper.trajectory(), truth);
    // The map's world is the first frame's ground frame; put it where that frame truly was.
    const Eigen::Isometry3d world_T_map = truth.front() * mapper.trajectory().front().inverse();
    const mapping::Grid map = mapper.classified_map();
    const OutdoorScene scene = make_outdoor_scene(reference_outdoor_scene_options());
    const mapping::Grid truth_grid =
        outdoor_truth_grid(scene, map.geometry, world_T_map, truth, K);
    out.quality = mapping::compare_maps(map, truth_grid);
    mapping::Grid shifted = map;  // the same map 1 m (10 cells) further along +x
    shifted.cells = cv::Mat(map.cells.size(), CV_8U, cv::Scalar(mapping::kUnknown));
    map.cells.colRange(0, map.cells.cols - 10).copyTo(shifted.cells.colRange(10, map.cells.cols));
    out.shifted = mapping::compare_maps(shifted, truth_grid);
    mapping::Grid blank = map;  // a map that saw no obstacles at all
    blank.cells.setTo(mapping::kFree, map.cells == mapping::kOccupied);
    out.blank = mapping::compare_maps(blank, truth_grid);
    std::printf("stereo mapping, %d frames: drift %.3f m over %.2f m (%.2f %%), heading %.2f deg, "
                "%d VO failures\n  map: occupied IoU %.3f (precision %.3f recall %.3f), free IoU "
                "%.3f, unknown IoU %.3f\n  shifted 1 m: occupied %.3f free %.3f; blank: occupied "
                "%.3f\n",
                kFrames, out.drift.final_error_m, out.drift.path_length_m, out.drift.drift_percent,
                out.drift.final_heading_error_deg, out.failures, out.quality.occupied_iou,
                out.quality.occupied_precision, out.quality.occupied_recall,
                out.quality.free_iou, out.quality.unknown_iou, out.shifted.occupied_iou,
                out.shifted.free_iou, out.blank.occupied_iou);
    return out;
  }();
  return m;
}

TEST(StereoMapping, DriftOnTheRenderedSequenceIsSmall) {
  const Mapped& m = mapped();
  EXPECT_EQ(m.drift.frames, 39);  // the first pair is held back (vision::SharpnessGate)
  EXPECT_NEAR(m.drift.path_length_m, 9.75, 0.3);
  // Measured 0.019 m (0.20 %) and 0.12 deg (0.012 m, 0.06 deg before the guided temporal search
  // of 2026-12-24, which finds other matches); the 50 m drive of docs/stereo-navigation.md ends at
  // 0.35 %. The bounds leave 5x for other OpenCV builds / floating-point orders.
  EXPECT_LT(m.drift.drift_percent, 0.6);
  EXPECT_LT(m.drift.final_heading_error_deg, 0.5);
  EXPECT_EQ(m.failures, 0);
}

TEST(StereoMapping, MapMatchesTheTrueOccupancyAndControlsScoreWorse) {
  const Mapped& m = mapped();
  EXPECT_GT(m.quality.cells, 100000);
  // Measured: occupied IoU 0.397 (precision 0.545, recall 0.593), free 0.47, unknown 0.98 (most
  // of the 80 m x 60 m grid is unseen in both). With SGBM's own sub-pixel fit it was 0.39 (0.44,
  // 0.78): the equiangular re-fit (mapping_disparity_options) moves faces back to their cells,
  // trading smeared cells, some of them inside the truth's footprints, for precision. Precision
  // is still low because the front faces smear in depth (docs/stereo-navigation.md, "Maps");
  // truth counts occluded cells as seen, which caps recall (sim::SeenGround's truth does not:
  // the stereo-mapping run's `stereo.map_seen`).
  EXPECT_GT(m.quality.occupied_iou, 0.3);
  EXPECT_GT(m.quality.occupied_precision, 0.45);
  EXPECT_GT(m.quality.occupied_recall, 0.5);
  EXPECT_GT(m.quality.free_iou, 0.38);
  EXPECT_GT(m.quality.unknown_iou, 0.9);
  // Controls: the map shifted by 1 m (measured 0.03), and a map without obstacles.
  EXPECT_LT(m.shifted.occupied_iou, 0.5 * m.quality.occupied_iou);
  EXPECT_LT(m.blank.occupied_iou, 1e-9);
}

// A faulty camera's pairs (sim::FaultyCamera): a dropped frame, a stale re-delivery and a blurred
// pair. Only fresh, sharp pairs are mapped, each under its source index, so the truth of frame k
// is compared with the estimate of frame k (before, the estimates were matched to the truth by
// step count, which under drops compared each pose with an earlier true one).
TEST(StereoMapping, StaleAndBlurredPairsAreRefusedAndFramesKeepTheirIndices) {
  const RenderedStereoSequence seq = render_reference_stereo_sequence(6);
  mapping::StereoMappingOptions o;
  const camera::Intrinsics& K = seq.sequence.intrinsics;
  o.geometry = {K.fx, seq.sequence.baseline_m, K.cx, K.cy};
  mapping::StereoMapper mapper(o);
  auto feed = [&](int k, double stamp, bool blur = false) {
    cv::Mat l = seq.left[static_cast<std::size_t>(k)], r = seq.right[static_cast<std::size_t>(k)];
    if (blur) {  // into new images: the sequence's stay sharp
      cv::blur(seq.left[static_cast<std::size_t>(k)], l = cv::Mat(), cv::Size(7, 1));
      cv::blur(seq.right[static_cast<std::size_t>(k)], r = cv::Mat(), cv::Size(7, 1));
    }
    return mapper.step(l, r, stamp, k);
  };
  EXPECT_TRUE(feed(0, 0.0).settling);  // nothing to judge its sharpness against yet
  EXPECT_TRUE(feed(1, 0.2).fused);
  EXPECT_TRUE(feed(3, 0.6).fused);        // frame 2 dropped
  EXPECT_TRUE(feed(1, 0.2).stale);        // frame 1 again: a latency spike
  const mapping::StereoMappingStep blurred = feed(4, 0.8, true);
  EXPECT_TRUE(blurred.degraded);
  EXPECT_FALSE(blurred.ok || blurred.fused);
  const mapping::StereoMappingStep last = feed(5, 1.0);
  EXPECT_TRUE(last.ok && last.fused && last.odometry.ok);
  EXPECT_EQ(mapper.trajectory_frames(), (std::vector<std::int64_t>{1, 3, 5}));
  EXPECT_EQ(mapper.stale_frames(), 1);
  EXPECT_EQ(mapper.degraded_frames(), 1);
  EXPECT_EQ(mapper.odometry_failures(), 0);
  std::vector<Eigen::Isometry3d> truth;
  for (const auto k : mapper.trajectory_frames())
    truth.push_back(seq.sequence.world_T_left[static_cast<std::size_t>(k)]);
  const mapping::DriftResult d = mapping::evaluate_drift(mapper.trajectory(), truth);
  std::printf("faulty pairs: drift %.3f m over %.2f m\n", d.final_error_m, d.path_length_m);
  EXPECT_LT(d.final_error_m, 0.02);
  // Control: the same estimates against the truth by step count (0, 1, 2) are off by the
  // frames dropped and refused (two steps of 0.25 m).
  std::vector<Eigen::Isometry3d> by_step(seq.sequence.world_T_left.begin(),
                                         seq.sequence.world_T_left.begin() + 3);
  EXPECT_GT(mapping::evaluate_drift(mapper.trajectory(), by_step).final_error_m, 0.3);
}

// A non-finite camera pose cast floor(NaN) to int before (undefined); now an Error. Control: a
// finite pose far off the grid sees nothing, so every cell stays unknown.
// The paper's XZ projection (section 3.1) levelled by the mount: on flat ground its plane is the
// one RANSAC fits (ours), so the sign conventions of the mounted plane are those of the fit; its
// local grid sees the same obstacles.
TEST(StereoMapping, MountedXZPlaneIsTheFittedPlaneOnFlatGround) {
  OutdoorSceneOptions so;
  so.roughness_m = 0.0;
  so.random_obstacles = 20;
  so.corridor_half_width_m = 1.0;
  const OutdoorScene scene = make_outdoor_scene(so);
  const camera::Intrinsics K{400, 400, 319.5, 239.5, 640, 480};
  Renderer renderer(camera::PinholeCamera(K), {});
  cv::Mat left, right;
  render_stereo_pair(renderer, scene.world, camera_pose_on_ground(scene, 0.0, 0.0, 0.0, 0.6, 0.12),
                     0.12, left, right);
  auto first_step = [&](mapping::GroundProjection projection, double pitch) {
    mapping::StereoMappingOptions o;
    o.geometry = {K.fx, 0.12, K.cx, K.cy};
    o.ground_projection = projection;
    o.mount_height_m = 0.6;
    o.mount_pitch_rad = pitch;
    mapping::StereoMapper mapper(o);
    mapper.step(left, right);  // held back: the sharpness gate's first pair
    const mapping::StereoMappingStep step = mapper.step(left, right);
    return std::pair{step, mapper.local_grid().grid.count(mapping::kOccupied)};
  };
  const auto [fitted, fitted_occupied] = first_step(mapping::GroundProjection::kFittedPlane, 0.0);
  const auto [xz, xz_occupied] = first_step(mapping::GroundProjection::kCameraXZ, 0.12);
  ASSERT_TRUE(fitted.plane_found && xz.plane_found && xz.fused);
  const double angle = std::acos(std::min(1.0, fitted.plane.normal.dot(xz.plane.normal)));
  std::printf("XZ plane vs fitted: %.2f deg, heights %.3f / %.3f m, occupied cells %d / %d\n",
              angle * 180 / M_PI, xz.plane.camera_height_m, fitted.plane.camera_height_m,
              xz_occupied, fitted_occupied);
  EXPECT_LT(angle, 0.01);
  EXPECT_NEAR(xz.plane.camera_height_m, fitted.plane.camera_height_m, 0.02);
  EXPECT_GT(xz_occupied, 0.5 * fitted_occupied);
  // Control: a mount assumed level (pitch 0) is 0.12 rad off the ground.
  const mapping::StereoMappingStep level = first_step(mapping::GroundProjection::kCameraXZ, 0.0).first;
  EXPECT_GT(std::acos(std::min(1.0, fitted.plane.normal.dot(level.plane.normal))), 0.1);
}

TEST(OutdoorTruth, RejectsNonFinitePosesAndIgnoresFarOnes) {
  const OutdoorScene scene = make_outdoor_scene(reference_outdoor_scene_options());
  const mapping::GridGeometry g{0.1, {0.0, -2.0}, 40, 40};
  const camera::Intrinsics K{400, 400, 320, 240, 640, 480};
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  EXPECT_THROW(outdoor_truth_grid(scene, g, id, {bad}, K), Error);
  EXPECT_THROW(outdoor_truth_grid(scene, g, bad, {id}, K), Error);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1e30, -1e30, 0.0);
  EXPECT_EQ(outdoor_truth_grid(scene, g, id, {far}, K).count(mapping::kUnknown), 40 * 40);
}

// The occlusion-aware truth: one box 4 m ahead of a camera on flat ground. Its front face and the
// ground before and beside it are seen; its back, the ground behind it and everything past the
// local grid's 10 m are unknown.
TEST(OutdoorTruth, SeenGroundLeavesOutWhatTheBoxHides) {
  OutdoorSceneOptions so;
  so.random_obstacles = 0;
  so.ball = false;
  so.roughness_m = 0.0;
  OutdoorObstacle box;
  box.centre = {4.5, 0.0};
  box.size = {1.0, 1.0};
  box.height = 1.0;
  so.obstacles = {box};
  const OutdoorScene scene = make_outdoor_scene(so);
  const camera::PinholeCamera cam(camera::Intrinsics{200, 200, 159.5, 119.5, 320, 240});
  Renderer renderer(cam);
  const Eigen::Isometry3d T = camera_pose_on_ground(scene, 0.0, 0.0, 0.0, 0.6, 0.12);
  cv::Mat left, right, depth;
  render_stereo_pair(renderer, scene.world, T, 0.12, left, right, &depth);
  SeenGround seen(scene);
  seen.add(depth, cam.intrinsics(), T, mapping::LocalGridOptions{}.geometry);
  EXPECT_EQ(seen.views(), 1);
  // A grid on the world's ground, 0.1 m cells over x in [0, 14), y in [-3, 3).
  const mapping::GridGeometry g{0.1, {0.0, -3.0}, 140, 60};
  const mapping::Grid t = seen_truth_grid(scene, g, Eigen::Isometry3d::Identity(), seen);
  auto at = [&](double x, double y) {
    int r = 0, c = 0;
    EXPECT_TRUE(g.cell_of({x, y}, r, c));
    return t.cells.at<std::uint8_t>(r, c);
  };
  EXPECT_EQ(at(4.02, 0.0), mapping::kOccupied);  // the front face (x = 4)
  EXPECT_EQ(at(4.02, 0.3), mapping::kOccupied);
  EXPECT_EQ(at(3.0, 0.0), mapping::kFree);       // the ground before it
  EXPECT_EQ(at(4.5, 1.5), mapping::kFree);       // and beside it
  EXPECT_EQ(at(4.95, 0.0), mapping::kUnknown);   // its back (x = 5)
  EXPECT_EQ(at(4.5, 0.0), mapping::kUnknown);    // its inside
  EXPECT_EQ(at(6.0, 0.0), mapping::kUnknown);    // the ground it hides
  EXPECT_EQ(at(12.0, 0.0), mapping::kUnknown);   // past the local grid
  // The footprint truth counts the whole box; the seen one only its face.
  const mapping::Grid all = outdoor_truth_grid(scene, g, Eigen::Isometry3d::Identity());
  EXPECT_GT(all.count(mapping::kOccupied), 3 * t.count(mapping::kOccupied));
  EXPECT_GT(t.count(mapping::kOccupied), 5);
  EXPECT_THROW(seen.add(cv::Mat(10, 10, CV_32F), cam.intrinsics(), T, g), Error);
}

}  // namespace
}  // namespace visnav::sim
