#include "visnav/runtime/success.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace visnav::runtime {
namespace {

TEST(SuccessCheck, RulesAndNotMeasuredValuesFail) {
  EXPECT_TRUE(at_most("position_error_m", 0.05, 0.05).passed());
  EXPECT_FALSE(at_most("position_error_m", 0.0501, 0.05).passed());
  EXPECT_FALSE(at_most("position_error_m", std::nan(""), 0.05).passed());
  EXPECT_TRUE(at_least("occupied_iou", 0.3, 0.3).passed());
  EXPECT_FALSE(at_least("occupied_iou", 0.29, 0.3).passed());
  EXPECT_FALSE(at_least("occupied_iou", std::nan(""), 0.3).passed());  // not a measurement
  EXPECT_TRUE(holds("converged", true).passed());
  EXPECT_FALSE(holds("converged", false).passed());
  EXPECT_FALSE(all_passed({}));
}

TEST(SuccessCheck, ASuccessNeedsEveryCheckAndTheMetricsSayWhichFailed) {
  // Converged in the image, but the truth says the robot stopped 8 cm from the goal.
  nlohmann::json m;
  judge_success(m, {holds("converged", true), at_least("occupied_iou", 0.4, 0.3),
                    at_most("position_error_m", 0.08, 0.05)});
  EXPECT_FALSE(m["success"].get<bool>());
  ASSERT_EQ(m["checks"].size(), 3u);
  EXPECT_EQ(m["checks"][0]["name"], "converged");
  EXPECT_EQ(m["checks"][0]["value"], true);
  EXPECT_TRUE(m["checks"][0]["limit"].is_null());
  EXPECT_EQ(m["checks"][1]["rule"], ">=");
  EXPECT_EQ(m["checks"][2]["rule"], "<=");
  EXPECT_DOUBLE_EQ(m["checks"][2]["value"].get<double>(), 0.08);
  EXPECT_DOUBLE_EQ(m["checks"][2]["limit"].get<double>(), 0.05);
  EXPECT_FALSE(m["checks"][2]["passed"].get<bool>());
  judge_success(m, {holds("converged", true), at_most("position_error_m", 0.01, 0.05)});
  EXPECT_TRUE(m["success"].get<bool>());
  EXPECT_EQ(m["checks"].size(), 2u);
}

}  // namespace
}  // namespace visnav::runtime
