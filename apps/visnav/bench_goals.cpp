// `visnav bench`'s "goals" object: the goals of issues 15 and 26, each goal's measured value, its
// target and their ratio, read from the other sections' results of the same run (so the ratios
// share one machine state). A goal whose section did not measure it (quick mode) has value null.
#include <algorithm>
#include <fmt/format.h>
#include <iostream>
#include <optional>

#include "bench_section.hpp"

namespace visnav::cli {
namespace {

std::optional<double> number_at(const nlohmann::json& j, const std::string& pointer) {
  const nlohmann::json::json_pointer p(pointer);
  if (!j.contains(p) || !j.at(p).is_number()) return std::nullopt;
  return j.at(p).get<double>();
}

/// One goal: `value` compared with `target` (kAtMost: value <= target). ratio = value / target.
enum class Bound { kAtMost, kAtLeast };

nlohmann::json goal(const std::string& measure, std::optional<double> value, double target,
                    Bound bound, const std::string& unit) {
  nlohmann::json g{{"measure", measure},
                   {"goal", target},
                   {"comparison", bound == Bound::kAtMost ? "<=" : ">="},
                   {"unit", unit}};
  if (!value) {
    g["value"] = nullptr, g["ratio"] = nullptr, g["met"] = nullptr;
    return g;
  }
  g["value"] = *value;
  // A goal of 0 (a count of wrong cases) has no ratio.
  g["ratio"] = target != 0 ? nlohmann::json(*value / target) : nlohmann::json(nullptr);
  g["met"] = bound == Bound::kAtMost ? *value <= target : *value >= target;
  return g;
}

std::optional<double> ratio_of(std::optional<double> a, std::optional<double> b) {
  if (!a || !b || *b <= 0) return std::nullopt;
  return *a / *b;
}

/// Rendered-pair suite: the worst of ours / allowed, allowed = max(1.1 MAGSAC, MAGSAC + 0.5 px)
/// ("never worse by more than 10 % or 0.5 px"), over the pairs whose epipole is determined.
std::optional<double> worst_pair_ratio(const nlohmann::json& sections, nlohmann::json& detail) {
  const nlohmann::json::json_pointer p("/two_view_pairs/pairs");
  if (!sections.contains(p) || !sections.at(p).is_array()) return std::nullopt;
  std::optional<double> worst;
  for (const nlohmann::json& pair : sections.at(p)) {
    if (!pair.value("determined", false)) continue;
    const auto ours = number_at(pair, "/epipole_error_px/ours");
    const auto magsac = number_at(pair, "/epipole_error_px/usac_magsac");
    if (!ours || !magsac) continue;
    const double r = *ours / std::max(1.1 * *magsac, *magsac + 0.5);
    detail[pair.value("name", "?")] = r;
    worst = std::max(worst.value_or(r), r);
  }
  return worst;
}

/// Our matches against OpenCV SIFT + cross-check on every pair of section two_view_pairs (the
/// rendered pairs and graf): the worst over pairs of `ratio(pair)` (nullopt: not measured on that
/// pair), each pair's ratio in `detail`.
template <class Ratio>
std::optional<double> worst_match_ratio(const nlohmann::json& sections, Ratio ratio,
                                        nlohmann::json& detail) {
  std::optional<double> worst;
  const auto consider = [&](const std::string& name, const nlohmann::json& pair) {
    if (!pair.contains("matches_vs_opencv")) return;
    const std::optional<double> r = ratio(pair.at("matches_vs_opencv"));
    if (!r) return;
    detail[name] = *r;
    worst = std::max(worst.value_or(*r), *r);
  };
  if (const nlohmann::json::json_pointer p("/two_view_pairs/pairs");
      sections.contains(p) && sections.at(p).is_array())
    for (const nlohmann::json& pair : sections.at(p)) consider(pair.value("name", "?"), pair);
  if (const nlohmann::json::json_pointer p("/two_view_pairs/graf"); sections.contains(p))
    consider("graf1/graf3", sections.at(p));
  return worst;
}

}  // namespace

nlohmann::json bench_goals(const nlohmann::json& s) {
  using B = Bound;
  nlohmann::json g;
  // The perceive stage of the default scenario's loop (section "loop"), the control thread's CPU
  // time per frame: what `visnav run` writes in metrics.json timing.stages.perceive.
  const auto perceive = [&](const char* size, const char* stat) {
    return number_at(s, fmt::format("/loop/{}/timing/stages/perceive/{}", size, stat));
  };
  g["perception_320x240_median"] =
      goal("homing perception per frame (a default run's perceive stage, control thread CPU), "
           "320x240",
           perceive("320x240", "cpu_median_ms"), 5.0, B::kAtMost, "ms");
  g["perception_320x240_p99"] =
      goal("its p99 / median",
           ratio_of(perceive("320x240", "cpu_p99_ms"), perceive("320x240", "cpu_median_ms")), 2.0,
           B::kAtMost, "x");
  g["perception_640x480_median"] = goal("same at 640x480", perceive("640x480", "cpu_median_ms"),
                                        11.0, B::kAtMost, "ms");
  g["perception_640x480_p99"] =
      goal("its p99 / median",
           ratio_of(perceive("640x480", "cpu_p99_ms"), perceive("640x480", "cpu_median_ms")), 2.0,
           B::kAtMost, "x");
  nlohmann::json per_pair = nlohmann::json::object();
  g["rendered_pairs_epipole"] =
      goal("rendered-pair suite: worst epipole error / max(1.1 MAGSAC, MAGSAC + 0.5 px)",
           worst_pair_ratio(s, per_pair), 1.0, B::kAtMost, "x");
  g["rendered_pairs_epipole"]["pairs"] = per_pair;
  // Issue 26: our features and matching no worse than plain OpenCV SIFT + cross-check.
  nlohmann::json share_pairs = nlohmann::json::object(), epipole_pairs = nlohmann::json::object();
  g["matches_correct_share_vs_opencv"] =
      goal("pair suite + graf: worst OpenCV SIFT/cross-check's share of correct matches / ours",
           worst_match_ratio(
               s,
               [](const nlohmann::json& m) {
                 return ratio_of(number_at(m, "/opencv_sift_crosscheck/correct_share"),
                                 number_at(m, "/ours/correct_share"));
               },
               share_pairs),
           1.0, B::kAtMost, "x");
  g["matches_correct_share_vs_opencv"]["pairs"] = share_pairs;
  g["matches_epipole_vs_opencv"] =
      goal("pair suite (F determined): worst USAC_MAGSAC epipole error on our matches / on "
           "OpenCV SIFT/cross-check's",
           worst_match_ratio(
               s,
               [](const nlohmann::json& m) {
                 const std::string key = "/usac_magsac_epipole_error_px";
                 return ratio_of(number_at(m, "/ours" + key),
                                 number_at(m, "/opencv_sift_crosscheck" + key));
               },
               epipole_pairs),
           1.0, B::kAtMost, "x");
  g["matches_epipole_vs_opencv"]["pairs"] = epipole_pairs;
  std::optional<double> h_chosen;  // 1 when the model selection chose H on the planar pair
  if (const nlohmann::json::json_pointer m("/two_view_pairs/graf/model"); s.contains(m))
    h_chosen = s.at(m) == "H" ? 1.0 : 0.0;
  g["real_planar_model"] =
      goal("real planar pair (graf 1-3): H chosen (1 = yes)", h_chosen, 1.0, B::kAtLeast, "");
  g["real_planar_h_error"] =
      goal("real planar pair: H transfer error to the truth / findHomography's",
           ratio_of(number_at(s, "/two_view_pairs/graf/ours_h_error_px"),
                    number_at(s, "/two_view_pairs/graf/opencv_h_error_px")),
           1.0, B::kAtMost, "x");
  // Issue 26: model selection right on both kinds of scene (section model_selection).
  g["model_selection_wrong_pairs"] =
      goal("model-selection confusion table (default criterion): pairs of either kind with the "
           "wrong model or none",
           number_at(s, "/model_selection/default_wrong"), 0.0, B::kAtMost, "pairs");
  for (const char* n : {"500", "2000"}) {
    const std::string sec = fmt::format("/two_view/matches_{}/", n);
    g[fmt::format("mapsac_time_{}", n)] =
        goal(fmt::format("MAPSAC time / USAC_MAGSAC's, {} matches", n),
             number_at(s, sec + "mapsac/time_ratio_vs_usac_magsac"), 1.0, B::kAtMost, "x");
    // Issue 26's goal is "faster than USAC_MAGSAC" (<= 1); its stretch, 3x faster, was issue
    // 15's goal (0.33).
    g[fmt::format("mapsac_epipole_{}", n)] =
        goal(fmt::format("MAPSAC epipole error / USAC_MAGSAC's, {} matches", n),
             ratio_of(number_at(s, sec + "mapsac/epipole_error_px"),
                      number_at(s, sec + "USAC_MAGSAC/epipole_error_px")),
             1.0, B::kAtMost, "x");
  }
  g["principal_point_error"] =
      goal("homing with the principal point 20 px off: final position error",
           number_at(s, "/epipolar_calibration/epipolar-homing-principal-point/position_error_m"),
           0.10, B::kAtMost, "m");
  g["astar_clearance_ms"] =
      goal("A* with clearance, 1000x1000 cells, 20 % obstacles (hard clearance, weight 0)",
           number_at(s, "/planning/astar_weight0/ours_ms"), 10.0, B::kAtMost, "ms");
  g["astar_soft_clearance_ms"] =
      goal("same with the soft clearance cost (weight 1)",
           number_at(s, "/planning/astar_weight1/ours_ms"), 10.0, B::kAtMost, "ms");
  g["costmap_vs_distance_transform"] =
      goal("costmap time / cv::distanceTransform's alone, same grid",
           number_at(s, "/planning/costmap/ratio_vs_distance_transform"), 1.2, B::kAtMost, "x");
  // An update that differs from the full rebuild has no time worth reporting.
  const nlohmann::json::json_pointer same("/planning/costmap_update/equal_to_full_rebuild");
  const bool update_exact = s.contains(same) && s.at(same) == true;
  g["costmap_update_ms"] =
      goal("costmap update for one new 10 m x 10 m local grid (equal to a full rebuild)",
           update_exact ? number_at(s, "/planning/costmap_update/ms") : std::nullopt, 2.0,
           B::kAtMost, "ms");
  // Dense disparity against bare SGBM in the same run (issue 26): bad 1 / bad 2 px and CPU time,
  // under `id` (goal ids disparity_<id>_...) from the section's scores at `m`.
  const auto disparity_vs_sgbm = [&](const std::string& id, const std::string& label,
                                     const std::string& m) {
    for (const char* bad : {"bad1_all", "bad2_all"})
      g[fmt::format("disparity_{}_{}_vs_sgbm", id, bad)] =
          goal(fmt::format("{}: our dense disparity's {} / bare SGBM's", label, bad),
               ratio_of(number_at(s, m + "ours_dense/" + bad),
                        number_at(s, m + "opencv_sgbm/" + bad)),
               1.0, B::kAtMost, "x");
    g[fmt::format("disparity_{}_time_vs_sgbm", id)] =
        goal(fmt::format("{}: our dense disparity's CPU time / bare SGBM's", label),
             ratio_of(number_at(s, m + "ours_dense/cpu_ms"), number_at(s, m + "opencv_sgbm/cpu_ms")),
             1.0, B::kAtMost, "x");
  };
  // Middlebury 2001, and against the published SGM figure (Hirschmueller 2008, bad 1 px over all
  // pixels, as listed in the Middlebury v2 table: Tsukuba 3.96 %, Venus 1.57 %).
  for (const auto& [pair, published] : {std::pair{"tsukuba", 3.96}, std::pair{"venus", 1.57}}) {
    const std::string m = fmt::format("/middlebury/{}/", pair);
    disparity_vs_sgbm(pair, fmt::format("Middlebury {}", pair), m);
    const auto bad1 = number_at(s, m + "ours_dense/bad1_all");
    g[fmt::format("disparity_{}_vs_published_sgm", pair)] =
        goal(fmt::format("Middlebury {}: our dense bad 1 px (all pixels) vs the published SGM's",
                         pair),
             bad1 ? std::optional<double>(100.0 * *bad1) : std::nullopt, published, B::kAtMost,
             "%");
    // The paper's matcher itself: our SGM-MI (vision/sgm_mi.hpp) with our dense fill, and its
    // time against bare SGBM's.
    const auto mi_bad1 = number_at(s, m + "sgm_mi_dense/bad1_all");
    g[fmt::format("disparity_{}_sgm_mi_vs_published_sgm", pair)] = goal(
        fmt::format("Middlebury {}: our SGM-MI (dense) bad 1 px (all pixels) vs the published's",
                    pair),
        mi_bad1 ? std::optional<double>(100.0 * *mi_bad1) : std::nullopt, published, B::kAtMost,
        "%");
    g[fmt::format("disparity_{}_sgm_mi_time_vs_sgbm", pair)] =
        goal(fmt::format("Middlebury {}: our SGM-MI's CPU time / bare SGBM's", pair),
             ratio_of(number_at(s, m + "sgm_mi/cpu_ms"), number_at(s, m + "opencv_sgbm/cpu_ms")),
             1.0, B::kAtMost, "x");
  }
  // The rendered pairs with exact truth (section rendered_disparity).
  for (const char* scene : {"outdoor_flat", "outdoor_sloped", "corridor"})
    disparity_vs_sgbm(fmt::format("rendered_{}", scene), fmt::format("rendered {}", scene),
                      fmt::format("/rendered_disparity/{}/", scene));
  // Maps against the simulator's true map (issue 26; section maps): the local grid of one
  // rendered pair, and the global map of the stereo-mapping drive (full bench only).
  g["grid_iou_flat"] = goal("local grid occupied IoU, flat ground (one rendered pair)",
                            number_at(s, "/maps/local_grid/flat/estimate/occupied_iou"), 0.75,
                            B::kAtLeast, "");
  g["grid_iou_sloped"] = goal("local grid occupied IoU, sloped ground (0.12, 6.8 deg)",
                              number_at(s, "/maps/local_grid/sloped/estimate/occupied_iou"), 0.70,
                              B::kAtLeast, "");
  g["global_map_iou"] = goal("stereo-mapping drive (20 m): global map occupied IoU",
                             number_at(s, "/maps/global_map/occupied_iou"), 0.6, B::kAtLeast, "");
  if (const nlohmann::json::json_pointer why("/maps/global_map/skipped"); s.contains(why))
    g["global_map_iou"]["reason"] = s.at(why);
  g["renderer_room_fps"] =
      goal("renderer, 206-triangle room, 320x240 bilinear (frames per CPU second)",
           number_at(s, "/renderer/room/cpu_fps_320x240_bilinear"), 1000.0, B::kAtLeast, "fps");
  return g;
}

void print_goals(const nlohmann::json& goals) {
  std::cout << "goals (issues 15 and 26; ratio = value / goal):\n";
  for (const auto& [id, g] : goals.items()) {
    const std::string value =
        g["value"].is_null() ? "not measured" : fmt::format("{:.4g}", g["value"].get<double>());
    const std::string met =
        g["met"].is_null() ? "-" : (g["met"].get<bool>() ? "met" : "NOT met");
    std::cout << fmt::format("  {:<28} {:>12} {} {} {:<4} {:>8}  {}\n", id, value,
                             g["comparison"].get<std::string>(), g["goal"].get<double>(),
                             g["unit"].get<std::string>(),
                             g["ratio"].is_null() ? "" : fmt::format("{:.3f}", g["ratio"].get<double>()),
                             met);
  }
}

}  // namespace visnav::cli
