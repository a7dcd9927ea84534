// plan_on_map and fov_path_json, the reports behind `visnav plan` / `visnav fov-path` and their
// Python bindings: what they hold and how they fail.
#include "visnav/planning/map_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "visnav/core/error.hpp"
#include "visnav/planning/fov_path_report.hpp"

namespace visnav::planning {
namespace {

const std::string kMap = std::string(VISNAV_SOURCE_DIR) + "/data/maps/two-rooms.yaml";

TEST(MapPlan, FoundPathAndItsReport) {
  const MapPlan p = plan_on_map(kMap, {1, 1}, {11, 1});
  ASSERT_TRUE(p.found());
  EXPECT_FALSE(p.smoothed.samples.empty());
  const nlohmann::json j = map_plan_json(p);
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["map"], kMap);
  EXPECT_EQ(j["path"].size(), p.path.points.size());
  EXPECT_EQ(j["smoothed"]["samples"].size(), p.smoothed.samples.size());
  EXPECT_DOUBLE_EQ(j["length_m"].get<double>(), p.path.length_m);
  EXPECT_GE(j["min_clearance_m"].get<double>(), 0.3 - 1e-9);  // the default clearance
}

TEST(MapPlan, NotFoundIsAStatusWithoutPath) {
  const MapPlan p = plan_on_map(kMap, {0.05, 0.05}, {5, 5});  // the start is in the outer wall
  EXPECT_EQ(p.path.status, PlanStatus::kStartBlocked);
  EXPECT_TRUE(p.smoothed.samples.empty());
  const nlohmann::json j = map_plan_json(p);
  EXPECT_EQ(j["status"], "start-blocked");
  EXPECT_FALSE(j.contains("path"));
  EXPECT_FALSE(j.contains("smoothed"));
  MapPlanOptions o;
  o.clearance = 0.7;  // wider than the door
  EXPECT_EQ(plan_on_map(kMap, {1, 1}, {11, 1}, o).path.status, PlanStatus::kNoPath);
}

TEST(MapPlan, BadOptionsAreErrors) {
  MapPlanOptions o;
  o.unknown = "maybe";
  EXPECT_THROW(plan_on_map(kMap, {1, 1}, {2, 2}, o), Error);
  o = {};
  o.clearance_weight = -1;
  EXPECT_THROW(plan_on_map(kMap, {1, 1}, {2, 2}, o), Error);
  EXPECT_THROW(plan_on_map(kMap, {std::nan(""), 1}, {2, 2}), Error);
  EXPECT_THROW(plan_on_map(kMap + ".missing", {1, 1}, {2, 2}), Error);
  o = {};
  o.unknown = "forbid";
  EXPECT_TRUE(plan_on_map(kMap, {1, 1}, {2, 2}, o).found());  // control
}

TEST(FovPathReport, OptionsInDegreesAndTheReport) {
  for (double bad : {0.0, -5.0, 90.0, std::nan("")})
    EXPECT_THROW(fov_path_options(bad), Error) << bad;
  const FovPathOptions o = fov_path_options(30);
  EXPECT_NEAR(o.half_fov_rad, 0.5235987755982988, 1e-15);
  const FovPath p = shortest_fov_path({2.06, 0.76}, {1, 0}, o);
  const nlohmann::json j = fov_path_json(p, o);
  EXPECT_EQ(j["word"], "SL-T1_P");
  EXPECT_NEAR(j["half_fov_deg"].get<double>(), 30.0, 1e-12);
  EXPECT_LE(j["max_bearing_deg"].get<double>(), 30.0 + 1e-6);
  ASSERT_EQ(j["arcs"].size(), p.arcs.size());
  EXPECT_EQ(j["arcs"][0]["kind"], "SL");
  EXPECT_EQ(j["arcs"][1]["kind"], "T1");
  ASSERT_EQ(j["samples"].size(), p.samples.size());
  EXPECT_EQ(j["samples"][0][0].get<double>(), p.samples[0].x());
}

}  // namespace
}  // namespace visnav::planning
