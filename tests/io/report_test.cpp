#include "visnav/io/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../support/temp_dir_test.hpp"
#include "visnav/core/error.hpp"
#include "visnav/io/base64.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/io/video.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;

class ReportTest : public test::TempDirTest {
 protected:
  ReportTest() : TempDirTest("visnav_io_report_") {}
};

cv::Mat pattern_image() {
  cv::Mat m(30, 40, CV_8UC3);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      m.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<uchar>(6 * c), static_cast<uchar>(8 * r),
                                        static_cast<uchar>((r * c) % 256));
    }
  }
  return m;
}

/// Decodes the first PNG data URI of the page.
cv::Mat first_embedded_png(const std::string& html) {
  const std::string prefix = "data:image/png;base64,";
  const auto start = html.find(prefix);
  if (start == std::string::npos) return {};
  const auto begin = start + prefix.size();
  const auto end = html.find('"', begin);
  const std::string bytes = base64_decode(html.substr(begin, end - begin));
  return cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
}

TEST_F(ReportTest, EmbedsImagesSvgsAndMetrics) {
  const nlohmann::json metrics = {{"converged", true},
                                  {"final_error_px", 0.123456789},
                                  {"scenario", "a <b> & c"},
                                  {"timing", {{"perception_ms", 3.5}, {"control_ms", 0.01}}},
                                  {"final_pose", {1.0, 2.0, 0.5}},
                                  {"nan_value", std::nan("")}};
  SvgPlot plot;
  plot.add_line("series-in-report", {0, 1}, {0, 1});
  ReportSection s;
  s.title = "Plots & images";
  s.svgs = {plot.to_svg()};
  s.images = {{"first frame", pattern_image()}, {"nothing", cv::Mat()}};
  s.html = "<p id=\"extra\">extra markup</p>";
  const std::string path = (dir_ / "report.html").string();
  write_html_report(path, "Run <1>", metrics, {s}, "");
  const std::string html = read_file_bytes(path);

  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>Run &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("Plots &amp; images"), std::string::npos);
  EXPECT_NE(html.find("series-in-report"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"plot\" style=\"max-width:" +
                      std::to_string(plot.options().width) + "px\">"),
            std::string::npos);
  EXPECT_NE(html.find("<p id=\"extra\">extra markup</p>"), std::string::npos);
  EXPECT_NE(html.find("(empty image)"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  // Metrics: grouped by section, formatted values, escaped text.
  for (const char* s : {">converged<", ">true<", ">final_error_px<", ">0.1235<",
                        "<summary>timing</summary>", ">perception_ms<", ">3.5<", ">final_pose<",
                        ">[1, 2, 0.5]<", ">a &lt;b&gt; &amp; c<", ">NaN<"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  // The PNG decodes back to exactly the image given.
  const cv::Mat back = first_embedded_png(html);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, pattern_image(), cv::NORM_INF), 0.0);
  // Self-contained: no external resources.
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
}

TEST_F(ReportTest, SmallVideoIsEmbeddedLargeOneIsReferenced) {
  const std::string bytes = "pretend this is a webm file \x01\x02\x03";
  write_text_file_atomic((dir_ / "camera.webm").string(), bytes);
  const std::string path = (dir_ / "report.html").string();
  write_html_report(path, "video", nlohmann::json::object(), {}, "camera.webm");
  std::string html = read_file_bytes(path);
  EXPECT_NE(html.find("<video"), std::string::npos);
  EXPECT_NE(html.find("data:video/webm;base64," + base64_encode(bytes)), std::string::npos);
  EXPECT_NE(html.find("href=\"camera.webm\""), std::string::npos);

  ReportOptions small;
  small.max_embedded_video_bytes = 4;
  write_html_report(path, "video", nlohmann::json::object(), {}, "camera.webm", small);
  html = read_file_bytes(path);
  EXPECT_EQ(html.find("data:video/webm"), std::string::npos);
  EXPECT_NE(html.find("src=\"camera.webm\""), std::string::npos);

  write_html_report(path, "video", nlohmann::json::object(), {}, "missing.webm");
  html = read_file_bytes(path);
  EXPECT_NE(html.find("not found"), std::string::npos);

  EXPECT_THROW(write_html_report((dir_ / "nope" / "r.html").string(), "x", {}, {}, ""),
               visnav::Error);
}

TEST(FlattenMetrics, NestedObjectsAndArrays) {
  const nlohmann::json j = {{"a", {{"b", {{"c", 1}}}}},
                            {"runs", {{{"error", 0.5}}, {{"error", 0.25}}}},
                            {"empty", nlohmann::json::object()}};
  const auto rows = flatten_metrics(j);
  auto value_of = [&](const std::string& k) {
    for (const auto& [key, v] : rows) {
      if (key == k) return v;
    }
    return std::string("<absent>");
  };
  EXPECT_EQ(value_of("a.b.c"), "1");
  EXPECT_EQ(value_of("runs[0].error"), "0.5");
  EXPECT_EQ(value_of("runs[1].error"), "0.25");
  EXPECT_EQ(value_of("empty"), "{}");
  EXPECT_TRUE(flatten_metrics(nlohmann::json()).empty());
  EXPECT_EQ(flatten_metrics(nlohmann::json(3.0)).size(), 1u);
}

TEST(PngDataUri, RejectsEmptyAndFloatImages) {
  EXPECT_THROW(png_data_uri(cv::Mat()), visnav::Error);
  EXPECT_THROW(png_data_uri(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0))), visnav::Error);
  EXPECT_EQ(png_data_uri(cv::Mat(4, 4, CV_8UC1, cv::Scalar(9))).rfind("data:image/png;base64,", 0),
            0u);
}

// A complete sample report with every plot kind, an image and a real video. Written to
// $VISNAV_IO_SAMPLE_DIR if set (kept, to look at), otherwise to a temporary folder.
TEST(SampleReport, AllPlotKindsInOnePage) {
  const char* keep = std::getenv("VISNAV_IO_SAMPLE_DIR");
  const fs::path dir = keep ? fs::path(keep) : fs::temp_directory_path() / "visnav_io_sample";
  fs::create_directories(dir);

  // Robot path: a smooth approach towards the goal.
  std::vector<double> xs, ys, oxs, oys;
  for (int k = 0; k <= 100; ++k) {
    const double s = k / 100.0;
    xs.push_back(3.0 * s);
    ys.push_back(1.0 * std::sin(M_PI * s) * (1 - s) + 0.5 * s);
    oxs.push_back(xs.back() * 1.03);
    oys.push_back(ys.back() + 0.05 * s);
  }
  const auto top =
      top_view_plot({{"true path", xs, ys, "", false}, {"odometry", oxs, oys, "", true}},
                    {{"start", 0, 0, MarkerShape::kCircle, "#59a14f", "start"},
                     {"goal", 3, 0.5, MarkerShape::kStar, "#e15759", "goal"},
                     {"target", 3.8, 0.5, MarkerShape::kSquare, "#b07aa1", ""}});
  // Four features converging to a square (the Set-Point paper's Fig. 4.4 layout).
  std::vector<FeatureTrack> tracks(4);
  std::vector<std::array<double, 2>> desired = {{220, 140}, {420, 140}, {420, 340}, {220, 340}};
  const std::array<double, 2> start[4] = {{400, 190}, {470, 195}, {468, 262}, {398, 258}};
  std::vector<double> t, err, v, w;
  std::vector<std::string> phase;
  for (int k = 0; k <= 200; ++k) {
    const double s = 1 - std::exp(-k / 40.0);
    for (int f = 0; f < 4; ++f) {
      tracks[f].us.push_back(start[f][0] + s * (desired[f][0] - start[f][0]) +
                             15 * std::sin(s * 3));
      tracks[f].vs.push_back(start[f][1] + s * (desired[f][1] - start[f][1]));
    }
    t.push_back(0.05 * k);
    err.push_back(180 * std::exp(-k / 40.0));
    v.push_back(0.3 * std::exp(-k / 50.0) * (1 - std::exp(-k / 5.0)));
    w.push_back(0.4 * std::exp(-k / 30.0) * std::cos(k / 15.0));
    phase.push_back(k < 30 ? "rotate" : k < 160 ? "approach" : "final alignment");
  }
  const auto bands = phase_bands(t, phase);
  TimeSeriesOptions eo;
  eo.title = "Feature error";
  eo.y_label = "error [px]";
  TimeSeriesOptions vo;
  vo.title = "Velocities";
  vo.y_label = "v [m/s], \u03c9 [rad/s]";

  const fs::path video_file = dir / "camera";
  std::string video_name;
  {
    VideoRecorder rec(video_file.string(), cv::Size(320, 240));
    for (int k = 0; k < 30; ++k) {
      cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(235, 235, 235));
      cv::circle(frame, {60 + 6 * k, 120}, 25, cv::Scalar(40, 40, 220), -1);
      rec.write(frame);
    }
    video_name = fs::path(rec.path()).filename().string();
  }
  cv::Mat first(240, 320, CV_8UC3, cv::Scalar(235, 235, 235));
  cv::circle(first, {60, 120}, 25, cv::Scalar(40, 40, 220), -1);

  std::vector<ReportSection> sections(3);
  sections[0].title = "Trajectories";
  sections[0].svgs = {top.to_svg(), image_trajectories_plot(640, 480, tracks, desired).to_svg()};
  sections[1].title = "Signals";
  sections[1].svgs = {
      time_series_plot(t, {{"|e|", err, "", false}}, bands, eo).to_svg(),
      time_series_plot(t, {{"v", v, "", false}, {"omega", w, "", true}}, bands, vo).to_svg()};
  sections[2].title = "Camera";
  sections[2].images = {{"first frame", first}, {"goal image", first}};
  const nlohmann::json metrics = {{"scenario", "sample"},
                                  {"converged", true},
                                  {"final_error_px", err.back()},
                                  {"duration_s", t.back()},
                                  {"timing_ms", {{"perception", 2.5}, {"control", 0.02}}}};
  const std::string path = (dir / "report.html").string();
  write_html_report(path, "visnav sample report", metrics, sections, video_name);
  const std::string html = read_file_bytes(path);
  EXPECT_NE(html.find("data:video/"), std::string::npos);
  EXPECT_EQ(std::count(html.begin(), html.end(), '\0'), 0);
  std::size_t svgs = 0;
  for (std::size_t p = 0; (p = html.find("<svg", p)) != std::string::npos; ++p) ++svgs;
  EXPECT_EQ(svgs, 4u);
  if (!keep) fs::remove_all(dir);
}

/// The metrics of a real run (the shape common_metrics writes, trimmed).
nlohmann::json run_metrics(bool success) {
  nlohmann::json m = nlohmann::json::parse(R"({
    "scenario": "epipolar-homing-points", "system": "epipolar-homing", "seed": 1,
    "success": true, "status": "converged", "reason": "converged",
    "steps": 554, "sim_time_s": 55.300000000000004, "path_length_m": 11.298013816387515,
    "final": {"position_error_m": 0.033032461493949644, "heading_error_deg": 0.07146580651559084,
              "feature_error_px": null,
              "pose": {"theta_deg": -0.0714, "x": -0.0168, "y": -0.0284}},
    "start": {"theta_deg": -5.0, "x": -10.0, "y": 2.0},
    "goal": {"theta_deg": 0.0, "x": 0.0, "y": 0.0},
    "timing": {"frame_ms_median": 20.0, "frame_ms_p99": 46.553306660000054,
               "stages": {"grab": {"median_ms": 16.41, "p99_ms": 39.6},
                          "perceive": {"median_ms": 1.23, "p99_ms": 17.6}}},
    "epipolar": {"mode": "points", "phase_start_s": {"align": 0.0, "approach": 8.0}}
  })");
  if (!success) {
    m.merge_patch({{"success", false},
                   {"status", "lost"},
                   {"reason", "target lost for 2 s"},
                   {"final", {{"feature_error_px", 12.5}}}});
  }
  return m;
}

std::string between(const std::string& html, const std::string& from, const std::string& to) {
  const auto a = html.find(from);
  if (a == std::string::npos) return {};
  const auto b = html.find(to, a);
  return html.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

TEST(ReportLayout, SummaryCardComesFirstWithStatusAndFinalErrors) {
  const std::string html = render_html_report("run", run_metrics(true), {}, "", "");
  const auto summary = html.find("id=\"summary\"");
  ASSERT_NE(summary, std::string::npos);
  EXPECT_LT(summary, html.find("id=\"metrics\""));
  const std::string card = between(html, "id=\"summary\"", "</section>");
  for (const char* s :
       {"badge ok\">success<", ">converged<", "final position error", ">0.03303<",
        "final heading error", ">0.07147<", "path length", ">11.3<", "simulated time", ">55.3<",
        ">554<", "frame rate", ">50<", "fps", "frame time p99", ">46.55<"}) {
    EXPECT_NE(card.find(s), std::string::npos) << s;
  }
  // No feature error measured: no tile for it.
  EXPECT_EQ(card.find("final feature error"), std::string::npos);

  const std::string failed = between(render_html_report("run", run_metrics(false), {}, "", ""),
                                     "id=\"summary\"", "</section>");
  for (const char* s : {"summary bad", "badge bad\">failure<", "lost: target lost for 2 s",
                        "final feature error", ">12.5<"}) {
    EXPECT_NE(failed.find(s), std::string::npos) << s;
  }
  // Metrics that are not a run's (no status) get no card.
  EXPECT_EQ(render_html_report("x", {{"a", 1}}, {}, "", "").find("id=\"summary\""),
            std::string::npos);
}

TEST(ReportLayout, SummaryCardListsTheChecksBehindSuccess) {
  nlohmann::json m = run_metrics(false);
  m["checks"] = nlohmann::json::parse(R"([
    {"name": "converged", "value": true, "limit": null, "rule": "holds", "passed": true},
    {"name": "position_error_m", "value": 0.08, "limit": 0.05, "rule": "<=", "passed": false}])");
  const std::string html = render_html_report("run", m, {}, "", "");
  const std::string card = between(html, "id=\"summary\"", "</section>");
  EXPECT_NE(card.find("<li class=\"pass\">&#10003; converged</li>"), std::string::npos) << card;
  EXPECT_NE(card.find("<li class=\"fail\">&#10007; position_error_m 0.08 &lt;= 0.05</li>"),
            std::string::npos)
      << card;
  // Shown in the card, not again among the run's metrics.
  EXPECT_EQ(between(html, "id=\"metrics\"", "</body>").find("position_error_m 0.08"),
            std::string::npos);
}

TEST(ReportLayout, MetricsAreGroupedBySectionNotFlattened) {
  const std::string html = render_html_report("run", run_metrics(true), {}, "", "");
  const std::string metrics = between(html, "id=\"metrics\"", "</section>");
  // One group per top-level object, final first, start and goal together.
  std::vector<std::size_t> at;
  for (const char* g :
       {"<summary>run</summary>", "<summary>final</summary>", "<summary>start / goal</summary>",
        "<summary>timing</summary>", "<summary>epipolar</summary>"}) {
    at.push_back(metrics.find(g));
    EXPECT_NE(at.back(), std::string::npos) << g;
  }
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end()));
  EXPECT_EQ(metrics.find("<summary>start</summary>"), std::string::npos);
  // No dotted keys anywhere.
  for (const char* s : {"final.", "timing.", "stages.", "epipolar."}) {
    EXPECT_EQ(metrics.find(">" + std::string(s)), std::string::npos) << s;
  }
  // Stage timings: a matrix, one row per stage, a column per statistic.
  const std::string timing = between(metrics, "<summary>timing</summary>", "</details>");
  for (const char* s : {"<th>median_ms</th><th>p99_ms</th>", ">grab</td><td>16.41</td><td>39.6<",
                        ">perceive</td><td>1.23</td><td>17.6<"}) {
    EXPECT_NE(timing.find(s), std::string::npos) << s;
  }
  // Start and goal as rows of one table; a pose in one cell.
  const std::string poses = between(metrics, "<summary>start / goal</summary>", "</details>");
  EXPECT_NE(poses.find(">start</td><td>-5</td><td>-10</td><td>2<"), std::string::npos);
  const std::string final_group = between(metrics, "<summary>final</summary>", "</details>");
  EXPECT_NE(final_group.find("<span class=\"k\">x</span>-0.0168</span>"), std::string::npos);
  EXPECT_NE(final_group.find(">feature_error_px</td><td class=\"v\">null<"), std::string::npos);
}

}  // namespace
}  // namespace visnav::io
