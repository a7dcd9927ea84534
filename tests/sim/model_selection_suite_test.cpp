// Issue 26's model-selection suite (tests/sim/model_selection_suite.hpp): the suite is built with
// pairs of both kinds, every pair is matched and scored by every criterion, and each criterion's
// confusion table accounts for every pair with a determined truth. The quick suite (as in
// `visnav bench --quick`) keeps the test short; the criteria's results are printed, not asserted
// (the measured tables are in docs/two-view.md).
#include "model_selection_suite.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace visnav::test {
namespace {

const std::string kDataDir = std::string(VISNAV_SOURCE_DIR) + "/data";

TEST(ModelSelectionSuite, FullSuiteHasManyPairsOfEachKind) {
  const SuiteTextures textures(kDataDir);
  const std::vector<SelectionCase> cases = model_selection_cases(textures, /*quick=*/false);
  int h = 0, f = 0, real = 0;
  for (const SelectionCase& c : cases) {
    h += c.truth == 'H', f += c.truth == 'F', real += c.kind == "real";
    EXPECT_TRUE(c.truth == 'H' || c.truth == 'F') << c.name;
  }
  EXPECT_GE(h, 20);
  EXPECT_GE(f, 15);
  EXPECT_EQ(real, 4);
}

TEST(ModelSelectionSuite, QuickSuiteConfusionTablesAddUp) {
  const SuiteTextures textures(kDataDir);
  const std::vector<SelectionCase> cases = model_selection_cases(textures, /*quick=*/true);
  std::vector<SelectionOutcome> outcomes;
  for (const SelectionCase& c : cases) {
    outcomes.push_back(run_selection_case(c, kDataDir));
    const SelectionOutcome& o = outcomes.back();
    EXPECT_EQ(o.status, "ok") << o.name;
    EXPECT_GE(o.matches, 20) << o.name;  // aero1/aero3: ~24 (a large tilt)
    // Planes and rotations are exact homographies; the renderer's depth must say so.
    if (o.kind == "planar" || o.kind == "rotation") {
      EXPECT_LT(o.true_parallax_px, 0.3) << o.name;
    }
    std::printf("%-45s truth %c  parallax %6.2f px  matches %4d ", o.name.c_str(), o.truth,
                o.true_parallax_px, o.matches);
    for (std::size_t k = 0; k < kSelections.size(); ++k)
      std::printf(" %s %c", selection_name(kSelections[k]), o.chosen[k] ? o.chosen[k] : '-');
    std::printf("\n");
  }
  int determined = 0, h_truth = 0;
  for (const SelectionOutcome& o : outcomes) {
    determined += o.truth == 'H' || o.truth == 'F';
    h_truth += o.truth == 'H';
  }
  EXPECT_GT(h_truth, 0);
  EXPECT_GT(determined - h_truth, 0);
  for (std::size_t k = 0; k < kSelections.size(); ++k) {
    const Confusion t = confusion(outcomes, k);
    SCOPED_TRACE(selection_name(kSelections[k]));
    EXPECT_EQ(t.pairs(), determined);
    EXPECT_EQ(t.count[0][0] + t.count[0][1] + t.count[0][2], h_truth);
    int wrong = 0;
    for (const SelectionOutcome& o : outcomes)
      if (o.truth == 'H' || o.truth == 'F') wrong += o.chosen[k] != o.truth;
    EXPECT_EQ(t.wrong(), wrong);
    std::printf("%-18s truth H: H %d F %d none %d | truth F: H %d F %d none %d | wrong %d\n",
                selection_name(kSelections[k]), t.count[0][0], t.count[0][1], t.count[0][2],
                t.count[1][0], t.count[1][1], t.count[1][2], t.wrong());
  }
}

}  // namespace
}  // namespace visnav::test
