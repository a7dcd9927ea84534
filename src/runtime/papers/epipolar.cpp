// "Nonholonomic epipolar visual servoing" (ICRA 2006) as `visnav reproduce epipolar` runs it:
// scenarios/paper/epipolar/.
#include <string>
#include <vector>

#include "papers.hpp"

namespace visnav::runtime {

namespace {

std::vector<PaperVariant> noise_variants() {
  std::vector<PaperVariant> v;
  for (const char* s : {"0.1", "0.5", "1", "2"}) {
    const std::string sigma(s);
    v.push_back({"sigma = " + sigma + " px",
                 {"perception.noise_px=" + sigma, "perception.sigma_px=" + sigma},
                 sigma == "0.1" || sigma == "2"});
  }
  return v;
}

// Fig. 8: the true focal length changes, the law keeps its own (300 px).
std::vector<PaperVariant> focal_variants() {
  std::vector<PaperVariant> v;
  for (const char* f : {"240", "300", "360"}) {
    const std::string fx(f);
    v.push_back({"true f = " + fx + " px, assumed 300",
                 {"camera.fx=" + fx, "camera.fy=" + fx, "perception.assumed.fx=300",
                  "perception.assumed.fy=300"},
                 fx == "240"});
  }
  return v;
}

// Fig. 9: the law assumes the principal point at the centre (x0 = 0), the true one is off.
std::vector<PaperVariant> principal_point_variants() {
  std::vector<PaperVariant> v;
  for (int d : {0, 10, 20}) {
    v.push_back({"x0 off by " + std::to_string(d) + " px",
                 {"camera.cx=" + std::to_string(159.5 + d), "perception.assumed.cx=159.5"},
                 d == 20});
  }
  return v;
}

}  // namespace

Paper epipolar_paper() {
  Paper p;
  p.id = "epipolar";
  p.title = "Nonholonomic epipolar visual servoing (ICRA 2006)";
  p.doc = "docs/epipolar-servoing.md";
  p.configs = {
      {"paper", {}, "the paper's method: its IO-linearising law (5)-(7), F by 7-point MAPSAC, "
                    "and its ending, one final rotation from the image features once the "
                    "epipoles jump; Harris-Laplace points with mutual matching in image mode"},
      {"ours",
       {"controller.last_metre=true", "controller.compensate_offset=true",
        "perception.features=sift", "perception.ratio=0.8"},
       "ours: the same law, then the last metre closed from the feature scale and the rotation "
       "twice (the default of the built-in epipolar scenarios), GRIC and the seek; SIFT with "
       "Lowe's ratio; the camera offset compensated"}};
  p.columns = {{"lateral x (m)", "/final/goal_frame/paper_x_m"},
               {"depth z (m)", "/final/goal_frame/paper_z_m"}};
  const PaperFigure path{"Paths", "path", {}, ""};
  const PaperFigure rotation{"Rotation", "series", {"true_theta_deg"}, "heading (deg)"};
  const PaperFigure epipoles{"Epipoles e_c (solid), e_t (dashed)", "series",
                             {"e_c_px", "e_t_px"}, "epipole (px)"};
  p.experiments = {
      {"noise",
       "Image noise (section VI-A, Figs. 6-7)",
       "paper/epipolar/simulation",
       noise_variants(),
       "robust to image noise: the paths and rotations superpose for sigma 0.1-2 px; the "
       "epipoles are ill-conditioned in the last phase (from 40 s on). No final errors given.",
       {path, rotation, epipoles}},
      {"focal",
       "Focal length error (section VI-A, Fig. 8)",
       "paper/epipolar/simulation",
       focal_variants(),
       "the path is the same for every focal length, only the control output scales.",
       {path, rotation}},
      {"principal-point",
       "Principal point error (section VI-A, Fig. 9)",
       "paper/epipolar/simulation",
       principal_point_variants(),
       "a lateral error without rotation error, growing with the principal point's error.",
       {path, rotation}},
      {"real",
       "The real experiment's setup (section VI-B, Fig. 12)",
       "paper/epipolar/real",
       {{"0.5 Hz, 0.04 m/s, 0.02 rad/s, uncalibrated", {}, true}},
       "final error 8 cm lateral (x) and 11 cm in depth (z), negligible rotation (the camera is "
       "off the rotation axis).",
       {{"Lateral, depth, rotation (Fig. 12 a-c)", "series",
         {"true_y", "true_x", "true_theta_deg"}, "y, x (m), heading (deg)"},
        path,
        epipoles,
        {"Matches per step (Fig. 12 f)", "series", {"matches"}, "matches"},
        {"Image sequence (Fig. 11)", "frames", {"5"}, ""}}}};
  p.deviations = {
      "The simulation's random points: ours lie on five textured planes 4-16 m behind the goal "
      "(the paper does not say where its points are).",
      "Our frames: x forward, y left; the paper's (x lateral, z forward, phi) = (-y, x, -theta). "
      "The lateral/depth columns are the paper's x and z.",
      "The ending's threshold (an epipole jump of jump_px = 25 px from the running median, 3 "
      "frames in a row) is ours: the paper says only that it was set experimentally.",
      "The paper's 'correlation scheme based on the image features' for the final rotation is "
      "not specified; ours turns by the rotation of a similarity fitted to the matched features.",
      "The real experiment runs in simulation: the room, the start, the true camera (f 300 px, "
      "principal point 6 px off) and its 0.2 m offset ahead of the axis are ours; the paper's "
      "domestic setting and its start are not given.",
      "Harris-Laplace is our implementation (Debian's OpenCV has no xfeatures2d). In the real "
      "setup's room it yields 11-18 mutual matches per frame where SIFT yields 110-125: the "
      "paper's detector is the weak part here (issue 26).",
      "Fig. 11 (the real experiment's image sequence) is made of our rendered frames of the "
      "same setup, five evenly spaced from the start to the end of each configuration's run."};
  p.demo =
      "`make demo` runs the built-in default scenario, epipolar-homing with ours (image mode, "
      "the last metre from the feature scale): the paper's ending stops where the epipoles "
      "degenerate, 0.5-1.7 m short from 0.5 px of noise (the table above).";
  return p;
}

}  // namespace visnav::runtime
