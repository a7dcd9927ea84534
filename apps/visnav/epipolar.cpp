// `visnav epipolar IMG1 IMG2`: features, mutual matching, robust F and H, GRIC, epipoles
// ("Nonholonomic epipolar visual servoing", section III), as JSON and as pictures like its
// Fig. 1 (matches) and Fig. 2 (epipolar lines and epipoles).
#include <Eigen/Geometry>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <opencv2/core/eigen.hpp>

#include "command.hpp"
#include "visnav/core/error.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/two_view.hpp"

namespace visnav::cli {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

cv::Mat load(const std::string& path) {
  require(std::filesystem::is_regular_file(path), "epipolar: cannot read '{}': no such file", path);
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  require(!img.empty(), "epipolar: '{}' is not a readable image", path);
  return img;
}

nlohmann::json mat9(const Eigen::Matrix3d& M) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(M(r, c));
  return a;
}

nlohmann::json point_or_null(const vision::Epipole& e) {
  if (!e.pixel) return nullptr;
  return {e.pixel->x(), e.pixel->y()};
}

void draw_lines(cv::Mat& img, const std::vector<Eigen::Vector3d>& lines,
                const vision::Epipole& epipole) {
  cv::RNG rng(3);
  for (const auto& l : lines) {
    const cv::Scalar colour(rng.uniform(60, 255), rng.uniform(60, 255), rng.uniform(60, 255));
    // Intersections with x = 0 and x = width - 1 (or y borders for near-vertical lines).
    cv::Point2d p0, p1;
    if (std::abs(l.y()) > std::abs(l.x())) {
      p0 = {0, -l.z() / l.y()};
      p1 = {img.cols - 1.0, -(l.z() + l.x() * (img.cols - 1)) / l.y()};
    } else {
      p0 = {-l.z() / l.x(), 0};
      p1 = {-(l.z() + l.y() * (img.rows - 1)) / l.x(), img.rows - 1.0};
    }
    cv::line(img, p0, p1, colour, 1, cv::LINE_AA);
  }
  if (epipole.pixel) {
    const cv::Point2d e(epipole.pixel->x(), epipole.pixel->y());
    cv::drawMarker(img, e, cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 25, 3);
  }
}

int run(const std::string& p1, const std::string& p2, const std::string& features,
        const std::string& estimator, const std::string& out_dir, bool json) {
  vision::FeatureOptions fo;
  fo.type = vision::parse_feature_type(features);
  fo.max_features = 2000;
  const bool use_opencv = estimator == "opencv";
  vision::TwoViewOptions to;
  if (!use_opencv) to.fundamental.method = to.homography.method = vision::parse_robust_method(estimator);
  const cv::Mat img1 = load(p1), img2 = load(p2);

  auto t0 = Clock::now();
  vision::FeatureExtractor ex(fo);
  const vision::Features f1 = ex.extract(img1);
  const vision::Features f2 = ex.extract(img2);
  const double t_detect = ms_since(t0);
  require(f1.keypoints.size() >= 7 && f2.keypoints.size() >= 7,
          "epipolar: too few features ({} and {}): textureless image?", f1.keypoints.size(),
          f2.keypoints.size());
  t0 = Clock::now();
  const auto matches = vision::match_descriptors(f1.descriptors, f2.descriptors);
  const double t_match = ms_since(t0);
  require(matches.size() >= 7, "epipolar: too few matches ({} < 7)", matches.size());
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<float> scores;
  for (const auto& m : matches) {
    x1.emplace_back(f1.keypoints[m.index1].pt.x, f1.keypoints[m.index1].pt.y);
    x2.emplace_back(f2.keypoints[m.index2].pt.x, f2.keypoints[m.index2].pt.y);
    scores.push_back(m.distance);
  }
  t0 = Clock::now();
  to.epipoles.image_width = img1.cols;
  to.epipoles.image_height = img1.rows;
  vision::TwoViewResult r = vision::estimate_two_view(x1, x2, to, scores);
  if (use_opencv && r.ok) {  // replace F by OpenCV's USAC_MAGSAC, keep our H and GRIC
    std::vector<cv::Point2d> a, b;
    for (std::size_t i = 0; i < x1.size(); ++i) a.emplace_back(x1[i].x(), x1[i].y()), b.emplace_back(x2[i].x(), x2[i].y());
    cv::Mat mask;
    const cv::Mat F = cv::findFundamentalMat(a, b, cv::USAC_MAGSAC, 1.96, 0.999, 2000, mask);
    if (F.rows == 3 && F.cols == 3) {
      cv::cv2eigen(F, r.fundamental.model);
      r.fundamental.inlier_mask.assign(mask.begin<std::uint8_t>(), mask.end<std::uint8_t>());
      r.fundamental.num_inliers = cv::countNonZero(mask);
      r.epipoles = vision::compute_epipoles(r.fundamental.model, to.epipoles);
    }
  }
  const double t_estimate = ms_since(t0);
  require(r.ok, "epipolar: {}", r.status);

  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::vector<cv::KeyPoint> k1, k2;
    std::vector<cv::DMatch> dm;
    for (std::size_t i = 0; i < matches.size(); ++i)
      if (r.fundamental.inlier_mask[i])
        dm.emplace_back(matches[i].index1, matches[i].index2, matches[i].distance);
    cv::Mat vis;
    cv::drawMatches(img1, f1.keypoints, img2, f2.keypoints, dm, vis);
    cv::imwrite(out_dir + "/matches.png", vis);
    // Fig. 2: epipolar lines of a subset of inliers in both images, epipoles marked.
    std::vector<Eigen::Vector3d> l1, l2;
    const Eigen::Matrix3d& F = r.fundamental.model;
    int drawn = 0;
    for (std::size_t i = 0; i < x1.size() && drawn < 25; ++i) {
      if (!r.fundamental.inlier_mask[i] || i % 3) continue;
      l2.push_back(F * x1[i].homogeneous());
      l1.push_back(F.transpose() * x2[i].homogeneous());
      ++drawn;
    }
    cv::Mat e1 = img1.clone(), e2 = img2.clone();
    draw_lines(e1, l1, r.epipoles.image1);
    draw_lines(e2, l2, r.epipoles.image2);
    cv::imwrite(out_dir + "/epipolar_image1.png", e1);
    cv::imwrite(out_dir + "/epipolar_image2.png", e2);
  }

  const bool is_h = r.model == vision::TwoViewModel::kHomography;
  nlohmann::json j;
  j["matches"] = matches.size();
  j["inliers"] = is_h ? r.homography.num_inliers : r.fundamental.num_inliers;
  j["inliers_F"] = r.fundamental.num_inliers;
  j["inliers_H"] = r.homography.num_inliers;
  j["model"] = is_h ? "H" : "F";
  j["F"] = mat9(r.fundamental.model);
  j["H"] = r.homography.ok ? mat9(r.homography.model) : nlohmann::json(nullptr);
  j["epipoles"] = {{"image1", point_or_null(r.epipoles.image1)},
                   {"image2", point_or_null(r.epipoles.image2)},
                   {"conditioning", r.epipoles.conditioning}};
  j["gric"] = {{"F", r.gric_f}, {"H", r.gric_h}, {"sigma_px", r.gric_sigma_px}};
  j["timing_ms"] = {{"detect", t_detect}, {"match", t_match}, {"estimate", t_estimate}};
  j["features"] = features;
  j["estimator"] = estimator;
  j["status"] = r.status;
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{} matches, model {}, F inliers {}, H inliers {}, GRIC F {:.1f} H {:.1f}\n",
                             matches.size(), is_h ? "H" : "F", r.fundamental.num_inliers,
                             r.homography.num_inliers, r.gric_f, r.gric_h);
    std::cout << "epipoles: image1 " << j["epipoles"]["image1"].dump() << ", image2 "
              << j["epipoles"]["image2"].dump() << "\n";
  }
  return 0;
}

const bool registered = register_command(20, [](CLI::App& app) -> Runner {
  auto* sub = app.add_subcommand("epipolar", "Two-view geometry between two images: F, H, epipoles");
  auto img1 = std::make_shared<std::string>(), img2 = std::make_shared<std::string>();
  auto features = std::make_shared<std::string>("sift");
  auto estimator = std::make_shared<std::string>("mapsac");
  auto out = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("IMG1", *img1, "current image")->required();
  sub->add_option("IMG2", *img2, "reference image")->required();
  sub->add_option("--features", *features, "sift | harris-laplace | orb")
      ->check(CLI::IsMember({"sift", "harris-laplace", "orb"}));
  sub->add_option("--estimator", *estimator, "mapsac | msac | ransac | opencv")
      ->check(CLI::IsMember({"mapsac", "msac", "ransac", "opencv"}));
  sub->add_option("--out", *out, "directory for matches.png and epipolar_image{1,2}.png");
  sub->add_flag("--json", *json, "print the result as JSON");
  return [=] { return run(*img1, *img2, *features, *estimator, *out, *json); };
});

}  // namespace
}  // namespace visnav::cli
