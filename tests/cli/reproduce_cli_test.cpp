// `visnav reproduce epipolar --quick`: the page has a row for every quick variant of every
// experiment with each configuration, and a figure for each of the paper's figure types.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_helpers.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/runtime/reproduce.hpp"
#include "visnav/runtime/scenario.hpp"

using visnav::test::run_cli;

namespace {

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST(ReproduceCli, QuickEpipolarPageHasEveryRowAndFigure) {
  const auto out = std::filesystem::temp_directory_path() / "visnav_reproduce_test";
  std::filesystem::remove_all(out);
  const auto r = run_cli("reproduce epipolar --quick --jobs 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out / "epipolar.html");
  ASSERT_TRUE(in) << r.out;
  std::stringstream page;
  page << in.rdbuf();
  const std::string html = page.str();
  const auto& paper = visnav::runtime::find_paper("epipolar");
  const auto rows = nlohmann::json::parse(std::ifstream(out / "epipolar.json"));
  std::size_t expected_rows = 0;
  for (const auto& e : paper.experiments) {
    int quick = 0;
    for (const auto& v : e.variants) quick += v.quick;
    ASSERT_GE(quick, 1) << e.id;  // every experiment has a row in --quick
    const int n = quick * static_cast<int>(paper.configs.size());
    expected_rows += n;
    EXPECT_EQ(count(html, "data-experiment=\"" + e.id + "\""), n) << e.id;
    // One plot per figure and configuration.
    for (const auto& f : e.figures)
      EXPECT_GE(count(html, f.title + " ("), static_cast<int>(paper.configs.size())) << f.title;
  }
  ASSERT_EQ(rows.size(), expected_rows);
  // Image-sequence figures ("frames", Fig. 11): that many camera frames per configuration.
  int frames = 0;
  for (const auto& e : paper.experiments)
    for (const auto& f : e.figures)
      if (f.kind == "frames")
        frames += std::stoi(f.columns.at(0)) * static_cast<int>(paper.configs.size());
  EXPECT_GT(frames, 0);
  EXPECT_EQ(count(html, "<img src=\"data:image/jpeg;base64,"), frames);
  for (const auto& row : rows) {
    EXPECT_NE(row["status"], "error") << row.dump();
    EXPECT_TRUE(row["position_error_m"].is_number()) << row.dump();
  }
  EXPECT_EQ(count(html, "<h2>Deviations from the paper</h2>"), 1);
  for (const auto& d : paper.deviations)
    EXPECT_EQ(count(html, "<li>" + visnav::io::xml_escape(d) + "</li>"), 1) << d;
}

TEST(ReproduceCli, UnknownPaperIsBadInput) {
  const auto r = run_cli("reproduce nosuchpaper --out /tmp/visnav_reproduce_bad");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no paper 'nosuchpaper'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("epipolar"), std::string::npos) << r.err;
}

// The stereo paper's page (too slow for a --quick run here: each exploration run takes about a
// minute): every experiment has variants, a quick one, figures, and its scenario loads with
// every configuration and variant (the keys exist and are valid).
TEST(ReproducePapers, StereoPaperIsDefined) {
  const auto& paper = visnav::runtime::find_paper("stereo");
  ASSERT_EQ(paper.configs.size(), 2u);
  EXPECT_EQ(paper.configs[0].name, "paper");
  EXPECT_EQ(paper.configs[1].name, "ours");
  for (const auto& e : paper.experiments) {
    int quick = 0;
    for (const auto& v : e.variants) {
      quick += v.quick;
      for (const auto& c : paper.configs) {
        EXPECT_NO_THROW(
            visnav::runtime::load_scenario(e.scenario, visnav::runtime::run_overrides(e, v, c)))
            << e.id << " / " << v.label << " / " << c.name;
      }
    }
    EXPECT_EQ(quick, 1) << e.id;  // --quick: one run per configuration and experiment
    EXPECT_FALSE(e.figures.empty()) << e.id;
    EXPECT_FALSE(e.paper.empty()) << e.id;
  }
  EXPECT_GE(paper.deviations.size(), 4u);
}
