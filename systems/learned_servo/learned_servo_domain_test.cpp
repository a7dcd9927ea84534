// The learned servo's documented start domain (the scenario's `sweep:`, facing the target) has
// both squares in view at every start, judged on the simulator's true projection: a start with a
// square already outside the image is a failure of the domain, not of the controller (issue 24).
#include <gtest/gtest.h>

#include <cmath>

#include "visnav/runtime/simulation.hpp"
#include "visnav/runtime/sweep.hpp"

using namespace visnav::runtime;

namespace {

const std::string kScenario = std::string(VISNAV_SOURCE_DIR) + "/scenarios/learned-servo.yaml";

/// The smallest distance (px) of the true target points to the image border at the start; NaN
/// with a point behind the camera. controller.type=ibvs: no network to load or train.
double border_distance(const SweepStart& start) {
  const Scenario s =
      load_scenario(kScenario, start.overrides({"controller.type=ibvs", "run.video=false"}));
  RunScenarioOptions o;
  o.write_outputs = false;
  Simulation sim(s, o);
  const auto points = sim.true_image_points();
  EXPECT_EQ(points.size(), 8u);
  const double w = s.camera.intrinsics.width, h = s.camera.intrinsics.height;
  double d = 1e9;
  for (const auto& p : points)
    d = std::min({d, p.x(), w - 1 - p.x(), p.y(), h - 1 - p.y()});  // NaN stays NaN
  return d;
}

}  // namespace

TEST(LearnedServoDomain, EveryStartOfTheSweepSeesBothSquares) {
  const std::vector<SweepStart> starts = sweep_starts(kScenario, {});
  ASSERT_EQ(starts.size(), 200u);
  double worst = 1e9;
  for (const SweepStart& st : starts) {
    const double d = border_distance(st);
    ASSERT_TRUE(std::isfinite(d)) << "start " << st.index;
    worst = std::min(worst, d);
  }
  // The visibility guard's margin (border_margin_px 25) with room to spare: 20 px.
  EXPECT_GE(worst, 20.0);
  RecordProperty("closest_to_the_border_px", std::to_string(worst));
}

TEST(LearnedServoDomain, TheOldAbsoluteHeadingsHadASquareOutOfView) {
  // The control: the same box with absolute headings (no `face`), the domain before issue 24's
  // fix; start 23 of that sweep, (1.25, 0.21, 9.7 deg), had the blue square at u 283-331.
  SweepOptions o;
  o.domain = SweepDomain{0.5, 1.5, -0.4, 0.4, -10, 10};
  const std::vector<SweepStart> starts = sweep_starts(kScenario, o);
  ASSERT_GT(starts.size(), 23u);
  EXPECT_LT(border_distance(starts[23]), 0.0);
}
