// The Levenberg-Marquardt image plan against the projection of the planned path's switching
// poses: the LM sees only the start and desired images and Omega.
#include "visnav/control/fov_image_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::control {
namespace {

constexpr double kPi = std::numbers::pi;
const FovImageModel kModel{300.0, 280.0, 0.5};

struct Case {
  Eigen::Vector2d start;
  const char* word;
};

class FovImagePlanWords : public ::testing::TestWithParam<Case> {};

TEST_P(FovImagePlanWords, MatchesTheProjectedSwitchingPoses) {
  const Case& c = GetParam();
  planning::FovPathOptions po;
  po.half_fov_rad = 30.0 * kPi / 180.0;
  const Eigen::Vector2d goal(1.0, 0.0);
  const planning::FovPath path = planning::shortest_fov_path(c.start, goal, po);
  ASSERT_EQ(path.word, c.word);
  // Start and goal headings with the feature off-centre (any heading in the view cone works).
  const Eigen::Vector2d to_feature = -c.start;
  const double th_start = std::atan2(to_feature.y(), to_feature.x()) - 0.15;
  const double th_goal = kPi + 0.1;
  const auto truth =
      fov_switching_images(path, th_start, th_goal, po.landmark, po.half_fov_rad, kModel);
  const double omega = geometry::wrap_angle(th_goal - th_start);
  FovImagePlanOptions o;
  o.model = kModel;
  o.half_fov_rad = po.half_fov_rad;
  const std::vector<Eigen::Vector2d> inner(truth.begin() + 1, truth.end() - 1);
  const FovImagePlanResult r =
      solve_fov_image_plan(path.word, truth.front(), truth.back(), omega, o, inner);
  ASSERT_TRUE(r.converged) << path.word << " residual " << r.residual;
  // The image alone sufficed here (the reconstruction only pins the free unknowns).
  EXPECT_FALSE(r.from_reconstruction) << path.word;
  ASSERT_EQ(r.arcs.size() + 1, truth.size());
  // To 2e-3 px: the planner's junctions are found by bisection / golden section (measured
  // worst 6.3e-4 px, SL-T1*T2_P); the LM residual itself is below 1e-7.
  double worst = 0.0;
  for (std::size_t k = 0; k < r.arcs.size(); ++k) {
    worst = std::max({worst, (r.arcs[k].from - truth[k]).norm(),
                      (r.arcs[k].to - truth[k + 1]).norm()});
    EXPECT_LT((r.arcs[k].from - truth[k]).norm(), 2e-3) << path.word << " point " << k;
    EXPECT_LT((r.arcs[k].to - truth[k + 1]).norm(), 2e-3) << path.word << " point " << k + 1;
  }
  RecordProperty("worst_px", std::to_string(worst));
  // Control: a wrong Omega moves the solution by pixels, so the match above is not vacuous.
  const FovImagePlanResult wrong =
      solve_fov_image_plan(path.word, truth.front(), truth.back(), omega + 0.1, o, inner);
  double moved = 0.0;
  for (std::size_t k = 0; k + 1 < wrong.arcs.size(); ++k)
    moved = std::max(moved, (wrong.arcs[k].to - truth[k + 1]).norm());
  EXPECT_TRUE(!wrong.converged || moved > 1.0) << path.word << " moved " << moved;
}

INSTANTIATE_TEST_SUITE_P(
    Regions, FovImagePlanWords,
    ::testing::Values(Case{{2.2, 0.2}, "SL"}, Case{{0.3, 0.02}, "SL"},
                      Case{{2.06, 0.76}, "SL-T1_P"}, Case{{2.06, -0.76}, "SL-T2_P"},
                      Case{{0.24, 0.18}, "T2-SL"}, Case{{0.56, 0.2}, "T1*T2_P"},
                      Case{{0.0, 1.5}, "SL-T1*T2_P"}, Case{{0.0, 0.3}, "T1*T2-SL"}));

TEST(FovImagePlan, WordsBecomeImageArcs) {
  using K = FovImageArcKind;
  EXPECT_EQ(fov_word_image_arcs("SL"), (std::vector{K::kRotation, K::kStraight, K::kRotation}));
  EXPECT_EQ(fov_word_image_arcs("SL-T1_P"),
            (std::vector{K::kRotation, K::kStraight, K::kSpiralT1, K::kRotation}));
  EXPECT_EQ(fov_word_image_arcs("T2*T1_P"), (std::vector{K::kRotation, K::kSpiralT2,
                                                         K::kRotation, K::kSpiralT1,
                                                         K::kRotation}));
  EXPECT_THROW(fov_word_image_arcs("SL-X"), Error);
  EXPECT_THROW(fov_word_image_arcs("SL-"), Error);
  EXPECT_THROW(fov_word_image_arcs(""), Error);
}

TEST(FovImagePlan, RejectsBadInput) {
  FovImagePlanOptions o;
  o.model = kModel;
  EXPECT_THROW(solve_fov_image_plan("SL", {0, -50}, {0, 0}, 0.1, o), Error);  // Y = 0
  EXPECT_THROW(solve_fov_image_plan("SL", {NAN, -50}, {0, -60}, 0.1, o), Error);
  // A word with free unknowns needs the reconstruction to pin them.
  EXPECT_THROW(solve_fov_image_plan("SL-T1*T2_P", {10, -50}, {0, -60}, 0.1, o), Error);
  o.half_fov_rad = 0.0;
  EXPECT_THROW(solve_fov_image_plan("SL", {10, -50}, {0, -60}, 0.1, o), Error);
}

}  // namespace
}  // namespace visnav::control
