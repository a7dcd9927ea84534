// Two-view estimation: our MAPSAC against cv::findFundamentalMat on identical correspondences
// (synthetic 640x480, 30 % outliers, 1 px noise), and per-stage detection / matching timings.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../tests/vision/two_view_scene.hpp"
#include "visnav/vision/features.hpp"
#include "visnav/vision/matching.hpp"
#include "visnav/vision/robust.hpp"

namespace {

using namespace visnav::vision;

const testing::Scene& scene(int n) {
  static std::map<int, testing::Scene> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    testing::SceneSpec s;
    s.num_points = n;
    it = cache.emplace(n, testing::make_scene(s)).first;
  }
  return it->second;
}

void BM_Mapsac(benchmark::State& st) {
  const auto& sc = scene(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(estimate_fundamental(sc.x1, sc.x2, {}, sc.scores));
}
void BM_OpenCV(benchmark::State& st) {
  const auto& sc = scene(static_cast<int>(st.range(0)));
  std::vector<cv::Point2d> a, b;
  for (std::size_t i = 0; i < sc.x1.size(); ++i)
    a.emplace_back(sc.x1[i].x(), sc.x1[i].y()), b.emplace_back(sc.x2[i].x(), sc.x2[i].y());
  const int flag = static_cast<int>(st.range(1));
  for (auto _ : st) benchmark::DoNotOptimize(cv::findFundamentalMat(a, b, flag, 1.96, 0.999, 2000));
}
BENCHMARK(BM_Mapsac)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCV)
    ->Args({500, cv::FM_RANSAC})->Args({500, cv::USAC_MAGSAC})->Args({500, cv::USAC_ACCURATE})
    ->Args({2000, cv::FM_RANSAC})->Args({2000, cv::USAC_MAGSAC})->Args({2000, cv::USAC_ACCURATE})
    ->Unit(benchmark::kMillisecond);

cv::Mat box_scene(int w, int h) {
  cv::Mat img = cv::imread(std::string(__FILE__).substr(0, std::string(__FILE__).rfind("/bench/")) + "/data/box_in_scene.png", cv::IMREAD_GRAYSCALE);
  if (img.empty()) img = cv::Mat(h, w, CV_8UC1, cv::Scalar(0));
  cv::resize(img, img, cv::Size(w, h));
  return img;
}
void BM_Detect(benchmark::State& st) {
  const cv::Mat img = box_scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(0)) * 3 / 4);
  FeatureOptions fo;
  fo.type = static_cast<FeatureType>(st.range(1));
  FeatureExtractor ex(fo);
  for (auto _ : st) benchmark::DoNotOptimize(ex.extract(img).keypoints.size());
}
BENCHMARK(BM_Detect)->ArgsProduct({{320, 640}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

void BM_Match(benchmark::State& st) {
  const cv::Mat img = box_scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(0)) * 3 / 4);
  const auto f = extract_features(img);
  cv::Mat work;
  for (auto _ : st) benchmark::DoNotOptimize(match_descriptors(f.descriptors, f.descriptors, {}, &work));
}
BENCHMARK(BM_Match)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);

}  // namespace
