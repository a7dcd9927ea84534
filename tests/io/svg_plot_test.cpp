#include "visnav/io/svg_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>

#include "visnav/core/error.hpp"
#include "visnav/io/plots.hpp"

namespace visnav::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Checks that every element is closed in order; returns an empty string or the first problem.
std::string check_balanced(const std::string& xml) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    const std::size_t end = xml.find('>', i);
    if (end == std::string::npos) return "unterminated tag at " + std::to_string(i);
    const std::string tag = xml.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty()) return "empty tag";
    if (tag[0] == '!' || tag[0] == '?') continue;
    // Attribute values are quoted: an odd count of quotes means a broken tag.
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return "odd quotes in <" + tag + ">";
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return "unexpected </" + name + ">";
      stack.pop_back();
      continue;
    }
    if (tag.back() == '/') continue;
    stack.push_back(tag.substr(0, tag.find_first_of(" \n\t")));
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  return {};
}

/// All numeric attribute values must be plain finite numbers (and path data only numbers and
/// commands): no nan, inf or exponent forms.
void expect_clean_coordinates(const std::string& svg) {
  const std::regex num_attr(
      R"re(\s(x|y|x1|y1|x2|y2|cx|cy|r|width|height|stroke-width)="([^"]*)")re");
  const std::regex number(R"(-?\d+(\.\d+)?)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), num_attr);
       it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(std::regex_match((*it)[2].str(), number)) << (*it)[1] << "=\"" << (*it)[2] << "\"";
  }
  const std::regex d_attr(R"re(\sd="([^"]*)")re");
  const std::regex path_data(R"([MLHVZ0-9.\- ]*)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), d_attr); it != std::sregex_iterator();
       ++it) {
    EXPECT_TRUE(std::regex_match((*it)[1].str(), path_data)) << "d=\"" << (*it)[1] << "\"";
  }
  std::string lower = svg;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  EXPECT_EQ(lower.find("nan"), std::string::npos);
  EXPECT_EQ(lower.find("inf"), std::string::npos);
}

void expect_well_formed(const std::string& svg) {
  ASSERT_EQ(svg.rfind("<svg", 0), 0u) << svg.substr(0, 40);
  EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_EQ(check_balanced(svg), "");
  expect_clean_coordinates(svg);
}

/// The `d` of the path drawn with stroke `colour`.
std::vector<std::string> paths_with_stroke(const std::string& svg, const std::string& colour) {
  std::vector<std::string> out;
  const std::regex re("<path d=\"([^\"]*)\" fill=\"none\" stroke=\"" + colour + "\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

/// (cx, cy) of circles filled with `colour`.
std::vector<std::pair<double, double>> circles(const std::string& svg, const std::string& colour) {
  std::vector<std::pair<double, double>> out;
  const std::regex re("<circle cx=\"([-0-9.]+)\" cy=\"([-0-9.]+)\" r=\"[-0-9.]+\" fill=\"" +
                      colour + "\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it) {
    out.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  }
  return out;
}

TEST(SvgPlot, FullPlotIsWellFormedAndNamesEverything) {
  SvgPlot::Options o;
  o.title = "Feature error <&> test";
  o.x_label = "t [s]";
  o.y_label = "error [px]";
  SvgPlot plot(o);
  std::vector<double> t, a, b;
  for (int i = 0; i < 50; ++i) {
    t.push_back(0.1 * i);
    a.push_back(std::exp(-0.1 * i));
    b.push_back(std::sin(0.2 * i));
  }
  plot.add_line("decay", t, a);
  plot.add_line("wave", t, b, "#123456", true);
  plot.add_marker("start", 0.0, 1.0, MarkerShape::kStar);
  plot.add_markers({"targets", {1, 2, 3}, {0.1, 0.2, 0.3}, MarkerShape::kTriangle, "", 6, false});
  plot.add_annotation({2.0, 0.5, "note here"});
  plot.add_band({0.0, 2.0, "approach", ""});
  plot.add_band({2.0, 4.9, "final rotation", ""});
  const std::string svg = plot.to_svg();
  expect_well_formed(svg);
  for (const char* s : {"decay", "wave", "start", "targets", "note here", "approach",
                        "final rotation", "t [s]", "error [px]"}) {
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  }
  EXPECT_NE(svg.find("Feature error &lt;&amp;&gt; test"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(SvgPlot, NanBreaksTheLine) {
  SvgPlot plot;
  plot.add_line("gappy", {0, 1, 2, 3, 4, 5, 6}, {0, 1, kNaN, 3, 4, kNaN, 6}, "#aa0000");
  const std::string svg = plot.to_svg();
  expect_well_formed(svg);
  const auto d = paths_with_stroke(svg, "#aa0000");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(std::count(d[0].begin(), d[0].end(), 'M'), 3);  // three runs: [0,1], [3,4], [6]
  EXPECT_EQ(std::count(d[0].begin(), d[0].end(), 'L'), 2);
}

TEST(SvgPlot, EmptyPlotSaysNoData) {
  SvgPlot plot;
  const std::string svg = plot.to_svg();
  expect_well_formed(svg);
  EXPECT_NE(svg.find("no data"), std::string::npos);

  SvgPlot all_nan;
  all_nan.add_line("nothing", {kNaN, kNaN}, {kNaN, 1.0});
  expect_well_formed(all_nan.to_svg());
}

TEST(SvgPlot, ConstantAndSinglePointSeries) {
  SvgPlot constant;
  constant.add_line("flat", {0, 1, 2, 3}, {5, 5, 5, 5}, "#00aa00");
  const std::string svg = constant.to_svg();
  expect_well_formed(svg);
  EXPECT_EQ(paths_with_stroke(svg, "#00aa00").size(), 1u);
  EXPECT_TRUE(std::regex_search(svg, std::regex(">5(\\.0+)?<")));  // a tick at the constant value

  SvgPlot zero;
  zero.add_line("zeros", {1, 1}, {0, 0});
  expect_well_formed(zero.to_svg());

  SvgPlot::Options eq;
  eq.equal_aspect = true;
  eq.auto_height = true;
  SvgPlot single(eq);
  single.add_marker("only", 3.0, 3.0, MarkerShape::kCircle);
  expect_well_formed(single.to_svg());
}

TEST(SvgPlot, HugeOffscaleValuesStayClean) {
  SvgPlot::Options o;
  o.x_range = {0.0, 1.0};
  o.y_range = {0.0, 1.0};
  SvgPlot plot(o);
  plot.add_line("wild", {0, 0.5, 1}, {0, 1e300, -1e300});
  plot.add_line("unbounded", {0, 1}, {std::numeric_limits<double>::infinity(), 0.5});
  expect_well_formed(plot.to_svg());
}

TEST(SvgPlot, InvertedYDrawsLargerValuesLower) {
  for (bool invert : {false, true}) {
    SvgPlot::Options o;
    o.invert_y = invert;
    SvgPlot plot(o);
    plot.add_marker("low", 0.0, 0.0, MarkerShape::kCircle, "#111111");
    plot.add_marker("high", 1.0, 10.0, MarkerShape::kCircle, "#222222");
    const std::string svg = plot.to_svg();
    const auto low = circles(svg, "#111111");
    const auto high = circles(svg, "#222222");
    ASSERT_EQ(low.size(), 2u);  // the data point and its legend symbol
    ASSERT_EQ(high.size(), 2u);
    // Pixel y grows downwards: without inversion the larger value is higher up (smaller y).
    if (invert) {
      EXPECT_GT(high[0].second, low[0].second);
    } else {
      EXPECT_LT(high[0].second, low[0].second);
    }
    EXPECT_GT(high[0].first, low[0].first);
  }
}

TEST(SvgPlot, EqualAspectUsesOneScale) {
  for (bool auto_height : {false, true}) {
    SvgPlot::Options o;
    o.equal_aspect = true;
    o.auto_height = auto_height;
    o.legend = false;
    SvgPlot plot(o);
    plot.add_marker("", 0.0, 0.0, MarkerShape::kCircle, "#111111");
    plot.add_marker("", 10.0, 0.0, MarkerShape::kCircle, "#222222");
    plot.add_marker("", 0.0, 2.0, MarkerShape::kCircle, "#333333");
    const std::string svg = plot.to_svg();
    const auto o0 = circles(svg, "#111111")[0];
    const auto ox = circles(svg, "#222222")[0];
    const auto oy = circles(svg, "#333333")[0];
    const double sx = (ox.first - o0.first) / 10.0;
    const double sy = (o0.second - oy.second) / 2.0;
    EXPECT_GT(sx, 0.0);
    EXPECT_NEAR(sx, sy, 0.02 * sx);
  }
}

TEST(SvgPlot, BandsAppearOnceInTheLegendAndShareColours) {
  SvgPlot plot;
  plot.add_line("x", {0, 10}, {0, 1});
  plot.add_band({0, 2, "turn", ""});
  plot.add_band({2, 5, "go", ""});
  plot.add_band({5, 7, "turn", ""});
  const std::string svg = plot.to_svg();
  expect_well_formed(svg);
  // Legend text elements for the bands: exactly one "turn" entry.
  const std::regex legend_turn(R"(<text x="[-0-9.]+" y="[-0-9.]+">turn</text>)");
  const auto n = std::distance(std::sregex_iterator(svg.begin(), svg.end(), legend_turn),
                               std::sregex_iterator());
  EXPECT_EQ(n, 1);
}

TEST(SvgPlot, SaveWritesTheSvg) {
  const auto dir = std::filesystem::temp_directory_path() / "visnav_io_svg_save";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "plot.svg").string();
  SvgPlot plot;
  plot.add_line("saved", {0, 1}, {1, 0});
  plot.save(file);
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), plot.to_svg());
  EXPECT_THROW(plot.save((dir / "missing" / "plot.svg").string()), visnav::Error);
  std::filesystem::remove_all(dir);
}

TEST(NiceTicks, StepsAreOneTwoFiveAndCoverTheRange) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exp10(-6, 6), u(0, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const double scale = std::pow(10.0, exp10(rng));
    const double lo = (u(rng) - 0.5) * 10 * scale;
    const double hi = lo + (0.01 + u(rng)) * scale;
    const auto ticks = nice_ticks(lo, hi, 6);
    ASSERT_GE(ticks.size(), 2u) << lo << " " << hi;
    ASSERT_LE(ticks.size(), 12u) << lo << " " << hi;
    const double step = ticks[1] - ticks[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                std::abs(mantissa - 5) < 1e-6 || std::abs(mantissa - 10) < 1e-6)
        << mantissa;
    EXPECT_GE(ticks.front(), lo - 1e-9 * step);
    EXPECT_LE(ticks.back(), hi + 1e-9 * step);
    EXPECT_GT(ticks.back() + step, hi);
    EXPECT_LT(ticks.front() - step, lo);
  }
  const auto unit = nice_ticks(0, 1, 6);
  ASSERT_EQ(unit.size(), 6u);
  for (std::size_t i = 0; i < unit.size(); ++i) EXPECT_NEAR(unit[i], 0.2 * i, 1e-12);
  EXPECT_EQ(nice_ticks(3, 3).size(), 1u);
  EXPECT_TRUE(nice_ticks(kNaN, 1).empty());
}

TEST(XmlEscape, EscapesMarkup) {
  EXPECT_EQ(xml_escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
}

// ---- plots.hpp builders -------------------------------------------------------------------

TEST(Plots, TopViewHasPathsAndMarkers) {
  const std::string svg = top_view_plot({{"true path", {0, 1, 2}, {0, 0.5, 0.7}, "", false},
                                         {"odometry", {0, 1.1, 2.2}, {0, 0.4, 0.6}, "", true}},
                                        {{"start", 0, 0, MarkerShape::kCircle, "", "S"},
                                         {"goal", 2, 1, MarkerShape::kStar, "", ""}})
                              .to_svg();
  expect_well_formed(svg);
  for (const char* s : {"true path", "odometry", "start", "goal", "x [m]", "y [m]"}) {
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  }
  EXPECT_THROW(top_view_plot({{"bad", {0, 1}, {0}, "", false}}), visnav::Error);
}

TEST(Plots, ImageTrajectoriesInImageBox) {
  std::vector<FeatureTrack> tracks(4);
  std::vector<std::array<double, 2>> desired;
  for (int f = 0; f < 4; ++f) {
    for (int k = 0; k <= 20; ++k) {
      tracks[f].us.push_back(100 + 100 * f + 3.0 * k);
      tracks[f].vs.push_back(50 + 10.0 * k);
    }
    desired.push_back({tracks[f].us.back() + 5, tracks[f].vs.back() + 5});
  }
  tracks[2].us[5] = kNaN;  // a lost detection
  const SvgPlot plot = image_trajectories_plot(640, 480, tracks, desired);
  EXPECT_TRUE(plot.options().invert_y);
  EXPECT_TRUE(plot.options().equal_aspect);
  const std::string svg = plot.to_svg();
  expect_well_formed(svg);
  for (const char* s : {"feature 1", "feature 4", "desired", "start", "end", "u [px]"}) {
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  }
  EXPECT_THROW(image_trajectories_plot(0, 480, tracks, desired), visnav::Error);
  expect_well_formed(image_trajectories_plot(640, 480, {}, {}).to_svg());
}

TEST(Plots, TimeSeriesWithPhases) {
  const std::vector<double> t = {0, 1, 2, 3, 4};
  const auto bands = phase_bands(t, {"rotate", "rotate", "approach", "approach", "rotate"});
  ASSERT_EQ(bands.size(), 3u);
  EXPECT_EQ(bands[0].label, "rotate");
  EXPECT_DOUBLE_EQ(bands[0].x0, 0);
  EXPECT_DOUBLE_EQ(bands[0].x1, 2);
  EXPECT_EQ(bands[1].label, "approach");
  EXPECT_DOUBLE_EQ(bands[1].x0, 2);
  EXPECT_DOUBLE_EQ(bands[1].x1, 4);
  EXPECT_DOUBLE_EQ(bands[2].x0, 4);
  EXPECT_TRUE(phase_bands({}, {}).empty());
  EXPECT_EQ(phase_bands({0, 1}, {"", ""}).size(), 0u);
  EXPECT_THROW(phase_bands({0, 1}, {"a"}), visnav::Error);

  TimeSeriesOptions o;
  o.title = "Velocities";
  o.y_label = "v [m/s], omega [rad/s]";
  const std::string svg = time_series_plot(t,
                                           {{"v", {0.1, 0.2, 0.2, 0.1, 0}, "", false},
                                            {"omega", {0, -0.1, kNaN, 0.1, 0}, "", true}},
                                           bands, o)
                              .to_svg();
  expect_well_formed(svg);
  for (const char* s : {"Velocities", "omega", "approach", "t [s]"}) {
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  }
  EXPECT_THROW(time_series_plot(t, {{"short", {1, 2}, "", false}}), visnav::Error);
}

/// The y tick values of a plot (the labels right-aligned left of the plot area).
std::vector<double> y_ticks(const std::string& svg) {
  std::vector<double> out;
  const std::regex re(R"re(<text x="[-0-9.]+" y="[-0-9.]+" text-anchor="end">([-0-9.]+)</text>)re");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator();
       ++it) {
    out.push_back(std::stod((*it)[1]));
  }
  return out;
}

std::size_t count_of(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = 0; (p = s.find(what, p)) != std::string::npos; p += what.size()) ++n;
  return n;
}

/// 200 samples of a slow sine of amplitude 100 around 20, like an epipole that is followed.
std::vector<double> bulk_signal() {
  std::vector<double> v;
  for (int k = 0; k < 200; ++k) v.push_back(20.0 + 100.0 * std::sin(0.03 * k));
  return v;
}

std::vector<double> sample_times(std::size_t n) {
  std::vector<double> t;
  for (std::size_t k = 0; k < n; ++k) t.push_back(0.1 * static_cast<double>(k));
  return t;
}

TEST(RobustRange, OneSpikeDoesNotStretchTheAxis) {
  std::vector<double> y = bulk_signal();
  y[120] = 5000.0;
  const auto t = sample_times(y.size());
  const std::string svg = time_series_plot(t, {{"measured", y, "#4e79a7", false}}).to_svg();
  expect_well_formed(svg);
  const auto ticks = y_ticks(svg);
  ASSERT_GE(ticks.size(), 3u);
  EXPECT_LE(ticks.back(), 200.0);  // near the bulk's 120, far from 5000
  EXPECT_GE(ticks.front(), -200.0);
  EXPECT_NE(svg.find("<g class=\"clipped-outliers\">"), std::string::npos);
  EXPECT_NE(svg.find("1 outlier clipped"), std::string::npos);
  // One triangle on the upper edge, in the line's colour; the line breaks there.
  const std::string group = svg.substr(svg.find("clipped-outliers"));
  EXPECT_EQ(count_of(group.substr(0, group.find("</g>")), "fill=\"#4e79a7\""), 1u);
  EXPECT_EQ(paths_with_stroke(svg, "#4e79a7").size(), 1u);
  EXPECT_EQ(count_of(paths_with_stroke(svg, "#4e79a7")[0], "M"), 2u);

  // Control: the same plot without the robust range spans the spike.
  TimeSeriesOptions plain;
  plain.robust_y.reset();
  const std::string full = time_series_plot(t, {{"measured", y, "", false}}, {}, plain).to_svg();
  EXPECT_GE(y_ticks(full).back(), 4000.0);
  EXPECT_EQ(full.find("clipped"), std::string::npos);
}

TEST(RobustRange, DataWithoutOutliersKeepsItsNaturalRange) {
  const auto y = bulk_signal();
  const auto t = sample_times(y.size());
  TimeSeriesOptions plain;
  plain.robust_y.reset();
  const std::string robust = time_series_plot(t, {{"measured", y, "", false}}).to_svg();
  EXPECT_EQ(robust, time_series_plot(t, {{"measured", y, "", false}}, {}, plain).to_svg());
  EXPECT_EQ(robust.find("clipped"), std::string::npos);
  // A fast initial transient is data, not an outlier: within the margin of the bulk's span.
  std::vector<double> decay;
  for (int k = 0; k < 200; ++k) decay.push_back(180.0 * std::exp(-k / 40.0));
  EXPECT_EQ(time_series_plot(t, {{"error", decay, "", false}}).to_svg().find("clipped"),
            std::string::npos);
}

TEST(RobustRange, ReferenceCurvesAreAlwaysCovered) {
  std::vector<double> y(200, 0.0);
  y[50] = y[150] = -3000.0;  // 1 % wild samples
  std::vector<double> desired(200, 0.0);
  desired[0] = 400.0;  // the desired curve starts far from the (flat) measured bulk
  const auto t = sample_times(y.size());
  const std::string svg =
      time_series_plot(t, {{"measured", y, "", false}, {"desired", desired, "#d62728", true}})
          .to_svg();
  const auto ticks = y_ticks(svg);
  ASSERT_FALSE(ticks.empty());
  EXPECT_GE(ticks.back(), 400.0);
  EXPECT_GT(ticks.front(), -1000.0);
  EXPECT_NE(svg.find("2 outliers clipped"), std::string::npos);
  // The desired curve is drawn whole: one unbroken path.
  ASSERT_EQ(paths_with_stroke(svg, "#d62728").size(), 1u);
  EXPECT_EQ(count_of(paths_with_stroke(svg, "#d62728")[0], "M"), 1u);
}

TEST(RobustRange, WindowOfSamples) {
  std::vector<double> y(100);
  for (int k = 0; k < 100; ++k) y[k] = k;
  EXPECT_EQ(robust_window(y, {}), std::make_pair(0.0, 99.0));  // nothing beyond: full range
  y[50] = 1e6;
  y[51] = kNaN;
  const auto [lo, hi] = robust_window(y, {});
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 99.0);  // 1e6 is beyond 10 % of the 1..99 % span
  EXPECT_EQ(robust_window({}, {}), std::make_pair(0.0, 1.0));
  EXPECT_EQ(robust_window({kNaN, 5.0}, {}), std::make_pair(5.0, 5.0));
}

}  // namespace
}  // namespace visnav::io
