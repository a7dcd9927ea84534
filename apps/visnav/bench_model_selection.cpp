// `visnav bench` section "model_selection" (issue 26): the model-selection suite of
// tests/sim/model_selection_suite.hpp (rendered planar, rotation and general pairs with truth,
// and the real pairs in data/), each pair's model by every ModelSelection, and per criterion the
// confusion table truth H/F x chosen H/F/none. Goal `model_selection_wrong_pairs`: the wrong
// pairs of the default criterion (TwoViewOptions{}.selection). Quick mode: every fourth rendered
// pair and every real pair.
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "../../tests/sim/model_selection_suite.hpp"
#include "bench_section.hpp"

namespace visnav::cli {
namespace {

std::string data_dir() {
  if (const char* d = std::getenv("VISNAV_DATA_DIR"); d && *d) return d;
  return std::string(VISNAV_SOURCE_DIR) + "/data";
}

nlohmann::json run_model_selection_bench(bool quick) {
  const std::string dir = data_dir();
  const test::SuiteTextures textures(dir);
  std::vector<test::SelectionOutcome> outcomes;
  nlohmann::json pairs = nlohmann::json::array();
  for (const test::SelectionCase& c : test::model_selection_cases(textures, quick)) {
    const auto t0 = std::chrono::steady_clock::now();
    outcomes.push_back(test::run_selection_case(c, dir));
    const test::SelectionOutcome& o = outcomes.back();
    nlohmann::json p = {
        {"name", o.name},
        {"kind", o.kind},
        {"truth", std::string(1, o.truth)},
        {"matches", o.matches},
        {"f_inliers", o.f_inliers},
        {"h_inliers", o.h_inliers},
        {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    if (std::isfinite(o.true_parallax_px)) p["true_parallax_px"] = o.true_parallax_px;
    const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
    p["diagnostics"] = {{"sigma_f_px", num(o.sigma_f_px)},
                        {"sigma_h_px", num(o.sigma_h_px)},
                        {"parallax_points", o.parallax_points},
                        {"second_plane_points", o.second_plane_points},
                        {"second_plane_gain", num(o.second_plane_gain)},
                        {"h_residual_p50_px", num(o.h_residual_p50_px)},
                        {"h_residual_p90_px", num(o.h_residual_p90_px)}};
    if (o.status != "ok") p["status"] = o.status;
    for (std::size_t k = 0; k < test::kSelections.size(); ++k)
      p["chosen"][test::selection_name(test::kSelections[k])] =
          o.chosen[k] ? nlohmann::json(std::string(1, o.chosen[k])) : nlohmann::json(nullptr);
    pairs.push_back(std::move(p));
  }
  nlohmann::json criteria = nlohmann::json::object();
  const vision::ModelSelection default_selection = vision::TwoViewOptions{}.selection;
  int default_wrong = -1;
  for (std::size_t k = 0; k < test::kSelections.size(); ++k) {
    const test::Confusion t = test::confusion(outcomes, k);
    const char* truth_name[2] = {"H", "F"};
    nlohmann::json table = nlohmann::json::object(), rows = nlohmann::json::array();
    for (int r = 0; r < 2; ++r) {
      table[std::string("truth_") + truth_name[r]] = {
          {"chosen_H", t.count[r][0]}, {"chosen_F", t.count[r][1]}, {"none", t.count[r][2]}};
      rows.push_back(fmt::format("truth {}: chosen H {:>3}, F {:>3}, none {}", truth_name[r],
                                 t.count[r][0], t.count[r][1], t.count[r][2]));
    }
    criteria[test::selection_name(test::kSelections[k])] = {
        {"confusion", table}, {"table", rows}, {"pairs", t.pairs()}, {"wrong", t.wrong()}};
    if (test::kSelections[k] == default_selection) default_wrong = t.wrong();
  }
  int undetermined = 0;
  for (const auto& o : outcomes) undetermined += o.truth == '?';
  return {{"pairs", pairs},
          {"criteria", criteria},
          {"default_selection", test::selection_name(default_selection)},
          {"default_wrong", default_wrong},
          {"undetermined_pairs", undetermined},
          {"setup",
           "rendered 640x480 pairs (f = 500 px, supersample 2) with truth by construction, a "
           "general pair scored only if its true parallax (p90 residual of the true "
           "correspondences to their best homography) >= 3 px; real pairs graf1/3, box, aero1/3 "
           "(H) and leuvenA/B (F) from data/; SIFT 1500, mutual ratio 0.8; none = estimation "
           "failed (counted wrong)"}};
}

const bool registered = register_bench_section("model_selection", run_model_selection_bench);

}  // namespace
}  // namespace visnav::cli
