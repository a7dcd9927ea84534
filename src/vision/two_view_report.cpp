#include "visnav/vision/two_view_report.hpp"

#include <chrono>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <opencv2/core/eigen.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/stage_clock.hpp"

namespace visnav::vision {
namespace {


nlohmann::json mat9(const Eigen::Matrix3d& M) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(M(r, c));
  return a;
}

nlohmann::json point_or_null(const Epipole& e) {
  if (!e.pixel) return nullptr;
  return {e.pixel->x(), e.pixel->y()};
}

// F by OpenCV's USAC_MAGSAC in place of ours (the comparison estimator); H and GRIC stay ours.
void replace_fundamental_by_opencv(ImagePairResult& r, const EpipoleOptions& epipole_options) {
  std::vector<cv::Point2d> a, b;
  for (std::size_t i = 0; i < r.x1.size(); ++i) {
    a.emplace_back(r.x1[i].x(), r.x1[i].y());
    b.emplace_back(r.x2[i].x(), r.x2[i].y());
  }
  cv::Mat mask;
  const cv::Mat F = cv::findFundamentalMat(a, b, cv::USAC_MAGSAC, 1.96, 0.999, 2000, mask);
  if (F.rows != 3 || F.cols != 3) return;
  cv::cv2eigen(F, r.geometry.fundamental.model);
  r.geometry.fundamental.inlier_mask.assign(mask.begin<std::uint8_t>(), mask.end<std::uint8_t>());
  r.geometry.fundamental.num_inliers = cv::countNonZero(mask);
  r.geometry.epipoles = compute_epipoles(r.geometry.fundamental.model, epipole_options);
}

}  // namespace

cv::Mat read_colour_image(const std::string& path) {
  std::error_code ec;
  require(std::filesystem::is_regular_file(path, ec), "{}: no such image file", path);
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  require(!img.empty(), "{}: cannot be read as an image", path);
  return img;
}

ImagePairResult analyse_image_pair(const cv::Mat& img1, const cv::Mat& img2,
                                   const ImagePairOptions& options) {
  FeatureOptions fo;
  fo.type = parse_feature_type(options.features);
  fo.max_features = options.max_features;
  const bool use_opencv = options.estimator == "opencv";
  TwoViewOptions to;
  if (!use_opencv)
    to.fundamental.method = to.homography.method = parse_robust_method(options.estimator);
  require(!img1.empty() && !img2.empty(), "two-view: empty image");

  ImagePairResult r;
  auto t0 = SteadyClock::now();
  FeatureExtractor ex(fo);
  r.features1 = ex.extract(img1);
  r.features2 = ex.extract(img2);
  r.detect_ms = ms_since(t0);
  require(r.features1.keypoints.size() >= 7 && r.features2.keypoints.size() >= 7,
          "two-view: too few features ({} and {}): textureless image?",
          r.features1.keypoints.size(), r.features2.keypoints.size());
  t0 = SteadyClock::now();
  r.matches = match_descriptors(r.features1.descriptors, r.features2.descriptors);
  r.match_ms = ms_since(t0);
  require(r.matches.size() >= 7, "two-view: too few matches ({} < 7)", r.matches.size());
  std::vector<float> scores;
  for (const auto& m : r.matches) {
    const cv::Point2f& p1 = r.features1.keypoints[m.index1].pt;
    const cv::Point2f& p2 = r.features2.keypoints[m.index2].pt;
    r.x1.emplace_back(p1.x, p1.y);
    r.x2.emplace_back(p2.x, p2.y);
    scores.push_back(m.distance);
  }
  t0 = SteadyClock::now();
  to.epipoles.image_width = img1.cols;
  to.epipoles.image_height = img1.rows;
  r.geometry = estimate_two_view(r.x1, r.x2, to, scores);
  if (use_opencv && r.geometry.ok) replace_fundamental_by_opencv(r, to.epipoles);
  r.estimate_ms = ms_since(t0);
  require(r.geometry.ok, "two-view: {}", r.geometry.status);
  return r;
}

nlohmann::json image_pair_json(const ImagePairResult& result, const ImagePairOptions& options) {
  const TwoViewResult& g = result.geometry;
  const bool is_h = result.homography_model();
  nlohmann::json j;
  j["matches"] = result.matches.size();
  j["inliers"] = is_h ? g.homography.num_inliers : g.fundamental.num_inliers;
  j["inliers_F"] = g.fundamental.num_inliers;
  j["inliers_H"] = g.homography.num_inliers;
  j["model"] = is_h ? "H" : "F";
  j["F"] = mat9(g.fundamental.model);
  j["H"] = g.homography.ok ? mat9(g.homography.model) : nlohmann::json(nullptr);
  j["epipoles"] = {{"image1", point_or_null(g.epipoles.image1)},
                   {"image2", point_or_null(g.epipoles.image2)},
                   {"conditioning", g.epipoles.conditioning}};
  j["gric"] = {{"F", g.gric_f}, {"H", g.gric_h}, {"sigma_px", g.gric_sigma_px}};
  j["timing_ms"] = {
      {"detect", result.detect_ms}, {"match", result.match_ms}, {"estimate", result.estimate_ms}};
  j["features"] = options.features;
  j["estimator"] = options.estimator;
  j["status"] = g.status;
  return j;
}

}  // namespace visnav::vision
