#pragma once
// One self-contained HTML report per run: inline CSS, inline SVG plots, images as base64 PNG
// data URIs, a summary card (status, final errors, frame rate) and the metrics grouped by their
// top-level sections, and the camera-view video (embedded as a data
// URI when small enough, otherwise referenced by its relative file name).
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace visnav::io {

struct ReportSection {
  std::string title;
  std::vector<std::string> svgs;                        ///< inline SVG markup
  std::vector<std::pair<std::string, cv::Mat>> images;  ///< caption, BGR/grey 8-bit image
  std::string html;                                     ///< optional extra markup, verbatim
};

struct ReportOptions {
  /// Videos up to this size are embedded as a data URI so the page is self-contained.
  std::size_t max_embedded_video_bytes = 8u * 1024u * 1024u;
};

/// Writes the report to `path` atomically. `video_file` is relative to the report's folder and
/// may be empty; a missing video file is noted in the page, not an error. An empty image is shown
/// as a placeholder. visnav::Error if the page cannot be written or an image cannot be encoded.
void write_html_report(const std::string& path, const std::string& title,
                       const nlohmann::json& metrics, const std::vector<ReportSection>& sections,
                       const std::string& video_file, const ReportOptions& options = {});

/// The page itself (write_html_report without the file), for tests and for embedding. `base_dir`
/// is where `video_file` is looked up.
std::string render_html_report(const std::string& title, const nlohmann::json& metrics,
                               const std::vector<ReportSection>& sections,
                               const std::string& video_file, const std::string& base_dir,
                               const ReportOptions& options = {});

/// Flattens nested JSON into (dotted.key, display text) rows: objects by key, arrays of scalars
/// inline ("[1, 2, 3]" up to 12 items), other arrays by index ("key[0].x").
std::vector<std::pair<std::string, std::string>> flatten_metrics(const nlohmann::json& metrics);

/// PNG data URI ("data:image/png;base64,...") of an 8-bit image; visnav::Error if
/// empty/unencodable.
std::string png_data_uri(const cv::Mat& image);

}  // namespace visnav::io
