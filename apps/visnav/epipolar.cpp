// `visnav epipolar IMG1 IMG2`: features, mutual matching, robust F and H, GRIC, epipoles
// ("Nonholonomic epipolar visual servoing", section III), as JSON and as pictures like its
// Fig. 1 (matches) and Fig. 2 (epipolar lines and epipoles).
#include <Eigen/Geometry>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.hpp"
#include "visnav/core/error.hpp"
#include "visnav/vision/two_view_report.hpp"

namespace visnav::cli {
namespace {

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
  vision::ImagePairOptions options;
  options.features = features;
  options.estimator = estimator;
  const cv::Mat img1 = vision::read_colour_image(p1), img2 = vision::read_colour_image(p2);
  const vision::ImagePairResult pair = vision::analyse_image_pair(img1, img2, options);
  const vision::TwoViewResult& r = pair.geometry;

  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::vector<cv::DMatch> dm;
    for (std::size_t i = 0; i < pair.matches.size(); ++i)
      if (r.fundamental.inlier_mask[i])
        dm.emplace_back(pair.matches[i].index1, pair.matches[i].index2, pair.matches[i].distance);
    cv::Mat vis;
    cv::drawMatches(img1, pair.features1.keypoints, img2, pair.features2.keypoints, dm, vis);
    cv::imwrite(out_dir + "/matches.png", vis);
    // Fig. 2: epipolar lines of a subset of inliers in both images, epipoles marked.
    std::vector<Eigen::Vector3d> l1, l2;
    const Eigen::Matrix3d& F = r.fundamental.model;
    int drawn = 0;
    for (std::size_t i = 0; i < pair.x1.size() && drawn < 25; ++i) {
      if (!r.fundamental.inlier_mask[i] || i % 3) continue;
      l2.push_back(F * pair.x1[i].homogeneous());
      l1.push_back(F.transpose() * pair.x2[i].homogeneous());
      ++drawn;
    }
    cv::Mat e1 = img1.clone(), e2 = img2.clone();
    draw_lines(e1, l1, r.epipoles.image1);
    draw_lines(e2, l2, r.epipoles.image2);
    cv::imwrite(out_dir + "/epipolar_image1.png", e1);
    cv::imwrite(out_dir + "/epipolar_image2.png", e2);
  }

  const nlohmann::json j = vision::image_pair_json(pair, options);
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{} matches, model {}, F inliers {}, H inliers {}, GRIC F {:.1f} H {:.1f}\n",
                             pair.matches.size(), pair.homography_model() ? "H" : "F",
                             r.fundamental.num_inliers, r.homography.num_inliers, r.gric_f,
                             r.gric_h);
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
