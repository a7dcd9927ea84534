#include "visnav/io/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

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
)css";

std::string esc(const std::string& s) { return xml_escape(s); }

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
      return fmt::format("{:.6g}", d);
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
  const auto rows = flatten_metrics(metrics);
  if (!rows.empty()) h += "<a href=\"#metrics\">Metrics</a>";
  for (std::size_t i = 0; i < sections.size(); ++i) {
    h += fmt::format("<a href=\"#s{}\">{}</a>", i + 1, esc(sections[i].title));
  }
  if (!video_file.empty()) h += "<a href=\"#video\">Camera view</a>";
  h += "</nav></header>\n<main>\n";

  if (!rows.empty()) {
    h += "<section id=\"metrics\"><h2>Metrics</h2>\n<table class=\"metrics\">\n";
    h += "<tr><th>metric</th><th>value</th></tr>\n";
    for (const auto& [k, v] : rows) {
      h += fmt::format("<tr><td class=\"k\">{}</td><td class=\"v\">{}</td></tr>\n", esc(k), esc(v));
    }
    h += "</table>\n</section>\n";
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
