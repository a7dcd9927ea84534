// "Neural Network Vision-Based Visual Servoing and Navigation for KSU-IMR Mobile Robot Using
// Epipolar Geometry" (JSCSE 3(3), SCSE'13) as `visnav reproduce learned` runs it:
// scenarios/paper/learned/.
#include <fmt/format.h>

#include <string>
#include <vector>

#include "papers.hpp"

namespace visnav::runtime {

namespace {

/// A start (x, y, heading) behind the goal at (1.8, 0, 0), facing the target: the paper's
/// "different mobile locations" (Fig. 9), its values ours.
PaperVariant start(double x, double y, double theta_deg, bool quick) {
  return {fmt::format("start ({}, {}, {} deg)", x, y, theta_deg),
          {fmt::format("robot.start.x={}", x), fmt::format("robot.start.y={}", y),
           fmt::format("robot.start.theta_deg={}", theta_deg)},
          quick};
}

}  // namespace

Paper learned_paper() {
  Paper p;
  p.id = "learned";
  p.title =
      "Neural Network Vision-Based Visual Servoing and Navigation for KSU-IMR Mobile Robot Using "
      "Epipolar Geometry (JSCSE 3(3), SCSE'13, 2013)";
  p.doc = "docs/learned-servoing.md";
  p.configs = {
      {"paper",
       {},
       "the paper's learning problem: 24 inputs, the differential feature changes f_d - f_c of "
       "the 8 points (u, v, apparent edge) -> the differential posture change (dx, dy, dtheta), "
       "over varied postures and goals, two hidden layers, backpropagation; the network is the "
       "controller: (v, omega) = K_p (dx, dtheta), saturated (controller.type network)"},
      {"ours",
       {"controller.type=learned", "controller.training.method=rprop"},
       "ours: the 8 points' absolute features -> the goal pose for this goal, labelled with the "
       "true pose, RPROP; the epipolar rotation first, then a posture law with the view window "
       "and the back-up (the learned-servo system's default)"}};
  p.columns = {{"error (23), training", "/learned_servo/training/train_mse"},
               {"error (23), validation", "/learned_servo/training/validation_mse"},
               {"wheel command RMS (rad/s)", "/learned_servo/training/command_rms/wheel_radps"},
               {"final feature error (px)", "/final/feature_error_px"}};
  const PaperFigure curve{"Training curve: error (23) against epoch",
                          "curve",
                          {"/learned_servo/training/curve", "epoch", "train_mse", "validation_mse"},
                          "log10 error (23), scaled outputs"};
  const PaperFigure wheels{
      "Wheel commands (rad/s): from the network's output against from the true posture change",
      "scatter",
      {"/learned_servo/training/wheels", "true_left", "network_left", "true_right",
       "network_right"},
      "from the network (rad/s)"};
  const PaperFigure path{"Paths from above (Fig. 7)", "path", {}, ""};
  const PaperFigure image{"Image trajectories of the 8 points (Fig. 8)", "image", {"points"}, ""};
  const PaperFigure commands{"Commands v (solid, m/s) and omega (dashed, rad/s) (Fig. 9)",
                             "series",
                             {"v_cmd", "omega_cmd"},
                             "v, omega"};
  const PaperFigure error{"Feature error", "series", {"feature_error_px"}, "RMS error (px)"};
  p.experiments = {
      {"training",
       "Training and the wheel-command error (sections V-A, V-B)",
       "paper/learned/servo",
       {start(0.8, 0.2, 12, true)},
       "the network trained on simulated patterns by backpropagation, error (23); "
       "'Difference in error was recorded within a range of (4x10^-6) for wheel motors "
       "movements' (no unit, no data set named).",
       {curve, wheels}},
      {"servo",
       "Servoing from different locations after training (section V-B, Figs. 7-9)",
       "paper/learned/servo",
       {start(0.8, 0.2, 12, true), start(1.0, 0.0, 0, true), start(0.7, -0.1, -8, false),
        start(1.2, -0.15, -8, false), start(1.0, -0.24, -7, false)},
       "the learned controller servos the robot to the desired posture (Figs. 7-8), its "
       "movement approaching zero (Fig. 9); no final errors given.",
       {path, image, commands, error}}};
  p.deviations = {
      "The paper gives no setup: the target (two colour squares at two depths: 8 coplanar "
      "points make F degenerate), camera, robot, goal and starts are ours "
      "(scenarios/paper/learned/servo.yaml says which).",
      "The third value per point: the paper's 24 inputs are 3 values per point; which third is "
      "not recoverable from the text. Ours is the apparent length of the square's vertical edge "
      "through the point (an image measure of inverse depth); the paper's input is its change.",
      "The paper's 4e-6 has no unit and no data set; ours is the RMS of the wheel-speed "
      "difference (rad/s) between the command from the network's output and from the true "
      "posture change, on fresh samples; the error (23) is on outputs scaled into +-0.95.",
      "The paper's network as the controller: a unicycle cannot make the lateral part dy of "
      "a posture change, so (19)-(20) command only (dx, dtheta): like two-input IBVS it can "
      "stall with a lateral offset (the Brockett limit), which the rows above measure.",
      "The run's stop rules are ours: converged at 1 px RMS for 5 frames; failed ('stalled') "
      "when the image error has not fallen by 1 % for 3 s. Success is the truth's 5 cm / 2 deg.",
      "Fig. 7's stereo views and Fig. 2's two cameras: the learned servo uses one camera; "
      "the paper's moving target (section V) is the learned-servo-moving scenario (ours only)."};
  p.demo =
      "`make demo` runs the built-in default scenario (epipolar homing, not this system); the "
      "learned-servo scenarios run ours, the goal-pose network with the posture law, because "
      "the paper's network alone stalls with a lateral offset (the servo rows above).";
  return p;
}

}  // namespace visnav::runtime
