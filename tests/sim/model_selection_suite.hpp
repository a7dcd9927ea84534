#pragma once
// Issue 26's model-selection suite: many two-view pairs whose true model is known, each matched
// once (SIFT 1500, mutual, ratio 0.8, as tests/sim/two_view_suite.hpp) and put through
// estimate_two_view with every ModelSelection; the result is a confusion table (truth H/F x
// chosen H/F) per selection criterion.
//
// Rendered pairs (640x480, f = 500, exact truth from the simulator):
//  - planar, truth H: one textured wall (random texture or a photograph as a poster) at 1.5-6 m,
//    slanted 0-65 deg, seen after sideways / forward / turning motions;
//  - pure rotation, truth H: the general scene seen from one centre, turned;
//  - general, truth F: textured panels at 3-7 m and a deep scene at 4-25 m, seen from near, mid
//    and far (up to 18-22 m), sideways / forward, with turns up to 40 deg.
// A rendered pair's truth comes from its construction, and is checked against the rendered
// depth: the true correspondences of a 8 px grid of image 1 are fitted by one homography
// (RANSAC, 0.5 px, exact data), and `true_parallax_px` is the 90th percentile of their residuals
// (0 for a plane or a rotation). A general pair counts as F only if that is at least
// kMinDeterminedParallaxPx (else the data do not determine F and the pair is reported as
// undetermined, not scored).
// Real pairs (data/): graf1/graf3 (a planar wall, published H), box/box_in_scene (a planar box
// face in a cluttered scene), aero1/aero3 (an aerial view of a city from altitude) for H, and
// leuvenA/leuvenB (a street of houses, general 3-D) for F.
// No assertions: used by tests/sim/model_selection_suite_test.cpp and `visnav bench` (section
// model_selection).
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "../vision/matched_pair.hpp"
#include "../vision/rendered_pair.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::test {

/// Every selection criterion the suite scores, in ModelSelection's order.
inline constexpr std::array<vision::ModelSelection, 5> kSelections{
    vision::ModelSelection::kGricInliers, vision::ModelSelection::kGricAll,
    vision::ModelSelection::kParallax, vision::ModelSelection::kGricSharedSigma,
    vision::ModelSelection::kSecondPlane};
inline const char* selection_name(vision::ModelSelection s) {
  switch (s) {
    case vision::ModelSelection::kGricInliers:
      return "gric_inliers";
    case vision::ModelSelection::kGricAll:
      return "gric_all";
    case vision::ModelSelection::kParallax:
      return "parallax";
    case vision::ModelSelection::kGricSharedSigma:
      return "gric_shared_sigma";
    case vision::ModelSelection::kSecondPlane:
      return "second_plane";
  }
  return "?";
}

/// A general rendered pair whose true parallax (see above) is below this is undetermined.
inline constexpr double kMinDeterminedParallaxPx = 3.0;

struct SelectionCase {
  std::string name;
  char truth = '?';  ///< 'H' or 'F' by construction
  std::string kind;  ///< "planar", "rotation", "general", "real"
  // Rendered pairs: the scene and the two camera poses (camera_pose: position, yaw).
  std::function<sim::World()> scene;
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero(), p2 = Eigen::Vector3d::Zero();
  double yaw1_deg = 0, yaw2_deg = 0;
  // Real pairs: file names in data/.
  std::string file1, file2;
};

struct SelectionOutcome {
  std::string name, kind;
  char truth = '?';           ///< after the determinacy check: 'H', 'F', or '?' (not scored)
  std::string status = "ok";  ///< else why no model was chosen (counted wrong)
  int matches = 0, f_inliers = 0, h_inliers = 0;
  double true_parallax_px = NAN;                  ///< rendered pairs only
  std::array<char, kSelections.size()> chosen{};  ///< 'H', 'F', or 0 when estimation failed
  // Diagnostics of the estimate (TwoViewResult): sigmas, parallax counts, kSecondPlane's
  // figures, and the 50th / 90th percentile of the H residual |x2 - H x1| over F's inliers.
  double sigma_f_px = NAN, sigma_h_px = NAN;
  int parallax_points = 0, second_plane_points = 0;
  double second_plane_gain = NAN;
  double h_residual_p50_px = NAN, h_residual_p90_px = NAN;
};

/// The textures the rendered pairs draw from: random feature textures, and two photographs
/// (posters) from data/ when they can be read.
class SuiteTextures {
 public:
  explicit SuiteTextures(const std::string& data_dir) {
    for (std::uint64_t s = 31; s < 34; ++s) pool_.push_back(sim::make_feature_texture(s, 1024));
    for (const char* f : {"/aloeL.jpg", "/graf1.png"}) {
      const cv::Mat img = cv::imread(data_dir + f, cv::IMREAD_COLOR);
      if (!img.empty()) pool_.push_back(sim::Texture::from_image(img, sim::Wrap::kClamp));
    }
  }
  const sim::Texture& get(std::size_t i) const { return pool_[i % pool_.size()]; }
  std::size_t size() const { return pool_.size(); }

 private:
  std::vector<sim::Texture> pool_;
};

/// One wall `distance` m ahead of a camera at the origin looking along world +x, its normal
/// turned by `slant_deg` about the vertical; wide enough to fill the view of both cameras.
inline sim::World planar_scene(const sim::Texture& texture, double distance, double slant_deg) {
  sim::World w;
  const int t = w.add_texture(texture);
  const double s = slant_deg * M_PI / 180;
  const Eigen::Vector3d normal(-std::cos(s), std::sin(s), 0);
  const double width = 3.0 * distance / std::max(std::cos(s), 0.3);
  w.add_plane({distance, 0, 1}, normal, Eigen::Vector3d::UnitZ(), width, 2.2 * distance, t);
  return w;
}

/// Textured panels at different depths and slants in front of a back wall: `deep` = false, the
/// wall at 7 m and panels at 3-5 m (two_view_suite's general scene); true, the wall at 25 m and
/// panels at 4-16 m.
inline sim::World general_scene(const SuiteTextures& tex, bool deep) {
  sim::World w;
  std::vector<int> t;
  for (std::size_t i = 0; i < tex.size(); ++i) t.push_back(w.add_texture(tex.get(i)));
  const auto T = [&](std::size_t i) { return t[i % t.size()]; };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const double k = deep ? 25.0 / 7.0 : 1.0;  // the back wall's distance scale
  w.add_plane({7.0 * k, 0.0, 1.0}, -Eigen::Vector3d::UnitX(), up, 12.0 * k, 8.0 * k, T(0));
  const double d = deep ? 2.5 : 1.0;  // panels' depth spread
  w.add_plane({4.0 * d, 1.2 * d, 1.2}, Eigen::Vector3d(-1, -0.4, 0).normalized(), up, 1.8 * d,
              1.8 * d, T(1));
  w.add_plane({3.2 * d, -1.0 * d, 0.8}, Eigen::Vector3d(-1, 0.5, 0).normalized(), up, 1.6 * d,
              1.6 * d, T(2));
  w.add_plane({5.0 * d, -0.2 * d, 2.0}, Eigen::Vector3d(-1, 0, -0.3).normalized(), up, 2.0 * d,
              1.2 * d, T(3));
  w.add_plane({3.0 * d, 0.3 * d, 0.2}, Eigen::Vector3d(-1, 0, 0.6).normalized(), up, 1.4 * d,
              1.0 * d, T(4));
  return w;
}

/// The suite. `quick`: every fourth rendered pair (and every real pair), for `visnav bench
/// --quick` and the test.
inline std::vector<SelectionCase> model_selection_cases(const SuiteTextures& tex, bool quick) {
  std::vector<SelectionCase> cases;
  const auto add = [&](SelectionCase c) { cases.push_back(std::move(c)); };
  // Planar: 3 distances x 3 slants x 2 motions, textures in turn (photographs included).
  std::size_t ti = 0;
  for (double d : {1.5, 3.0, 6.0})
    for (double slant : {0.0, 40.0, 65.0})
      for (int m = 0; m < 2; ++m) {
        SelectionCase c;
        const sim::Texture& t = tex.get(ti++);
        c.scene = [&t, d, slant] { return planar_scene(t, d, slant); };
        c.truth = 'H';
        c.kind = "planar";
        c.p1 = {0, 0, 1};
        if (m == 0) {  // sideways with a turn towards the wall's centre
          c.p2 = {0.1 * d, 0.3 * d, 1};
          c.yaw2_deg = -8;
        } else {  // forward with a turn the other way
          c.p2 = {0.25 * d, -0.05 * d, 1};
          c.yaw2_deg = 12;
        }
        c.name = fmt::format("wall {} m, slant {} deg, {}", d, slant,
                             m == 0 ? "sideways + 8 deg" : "forward + 12 deg");
        add(std::move(c));
      }
  // Pure rotation: one centre, the general scene.
  for (double yaw : {6.0, 15.0, 30.0}) {
    SelectionCase c;
    c.scene = [&tex] { return general_scene(tex, false); };
    c.truth = 'H';
    c.kind = "rotation";
    c.p1 = c.p2 = {0, 0, 1};
    c.yaw1_deg = -yaw / 2, c.yaw2_deg = yaw / 2;
    c.name = fmt::format("pure rotation {} deg", yaw);
    add(std::move(c));
  }
  // General: near (panels 3-5 m, wall 7 m), mid (+4 m back), far (+8 m: 11-15 m) and very far
  // (+15 m: 18-22 m), and the deep scene (4-25 m).
  struct Motion {
    const char* what;
    Eigen::Vector3d p1;
    double yaw1;
    Eigen::Vector3d p2;
    double yaw2;
    bool deep;
  };
  const Motion motions[]{
      {"near, forward 1 m", {0, 0, 1}, 0, {1.0, 0, 1}, 0, false},
      {"near, sideways 0.8 m (+0.4 forward), 5 deg", {0, 0, 1}, 0, {0.4, 0.8, 1}, 5, false},
      {"near, sideways 0.3 m", {0, 0, 1}, 0, {0, 0.3, 1}, 0, false},
      {"near, strong rotation 40 deg, 0.5 m", {0, 0, 1}, -20, {0.5, 0.2, 1}, 20, false},
      {"near, forward 0.6 m, 15 deg", {0, 0, 1}, 0, {0.6, -0.2, 1}, -15, false},
      {"mid (7-11 m), sideways 0.8 m, 10 deg", {-4, 0, 1}, 0, {-4, 0.8, 1}, 10, false},
      {"mid (7-11 m), forward 1 m, -15 deg", {-4, 0, 1}, 0, {-3, 0.2, 1}, -15, false},
      {"far (11-15 m), 1 m, 20 deg turn", {-8, 0, 1}, 0, {-7, 0.5, 1}, 20, false},
      {"far (11-15 m), sideways 1 m", {-8, 0, 1}, 0, {-8, 1.0, 1}, 0, false},
      {"far (11-15 m), forward 1.5 m, 10 deg", {-8, 0, 1}, 0, {-6.5, 0.3, 1}, 10, false},
      {"very far (18-22 m), sideways 1.5 m, 5 deg", {-15, 0, 1}, 0, {-15, 1.5, 1}, 5, false},
      {"very far (18-22 m), 2 m, 20 deg turn", {-15, 0, 1}, -10, {-13.5, 1.2, 1}, 10, false},
      {"deep (4-25 m), forward 1 m", {0, 0, 1}, 0, {1.0, 0, 1}, 0, true},
      {"deep (4-25 m), sideways 0.6 m, 20 deg", {0, 0, 1}, 0, {0.2, 0.6, 1}, 20, true},
      {"deep (4-25 m), forward 2 m, -10 deg", {0, 0, 1}, 0, {2.0, 0.4, 1}, -10, true},
  };
  for (const Motion& m : motions) {
    SelectionCase c;
    const bool deep = m.deep;
    c.scene = [&tex, deep] { return general_scene(tex, deep); };
    c.truth = 'F';
    c.kind = "general";
    c.p1 = m.p1, c.yaw1_deg = m.yaw1, c.p2 = m.p2, c.yaw2_deg = m.yaw2;
    c.name = m.what;
    add(std::move(c));
  }
  if (quick) {
    std::vector<SelectionCase> q;
    for (std::size_t i = 0; i < cases.size(); i += 4) q.push_back(cases[i]);
    cases = std::move(q);
  }
  const auto real = [&](const char* name, char truth, const char* f1, const char* f2) {
    SelectionCase c;
    c.name = name, c.truth = truth, c.kind = "real", c.file1 = f1, c.file2 = f2;
    add(std::move(c));
  };
  real("graf1/graf3 (planar wall)", 'H', "graf1.png", "graf3.png");
  real("box/box_in_scene (planar box face)", 'H', "box.png", "box_in_scene.png");
  real("aero1/aero3 (city from altitude)", 'H', "aero1.jpg", "aero3.jpg");
  real("leuvenA/leuvenB (street, 3-D)", 'F', "leuvenA.jpg", "leuvenB.jpg");
  return cases;
}

/// 90th percentile of the residuals of the true correspondences (8 px grid of image 1 carried
/// through its true depth into image 2) to the one homography that fits most of them.
inline double true_parallax_px(const cv::Mat& depth1, const camera::Intrinsics& K,
                               const Eigen::Isometry3d& cam2_T_cam1) {
  std::vector<cv::Point2f> a, b;
  for (int v = 4; v < depth1.rows; v += 8)
    for (int u = 4; u < depth1.cols; u += 8) {
      const double z = depth1.at<float>(v, u);
      if (!std::isfinite(z)) continue;
      const Eigen::Vector3d X2 =
          cam2_T_cam1 * Eigen::Vector3d(z * (u - K.cx) / K.fx, z * (v - K.cy) / K.fy, z);
      if (!(X2.z() > 0)) continue;
      const double x = K.fx * X2.x() / X2.z() + K.cx, y = K.fy * X2.y() / X2.z() + K.cy;
      if (x < 0 || y < 0 || x >= K.width || y >= K.height) continue;
      a.emplace_back(u, v), b.emplace_back(x, y);
    }
  if (a.size() < 8) return NAN;
  const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, 0.5, cv::noArray(), 5000, 0.999);
  if (H.empty()) return NAN;
  std::vector<cv::Point2f> ha;
  cv::perspectiveTransform(a, ha, H);
  std::vector<double> r(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) r[i] = cv::norm(ha[i] - b[i]);
  std::nth_element(r.begin(), r.begin() + r.size() * 9 / 10, r.end());
  return r[r.size() * 9 / 10];
}

/// Matches the pair and runs every selection. `data_dir` holds the real pairs.
inline SelectionOutcome run_selection_case(const SelectionCase& c, const std::string& data_dir) {
  SelectionOutcome o;
  o.name = c.name, o.kind = c.kind, o.truth = c.truth;
  cv::Mat img1, img2;
  if (c.kind == "real") {
    img1 = cv::imread(data_dir + "/" + c.file1, cv::IMREAD_GRAYSCALE);
    img2 = cv::imread(data_dir + "/" + c.file2, cv::IMREAD_GRAYSCALE);
    if (img1.empty() || img2.empty()) {
      o.status = "cannot read " + c.file1 + " or " + c.file2;
      return o;
    }
  } else {
    const auto cam = test_camera();
    const sim::World w = c.scene();
    const Eigen::Isometry3d T1 = camera_pose(c.p1, c.yaw1_deg * M_PI / 180);
    const Eigen::Isometry3d T2 = camera_pose(c.p2, c.yaw2_deg * M_PI / 180);
    sim::RenderOptions ro;
    ro.supersample = 2;
    sim::Renderer r(cam, ro);
    cv::Mat depth1;
    r.render(w, T1, img1, nullptr, &depth1);
    r.render(w, T2, img2);
    o.true_parallax_px = true_parallax_px(depth1, cam.intrinsics(), T2.inverse() * T1);
    if (c.truth == 'F' && !(o.true_parallax_px >= kMinDeterminedParallaxPx)) o.truth = '?';
  }
  const MatchedPair mp = match_pair(img1, img2, 0.8);
  o.matches = static_cast<int>(mp.x1.size());
  vision::TwoViewOptions tv;
  for (std::size_t k = 0; k < kSelections.size(); ++k) {
    tv.selection = kSelections[k];
    const vision::TwoViewResult r = vision::estimate_two_view(mp.x1, mp.x2, tv, mp.scores);
    if (!r.ok) {
      o.status = r.status;
      continue;
    }
    o.chosen[k] = r.model == vision::TwoViewModel::kHomography ? 'H' : 'F';
    o.f_inliers = r.fundamental.num_inliers;
    o.h_inliers = r.homography.num_inliers;
    o.sigma_f_px = r.gric_sigma_px, o.sigma_h_px = r.h_sigma_px;
    o.parallax_points = r.parallax_points;
    if (kSelections[k] == vision::ModelSelection::kSecondPlane) {
      o.second_plane_points = r.second_plane_points;
      o.second_plane_gain = r.second_plane_gain;
    }
    if (k == 0 && r.homography.ok) {
      std::vector<double> res;
      for (std::size_t i = 0; i < mp.x1.size(); ++i)
        if (r.fundamental.inlier_mask[i])
          res.push_back(
              (mp.x2[i] - (r.homography.model * mp.x1[i].homogeneous()).hnormalized()).norm());
      if (!res.empty()) {
        std::sort(res.begin(), res.end());
        o.h_residual_p50_px = res[res.size() / 2];
        o.h_residual_p90_px = res[res.size() * 9 / 10];
      }
    }
  }
  return o;
}

/// Truth (rows H, F) x chosen (columns H, F, none: estimation failed) for one criterion; pairs
/// whose truth is undetermined are left out.
struct Confusion {
  int count[2][3]{};
  int pairs() const {
    int n = 0;
    for (const auto& row : count)
      for (int v : row) n += v;
    return n;
  }
  int wrong() const { return count[0][1] + count[0][2] + count[1][0] + count[1][2]; }
};

inline Confusion confusion(const std::vector<SelectionOutcome>& outcomes, std::size_t k) {
  Confusion t;
  for (const SelectionOutcome& o : outcomes) {
    if (o.truth != 'H' && o.truth != 'F') continue;
    const int row = o.truth == 'H' ? 0 : 1;
    const int col = o.chosen[k] == 'H' ? 0 : o.chosen[k] == 'F' ? 1 : 2;
    ++t.count[row][col];
  }
  return t;
}

}  // namespace visnav::test
