// The colour-target set-point report as `visnav reproduce colour` runs it:
// scenarios/paper/colour/.
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "papers.hpp"

namespace visnav::runtime {

namespace {

// The colour target `lateral` m aside, 3 m down the room, facing the start; a box behind it for
// the range finder; the goal 0.8 m in front of it, facing it (scenarios/paper/colour/*.yaml).
PaperVariant colour_target_aside(double lateral, bool quick) {
  const double b = std::atan2(lateral, 3.0), deg = b * 180.0 / M_PI;
  return {fmt::format("target {:.2f} m aside ({:.1f} deg)", std::abs(lateral), std::abs(deg)),
          {fmt::format("world.posters=[{{centre: [3.0, {:.3f}, 0.3], yaw_deg: {:.2f}, side_m: "
                       "0.2, border_m: 0.05}}]",
                       lateral, 180.0 + deg),
           fmt::format("world.boxes=[{{centre: [{:.3f}, {:.3f}, 0.25], size: [0.12, 0.4, 0.5], "
                       "yaw_deg: {:.2f}, texture: solid}}]",
                       3.0 + 0.12 * std::cos(b), lateral + 0.12 * std::sin(b), deg),
           fmt::format("controller.goal={{x: {:.3f}, y: {:.3f}, theta_deg: {:.2f}}}",
                       3.0 - 0.8 * std::cos(b), lateral - 0.8 * std::sin(b), deg)},
          quick};
}

}  // namespace

Paper colour_paper() {
  Paper p;
  p.id = "colour";
  p.title = "Set-Point Control of a Mobile Robot with Real-Time Visual Servoing (X80SV, 2016)";
  p.doc = "docs/ibvs-colour.md";
  p.configs = {
      {"paper", {}, "the report's method: the four corners' IBVS law (3.10) through N (3.8) from "
                    "the start, the depth from the one-beam range finder"},
      {"ours", {"controller.type=pbvs-ibvs"},
       "ours: PBVS on the square's corners (the goal-frame EKF and the switched FOV laws) to the "
       "set-point, then the same IBVS law"}};
  const PaperFigure path{"Path from above (Figs. 4.2 / 4.6 / 4.10)", "path", {}, ""};
  const PaperFigure error{"Feature error (Figs. 4.3 / 4.7 / 4.11)", "series",
                          {"feature_error_px"}, "error (px)"};
  const PaperFigure centre{"Image trajectory of the square's centre (Figs. 4.4 / 4.8 / 4.12)",
                           "image", {"target_centroid_u", "target_centroid_v"}, ""};
  const PaperFigure speeds{"Velocity (solid, m/s) and rotation (dashed, rad/s) (Figs. 4.5 / 4.9 "
                           "/ 4.13)", "series", {"v_cmd", "omega_cmd"}, "v, omega"};
  const std::string converges =
      "the four points' errors decrease to small values and the robot reaches the target "
      "(curves, then no numbers: the report gives no final pose error).";
  std::vector<PaperVariant> left, right;
  for (double l : {0.15, 0.3, 0.6, 0.9}) {
    left.push_back(colour_target_aside(l, l == 0.15 || l == 0.9));
    right.push_back(colour_target_aside(-l, l == 0.9));
  }
  p.experiments = {
      {"left", "Target on the left (section 4.2)", "paper/colour/left", left,
       "the robot curves to the left; " + converges, {path, error, centre, speeds}},
      {"ahead", "Target ahead (section 4.3)", "paper/colour/ahead",
       {{"start 2.2 m from the goal", {}, true},
        {"start 1.2 m from the goal", {"robot.start.x=1.0"}, false}},
       "the robot moves in a straight line; " + converges, {path, error, centre, speeds}},
      {"right", "Target on the right (section 4.4)", "paper/colour/right", right,
       "the robot curves to the right; " + converges, {path, error, centre, speeds}}};
  p.deviations = {
      "The report gives no distances: the poster 3 m down the room, 0.15-0.9 m aside and facing "
      "the start, the goal 0.8 m in front of it, are ours (a figure variant each).",
      "The report's figures show the robot reaching the target in all three cases; with its law "
      "alone ours stalls once the target is 0.3 m or more aside (the rows above): IBVS on the "
      "four corners commands v and omega by least squares, the corners' spread (approach) "
      "outweighs their common shift (turn), and the robot drives forward while the target slides "
      "out of view. Ours adds the PBVS phase for that reason.",
      "The range finder is one beam along the optical axis with 5 mm noise (the report: 'the "
      "on-board distance finder'); off the target it reads the box or the wall behind it.",
      "A run ends 'stalled' when the image error stops falling for 3 s (ours; the report has no "
      "stop rule). Success is the truth's 5 cm / 2 deg, not the image error.",
      "Colour: our segmentation thresholds hue and saturation (the report: HSV); frames are "
      "undistorted with a Zhang calibration of the simulated webcam, as the report calibrates."};
  p.demo =
      "`make demo` runs the built-in default scenario (epipolar homing, not this system); the "
      "colour scenarios (ibvs-colour-*) run ours, PBVS then IBVS, because the report's law "
      "alone stalls from 0.3 m aside (the table above).";
  return p;
}

}  // namespace visnav::runtime
