// Two-view geometry on rendered pairs with exact truth (tests/sim/two_view_suite.hpp): our
// pipeline (SIFT, mutual matching, MAPSAC F, GRIC) against OpenCV's USAC_MAGSAC on the same
// matches; the table is printed (docs/two-view.md) and the model choice is asserted. Lives in
// sim_tests because it needs the renderer.
#include "two_view_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace visnav::vision {
namespace {

const char* name(TwoViewModel m) { return m == TwoViewModel::kHomography ? "H" : "F"; }

TEST(RenderedTwoViewSuite, EpipolesAgainstMagsacAndModelChoice) {
  std::printf(
      "| pair | matches | ours MAPSAC | USAC_MAGSAC | parallax pts / F inliers | GRIC inliers | "
      "GRIC all | parallax | truth |\n|---|---|---|---|---|---|---|---|---|\n");
  int right[3] = {0, 0, 0};
  test::RenderedPairScenes scenes;
  for (const auto& c : test::rendered_pair_cases()) {
    const test::PairOutcome o = test::run_rendered_pair(c, scenes);
    EXPECT_TRUE(o.ok) << c.name << ": " << o.status;
    for (int k = 0; k < 3; ++k) right[k] += *name(o.model[k]) == c.expect;
    std::printf("| %s | %d | %.2f px | %.2f px | %d / %d | %s | %s | %s | %c |\n", c.name,
                o.matches, o.ours_px, o.magsac_px, o.parallax_points, o.f_inliers, name(o.model[0]),
                name(o.model[1]), name(o.model[2]), c.expect);
    EXPECT_GE(o.matches, 100) << c.name;
    if (c.expect != '?') {
      // The parallax criterion (ModelSelection::kParallax) is right on every decided pair.
      EXPECT_EQ(*name(o.model[2]), c.expect) << c.name;
    }
    if (c.expect == 'F') {
      EXPECT_TRUE(std::isfinite(o.ours_px)) << c.name;
    }
  }
  std::printf("model right (of 6 decided): GRIC inliers %d, GRIC all %d, parallax %d\n", right[0],
              right[1], right[2]);
}

}  // namespace
}  // namespace visnav::vision
