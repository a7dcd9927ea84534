// `visnav bench --json --quick`: every section runs, and the goals object carries each of issue
// 15's goals with a ratio that is its measured value over its goal (no timing is asserted).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"

using visnav::test::run_cli;

TEST(BenchCli, QuickRunReportsEveryGoalWithItsRatio) {
  const auto r = run_cli("bench --json --quick");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["quick"].get<bool>());
  ASSERT_TRUE(j.contains("goals"));
  const auto& goals = j["goals"];
  for (const char* id :
       {"perception_320x240_median", "perception_320x240_p99", "perception_640x480_median",
        "perception_640x480_p99", "rendered_pairs_epipole", "real_planar_model", "real_planar_h_error", "mapsac_time_500",
        "mapsac_time_2000", "mapsac_epipole_500", "mapsac_epipole_2000", "principal_point_error",
        "renderer_room_fps", "astar_clearance_ms", "astar_soft_clearance_ms",
        "costmap_vs_distance_transform", "costmap_update_ms", "matches_correct_share_vs_opencv",
        "matches_epipole_vs_opencv", "model_selection_wrong_pairs", "grid_iou_flat",
        "grid_iou_sloped", "global_map_iou", "disparity_rendered_outdoor_flat_bad1_all_vs_sgbm",
        "disparity_rendered_corridor_time_vs_sgbm"}) {
    SCOPED_TRACE(id);
    ASSERT_TRUE(goals.contains(id));
    const auto& g = goals[id];
    const double target = g["goal"].get<double>();
    const std::string cmp = g["comparison"].get<std::string>();
    ASSERT_TRUE(cmp == "<=" || cmp == ">=");
    if (g["value"].is_null()) {
      EXPECT_TRUE(g["ratio"].is_null() && g["met"].is_null());
      continue;
    }
    const double v = g["value"].get<double>();
    if (target == 0)
      EXPECT_TRUE(g["ratio"].is_null());
    else
      EXPECT_NEAR(g["ratio"].get<double>(), v / target, 1e-12);
    EXPECT_EQ(g["met"].get<bool>(), cmp == "<=" ? v <= target : v >= target);
  }
  // Quick mode still measures these (640x480 and 2000 matches are full-mode only).
  for (const char* id : {"perception_320x240_median", "perception_320x240_p99", "mapsac_time_500",
                         "mapsac_epipole_500", "principal_point_error", "renderer_room_fps",
                         "rendered_pairs_epipole", "real_planar_model", "real_planar_h_error",
                         "astar_clearance_ms", "astar_soft_clearance_ms",
                         "costmap_vs_distance_transform", "costmap_update_ms",
                         "matches_correct_share_vs_opencv", "matches_epipole_vs_opencv",
                         "model_selection_wrong_pairs"})
    EXPECT_FALSE(goals[id]["value"].is_null()) << id;
  EXPECT_TRUE(goals["perception_640x480_median"]["value"].is_null());
  // One measure for the bench and a run: the perceive stage of the loop's own metrics.
  EXPECT_EQ(goals["perception_320x240_median"]["value"],
            j["loop"]["320x240"]["timing"]["stages"]["perceive"]["cpu_median_ms"]);
  // The values are the sections' own numbers, not copies made elsewhere.
  EXPECT_EQ(goals["principal_point_error"]["value"],
            j["epipolar_calibration"]["epipolar-homing-principal-point"]["position_error_m"]);
  EXPECT_EQ(goals["renderer_room_fps"]["value"], j["renderer"]["room"]["cpu_fps_320x240_bilinear"]);
  EXPECT_EQ(j["renderer"]["room"]["triangles"].get<int>(), 206);
  EXPECT_EQ(goals["mapsac_time_500"]["value"],
            j["two_view"]["matches_500"]["mapsac"]["time_ratio_vs_usac_magsac"]);
  EXPECT_EQ(goals["astar_clearance_ms"]["value"], j["planning"]["astar_weight0"]["ours_ms"]);
  // Matches vs OpenCV SIFT + cross-check: each pair's ratio is the section's shares'.
  const auto& graf_vs = j["two_view_pairs"]["graf"]["matches_vs_opencv"];
  EXPECT_NEAR(goals["matches_correct_share_vs_opencv"]["pairs"]["graf1/graf3"].get<double>(),
              graf_vs["opencv_sift_crosscheck"]["correct_share"].get<double>() /
                  graf_vs["ours"]["correct_share"].get<double>(),
              1e-12);
  EXPECT_GT(graf_vs["ours"]["correct"].get<int>(), 0);
  EXPECT_EQ(goals["model_selection_wrong_pairs"]["value"], j["model_selection"]["default_wrong"]);
  EXPECT_EQ(goals["costmap_update_ms"]["value"], j["planning"]["costmap_update"]["ms"]);
  // Not timings: the planner's cost is the textbook A*'s, the updated costmap the rebuilt one.
  for (const char* w : {"astar_weight0", "astar_weight1"})
    EXPECT_NEAR(j["planning"][w]["ours_cost"].get<double>(),
                j["planning"][w]["textbook_cost"].get<double>(), 1e-9);
  EXPECT_TRUE(j["planning"]["costmap_update"]["equal_to_full_rebuild"].get<bool>());
}

TEST(BenchCli, MiddleburySectionAloneScoresBothPairsAgainstSgbm) {
  const auto r = run_cli("bench --json --quick --only middlebury");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.contains("renderer"));  // --only: the other sections do not run
  for (const char* pair : {"tsukuba", "venus"}) {
    SCOPED_TRACE(pair);
    for (const char* method :
         {"ours_dense", "ours_plain", "opencv_sgbm", "opencv_sgbm_hh", "sgm_mi", "sgm_mi_dense",
          "sgm_ad", "sgm_mi_toned", "sgm_ad_toned", "opencv_sgbm_toned"}) {
      const auto& m = j["middlebury"][pair][method];
      // Every pixel with truth right of the disparity band is scored, holes as bad.
      EXPECT_GT(m["evaluated"].get<int>(), 80000) << method;
      EXPECT_GE(m["bad1_all"].get<double>(), m["bad2_all"].get<double>()) << method;
      EXPECT_GE(m["bad2_all"].get<double>(), 1.0 - m["density"].get<double>() - 1e-12) << method;
    }
    // A real pair is not a toy: SGBM gets most pixels right, and not all of them.
    const double sgbm = j["middlebury"][pair]["opencv_sgbm"]["bad1_all"].get<double>();
    EXPECT_GT(sgbm, 0.01);
    EXPECT_LT(sgbm, 0.2);
    const auto& g = j["goals"][std::string("disparity_") + pair + "_bad1_all_vs_sgbm"];
    EXPECT_NEAR(g["value"].get<double>(),
                j["middlebury"][pair]["ours_dense"]["bad1_all"].get<double>() / sgbm, 1e-12);
    EXPECT_NEAR(j["goals"][std::string("disparity_") + pair + "_sgm_mi_vs_published_sgm"]["value"]
                    .get<double>(),
                100.0 * j["middlebury"][pair]["sgm_mi_dense"]["bad1_all"].get<double>(), 1e-12);
    // The tone curve on the right image: MI keeps its score, the absolute difference does not.
    const auto& mp = j["middlebury"][pair];
    EXPECT_LT(mp["sgm_mi_toned"]["bad1_all"].get<double>(),
              mp["sgm_mi"]["bad1_all"].get<double>() + 0.02);
    EXPECT_GT(mp["sgm_ad_toned"]["bad1_all"].get<double>(), 0.5);
  }
  EXPECT_TRUE(j["goals"]["renderer_room_fps"]["value"].is_null());
}

TEST(BenchCli, MapAndRenderedDisparityGoalsCarryTheSectionsValues) {
  const auto r = run_cli("bench --json --quick --only maps --only rendered_disparity");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& goals = j["goals"];
  for (const char* scene : {"outdoor_flat", "outdoor_sloped", "corridor"}) {
    SCOPED_TRACE(scene);
    const auto& sec = j["rendered_disparity"][scene];
    for (const char* bad : {"bad1_all", "bad2_all"}) {
      const auto& g =
          goals[std::string("disparity_rendered_") + scene + "_" + bad + "_vs_sgbm"];
      EXPECT_NEAR(g["value"].get<double>(),
                  sec["ours_dense"][bad].get<double>() / sec["opencv_sgbm"][bad].get<double>(),
                  1e-12);
    }
    EXPECT_FALSE(goals[std::string("disparity_rendered_") + scene + "_time_vs_sgbm"]["value"]
                     .is_null());
    // A 640x480 pair with truth nearly everywhere, and neither matcher perfect nor lost.
    EXPECT_GT(sec["opencv_sgbm"]["evaluated"].get<int>(), 100000);
    for (const char* m : {"ours_dense", "opencv_sgbm"}) {
      EXPECT_GT(sec[m]["bad1_all"].get<double>(), 0.0) << m;
      EXPECT_LT(sec[m]["bad2_all"].get<double>(), 0.2) << m;
    }
  }
  for (const char* ground : {"flat", "sloped"}) {
    SCOPED_TRACE(ground);
    const auto& grid = j["maps"]["local_grid"][ground];
    EXPECT_TRUE(grid["plane_found"].get<bool>());
    EXPECT_EQ(goals[std::string("grid_iou_") + ground]["value"],
              grid["estimate"]["occupied_iou"]);
    // The true disparity through the same chain is the ceiling the estimate is measured against.
    EXPECT_GT(grid["true_disparity"]["occupied_iou"].get<double>(),
              grid["estimate"]["occupied_iou"].get<double>());
    EXPECT_GT(grid["estimate"]["true_positive"].get<int>(), 0);
  }
  // The 20 m drive is full-bench only: null with the reason.
  EXPECT_TRUE(goals["global_map_iou"]["value"].is_null());
  EXPECT_FALSE(goals["global_map_iou"]["reason"].get<std::string>().empty());
}

TEST(BenchCli, UnknownSectionIsBadInput) {
  const auto r = run_cli("bench --only nosuchsection");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no section 'nosuchsection'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("middlebury"), std::string::npos) << r.err;
}
