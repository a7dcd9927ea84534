// `visnav bench` section "two_view": our MAPSAC against cv::findFundamentalMat (FM_RANSAC,
// USAC_MAGSAC, USAC_ACCURATE) on identical synthetic correspondences (30 % outliers, 1 px
// noise), medians over repetitions in this process.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "../../tests/vision/two_view_scene.hpp"
#include "bench_section.hpp"
#include "visnav/vision/robust.hpp"
#include "visnav/vision/two_view.hpp"
#include "visnav/core/stats.hpp"

namespace visnav::cli {
namespace {

using vision::testing::epipole_error_px;

nlohmann::json run_two_view_bench(bool quick) {
  nlohmann::json out;
  const std::vector<int> sizes = quick ? std::vector<int>{500} : std::vector<int>{500, 2000};
  const int reps = quick ? 3 : 15;
  for (int n : sizes) {
    struct Acc { std::vector<double> t, e, s; };
    std::map<std::string, Acc> acc;
    for (int rep = 0; rep < reps; ++rep) {
      vision::testing::SceneSpec spec;
      spec.num_points = n;
      spec.seed = 100 + rep;
      const auto sc = vision::testing::make_scene(spec);
      std::vector<cv::Point2d> a, b;
      for (std::size_t i = 0; i < sc.x1.size(); ++i)
        a.emplace_back(sc.x1[i].x(), sc.x1[i].y()), b.emplace_back(sc.x2[i].x(), sc.x2[i].y());
      auto record = [&](const std::string& name, const Eigen::Matrix3d& F, double ms) {
        const auto ep = vision::compute_epipoles(F);
        double s = 0;
        int k = 0;
        for (std::size_t i = 0; i < sc.x1.size(); ++i)
          if (sc.inlier[i]) s += vision::sampson_error_sq(F, sc.x1[i], sc.x2[i]), ++k;
        acc[name].t.push_back(ms);
        acc[name].e.push_back(0.5 * (epipole_error_px(ep.image1.homogeneous, sc.e1) +
                                     epipole_error_px(ep.image2.homogeneous, sc.e2)));
        acc[name].s.push_back(std::sqrt(s / std::max(k, 1)));
      };
      {
        vision::RobustOptions o;
        o.seed = spec.seed;
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = vision::estimate_fundamental(sc.x1, sc.x2, o, sc.scores);
        record("mapsac", r.model,
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      for (auto [name, flag] : {std::pair<const char*, int>{"FM_RANSAC", cv::FM_RANSAC},
                                {"USAC_MAGSAC", cv::USAC_MAGSAC},
                                {"USAC_ACCURATE", cv::USAC_ACCURATE}}) {
        cv::setRNGSeed(static_cast<int>(spec.seed));
        const auto t0 = std::chrono::steady_clock::now();
        const cv::Mat F = cv::findFundamentalMat(a, b, flag, 1.96, 0.999, 2000);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        Eigen::Matrix3d Fe = Eigen::Matrix3d::Identity();
        if (F.rows == 3 && F.cols == 3) cv::cv2eigen(F, Fe);
        record(name, Fe, ms);
      }
    }
    nlohmann::json sec;
    const double magsac_t = median(acc["USAC_MAGSAC"].t);
    for (auto& [name, a] : acc) {
      const double t = median(a.t);
      sec[name] = {{"median_time_ms", t},
                   {"epipole_error_px", median(a.e)},
                   {"sampson_rms_px", median(a.s)},
                   {"time_ratio_vs_usac_magsac", magsac_t > 0 ? t / magsac_t : 0.0}};
    }
    out["matches_" + std::to_string(n)] = sec;
  }
  out["setup"] = "synthetic 640x480, 30% outliers, 1 px noise; medians over repetitions";
  return out;
}

const bool registered = register_bench_section("two_view", run_two_view_bench);

}  // namespace
}  // namespace visnav::cli
