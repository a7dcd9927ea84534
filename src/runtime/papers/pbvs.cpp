// "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS Towards IBVS" (book
// chapter, University of Pisa) as `visnav reproduce pbvs` runs it: scenarios/paper/pbvs/. Its
// experiments run three systems (pbvs-fov / pbvs-single-law, visual-map, fov-path-ibvs), so the
// two configurations differ per experiment (PaperExperiment::config_overrides).
#include <fmt/format.h>

#include <string>
#include <vector>

#include "papers.hpp"
#include "visnav/planning/fov_path_report.hpp"
#include "visnav/planning/fov_paths.hpp"

namespace visnav::runtime {

namespace {

// The FOV-path scenarios' geometry (scenarios/paper/pbvs/fov-*.yaml): the feature at (3, 0), the
// goal at (2, 0). The partition of the plane (chapter Fig. 1.8) for the plan's half view.
std::vector<PaperCurve> partition(double half_fov_deg) {
  planning::FovPathOptions o = planning::fov_path_options(half_fov_deg);
  o.landmark = Eigen::Vector2d(3.0, 0.0);
  std::vector<PaperCurve> curves;
  for (const auto& c : planning::fov_partition_curves(Eigen::Vector2d(2.0, 0.0), o, 3.0)) {
    PaperCurve pc;
    pc.name = fmt::format("{} (Delta {:.0f} deg)", c.name, half_fov_deg);
    for (const Eigen::Vector2d& p : c.points) {
      pc.xs.push_back(p.x());
      pc.ys.push_back(p.y());
    }
    pc.dashed = c.name[0] != 'T';  // the spirals solid, the lines and arcs dashed
    curves.push_back(std::move(pc));
  }
  return curves;
}

std::vector<std::string> with(std::vector<std::string> v, const std::string& more) {
  v.push_back(more);
  return v;
}

PaperVariant start(double x, double y, double theta_deg, bool quick) {
  return {fmt::format("start ({:.1f}, {:.1f}, {:.0f} deg)", x, y, theta_deg),
          {fmt::format("robot.start={{x: {}, y: {}, theta_deg: {}}}", x, y, theta_deg)},
          quick};
}

std::vector<PaperVariant> seeds(int n) {
  std::vector<PaperVariant> v;
  for (int s = 1; s <= n; ++s)
    v.push_back({fmt::format("seed {}", s), {fmt::format("run.seed={}", s)}, s == 1});
  return v;
}

}  // namespace

Paper pbvs_paper() {
  Paper p;
  p.id = "pbvs";
  p.title =
      "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS Towards IBVS (book "
      "chapter, University of Pisa)";
  p.doc = "docs/pbvs-fov.md";
  p.configs = {
      {"paper",
       {},
       "the chapter's method where we have it: the five switched laws switching at Delta_j "
       "alone (no turn guard; our retreat and final IBVS on the goal image kept); the visual map's "
       "navigation advancing only when the next node localises, explored at 10 Hz; the FOV "
       "paths with Omega from the general F of >= 8 points, once, a SIFT-tracked feature, the "
       "loop at 7 Hz and Delta = pi/6 (per experiment below)"},
      {"ours",
       {},
       "the project's defaults (the built-in scenarios): the turn guard and the retreats of "
       "pbvs-fov; the map's reach rule at 5 Hz; Omega from the planar F re-measured while "
       "driving, the colour square's centre, 10 Hz, Delta = 22 deg"}};
  p.columns = {{"max bearing (deg)", "/fov/max_bearing_deg"},
               {"frames outside the view", "/fov/violations"},
               {"switches", "/fov/switches"},
               {"EKF median error (m)", "/ekf/position_error_median_m"},
               {"least squares median error (m)", "/ekf/least_squares_position_error_median_m"},
               {"word", "/omega_along_path/final_word"},
               {"Omega error, first (rad)", "/plan/omega_error_rad"},
               {"landmarks: EKF median error (m)", "/map/landmarks/ekf_median_error_m"},
               {"landmarks: triangulation median error (m)",
                "/map/landmarks/triangulation_median_error_m"},
               {"map nodes", "/map/nodes"},
               {"nodes visited", "/map/nodes_visited"}};

  const PaperFigure path{"Path from above", "path", {}, ""};
  const PaperFigure image4{
      "Image trajectories of the four features (Figs. 1.3-1.4: the final "
      "image against the goal image)",
      "image",
      {"feature0_u", "feature0_v", "feature1_u", "feature1_v", "feature2_u", "feature2_v",
       "feature3_u", "feature3_v"},
      ""};
  const PaperFigure pbvs_errors{
      "Errors over time: rho (solid, m) and the image error of the "
      "final IBVS (dashed, px)",
      "series",
      {"rho_m", "feature_error_px"},
      "rho (m), image error (px)"};
  const PaperFigure bearing{"Largest feature bearing (estimated; Delta = 30, Delta_j = 22.5 deg)",
                            "series",
                            {"max_bearing_est_deg"},
                            "bearing (deg)"};
  const PaperFigure heading{"Heading", "series", {"true_theta_deg"}, "heading (deg)"};
  PaperFigure fov_partition{"The FOV partition (Fig. 1.8) with the driven paths", "path", {}, ""};
  fov_partition.background = {{"paper", partition(30.0)}, {"ours", partition(22.0)}};
  const PaperFigure fov_image{
      "Image trajectory of the tracked feature (solid) and the current "
      "arc's end point (dashed) (Figs. 1.9-1.11)",
      "image",
      {"feature_u", "feature_v", "target_u", "target_v"},
      ""};
  const PaperFigure fov_error{
      "Feature error to the desired pixel", "series", {"feature_error_px"}, "error (px)"};

  // The paper's FOV-path configuration (section 1.4.2): Omega from >= 8 points (the general F),
  // measured once; the SIFT feature; the loop at about 7 Hz; Delta = pi/6. The camera (ours):
  // f = 200 px, a half view of 38.7 deg, so that the SIFT blob on the spiral's column
  // (X = f tan Delta) keeps its support inside the image (with f = 250 px it is lost there).
  const std::vector<std::string> fov_paper = {"perception.omega_model=general",
                                              "perception.feature=sift",
                                              "perception.omega_every_frames=0",
                                              "controller.replan_omega_rad=0",
                                              "run.dt=0.142857",
                                              "controller.plan_half_fov_deg=30",
                                              "camera.fx=200",
                                              "camera.fy=200"};
  const std::string fov_reported =
      "the tracked feature follows the planned image path; its final position 'almost "
      "coincident' with the desired one; the final pose close to the goal, the error 'mostly a "
      "translation along Y_w' (pictures, no numbers)";

  p.experiments = {
      {"parking",
       "Experiment 1: PBVS parking under the FOV constraint (section 1.3.5, Figs. 1.3-1.4)",
       "paper/pbvs/parking",
       {start(-2.5, 1.2, -14.3, true), start(-3.0, 0.8, -10.0, false),
        start(-2.2, 1.5, -22.0, false)},
       "the robot parks with every feature in view and the final image matches the goal image "
       "(images only: no final error, no switch count); the EKF 'outperforms the least mean "
       "squares approach' (section 1.3.1, no numbers)",
       {path, bearing, image4, pbvs_errors},
       {{"paper", {"controller.turn_guard=none"}}}},
      {"single-law",
       "Law (1.7) alone (section 1.3.2: why the laws are switched)",
       "paper/pbvs/single-law",
       {start(-2.5, 1.2, -14.3, true)},
       "no experiment: the chapter states that no single law keeps the features in the FOV "
       "(section 1.3.3)",
       {path, bearing}},
      {"map",
       "Experiment 2: the hybrid visual map and navigation in it (section 1.3.5, Figs. 1.5-1.7)",
       "paper/pbvs/map",
       {{"kidnapped at (0.3, -3.3, 15 deg), goal node 8", {}, true}},
       "a 50 s mapping run with the EKF at 10 Hz (T = 0.1 s) builds the image graph (Fig. 1.5), "
       "the EKF outperforming least squares (section 1.3.1); "
       "the kidnapped robot recognises its node and parks at I_3 from I_5 through the nodes of "
       "Fig. 1.7 (images, no numbers)",
       {path, heading},
       {{"paper", {"controller.reach_m=0.01", "controller.explore.dt=0.1"}}}},
      {"fov-sl",
       "FOV paths, experiment 1: the word SL in region I (section 1.4.2, Fig. 1.10)",
       "paper/pbvs/fov-sl",
       seeds(3),
       "the path SL: counter-clockwise rotation, forward, clockwise rotation; " + fov_reported,
       {fov_partition, fov_image, fov_error},
       {{"paper", fov_paper}}},
      {"fov-sl-t1",
       "FOV paths, experiment 2: the word SL-T1_P in region III (section 1.4.2, Fig. 1.11)",
       "paper/pbvs/fov-sl-t1",
       seeds(3),
       "the path SL-T1_P: rotation, forward to the view's edge, the spiral with the feature on "
       "the edge, rotation; " +
           fov_reported,
       {fov_partition, fov_image, fov_error},
       // With Delta = pi/6 the scenario's start is in region I: the paper configuration starts
       // 0.3 m further aside, in region III (visnav fov-path --half-fov-deg 30 --goal 2,0
       // --landmark 3,0 --start 0.8,-0.9: SL-T1_P).
       {{"paper", with(fov_paper, "robot.start={x: 0.8, y: -0.9, theta_deg: 10}")}}}};
  p.deviations = {
      "Experiment 1's setup is ours: four colour posters of known height stand for the four "
      "scene features (the paper: XVision tracking on a TRC LabMate), their layout, the start "
      "and the 320x240 camera with f = 250 px; Delta = pi/6 and Delta_j = pi/8 are the paper's.",
      "The paper's switching is instantaneous; ours comes once a 0.1 s frame and a command acts "
      "one period late, so the paper configuration (no turn guard) can overshoot Delta_j by a "
      "frame's turn (docs/pbvs-fov.md, 'The limit cycle').",
      "The final IBVS on the goal image (both configurations) is ours: the chapter shows the "
      "final image matching the goal image (Fig. 1.4) but gives no law for the last "
      "centimetres; its dead zone rho_D alone stops short (docs/pbvs-fov.md, 'Parking on the "
      "truth').",
      "EKF against least squares: both localise on every frame of the same run (the EKF in the "
      "loop, the least squares (1.5) from the same pixels, logged); the columns give the median "
      "position error of each against the truth.",
      "The visual map navigates on 3-D features triangulated from two views with the odometry "
      "(docs/visual-map.md) in both configurations; the chapter's EKF (one per landmark, fed by "
      "every frame matched to its node, the odometry poses taken as known) runs beside it on the "
      "same exploration and both are measured against the rendered truth (the landmark "
      "columns), but the map keeps the triangulation, and the robot does not stop at the nodes.",
      "The visual map's room, route (a 21 m loop, 68 s, where the paper's run took 50 s), start "
      "and goal node are ours.",
      "FOV paths: the feature is a green square's centre 0.25 m above the camera (ours: colour "
      "detection; the paper configuration tracks the goal image's SIFT keypoint at that centre "
      "by its descriptor); the scene, the start, the goal and the gains are ours; the plan's "
      "Delta is 22 deg in ours (inside the f = 300 px camera's 28 deg), pi/6 in the paper "
      "configuration, whose camera (f = 200 px, 38.7 deg) is ours: with f = 250 px (32.6 deg) "
      "the SIFT blob on the spiral's column, 16 px from the image's edge, was lost (measured: "
      "the region-III run ended 'lost' 3.4 cm and 30 deg off).",
      "The paper configuration's SIFT feature: the goal image's largest keypoint at the square's "
      "centre (all its orientations), recognised by descriptor in every frame (ratio 0.8, a "
      "40 px jump gate) and carried by Lucas-Kanade optical flow where SIFT misses it, as the "
      "chapter's setups use SIFT recognition and OpenCV's optical flow (section 1.3.5).",
      "The chapter computes the plan's word from the image by Levenberg-Marquardt as ours; its "
      "region VIII (behind the feature) is ours, found by brute force "
      "(docs/fov-optimal-paths.md)."};
  p.demo =
      "`make demo` runs the built-in default scenario (epipolar homing, not this chapter); the "
      "built-in pbvs-fov, visual-map and fov-path-region-* scenarios run ours, measured over "
      "200 starts each (README's table).";
  return p;
}

}  // namespace visnav::runtime
