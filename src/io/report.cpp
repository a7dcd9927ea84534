#include "visnav/io/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "visnav/core/error.hpp"
#include "visnav/io/base64.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/svg_plot.hpp"

namespace visnav::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCss = R"css(
:root { --fg:#1f2328; --muted:#656d76; --line:#d8dee4; --bg:#f6f8fa; --accent:#4e79a7; }
* { box-sizing: border-box; }
body { margin:0; background:var(--bg); color:var(--fg);
  font: 15px/1.5 -apple-system, "Segoe UI", Helvetica, Arial, "DejaVu Sans", sans-serif; }
header { background:#24292f; color:#fff; padding:18px 32px; }
header h1 { margin:0; font-size:22px; font-weight:600; }
header nav { margin-top:6px; font-size:13px; }
header nav a { color:#c9d1d9; margin-right:14px; text-decoration:none; }
header nav a:hover { color:#fff; text-decoration:underline; }
main { max-width:1240px; margin:0 auto; padding:20px 24px 48px; }
section { background:#fff; border:1px solid var(--line); border-radius:8px; padding:16px 22px 20px;
  margin:18px 0; }
h2 { margin:0 0 12px; font-size:18px; font-weight:600; border-bottom:1px solid var(--line);
  padding-bottom:6px; }
table.metrics { border-collapse:collapse; width:100%; font-size:13.5px; }
table.metrics th, table.metrics td { text-align:left; padding:4px 10px;
  border-bottom:1px solid #eaeef2; vertical-align:top; }
table.metrics th { background:#f0f3f6; font-weight:600; }
table.metrics td.k { font-family: ui-monospace, "DejaVu Sans Mono", monospace; color:#3b4450;
  white-space:nowrap; }
table.metrics td.v { font-family: ui-monospace, "DejaVu Sans Mono", monospace; }
table.metrics tr:nth-child(even) td { background:#fafbfc; }
.plots { display:flex; flex-wrap:wrap; gap:14px; }
.plot { flex:1 1 480px; min-width:0; }
.plot svg { width:100%; height:auto; display:block; border:1px solid #eaeef2; border-radius:4px; }
.images { display:flex; flex-wrap:wrap; gap:14px; }
figure { margin:0; flex:0 1 auto; max-width:100%; }
figure img { max-width:100%; height:auto; display:block; border:1px solid var(--line);
  border-radius:4px; image-rendering:auto; }
figcaption { font-size:13px; color:var(--muted); margin-top:4px; }
.placeholder { padding:30px 40px; border:1px dashed var(--line); color:var(--muted); }
video { max-width:100%; border-radius:4px; background:#000; display:block; }
.note { color:var(--muted); font-size:13px; }
.summary .status { display:flex; align-items:center; gap:14px; flex-wrap:wrap; margin-bottom:14px; }
.badge { display:inline-block; padding:3px 12px; border-radius:999px; font-weight:700;
  font-size:14px; letter-spacing:.02em; color:#fff; }
.badge.ok { background:#1a7f37; } .badge.bad { background:#cf222e; }
.summary.ok { border-left:6px solid #1a7f37; } .summary.bad { border-left:6px solid #cf222e; }
.summary .reason { font-size:15px; } .summary .who { color:var(--muted); font-size:13px; }
.summary .checks { list-style:none; padding:0; margin:12px 0 0; font-size:13px; }
.summary .checks .pass { color:#1a7f37; } .summary .checks .fail { color:#cf222e; }
.tiles { display:grid; grid-template-columns:repeat(auto-fill, minmax(132px, 1fr)); gap:10px; }
.tile { background:var(--bg); border:1px solid #eaeef2; border-radius:6px; padding:8px 12px; }
.tile .label { color:var(--muted); font-size:12.5px; }
.tile .value { font-size:21px; font-weight:600; font-variant-numeric:tabular-nums; }
.tile .unit { font-size:14px; font-weight:400; color:var(--muted); margin-left:3px; }
.groups { display:grid; grid-template-columns:repeat(auto-fill, minmax(380px, 1fr)); gap:12px;
  align-items:start; }
details.group { border:1px solid #eaeef2; border-radius:6px; padding:4px 10px 8px; }
details.group > summary { cursor:pointer; font-weight:600; padding:4px 0; }
table.metrics td.v table.metrics { width:auto; font-size:12.5px; }
table.metrics td.v table.metrics td, table.metrics td.v table.metrics th { padding:2px 8px; }
.kv { white-space:nowrap; margin-right:12px; display:inline-block; }
.kv .k { color:var(--muted); margin-right:4px; }
)css";

std::string esc(const std::string& s) { return xml_escape(s); }

/// Four significant digits (what a reader compares), whole numbers in full up to a billion.
std::string number_text(double d) {
  const double a = std::abs(d);
  if (a >= 1e4 && a < 1e9) return fmt::format("{:.0f}", d);
  return fmt::format("{:.4g}", d);
}

std::string scalar_text(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::number_integer:
      return std::to_string(v.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return std::to_string(v.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: {
      const double d = v.get<double>();
      if (std::isnan(d)) return "NaN";
      if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
      return number_text(d);
    }
    case nlohmann::json::value_t::string:
      return v.get<std::string>();
    default:
      return v.dump();
  }
}

bool is_scalar(const nlohmann::json& v) { return !v.is_object() && !v.is_array(); }

void flatten(const nlohmann::json& v, const std::string& key,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (v.is_object()) {
    if (v.empty()) out.emplace_back(key, "{}");
    for (const auto& [k, child] : v.items()) flatten(child, key.empty() ? k : key + "." + k, out);
    return;
  }
  if (v.is_array()) {
    const bool scalars = std::all_of(v.begin(), v.end(), is_scalar);
    if (scalars && v.size() <= 12) {
      std::string s = "[";
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + scalar_text(v[i]);
      out.emplace_back(key, s + "]");
      return;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      flatten(v[i], fmt::format("{}[{}]", key, i), out);
    }
    return;
  }
  out.emplace_back(key.empty() ? "value" : key, scalar_text(v));
}

bool all_scalars(const nlohmann::json& v) {
  return std::all_of(v.begin(), v.end(), [](const nlohmann::json& c) { return is_scalar(c); });
}

/// An object whose children are objects of scalars with the same keys (per-stage timings,
/// start and goal poses): one table with a row per child and a column per key.
bool is_matrix(const nlohmann::json& v) {
  if (!v.is_object() || v.size() < 2) return false;
  const nlohmann::json* first = nullptr;
  for (const auto& [k, child] : v.items()) {
    if (!child.is_object() || child.empty() || !all_scalars(child)) return false;
    if (!first) {
      first = &child;
      continue;
    }
    if (child.size() != first->size()) return false;
    for (const auto& [ck, cv] : child.items()) {
      if (!first->contains(ck)) return false;
    }
  }
  return true;
}

std::string value_html(const nlohmann::json& v);

std::string matrix_html(const nlohmann::json& v) {
  std::string h = "<table class=\"metrics\"><tr><th></th>";
  const auto& cols = v.begin().value();
  for (const auto& [ck, cv] : cols.items()) h += "<th>" + esc(ck) + "</th>";
  h += "</tr>";
  for (const auto& [k, row] : v.items()) {
    h += "<tr><td class=\"k\">" + esc(k) + "</td>";
    for (const auto& [ck, cv] : cols.items()) h += "<td>" + esc(scalar_text(row[ck])) + "</td>";
    h += "</tr>";
  }
  return h + "</table>";
}

/// Rows of a table, one per key of an object (or index of an array).
std::string rows_html(const nlohmann::json& v) {
  std::string h;
  auto row = [&](const std::string& k, const nlohmann::json& child) {
    h += fmt::format("<tr><td class=\"k\">{}</td><td class=\"v\">{}</td></tr>\n", esc(k),
                     value_html(child));
  };
  if (v.is_object()) {
    for (const auto& [k, child] : v.items()) row(k, child);
  } else {
    for (std::size_t i = 0; i < v.size(); ++i) row(fmt::format("[{}]", i), v[i]);
  }
  return h;
}

/// A value in one cell: scalars as text, short scalar arrays and small objects of scalars inline,
/// uniform objects as a matrix, anything else as a nested table.
std::string value_html(const nlohmann::json& v) {
  if (is_scalar(v)) return esc(scalar_text(v));
  if (v.empty()) return v.is_object() ? "{}" : "[]";
  if (v.is_array() && all_scalars(v) && v.size() <= 12) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + scalar_text(v[i]);
    return esc(s + "]");
  }
  if (v.is_object() && all_scalars(v) && v.size() <= 8) {
    std::string h;
    for (const auto& [k, child] : v.items()) {
      h += fmt::format("<span class=\"kv\"><span class=\"k\">{}</span>{}</span>", esc(k),
                       esc(scalar_text(child)));
    }
    return h;
  }
  if (is_matrix(v)) return matrix_html(v);
  return "<table class=\"metrics\">" + rows_html(v) + "</table>";
}

std::string group_html(const std::string& name, const nlohmann::json& v) {
  return fmt::format(
      "<details class=\"group\" open><summary>{}</summary>\n<table class=\"metrics\">\n{}"
      "</table></details>\n",
      esc(name),
      is_matrix(v) ? "<tr><td class=\"v\">" + matrix_html(v) + "</td></tr>" : rows_html(v));
}

/// The metrics by section: the top-level scalars as "run", then one group per top-level object
/// (final first, start and goal together, timing), the others in their order.
std::string metrics_html(const nlohmann::json& metrics) {
  if (!metrics.is_object()) return group_html("value", nlohmann::json{{"value", metrics}});
  nlohmann::json run = nlohmann::json::object();
  std::vector<std::pair<std::string, nlohmann::json>> groups;
  for (const auto& [k, v] : metrics.items()) {
    if (k == "checks") continue;  // in the summary card
    if (!v.is_object() || v.empty()) run[k] = v;
  }
  auto take = [&](const std::string& k) {
    if (metrics.contains(k) && metrics[k].is_object() && !metrics[k].empty()) {
      groups.emplace_back(k, metrics[k]);
    }
  };
  take("final");
  const bool start_goal = metrics.contains("start") && metrics.contains("goal") &&
                          metrics["start"].is_object() && metrics["goal"].is_object() &&
                          !metrics["start"].empty() && !metrics["goal"].empty();
  if (start_goal) {
    groups.emplace_back("start / goal",
                        nlohmann::json{{"start", metrics["start"]}, {"goal", metrics["goal"]}});
  }
  take("timing");
  for (const auto& [k, v] : metrics.items()) {
    if (k == "final" || k == "timing" || (start_goal && (k == "start" || k == "goal"))) continue;
    if (v.is_object() && !v.empty()) groups.emplace_back(k, v);
  }
  std::string h = "<div class=\"groups\">\n";
  if (!run.empty()) h += group_html("run", run);
  for (const auto& [k, v] : groups) h += group_html(k, v);
  return h + "</div>\n";
}

/// metrics[a][b]... as a finite number, if it is one.
std::optional<double> number_at(const nlohmann::json& metrics,
                                std::initializer_list<const char*> path) {
  const nlohmann::json* v = &metrics;
  for (const char* k : path) {
    if (!v->is_object() || !v->contains(k)) return std::nullopt;
    v = &(*v)[k];
  }
  if (!v->is_number()) return std::nullopt;
  const double d = v->get<double>();
  if (!std::isfinite(d)) return std::nullopt;
  return d;
}

std::string text_at(const nlohmann::json& metrics, const char* key) {
  return metrics.contains(key) && !metrics[key].is_null() ? scalar_text(metrics[key]) : "";
}

/// The checks behind `success` (runtime/success.hpp), one line each: passed or not, what was
/// measured against which limit.
std::string checks_html(const nlohmann::json& metrics) {
  if (!metrics.contains("checks") || !metrics["checks"].is_array() || metrics["checks"].empty())
    return {};
  std::string h = "<ul class=\"checks\">\n";
  for (const auto& c : metrics["checks"]) {
    if (!c.is_object()) continue;
    const bool passed = c.value("passed", false);
    std::string what = text_at(c, "name");
    if (c.contains("limit") && !c["limit"].is_null())
      what += " " + text_at(c, "value") + " " + text_at(c, "rule") + " " + text_at(c, "limit");
    h += fmt::format("<li class=\"{}\">{} {}</li>\n", passed ? "pass" : "fail",
                     passed ? "&#10003;" : "&#10007;", esc(what));
  }
  return h + "</ul>\n";
}

/// The card a reader sees first: did it work, why, how far from the goal, how fast, and the
/// checks that decided it.
std::string summary_html(const nlohmann::json& metrics) {
  if (!metrics.is_object() || !(metrics.contains("success") || metrics.contains("status"))) {
    return {};
  }
  const bool ok = metrics.contains("success") && metrics["success"].is_boolean()
                      ? metrics["success"].get<bool>()
                      : text_at(metrics, "status") == "converged";
  std::string h = fmt::format(
      "<section id=\"summary\" class=\"summary {}\"><h2>Summary</h2>\n<div class=\"status\">"
      "<span class=\"badge {}\">{}</span>",
      ok ? "ok" : "bad", ok ? "ok" : "bad", ok ? "success" : "failure");
  const std::string status = text_at(metrics, "status"), reason = text_at(metrics, "reason");
  std::string why = status;
  if (!reason.empty() && reason != status) why += (why.empty() ? "" : ": ") + reason;
  if (!why.empty()) h += "<span class=\"reason\">" + esc(why) + "</span>";
  std::string who;
  for (const char* k : {"scenario", "system"}) {
    const std::string t = text_at(metrics, k);
    if (!t.empty()) who += (who.empty() ? "" : " · ") + std::string(k) + " " + t;
  }
  if (metrics.contains("seed")) who += " · seed " + text_at(metrics, "seed");
  if (!who.empty()) h += "<span class=\"who\">" + esc(who) + "</span>";
  h += "</div>\n<div class=\"tiles\">\n";
  auto tile = [&](const char* label, std::optional<double> value, const char* unit) {
    if (!value) return;
    h += fmt::format(
        "<div class=\"tile\"><div class=\"label\">{}</div><div class=\"value\">{}<span "
        "class=\"unit\">{}</span></div></div>\n",
        label, esc(number_text(*value)), unit);
  };
  tile("final position error", number_at(metrics, {"final", "position_error_m"}), "m");
  tile("final heading error", number_at(metrics, {"final", "heading_error_deg"}), "deg");
  tile("final feature error", number_at(metrics, {"final", "feature_error_px"}), "px");
  tile("path length", number_at(metrics, {"path_length_m"}), "m");
  tile("simulated time", number_at(metrics, {"sim_time_s"}), "s");
  tile("steps", number_at(metrics, {"steps"}), "");
  const auto frame_ms = number_at(metrics, {"timing", "frame_ms_median"});
  tile("frame rate",
       frame_ms && *frame_ms > 0 ? std::optional<double>(1000.0 / *frame_ms) : std::nullopt, "fps");
  tile("frame time p99", number_at(metrics, {"timing", "frame_ms_p99"}), "ms");
  return h + "</div>\n" + checks_html(metrics) + "</section>\n";
}

/// The width attribute of the root <svg> element ("" if absent or not a plain number).
std::string svg_width(std::string_view svg) {
  const auto open = svg.find("<svg");
  if (open == std::string_view::npos) return {};
  const auto close = svg.find('>', open);
  const std::string_view tag =
      svg.substr(open, close == std::string_view::npos ? svg.npos : close - open);
  const auto at = tag.find(" width=\"");
  if (at == std::string_view::npos) return {};
  const auto begin = at + 8;
  const auto end = tag.find('"', begin);
  if (end == std::string_view::npos || end == begin) return {};
  const std::string_view value = tag.substr(begin, end - begin);
  for (char c : value) {
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.')) return {};
  }
  return std::string(value);
}

std::string video_mime(const std::string& file) {
  std::string ext = fs::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".webm") return "video/webm";
  if (ext == ".mp4" || ext == ".m4v") return "video/mp4";
  if (ext == ".ogv" || ext == ".ogg") return "video/ogg";
  if (ext == ".mkv") return "video/x-matroska";
  if (ext == ".avi") return "video/x-msvideo";
  return "application/octet-stream";
}

std::string video_section(const std::string& video_file, const std::string& base_dir,
                          const ReportOptions& options) {
  const fs::path file = base_dir.empty() ? fs::path(video_file) : fs::path(base_dir) / video_file;
  std::string html = "<section id=\"video\"><h2>Camera view</h2>\n";
  std::error_code ec;
  const bool exists = fs::is_regular_file(file, ec);
  if (!exists) {
    html += fmt::format("<p class=\"note\">Video file <code>{}</code> not found.</p>\n",
                        esc(video_file));
    return html + "</section>\n";
  }
  const auto size = fs::file_size(file, ec);
  const std::string mime = video_mime(video_file);
  std::string src = esc(video_file);
  bool embedded = false;
  if (!ec && size <= options.max_embedded_video_bytes) {
    src = "data:" + mime + ";base64," + base64_encode(read_file_bytes(file.string()));
    embedded = true;
  }
  html += fmt::format(
      "<video controls muted loop playsinline preload=\"metadata\"><source src=\"{}\" "
      "type=\"{}\">Your browser cannot play this video.</video>\n",
      src, mime);
  html += fmt::format(
      "<p class=\"note\">File: <a href=\"{0}\">{0}</a> ({1:.2f} MB{2}).{3}</p>\n", esc(video_file),
      static_cast<double>(size) / (1024.0 * 1024.0), embedded ? ", embedded in this page" : "",
      mime == "video/x-msvideo" ? " Browsers do not play AVI files; open it with a video player."
                                : "");
  return html + "</section>\n";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> flatten_metrics(const nlohmann::json& metrics) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!metrics.is_null()) flatten(metrics, "", out);
  return out;
}

std::string png_data_uri(const cv::Mat& image) {
  require(!image.empty(), "png_data_uri: empty image");
  require(image.depth() == CV_8U || image.depth() == CV_16U,
          "png_data_uri: PNG needs 8- or 16-bit images, got depth {}", image.depth());
  std::vector<uchar> buf;
  bool ok = false;
  try {
    ok = cv::imencode(".png", image, buf);
  } catch (const cv::Exception& e) {
    fail("png_data_uri: cannot encode {}x{} image with {} channels: {}", image.cols, image.rows,
         image.channels(), e.what());
  }
  require(ok, "png_data_uri: cannot encode {}x{} image with {} channels", image.cols, image.rows,
          image.channels());
  return "data:image/png;base64," +
         base64_encode(std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

std::string render_html_report(const std::string& title, const nlohmann::json& metrics,
                               const std::vector<ReportSection>& sections,
                               const std::string& video_file, const std::string& base_dir,
                               const ReportOptions& options) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  h += fmt::format("<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n", esc(title), kCss);
  h += fmt::format("<header><h1>{}</h1><nav>", esc(title));
  const std::string summary = summary_html(metrics);
  const bool has_metrics = !metrics.is_null() && !(metrics.is_object() && metrics.empty());
  if (!summary.empty()) h += "<a href=\"#summary\">Summary</a>";
  if (has_metrics) h += "<a href=\"#metrics\">Metrics</a>";
  for (std::size_t i = 0; i < sections.size(); ++i) {
    h += fmt::format("<a href=\"#s{}\">{}</a>", i + 1, esc(sections[i].title));
  }
  if (!video_file.empty()) h += "<a href=\"#video\">Camera view</a>";
  h += "</nav></header>\n<main>\n";

  h += summary;
  if (has_metrics) {
    h += "<section id=\"metrics\"><h2>Metrics</h2>\n" + metrics_html(metrics) + "</section>\n";
  }

  for (std::size_t i = 0; i < sections.size(); ++i) {
    const auto& s = sections[i];
    h += fmt::format("<section id=\"s{}\"><h2>{}</h2>\n", i + 1, esc(s.title));
    if (!s.svgs.empty()) {
      h += "<div class=\"plots\">\n";
      for (const auto& svg : s.svgs) {
        // Strip an XML prolog if present: it is not allowed inside HTML.
        std::string_view body(svg);
        if (body.substr(0, 5) == "<?xml") {
          const auto end = body.find("?>");
          body = end == std::string_view::npos ? body : body.substr(end + 2);
        }
        // A plot may shrink to fit but never grows beyond its own width (a lone plot in a
        // section would otherwise be scaled up to the page width, fonts and all).
        const std::string width = svg_width(body);
        h += width.empty() ? "<div class=\"plot\">"
                           : "<div class=\"plot\" style=\"max-width:" + width + "px\">";
        h += body;
        h += "</div>\n";
      }
      h += "</div>\n";
    }
    if (!s.images.empty()) {
      h += "<div class=\"images\">\n";
      for (const auto& [caption, image] : s.images) {
        h += "<figure>";
        if (image.empty()) {
          h += "<div class=\"placeholder\">(empty image)</div>";
        } else {
          h += fmt::format("<img src=\"{}\" width=\"{}\" height=\"{}\" alt=\"{}\">",
                           png_data_uri(image), image.cols, image.rows, esc(caption));
        }
        h += fmt::format("<figcaption>{}</figcaption></figure>\n", esc(caption));
      }
      h += "</div>\n";
    }
    h += s.html;
    h += "</section>\n";
  }
  if (!video_file.empty()) h += video_section(video_file, base_dir, options);
  h += "</main>\n</body>\n</html>\n";
  return h;
}

void write_html_report(const std::string& path, const std::string& title,
                       const nlohmann::json& metrics, const std::vector<ReportSection>& sections,
                       const std::string& video_file, const ReportOptions& options) {
  const std::string dir = fs::path(path).parent_path().string();
  write_text_file_atomic(path,
                         render_html_report(title, metrics, sections, video_file, dir, options));
}

}  // namespace visnav::io
