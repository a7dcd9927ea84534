// "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments" (Melon tracked robot,
// Bumblebee2) as `visnav reproduce stereo` runs it: scenarios/paper/stereo/.
#include <string>
#include <vector>

#include "papers.hpp"

namespace visnav::runtime {

Paper stereo_paper() {
  Paper p;
  p.id = "stereo";
  p.title =
      "Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments (Melon, Bumblebee2)";
  p.doc = "docs/stereo-navigation.md";
  p.configs = {
      {"paper",
       {"perception.object_histogram=hue", "perception.ground=xz", "perception.column_check=false",
        "perception.disparity_cost=mi", "perception.odometry=trifocal"},
       "the paper's choices where we have them: disparity by SGM with mutual information "
       "(section 3.1, Hirschmueller), visual odometry by two trifocal tensors and an ISPKF "
       "(section 3.2, eqs. 2-3), the object found by its hue histogram (section 4.3), the local "
       "map by projecting the cloud onto the camera's XZ plane (section 3.1; here at the known "
       "mount's height and pitch), no filter of ours on the cloud"},
      {"ours",
       {},
       "ours: OpenCV's SGBM, the stereo reprojection error minimised by Gauss-Newton, a "
       "hue-saturation histogram, the cloud projected onto the ground plane fitted by RANSAC in "
       "each frame, obstacle pixels checked against their image column"}};
  p.columns = {
      {"object error (m)", "/object_position_error_m"}, {"collisions", "/collisions"},
      {"map occupied IoU", "/stereo/map/occupied_iou"}, {"map free IoU", "/stereo/map/free_iou"},
      {"VO drift (%)", "/stereo/drift/drift_percent"},  {"VO failed steps", "/stereo/vo_failures"}};
  const PaperFigure global_map{
      "Global map, planned paths and the driven path (Figs. 9, 10-C)", "plot", {"exploration"}, ""};
  const PaperFigure local_map{
      "Local map with the planned path (blue) and the visual odometry "
      "(green), last frame (Fig. 11-B)",
      "plot",
      {"local_map"},
      ""};
  const PaperFigure probability{
      "Probability of the object: mean back-projection of the left "
      "image's blob (Fig. 12-B)",
      "series",
      {"object_probability"},
      "probability"};
  const PaperFigure frame{
      "Last left frame and its disparity (Figs. 10-A/B, 11-A, 12-A)", "plot", {"last_frame"}, ""};
  const PaperFigure map{
      "Global map and the odometry paths (Figs. 6, 10-C)", "plot", {"stereo_map"}, ""};
  const PaperFigure drift{
      "Visual odometry drift against distance (section 3.2)", "plot", {"drift"}, ""};
  p.experiments = {
      {"explore",
       "Exploration to the red ball (section 5, Figs. 9-12)",
       "paper/stereo/explore",
       {{"field of seed 1", {}, true},
        {"field of seed 2", {"run.seed=2"}, false},
        {"field of seed 3", {"run.seed=3"}, false}},
       "the robot explores the unknown field without colliding and stops on finding the red "
       "ball (one run, Figs. 9-12; no numbers).",
       {global_map, local_map, probability}},
      {"shadows",
       "Robustness to shadows (Fig. 11-A)",
       "paper/stereo/shadows",
       {{"unlit (no shadows)", {"world.outdoor.sun.shadows=false"}, false},
        {"sun at 45 deg", {"world.outdoor.sun.elevation_deg=45"}, false},
        {"sun at 20 deg (long shadows)", {}, true},
        {"sun at 20 deg, field of seed 2", {"run.seed=2"}, false},
        {"sun at 20 deg, field of seed 3", {"run.seed=3"}, false}},
       "shadows darken half of the image, and the navigation is robust to them (Fig. 11-A; "
       "no numbers).",
       {frame, local_map, probability}},
      {"mapping",
       "Global map and visual odometry on a 20 m drive (section 3, Figs. 3-6, 10-C)",
       "paper/stereo/mapping",
       {{"20 m corridor", {}, false}, {"first 8 m", {"controller.length_m=8"}, true}},
       "local maps put together by the visual odometry make the global map (Figs. 6, 10-C; "
       "no numbers, no drift figure).",
       {map, drift},
       // stereo-mapping has no object to find: the paper's mapping choices only.
       {{"paper",
         {"perception.ground=xz", "perception.column_check=false", "perception.disparity_cost=mi",
          "perception.odometry=trifocal"}}}}};
  p.deviations = {
      "Disparity: the paper's SGM with mutual information (Hirschmueller 2008) is our own code "
      "(vision/sgm_mi.hpp: 8 paths, hierarchical MI, left-right check); ours is OpenCV's "
      "semi-global block matching (SGBM, a Birchfield-Tomasi cost). Both keep our texture "
      "filter. MI matters for radiometric differences between the two cameras, which the "
      "simulator does not have (both cameras share one exposure), and costs about 2x SGBM's "
      "CPU time (docs/stereo-navigation.md). Its peak filter (section 3.4.1) is built.",
      "Visual odometry: the paper's two trifocal tensors and iterated sigma-point Kalman filter "
      "(after Kitt et al. 2010) are our own code (vision/trifocal.hpp: H&Z tensor and point "
      "transfer, RANSAC on 3-feature ISPKF updates); ours minimises the stereo reprojection "
      "error by Gauss-Newton (libviso2-style). Both share the features (bucketed FAST + ORB) "
      "and the circular matching; the paper's filter restarts from the constant-velocity "
      "prediction with a fixed prior each step (Kitt carries the motion as a filter state).",
      "The paper's XZ projection assumes the camera's XZ plane is the ground; ours projects onto "
      "the ground plane fitted in each frame. The paper configuration levels the XZ plane by "
      "the known mount (0.6 m, pitched 7 deg down), so on flat ground the two agree; on our "
      "uneven ground (and when the robot pitches on it) they differ: the rows above measure it.",
      "The object: the paper back-projects a hue histogram of the sample image; ours adds "
      "saturation. Both ignore grey and dark pixels (saturation < 60, value < 40), whose hue "
      "is noise, and both need the ball in both images of the pair (ours).",
      "Fig. 12-B shows the back-projection image; ours plots the mean back-projection over the "
      "left image's largest blob against time (0 when there is none).",
      "The fields, the ball's placement, the rates, speeds and the search area are ours (the "
      "paper shows one run on its field and reports no numbers); a differential drive stands in "
      "for the tracked Melon. Success is the simulator's truth: the ball found within 0.5 m, no "
      "collision.",
      "Shadows: our renderer darkens the pixels the sun cannot see to 0.45 of their colour "
      "(an orthographic shadow map from the sun); no shading by the surfaces' orientation, and "
      "both cameras see the same light. Off by default (every other scenario renders as before).",
      "The mapping drive follows a fixed corridor by pure pursuit on wheel odometry (ours), so "
      "that the map and the odometry of both methods are measured on the same path."};
  p.demo =
      "`make demo` runs the built-in default scenario (epipolar homing, not this system); the "
      "stereo scenarios (stereo-explore, stereo-mapping) run ours, measured in "
      "docs/stereo-navigation.md.";
  return p;
}

}  // namespace visnav::runtime
