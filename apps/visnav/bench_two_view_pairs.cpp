// `visnav bench` section "two_view_pairs": the rendered-pair suite with exact truth
// (tests/sim/two_view_suite.hpp: our estimate_two_view vs USAC_MAGSAC on the same matches) and
// the real planar pair graf1/graf3 with its published homography (tests/vision/graf_pair.hpp:
// model chosen, H error to the truth vs findHomography). Quick mode: the sideways, far and
// strong-rotation pairs only (the suite's worst against MAGSAC and against OpenCV's matches as
// measured in docs/two-view.md, so that a quick run's worst ratio is not a flattering one), and
// the graf pair. On each pair our matches are also compared with plain OpenCV SIFT + cross-check
// of the same images (tests/vision/match_quality.hpp): the share consistent with the truth
// (rendered: the true depth's transfer within 2 px; graf: H1to3p's within 2 px) and
// USAC_MAGSAC's epipole error on each match set (median over 41 orders of the matches: one
// order's figure is partly the sampler's luck).
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "../../tests/sim/two_view_suite.hpp"
#include "../../tests/vision/graf_pair.hpp"
#include "bench_section.hpp"

namespace visnav::cli {
namespace {

const char* model_name(vision::TwoViewModel m) {
  return m == vision::TwoViewModel::kHomography ? "H" : "F";
}

/// JSON number, or null when not finite (an epipole at infinity, an estimator that failed).
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

/// The project's data/ directory: $VISNAV_DATA_DIR, else the source tree this was built from.
std::string data_dir() {
  if (const char* d = std::getenv("VISNAV_DATA_DIR"); d && *d) return d;
  return std::string(VISNAV_SOURCE_DIR) + "/data";
}

nlohmann::json quality_json(const test::MatchSetQuality& q, bool with_epipole) {
  nlohmann::json j = {{"matches", q.matches},
                      {"correct", q.correct},
                      {"correct_share", finite_or_null(q.correct_share)}};
  if (with_epipole) j["usac_magsac_epipole_error_px"] = finite_or_null(q.magsac_epipole_px);
  return j;
}

nlohmann::json comparison_json(const test::MatchComparison& m, bool with_epipole) {
  return {{"ours", quality_json(m.ours, with_epipole)},
          {"opencv_sift_crosscheck", quality_json(m.opencv, with_epipole)}};
}

nlohmann::json run_two_view_pairs_bench(bool quick) {
  nlohmann::json pairs = nlohmann::json::array();
  const auto& cases = test::rendered_pair_cases();
  const std::size_t first = quick ? 1 : 0, last = quick ? 4 : cases.size();
  test::RenderedPairScenes scenes;
  for (std::size_t i = first; i < last; ++i) {
    const test::PairCase& c = cases[i];
    test::MatchComparison vs_opencv;
    const test::PairOutcome o =
        test::run_rendered_pair(c, scenes, /*all_selections=*/false, &vs_opencv);
    nlohmann::json p = {
        {"name", c.name},
        {"matches", o.matches},
        {"truth_model", c.expect == '?' ? "F or H" : std::string(1, c.expect)},
        {"ours_model", o.ok ? nlohmann::json(model_name(o.model[0])) : nullptr},
        {"epipole_error_px",
         {{"ours", finite_or_null(o.ours_px)}, {"usac_magsac", finite_or_null(o.magsac_px)}}},
        {"determined", c.expect == 'F'},
        {"matches_vs_opencv", comparison_json(vs_opencv, c.expect == 'F')}};
    if (!o.ok) p["status"] = o.status;
    pairs.push_back(std::move(p));
  }
  const test::GrafEvaluation g = test::evaluate_graf(data_dir());
  nlohmann::json graf = {
      {"model", g.status == "ok" ? nlohmann::json(model_name(g.model[0])) : nullptr},
      {"ours_h_error_px", finite_or_null(g.ours_h_error_px)},
      {"opencv_h_error_px", finite_or_null(g.opencv_h_error_px)}};
  if (g.status != "ok")
    graf["status"] = g.status;
  else
    graf["matches_vs_opencv"] = comparison_json(test::graf_match_comparison(data_dir(), g), false);
  return {{"pairs", pairs},
          {"graf", graf},
          {"setup",
           "rendered 640x480 pairs with exact truth, SIFT 1500, mutual ratio 0.8; epipole error in "
           "image 1, model selection GRIC on inliers (the default until 2026-12-24); graf1/graf3: SIFT ratio 0.8, mean "
           "transfer error to H1to3p over a 10 px grid of graf1; matches_vs_opencv: cv::SIFT "
           "defaults + BFMatcher cross-check, correct = within 2 px of the true depth's (rendered) "
           "or H1to3p's (graf) transfer, epipole of USAC_MAGSAC (1 px) on each match set, median "
           "over 41 orders of its input"}};
}

const bool registered = register_bench_section("two_view_pairs", run_two_view_pairs_bench);

}  // namespace
}  // namespace visnav::cli
