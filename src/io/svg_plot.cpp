#include "visnav/io/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "visnav/core/error.hpp"
#include "visnav/core/stats.hpp"
#include "visnav/io/json_io.hpp"

namespace visnav::io {

namespace {

constexpr const char* kFont = "Helvetica, Arial, 'DejaVu Sans', sans-serif";
constexpr double kTitleSize = 17.0;
constexpr double kLabelSize = 14.0;
constexpr double kTickSize = 12.5;
constexpr double kLegendSize = 13.0;
constexpr double kLegendRow = 20.0;

// Light band colours (paired with plot_palette() hues), drawn with low opacity.
const std::vector<std::string>& band_palette() {
  static const std::vector<std::string> p = {"#4e79a7", "#f28e2b", "#59a14f", "#b07aa1",
                                             "#edc948", "#76b7b2", "#e15759", "#9c755f"};
  return p;
}

/// Rough text width for a sans-serif font: enough to lay out margins and legends.
double text_width(const std::string& s, double size) {
  return 0.58 * size * static_cast<double>(s.size());
}

/// Pixel coordinate as text; clamped so off-scale values never produce huge or invalid numbers.
std::string px(double v) {
  if (!std::isfinite(v)) v = 0.0;
  v = std::clamp(v, -1e5, 1e5);
  std::string s = fmt::format("{:.2f}", v);
  // Trim trailing zeros: smaller files, same picture.
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-9) v = 0.0;
  const double mag = std::max(std::abs(v), step);
  if (mag >= 1e6 || mag < 1e-4) return fmt::format("{:.2g}", v);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

struct Range {
  double lo = 0.0;
  double hi = 1.0;
  double span() const { return hi - lo; }
};

void extend(Range& r, bool& any, double v) {
  if (!std::isfinite(v)) return;
  if (!any) {
    r.lo = r.hi = v;
    any = true;
  } else {
    r.lo = std::min(r.lo, v);
    r.hi = std::max(r.hi, v);
  }
}

/// Pads the data range and widens a degenerate one so the scale never divides by zero.
Range finish_range(Range r, bool any, double padding) {
  if (!any) return {0.0, 1.0};
  if (r.span() <= 1e-12 * std::max(1.0, std::abs(r.lo))) {
    const double half = r.lo != 0.0 ? 0.1 * std::abs(r.lo) : 1.0;
    return {r.lo - half, r.hi + half};
  }
  const double pad = padding * r.span();
  return {r.lo - pad, r.hi + pad};
}

Range fixed_range(const std::pair<double, double>& fixed) {
  Range r{std::min(fixed.first, fixed.second), std::max(fixed.first, fixed.second)};
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) return {0.0, 1.0};
  if (r.span() <= 0.0) return finish_range(r, true, 0.0);
  return r;
}

std::string dash_attr(bool dashed, double width) {
  return dashed ? fmt::format(" stroke-dasharray=\"{} {}\"", px(3.0 * width + 2.0),
                              px(2.0 * width + 1.0))
                : std::string();
}

/// One marker symbol centred at (x, y) in pixels.
std::string marker_svg(MarkerShape shape, double x, double y, double r, const std::string& color,
                       bool filled) {
  const std::string fill = filled ? color : "#ffffff";
  const std::string style = fmt::format("fill=\"{}\" stroke=\"{}\" stroke-width=\"1.6\"",
                                        xml_escape(fill), xml_escape(color));
  const std::string line_style =
      fmt::format("fill=\"none\" stroke=\"{}\" stroke-width=\"2.4\" stroke-linecap=\"round\"",
                  xml_escape(color));
  switch (shape) {
    case MarkerShape::kCircle:
      return fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {}/>", px(x), px(y), px(r), style);
    case MarkerShape::kSquare: {
      const double h = 0.85 * r;
      return fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {}/>", px(x - h),
                         px(y - h), px(2 * h), px(2 * h), style);
    }
    case MarkerShape::kTriangle:
      return fmt::format("<path d=\"M{} {}L{} {}L{} {}Z\" {}/>", px(x), px(y - r), px(x + 0.95 * r),
                         px(y + 0.7 * r), px(x - 0.95 * r), px(y + 0.7 * r), style);
    case MarkerShape::kDiamond:
      return fmt::format("<path d=\"M{} {}L{} {}L{} {}L{} {}Z\" {}/>", px(x), px(y - r),
                         px(x + 0.8 * r), px(y), px(x), px(y + r), px(x - 0.8 * r), px(y), style);
    case MarkerShape::kCross: {
      const double h = 0.75 * r;
      return fmt::format("<path d=\"M{} {}L{} {}M{} {}L{} {}\" {}/>", px(x - h), px(y - h),
                         px(x + h), px(y + h), px(x - h), px(y + h), px(x + h), px(y - h),
                         line_style);
    }
    case MarkerShape::kPlus:
      return fmt::format("<path d=\"M{} {}L{} {}M{} {}L{} {}\" {}/>", px(x - r), px(y), px(x + r),
                         px(y), px(x), px(y - r), px(x), px(y + r), line_style);
    case MarkerShape::kStar: {
      std::string d;
      for (int i = 0; i < 10; ++i) {
        const double a = -M_PI / 2 + i * M_PI / 5;
        const double rr = (i % 2 == 0) ? 1.25 * r : 0.5 * r;
        d += fmt::format("{}{} {}", i == 0 ? "M" : "L", px(x + rr * std::cos(a)),
                         px(y + rr * std::sin(a)));
      }
      return fmt::format("<path d=\"{}Z\" {}/>", d, style);
    }
  }
  return {};
}

/// An outlier marker: a small triangle just inside the plot edge, pointing at the edge.
std::string edge_triangle_svg(double x, double edge_y, bool up, const std::string& color) {
  const double tip = up ? edge_y + 1.0 : edge_y - 1.0, base = up ? tip + 7.0 : tip - 7.0;
  return fmt::format(
      "<path d=\"M{} {}L{} {}L{} {}Z\" fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"0.8\"/>",
      px(x), px(tip), px(x + 4.0), px(base), px(x - 4.0), px(base), xml_escape(color));
}

struct LegendEntry {
  enum Kind { kLine, kMarker, kBand } kind;
  std::string name;
  std::string color;
  bool dashed = false;
  double width = 2.0;
  MarkerShape shape = MarkerShape::kCircle;
  bool filled = true;
};

}  // namespace

const std::vector<std::string>& plot_palette() {
  static const std::vector<std::string> p = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                             "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
  return p;
}

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::pair<double, double> robust_window(const std::vector<double>& ys, const RobustRange& robust) {
  std::vector<double> v;
  v.reserve(ys.size());
  for (double y : ys) {
    if (std::isfinite(y)) v.push_back(y);
  }
  if (v.empty()) return {0.0, 1.0};
  std::sort(v.begin(), v.end());
  auto quantile = [&](double f) { return percentile(v, 100.0 * (std::isfinite(f) ? f : 0.0)); };
  const double lo = quantile(std::min(robust.low, robust.high));
  const double hi = quantile(std::max(robust.low, robust.high));
  const double reach =
      (std::isfinite(robust.margin) ? std::max(0.0, robust.margin) : 0.0) * (hi - lo);
  // The extreme samples still within reach; both exist because v.front() <= lo <= hi <= v.back().
  const double first = *std::lower_bound(v.begin(), v.end(), lo - reach);
  const double last = *(std::upper_bound(v.begin(), v.end(), hi + reach) - 1);
  return {first, last};
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  if (lo > hi) std::swap(lo, hi);
  const double span = hi - lo;
  if (span <= 0.0) {
    ticks.push_back(lo);
    return ticks;
  }
  target = std::max(2, target);
  // Heckbert's "nice numbers": the step is 1, 2 or 5 times a power of ten.
  const double raw = span / (target - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  const double step = nice * mag;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0; i < 1000; ++i) {
    double v = first + i * step;  // by index, so errors do not accumulate
    if (v > hi + step * 1e-9) break;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    ticks.push_back(v);
  }
  return ticks;
}

SvgPlot& SvgPlot::add_line(LineSeries series) {
  lines_.push_back(std::move(series));
  return *this;
}

SvgPlot& SvgPlot::add_line(std::string name, std::vector<double> xs, std::vector<double> ys,
                           std::string color, bool dashed) {
  LineSeries s;
  s.name = std::move(name);
  s.xs = std::move(xs);
  s.ys = std::move(ys);
  s.color = std::move(color);
  s.dashed = dashed;
  return add_line(std::move(s));
}

SvgPlot& SvgPlot::add_markers(MarkerSeries markers) {
  markers_.push_back(std::move(markers));
  return *this;
}

SvgPlot& SvgPlot::add_marker(std::string name, double x, double y, MarkerShape shape,
                             std::string color) {
  MarkerSeries m;
  m.name = std::move(name);
  m.xs = {x};
  m.ys = {y};
  m.shape = shape;
  m.color = std::move(color);
  return add_markers(std::move(m));
}

SvgPlot& SvgPlot::add_annotation(Annotation annotation) {
  annotations_.push_back(std::move(annotation));
  return *this;
}

SvgPlot& SvgPlot::add_band(PhaseBand band) {
  bands_.push_back(std::move(band));
  return *this;
}

namespace {

// Explicit colours win, the rest take palette colours in order.
struct SeriesColours {
  std::vector<std::string> lines, markers, bands;
};

SeriesColours series_colours(const std::vector<LineSeries>& lines,
                             const std::vector<MarkerSeries>& markers,
                             const std::vector<PhaseBand>& bands) {
  SeriesColours c;
  std::size_t next_colour = 0;
  auto pick = [&](const std::string& colour) {
    if (!colour.empty()) return colour;
    return plot_palette()[next_colour++ % plot_palette().size()];
  };
  for (const auto& l : lines) c.lines.push_back(pick(l.color));
  for (const auto& m : markers) c.markers.push_back(pick(m.color));
  // Bands with one label share one colour.
  std::map<std::string, std::string> band_colour_by_label;
  for (const auto& b : bands) {
    if (!b.color.empty()) {
      c.bands.push_back(b.color);
      band_colour_by_label.emplace(b.label, b.color);
      continue;
    }
    auto it = band_colour_by_label.find(b.label);
    if (it == band_colour_by_label.end()) {
      const std::string colour =
          band_palette()[band_colour_by_label.size() % band_palette().size()];
      it = band_colour_by_label.emplace(b.label, colour).first;
    }
    c.bands.push_back(it->second);
  }
  return c;
}

// The axes' ranges, and the robust y window (if kept) beyond which line samples are clipped.
struct DataRanges {
  Range xr, yr;
  bool has_data = false;
  std::optional<Range> keep;
  std::size_t n_clipped = 0;

  bool clipped(const LineSeries& l, double y) const {
    return keep && !l.reference && (y < keep->lo || y > keep->hi);
  }
};

// A robust y window, kept only when it leaves some sample outside.
std::optional<Range> robust_y_window(const RobustRange& robust,
                                     const std::vector<LineSeries>& lines,
                                     const std::vector<MarkerSeries>& markers) {
  std::vector<double> ys;
  for (const auto& l : lines) {
    if (l.reference) continue;
    const std::size_t n = std::min(l.xs.size(), l.ys.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(l.xs[i]) && std::isfinite(l.ys[i])) ys.push_back(l.ys[i]);
    }
  }
  if (ys.empty()) return std::nullopt;
  const auto [lo, hi] = robust_window(ys, robust);
  Range w{lo, hi};
  bool any_w = true;
  auto cover = [&](const std::vector<double>& xs, const std::vector<double>& vs) {
    const std::size_t n = std::min(xs.size(), vs.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(xs[i])) extend(w, any_w, vs[i]);
    }
  };
  for (const auto& l : lines) {
    if (l.reference) cover(l.xs, l.ys);
  }
  for (const auto& m : markers) cover(m.xs, m.ys);
  if (std::any_of(ys.begin(), ys.end(), [&](double y) { return y < w.lo || y > w.hi; })) return w;
  return std::nullopt;
}

// Ranges over the finite samples (and the bands' x), padded, or the fixed ones of the options.
DataRanges data_ranges(const SvgPlot::Options& o, const std::vector<LineSeries>& lines,
                       const std::vector<MarkerSeries>& markers,
                       const std::vector<PhaseBand>& bands) {
  DataRanges r;
  Range xr, yr;
  bool any_x = false, any_y = false;
  auto cover = [&](const std::vector<double>& xs, const std::vector<double>& ys) {
    const std::size_t n = std::min(xs.size(), ys.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(xs[i]) || !std::isfinite(ys[i])) continue;
      extend(xr, any_x, xs[i]);
      extend(yr, any_y, ys[i]);
      r.has_data = true;
    }
  };
  for (const auto& l : lines) cover(l.xs, l.ys);
  for (const auto& m : markers) cover(m.xs, m.ys);
  for (const auto& b : bands) {
    extend(xr, any_x, b.x0);
    extend(xr, any_x, b.x1);
  }
  if (o.robust_y && !o.y_range) r.keep = robust_y_window(*o.robust_y, lines, markers);
  for (const auto& l : lines) {
    const std::size_t n = std::min(l.xs.size(), l.ys.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(l.xs[i]) && std::isfinite(l.ys[i]) && r.clipped(l, l.ys[i])) {
        ++r.n_clipped;
      }
    }
  }
  const bool x_is_bands_only = !r.has_data && any_x;
  r.xr = o.x_range ? fixed_range(*o.x_range)
                   : finish_range(xr, any_x, x_is_bands_only ? 0 : o.padding);
  r.yr = o.y_range ? fixed_range(*o.y_range)
         : r.keep  ? finish_range(*r.keep, true, o.padding)
                   : finish_range(yr, any_y, o.padding);
  return r;
}

std::vector<LegendEntry> legend_entries(const std::vector<LineSeries>& lines,
                                        const std::vector<MarkerSeries>& markers,
                                        const std::vector<PhaseBand>& bands,
                                        const SeriesColours& colours, std::size_t n_clipped,
                                        const std::string& clipped_note) {
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].name.empty()) continue;
    legend.push_back(
        {LegendEntry::kLine, lines[i].name, colours.lines[i], lines[i].dashed, lines[i].width});
  }
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].name.empty()) continue;
    LegendEntry e{LegendEntry::kMarker, markers[i].name, colours.markers[i]};
    e.shape = markers[i].shape;
    e.filled = markers[i].filled;
    legend.push_back(e);
  }
  if (n_clipped > 0) {
    LegendEntry e{LegendEntry::kMarker, clipped_note, "#666666"};
    e.shape = MarkerShape::kTriangle;
    legend.push_back(e);
  }
  std::vector<std::string> seen;
  for (std::size_t i = 0; i < bands.size(); ++i) {
    if (bands[i].label.empty()) continue;
    if (std::find(seen.begin(), seen.end(), bands[i].label) != seen.end()) continue;
    seen.push_back(bands[i].label);
    legend.push_back({LegendEntry::kBand, bands[i].label, colours.bands[i]});
  }
  return legend;
}

double legend_width(const std::vector<LegendEntry>& legend) {
  double w = 0.0;
  for (const auto& e : legend) w = std::max(w, text_width(e.name, kLegendSize));
  return std::min(w, 220.0) + 46.0;
}

double y_label_width(const Range& r) {
  const auto ticks = nice_ticks(r.lo, r.hi);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  double w = 0.0;
  for (double t : ticks) w = std::max(w, text_width(tick_label(t, step), kTickSize));
  return w;
}

// The canvas and plot area (pixels) and the data-to-pixel maps.
struct Layout {
  Range xr, yr;
  double width = 0.0, height = 0.0;
  double left = 0.0, top = 0.0, right = 0.0, bottom = 0.0, plot_w = 0.0, plot_h = 0.0;
  bool invert_y = false;

  double sx(double x) const { return left + (x - xr.lo) / xr.span() * plot_w; }
  double sy(double y) const {
    const double f = (y - yr.lo) / yr.span();
    return invert_y ? top + f * plot_h : bottom - f * plot_h;
  }
};

// The left margin depends on the y tick labels, the right one on the legend (0: none).
Layout layout(const SvgPlot::Options& o, Range xr, Range yr, double legend_w) {
  const double width = std::max(200, o.width);
  const double margin_top = o.title.empty() ? 18.0 : 42.0;
  const double margin_bottom = o.x_label.empty() ? 34.0 : 54.0;
  const double margin_left = 18.0 + y_label_width(yr) + (o.y_label.empty() ? 0.0 : 22.0);
  const double margin_right = legend_w > 0.0 ? legend_w + 24.0 : 22.0;
  const double plot_w = std::max(60.0, width - margin_left - margin_right);
  double plot_h = std::max(60.0, o.height - margin_top - margin_bottom);
  if (o.equal_aspect && o.auto_height) {
    plot_h = std::clamp(plot_w * yr.span() / xr.span(), 160.0, 1100.0);
  }
  if (o.equal_aspect) {
    // One scale for both axes: widen the axis that would otherwise be stretched.
    const double s = std::min(plot_w / xr.span(), plot_h / yr.span());
    const double xc = 0.5 * (xr.lo + xr.hi), yc = 0.5 * (yr.lo + yr.hi);
    const double xh = 0.5 * plot_w / s, yh = 0.5 * plot_h / s;
    xr = {xc - xh, xc + xh};
    yr = {yc - yh, yc + yh};
  }
  const double height = margin_top + plot_h + margin_bottom;
  const double left = margin_left, top = margin_top;
  return {xr,           yr,     width,  height,    left, top, left + plot_w,
          top + plot_h, plot_w, plot_h, o.invert_y};
}

// Ids are shared by every SVG inlined in one HTML page; naming the clip by its rectangle makes
// equal ids mean equal rectangles, and keeps the output deterministic.
std::string clip_id_of(const Layout& lay) {
  std::string id =
      fmt::format("clip-{}-{}-{}-{}", px(lay.left), px(lay.top), px(lay.plot_w), px(lay.plot_h));
  std::replace(id.begin(), id.end(), '.', '_');
  return id;
}

// The <svg> element's start, the clip path, the background, the title and the plot area.
void append_canvas(std::string& svg, const SvgPlot::Options& o, const Layout& lay,
                   const std::string& clip_id) {
  svg += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"{}\">\n",
      px(lay.width), px(lay.height), px(lay.width), px(lay.height), kFont);
  svg += fmt::format(
      "<defs><clipPath id=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>"
      "</defs>\n",
      clip_id, px(lay.left), px(lay.top), px(lay.plot_w), px(lay.plot_h));
  svg += fmt::format("<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>\n",
                     px(lay.width), px(lay.height));
  if (!o.title.empty()) {
    svg += fmt::format(
        "<text x=\"{}\" y=\"26\" text-anchor=\"middle\" font-size=\"{}\" font-weight=\"bold\" "
        "fill=\"#222222\">{}</text>\n",
        px(lay.left + lay.plot_w / 2), px(kTitleSize), xml_escape(o.title));
  }
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#fcfcfd\" stroke=\"none\"/>\n",
      px(lay.left), px(lay.top), px(lay.plot_w), px(lay.plot_h));
}

// Phase bands, below the grid and the data.
void append_bands(std::string& svg, const std::vector<PhaseBand>& bands,
                  const std::vector<std::string>& band_colours, const Layout& lay,
                  const std::string& clip_id) {
  svg += fmt::format("<g clip-path=\"url(#{})\">\n", clip_id);
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const auto& b = bands[i];
    if (!std::isfinite(b.x0) || !std::isfinite(b.x1)) continue;
    const double x0 = lay.sx(std::min(b.x0, b.x1)), x1 = lay.sx(std::max(b.x0, b.x1));
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"0.13\"/>\n",
        px(x0), px(lay.top), px(std::max(0.0, x1 - x0)), px(lay.plot_h),
        xml_escape(band_colours[i]));
    if (!b.label.empty() && text_width(b.label, 11.0) + 6.0 < x1 - x0) {
      svg += fmt::format(
          "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"{}\" text-anchor=\"middle\">{}</text>\n",
          px(0.5 * (x0 + x1)), px(lay.top + 13), xml_escape(band_colours[i]), xml_escape(b.label));
    }
  }
  svg += "</g>\n";
}

// The grid and the zero line; returns the ticks and their labels, drawn over the data later.
std::string append_grid(std::string& svg, const SvgPlot::Options& o, const Layout& lay) {
  // About one tick per 75 px across and 50 px up: dense enough to read values, never cluttered.
  const auto xticks =
      nice_ticks(lay.xr.lo, lay.xr.hi, std::clamp(static_cast<int>(lay.plot_w / 75), 4, 10));
  const auto yticks =
      nice_ticks(lay.yr.lo, lay.yr.hi, std::clamp(static_cast<int>(lay.plot_h / 50), 4, 10));
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  std::string grid, labels;
  for (double t : xticks) {
    const double x = lay.sx(t);
    if (o.grid) {
      grid += fmt::format("M{} {}V{}", px(x), px(lay.top), px(lay.bottom));
    }
    labels += fmt::format(
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#555555\"/>"
        "<text x=\"{0}\" y=\"{3}\" text-anchor=\"middle\">{4}</text>\n",
        px(x), px(lay.bottom), px(lay.bottom + 5), px(lay.bottom + 19),
        xml_escape(tick_label(t, xstep)));
  }
  for (double t : yticks) {
    const double y = lay.sy(t);
    if (o.grid) {
      grid += fmt::format("M{} {}H{}", px(lay.left), px(y), px(lay.right));
    }
    labels += fmt::format(
        "<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"#555555\"/>"
        "<text x=\"{3}\" y=\"{4}\" text-anchor=\"end\">{5}</text>\n",
        px(lay.left - 5), px(lay.left), px(y), px(lay.left - 8), px(y + 4),
        xml_escape(tick_label(t, ystep)));
  }
  if (!grid.empty()) {
    svg +=
        fmt::format("<path d=\"{}\" stroke=\"#e3e5e8\" stroke-width=\"1\" fill=\"none\"/>\n", grid);
  }
  // Zero lines help reading signed errors and velocities.
  if (lay.yr.lo < 0 && lay.yr.hi > 0) {
    svg += fmt::format("<path d=\"M{} {}H{}\" stroke=\"#b8bcc2\" stroke-width=\"1\"/>\n",
                       px(lay.left), px(lay.sy(0)), px(lay.right));
  }
  return labels;
}

// Lines (with gaps at non-finite and clipped samples) and markers.
void append_series(std::string& svg, const std::vector<LineSeries>& lines,
                   const std::vector<MarkerSeries>& markers, const SeriesColours& colours,
                   const DataRanges& ranges, const Layout& lay, const std::string& clip_id) {
  svg += fmt::format(
      "<g clip-path=\"url(#{})\" stroke-linejoin=\"round\" stroke-linecap=\"round\">\n", clip_id);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& l = lines[i];
    const std::size_t n = std::min(l.xs.size(), l.ys.size());
    std::string d;
    bool pen_down = false;
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(l.xs[k]) || !std::isfinite(l.ys[k]) || ranges.clipped(l, l.ys[k])) {
        pen_down = false;  // a gap; outliers are marked on the edge (append_clipped_outliers)
        continue;
      }
      d += fmt::format("{}{} {}", pen_down ? "L" : "M", px(lay.sx(l.xs[k])), px(lay.sy(l.ys[k])));
      pen_down = true;
    }
    if (d.empty()) continue;
    svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n", d,
                       xml_escape(colours.lines[i]), px(l.width), dash_attr(l.dashed, l.width));
  }
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const auto& m = markers[i];
    const std::size_t n = std::min(m.xs.size(), m.ys.size());
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(m.xs[k]) || !std::isfinite(m.ys[k])) continue;
      svg += marker_svg(m.shape, lay.sx(m.xs[k]), lay.sy(m.ys[k]), m.size, colours.markers[i],
                        m.filled);
      svg += '\n';
    }
  }
  svg += "</g>\n";
}

// A triangle on the plot's edge for each clipped sample; the note in the corner without a legend.
void append_clipped_outliers(std::string& svg, const std::vector<LineSeries>& lines,
                             const std::vector<std::string>& line_colours, const DataRanges& ranges,
                             const Layout& lay, bool show_legend, const std::string& clipped_note) {
  svg += "<g class=\"clipped-outliers\">\n";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& l = lines[i];
    const std::size_t n = std::min(l.xs.size(), l.ys.size());
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(l.xs[k]) || !std::isfinite(l.ys[k]) || !ranges.clipped(l, l.ys[k])) {
        continue;
      }
      const double x = lay.sx(l.xs[k]);
      if (x < lay.left - 0.5 || x > lay.right + 0.5) continue;  // outside a fixed x range
      const bool up = lay.sy(l.ys[k]) < lay.top;                // beyond the upper edge on screen
      svg += edge_triangle_svg(x, up ? lay.top : lay.bottom, up, line_colours[i]);
      svg += '\n';
    }
  }
  svg += "</g>\n";
  if (!show_legend) {
    svg += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#555555\" text-anchor=\"end\">{}"
        "</text>\n",
        px(lay.right - 6), px(lay.top + 22), xml_escape(clipped_note));
  }
}

void append_annotations(std::string& svg, const std::vector<Annotation>& annotations,
                        const Layout& lay) {
  for (const auto& a : annotations) {
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || a.text.empty()) continue;
    const std::string anchor =
        (a.anchor == "middle" || a.anchor == "end") ? a.anchor : std::string("start");
    svg += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"{}\" text-anchor=\"{}\" "
        "paint-order=\"stroke\" stroke=\"#ffffff\" stroke-width=\"3\">{}</text>\n",
        px(lay.sx(a.x) + a.dx), px(lay.sy(a.y) + a.dy), xml_escape(a.color), anchor,
        xml_escape(a.text));
  }
}

// The axes' frame, the tick labels (from append_grid) and the axis labels.
void append_axes(std::string& svg, const SvgPlot::Options& o, const Layout& lay,
                 const std::string& tick_labels) {
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#555555\"/>\n",
      px(lay.left), px(lay.top), px(lay.plot_w), px(lay.plot_h));
  svg += fmt::format("<g font-size=\"{}\" fill=\"#333333\">\n{}</g>\n", px(kTickSize), tick_labels);
  if (!o.x_label.empty()) {
    svg += fmt::format(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"{}\" fill=\"#222222\">{}"
        "</text>\n",
        px(lay.left + lay.plot_w / 2), px(lay.bottom + 44), px(kLabelSize), xml_escape(o.x_label));
  }
  if (!o.y_label.empty()) {
    const double x = 18.0, y = lay.top + lay.plot_h / 2;
    svg += fmt::format(
        "<text x=\"{0}\" y=\"{1}\" transform=\"rotate(-90 {0} {1})\" text-anchor=\"middle\" "
        "font-size=\"{2}\" fill=\"#222222\">{3}</text>\n",
        px(x), px(y), px(kLabelSize), xml_escape(o.y_label));
  }
}

// The legend, right of the plot: one row per entry.
void append_legend(std::string& svg, const std::vector<LegendEntry>& legend, const Layout& lay) {
  const double lx = lay.right + 16.0;
  double ly = lay.top + 4.0;
  svg += fmt::format("<g font-size=\"{}\" fill=\"#333333\">\n", px(kLegendSize));
  for (const auto& e : legend) {
    const double cy = ly + kLegendRow / 2;
    switch (e.kind) {
      case LegendEntry::kLine:
        svg +=
            fmt::format("<path d=\"M{} {}H{}\" stroke=\"{}\" stroke-width=\"{}\" fill=\"none\"{}/>",
                        px(lx), px(cy), px(lx + 26), xml_escape(e.color),
                        px(std::min(e.width, 4.0)), dash_attr(e.dashed, std::min(e.width, 4.0)));
        break;
      case LegendEntry::kMarker:
        svg += marker_svg(e.shape, lx + 13, cy, 5.5, e.color, e.filled);
        break;
      case LegendEntry::kBand:
        svg += fmt::format(
            "<rect x=\"{}\" y=\"{}\" width=\"26\" height=\"12\" fill=\"{}\" fill-opacity=\"0.3\" "
            "stroke=\"{}\" stroke-opacity=\"0.5\"/>",
            px(lx), px(cy - 6), xml_escape(e.color), xml_escape(e.color));
        break;
    }
    std::string name = e.name;
    if (name.size() > 36) name = name.substr(0, 35) + "\u2026";
    svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>\n", px(lx + 34), px(cy + 4),
                       xml_escape(name));
    ly += kLegendRow;
  }
  svg += "</g>\n";
}

}  // namespace

std::string SvgPlot::to_svg() const {
  const Options& o = options_;
  const SeriesColours colours = series_colours(lines_, markers_, bands_);
  const DataRanges ranges = data_ranges(o, lines_, markers_, bands_);
  const std::size_t n_clipped = ranges.n_clipped;
  const std::string clipped_note =
      fmt::format("{} outlier{} clipped", n_clipped, n_clipped == 1 ? "" : "s");
  const std::vector<LegendEntry> legend =
      legend_entries(lines_, markers_, bands_, colours, n_clipped, clipped_note);
  const bool show_legend = o.legend && !legend.empty();
  const Layout lay = layout(o, ranges.xr, ranges.yr, show_legend ? legend_width(legend) : 0.0);
  const std::string clip_id = clip_id_of(lay);

  std::string svg;
  svg.reserve(16384);
  append_canvas(svg, o, lay, clip_id);
  append_bands(svg, bands_, colours.bands, lay, clip_id);
  const std::string tick_labels = append_grid(svg, o, lay);
  append_series(svg, lines_, markers_, colours, ranges, lay, clip_id);
  if (n_clipped > 0) {
    append_clipped_outliers(svg, lines_, colours.lines, ranges, lay, show_legend, clipped_note);
  }
  append_annotations(svg, annotations_, lay);
  if (!ranges.has_data) {
    svg += fmt::format(
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"14\" fill=\"#999999\">"
        "no data</text>\n",
        px(lay.left + lay.plot_w / 2), px(lay.top + lay.plot_h / 2));
  }
  append_axes(svg, o, lay, tick_labels);
  if (show_legend) append_legend(svg, legend, lay);
  svg += "</svg>\n";
  return svg;
}

void SvgPlot::save(const std::string& path) const { write_text_file_atomic(path, to_svg()); }

}  // namespace visnav::io
