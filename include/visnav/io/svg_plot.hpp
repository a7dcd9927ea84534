#pragma once
// A small, dependency-free SVG plotting library for run reports: line series, markers, text
// annotations, phase bands, legend, nice ticks and grid, equal aspect (top views) and an inverted
// y axis (image coordinates, v down). Non-finite samples break lines; empty or constant data
// never divides by zero.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace visnav::io {

/// Marker symbols for scatter points (start / goal / target ...).
enum class MarkerShape { kCircle, kSquare, kTriangle, kDiamond, kCross, kPlus, kStar };

struct LineSeries {
  std::string name;  ///< legend entry; empty = not in the legend
  std::vector<double> xs;
  std::vector<double> ys;
  std::string color;  ///< CSS colour; empty = next palette colour
  bool dashed = false;
  double width = 2.0;  ///< stroke width, px
  /// A desired / reference curve: a robust y range always covers it and never clips it.
  bool reference = false;
};

struct MarkerSeries {
  std::string name;  ///< legend entry; empty = not in the legend
  std::vector<double> xs;
  std::vector<double> ys;
  MarkerShape shape = MarkerShape::kCircle;
  std::string color;   ///< empty = next palette colour
  double size = 7.0;   ///< symbol radius, px
  bool filled = true;  ///< false: outline only (white inside)
};

struct Annotation {
  double x = 0.0;  ///< data coordinates
  double y = 0.0;
  std::string text;
  std::string color = "#333333";
  double dx = 6.0;  ///< pixel offset from the point
  double dy = -6.0;
  std::string anchor = "start";  ///< SVG text-anchor: start, middle, end
};

/// A shaded vertical band [x0, x1], e.g. a controller phase over time.
struct PhaseBand {
  double x0 = 0.0;
  double x1 = 0.0;
  std::string label;  ///< shown in the band (if it fits) and once in the legend
  std::string color;  ///< empty = colour by label from the band palette
};

/// A y range that rare outliers cannot stretch: the [low, high] quantiles of the finite samples
/// of the non-reference lines, widened to keep the samples within `margin` times that span (so
/// data without outliers keeps its full range) and to cover the reference lines and the markers.
/// Samples beyond it break their line and are drawn as small triangles on the edge they passed,
/// and counted in the legend ("3 outliers clipped").
struct RobustRange {
  double low = 0.01;
  double high = 0.99;
  double margin = 0.1;
};

/// The default categorical palette (Tableau 10), used in order for series without a colour.
const std::vector<std::string>& plot_palette();

class SvgPlot {
 public:
  struct Options {
    int width = 640;   ///< total picture size, px
    int height = 400;  ///< ignored when auto_height applies
    std::string title;
    std::string x_label;
    std::string y_label;
    bool equal_aspect = false;  ///< one data unit is the same length on both axes
    bool auto_height = false;   ///< with equal_aspect: pick the height from the data aspect
    bool invert_y = false;      ///< y grows downwards (image v axis)
    bool grid = true;
    bool legend = true;  ///< legend to the right of the plot area, if anything is named
    std::optional<std::pair<double, double>> x_range;  ///< fixed range instead of the data's
    std::optional<std::pair<double, double>> y_range;
    std::optional<RobustRange> robust_y;  ///< ignored when y_range is set
    double padding = 0.04;                ///< fraction of the data range added on each side
  };

  SvgPlot() = default;
  explicit SvgPlot(Options options) : options_(std::move(options)) {}

  SvgPlot& add_line(LineSeries series);
  SvgPlot& add_line(std::string name, std::vector<double> xs, std::vector<double> ys,
                    std::string color = {}, bool dashed = false);
  SvgPlot& add_markers(MarkerSeries markers);
  SvgPlot& add_marker(std::string name, double x, double y, MarkerShape shape,
                      std::string color = {});
  SvgPlot& add_annotation(Annotation annotation);
  SvgPlot& add_band(PhaseBand band);

  Options& options() { return options_; }
  const Options& options() const { return options_; }

  /// The complete SVG document (starts with "<svg").
  std::string to_svg() const;
  /// Writes to_svg() to `path` atomically; visnav::Error if it cannot be written.
  void save(const std::string& path) const;

 private:
  Options options_;
  std::vector<LineSeries> lines_;
  std::vector<MarkerSeries> markers_;
  std::vector<Annotation> annotations_;
  std::vector<PhaseBand> bands_;
};

/// The window [lo, hi] of `ys` (non-finite values ignored) that RobustRange keeps, before any
/// reference curve widens it; the full finite range when nothing lies beyond, {0, 1} when empty.
std::pair<double, double> robust_window(const std::vector<double>& ys, const RobustRange& robust);

/// "Nice" tick positions (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

/// Escapes & < > " ' for XML / HTML text and attribute values.
std::string xml_escape(const std::string& text);

}  // namespace visnav::io
