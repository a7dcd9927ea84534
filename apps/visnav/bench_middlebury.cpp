// `visnav bench` section "middlebury": dense disparity on the real Middlebury 2001 pairs with
// their published truth (data/middlebury/, PROVENANCE.md): bad 1 px and bad 2 px over every pixel
// with truth, holes counted bad, a left border as wide as the disparity range left out (the
// benchmark's usual measure), for our dense pipeline (its right view from the left map, the
// default, and by a second SGBM pass), our plain pipeline and bare OpenCV SGBM with the same cost
// and penalties (3-way and the full 8-path MODE_HH), with each one's median wall and process CPU
// time (the goals' time ratio: steadier on a shared machine). Beside them the paper's matcher,
// our SGM with the hierarchical mutual-information cost (vision/sgm_mi.hpp) alone and followed by
// our dense post-processing (the published SGM-MI figures are for filled maps), the same SGM with
// an absolute-difference cost, and three of them again with the right image through a tone curve
// (gamma 0.5, gain 0.8: the radiometric change MI is made for).
// Section "rendered_disparity": the same scores on rendered pairs whose truth is exact
// (sim/stereo_benchmark.hpp, 640x480, 64 disparities): the local-grid scene on flat and sloped
// ground and a view along the reference corridor (60 obstacles); ours dense, bare SGBM and
// SGM-MI alone and with our dense post-processing.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_section.hpp"
#include "visnav/core/error.hpp"
#include "visnav/sim/stereo_benchmark.hpp"
#include "visnav/vision/sgm_mi.hpp"
#include "visnav/vision/stereo.hpp"

namespace visnav::cli {
namespace {

struct MiddleburyPair {
  const char* name;
  const char* left;
  const char* right;
  const char* truth;
  double truth_scale;  // stored value / scale = disparity
  int range;           // largest true disparity + 1: the left border left out
};

constexpr MiddleburyPair kPairs[] = {
    {"tsukuba", "tsukuba/im3.png", "tsukuba/im4.png", "tsukuba/disp3.pgm", 16.0, 16},
    {"venus", "venus/im2.png", "venus/im6.png", "venus/disp2.pgm", 8.0, 20}};

cv::Mat read_image(const std::string& path, int flags) {
  cv::Mat m = cv::imread(path, flags);
  require(!m.empty(), "bench middlebury: cannot read {} (set VISNAV_DATA_DIR to data/)", path);
  return m;
}

nlohmann::json scores(const cv::Mat& disparity, const cv::Mat& truth, int range, WallAndCpuMs t,
                      int border = 0) {
  const vision::DisparityErrorStats s =
      vision::evaluate_disparity(disparity, truth, range, border);
  return {{"bad1_all", s.bad1_all}, {"bad2_all", s.bad2_all}, {"density", s.density},
          {"ms", t.wall},          {"cpu_ms", t.cpu},        {"evaluated", s.evaluated}};
}

// OpenCV's SGBM as our pipeline configures it (DisparityOptions' defaults), nothing after it.
cv::Ptr<cv::StereoSGBM> bare_sgbm(int disparities, int mode) {
  const int block = 5;
  return cv::StereoSGBM::create(0, disparities, block, 8 * block * block, 32 * block * block, 1,
                                31, 10, 100, 2, mode);
}

cv::Mat bare_sgbm_disparity(cv::StereoSGBM& sgbm, const cv::Mat& grey_l, const cv::Mat& grey_r) {
  cv::Mat raw, out;
  sgbm.compute(grey_l, grey_r, raw);
  raw.convertTo(out, CV_32F, 1.0 / 16.0);
  out.setTo(std::numeric_limits<float>::infinity(), raw < 0);
  return out;
}

std::string data_dir() {
  if (const char* d = std::getenv("VISNAV_DATA_DIR"); d && *d) return d;
  return std::string(VISNAV_SOURCE_DIR) + "/data";
}

nlohmann::json middlebury_section(bool quick) {
  const int reps = quick ? 1 : 5;
  nlohmann::json out = nlohmann::json::object();
  for (const MiddleburyPair& p : kPairs) {
    const std::string dir = data_dir() + "/middlebury/";
    const cv::Mat left = read_image(dir + p.left, cv::IMREAD_COLOR);
    const cv::Mat right = read_image(dir + p.right, cv::IMREAD_COLOR);
    cv::Mat truth;
    read_image(dir + p.truth, cv::IMREAD_GRAYSCALE).convertTo(truth, CV_32F, 1.0 / p.truth_scale);
    cv::Mat grey_l, grey_r;
    cv::cvtColor(left, grey_l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, grey_r, cv::COLOR_BGR2GRAY);
    const int disparities = (p.range + 15) / 16 * 16;
    nlohmann::json pair;
    vision::DisparityOptions dense;
    dense.max_disparity = disparities;
    dense.dense = true;
    vision::DisparityOptions plain;
    plain.max_disparity = disparities;
    // Each method is constructed once and timed per frame, as a running mapper uses it (the
    // first calls pay for fresh allocations), on the same grey images.
    vision::DisparityOptions dense_right_pass = dense;  // the right view by a second SGBM pass
    dense_right_pass.right_from_left = false;
    vision::StereoMatcher ours_dense(dense), ours_right_pass(dense_right_pass), ours_plain(plain);
    const cv::Ptr<cv::StereoSGBM> sgbm_3way = bare_sgbm(disparities, cv::StereoSGBM::MODE_SGBM_3WAY);
    const cv::Ptr<cv::StereoSGBM> sgbm_hh = bare_sgbm(disparities, cv::StereoSGBM::MODE_HH);
    cv::Mat d;
    WallAndCpuMs ms = median_wall_and_cpu_ms(reps, [&] { d = ours_dense.compute(grey_l, grey_r).disparity; });
    pair["ours_dense"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = ours_right_pass.compute(grey_l, grey_r).disparity; });
    pair["ours_dense_right_pass"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = ours_plain.compute(grey_l, grey_r).disparity; });
    pair["ours_plain"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = bare_sgbm_disparity(*sgbm_3way, grey_l, grey_r); });
    pair["opencv_sgbm"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = bare_sgbm_disparity(*sgbm_hh, grey_l, grey_r); });
    pair["opencv_sgbm_hh"] = scores(d, truth, p.range, ms);
    vision::SgmOptions mi;
    mi.max_disparity = disparities;
    vision::SgmOptions ad = mi;
    ad.cost = vision::SgmCost::kAbsoluteDifference;
    vision::SgmMatcher sgm_mi(mi), sgm_ad(ad);
    vision::DisparityOptions mi_dense = dense;
    mi_dense.cost = vision::DisparityCost::kMutualInformation;
    vision::StereoMatcher ours_mi_dense(mi_dense);
    ms = median_wall_and_cpu_ms(reps, [&] { d = sgm_mi.compute(grey_l, grey_r); });
    pair["sgm_mi"] = scores(d, truth, p.range, ms);
    for (const int paths : {5, 4}) {  // one sweep over the rows, as OpenCV's SGBM
      vision::SgmOptions one_sweep = mi;
      one_sweep.paths = paths;
      vision::SgmMatcher sgm(one_sweep);
      ms = median_wall_and_cpu_ms(reps, [&] { d = sgm.compute(grey_l, grey_r); });
      pair[fmt::format("sgm_mi_{}_paths", paths)] = scores(d, truth, p.range, ms);
    }
    ms = median_wall_and_cpu_ms(reps, [&] { d = ours_mi_dense.compute(grey_l, grey_r).disparity; });
    pair["sgm_mi_dense"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = sgm_ad.compute(grey_l, grey_r); });
    pair["sgm_ad"] = scores(d, truth, p.range, ms);
    cv::Mat toned;  // 0.8 * 255 * (I / 255)^0.5
    grey_r.convertTo(toned, CV_32F, 1.0 / 255.0);
    cv::sqrt(toned, toned);
    toned.convertTo(toned, CV_8U, 0.8 * 255.0);
    ms = median_wall_and_cpu_ms(reps, [&] { d = sgm_mi.compute(grey_l, toned); });
    pair["sgm_mi_toned"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = sgm_ad.compute(grey_l, toned); });
    pair["sgm_ad_toned"] = scores(d, truth, p.range, ms);
    ms = median_wall_and_cpu_ms(reps, [&] { d = bare_sgbm_disparity(*sgbm_3way, grey_l, toned); });
    pair["opencv_sgbm_toned"] = scores(d, truth, p.range, ms);
    out[p.name] = pair;
  }
  return out;
}

/// Ours (dense) and bare SGBM on one rendered pair: every pixel whose true disparity lies in the
/// search range, 4 px from the edges and right of the 64 px band, holes counted bad.
nlohmann::json rendered_pair_scores(const sim::RenderedStereoPair& p, int reps) {
  constexpr int kDisparities = 64;
  cv::Mat truth = p.true_disparity();
  truth.setTo(std::numeric_limits<float>::infinity(), truth > kDisparities - 1.0f);
  cv::Mat grey_l, grey_r;
  cv::cvtColor(p.left, grey_l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(p.right, grey_r, cv::COLOR_BGR2GRAY);
  vision::DisparityOptions dense;
  dense.max_disparity = kDisparities;
  dense.dense = true;
  vision::StereoMatcher ours(dense);
  const cv::Ptr<cv::StereoSGBM> sgbm = bare_sgbm(kDisparities, cv::StereoSGBM::MODE_SGBM_3WAY);
  nlohmann::json out;
  cv::Mat d;
  WallAndCpuMs ms = median_wall_and_cpu_ms(reps, [&] { d = ours.compute(grey_l, grey_r).disparity; });
  out["ours_dense"] = scores(d, truth, kDisparities, ms, 4);
  ms = median_wall_and_cpu_ms(reps, [&] { d = bare_sgbm_disparity(*sgbm, grey_l, grey_r); });
  out["opencv_sgbm"] = scores(d, truth, kDisparities, ms, 4);
  vision::SgmOptions mi;
  mi.max_disparity = kDisparities;
  vision::SgmMatcher sgm_mi(mi);
  ms = median_wall_and_cpu_ms(reps, [&] { d = sgm_mi.compute(grey_l, grey_r); });
  out["sgm_mi"] = scores(d, truth, kDisparities, ms, 4);
  for (const int paths : {5, 4}) {  // one sweep over the rows, as OpenCV's SGBM
    vision::SgmOptions one_sweep = mi;
    one_sweep.paths = paths;
    vision::SgmMatcher sgm(one_sweep);
    ms = median_wall_and_cpu_ms(reps, [&] { d = sgm.compute(grey_l, grey_r); });
    out[fmt::format("sgm_mi_{}_paths", paths)] = scores(d, truth, kDisparities, ms, 4);
  }
  vision::DisparityOptions mi_dense = dense;
  mi_dense.cost = vision::DisparityCost::kMutualInformation;
  vision::StereoMatcher ours_mi(mi_dense);
  ms = median_wall_and_cpu_ms(reps, [&] { d = ours_mi.compute(grey_l, grey_r).disparity; });
  out["sgm_mi_dense"] = scores(d, truth, kDisparities, ms, 4);
  return out;
}

nlohmann::json rendered_disparity_section(bool quick) {
  const int reps = quick ? 1 : 5;
  nlohmann::json out;
  for (const auto& [name, slope] :
       {std::pair{"outdoor_flat", 0.0}, std::pair{"outdoor_sloped", 0.12}}) {
    const sim::OutdoorScene scene = sim::make_outdoor_scene(sim::local_grid_scene_options(slope));
    out[name] = rendered_pair_scores(sim::render_local_grid_pair(scene), reps);
  }
  const sim::OutdoorScene corridor = sim::make_outdoor_scene(sim::reference_outdoor_scene_options());
  const double y0 = corridor.corridor_y(0.0);
  const double heading = std::atan2(corridor.corridor_y(1.0) - y0, 1.0);
  out["corridor"] = rendered_pair_scores(
      sim::render_benchmark_pair(corridor,
                                 sim::camera_pose_on_ground(corridor, 0.0, y0, heading, 0.6, 0.12)),
      reps);
  return out;
}

const bool registered = register_bench_section("middlebury", middlebury_section) &&
                        register_bench_section("rendered_disparity", rendered_disparity_section);

}  // namespace
}  // namespace visnav::cli
