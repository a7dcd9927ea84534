#include "visnav/io/plots.hpp"

#include <algorithm>

#include "visnav/core/error.hpp"

namespace visnav::io {

SvgPlot top_view_plot(const std::vector<NamedPath>& paths, const std::vector<PlotMarker>& markers,
                      const TopViewOptions& options) {
  SvgPlot::Options o;
  o.title = options.title;
  o.x_label = options.x_label;
  o.y_label = options.y_label;
  o.width = options.width;
  o.equal_aspect = true;
  o.auto_height = true;
  o.padding = 0.08;
  SvgPlot plot(o);
  for (const auto& p : paths) {
    require(p.xs.size() == p.ys.size(), "top_view_plot: path '{}' has {} x and {} y values", p.name,
            p.xs.size(), p.ys.size());
    plot.add_line(p.name, p.xs, p.ys, p.color, p.dashed);
  }
  for (const auto& m : markers) {
    plot.add_marker(m.name, m.x, m.y, m.shape, m.color);
    if (!m.label.empty()) plot.add_annotation({m.x, m.y, m.label, "#333333", 8.0, -8.0, "start"});
  }
  return plot;
}

SvgPlot image_trajectories_plot(int image_width, int image_height,
                                const std::vector<FeatureTrack>& tracks,
                                const std::vector<std::array<double, 2>>& desired,
                                const ImageTrajectoriesOptions& options) {
  require(image_width > 0 && image_height > 0,
          "image_trajectories_plot: image size must be positive, got {}x{}", image_width,
          image_height);
  const double w = image_width, h = image_height;
  SvgPlot::Options o;
  o.title = options.title;
  o.x_label = "u [px]";
  o.y_label = "v [px]";
  o.width = options.width;
  o.equal_aspect = true;
  o.auto_height = true;
  o.invert_y = true;
  o.x_range = {0.0, w};
  o.y_range = {0.0, h};
  SvgPlot plot(o);
  // The image border, so points leaving the field of view are visible as such.
  plot.add_line({"", {0, w, w, 0, 0}, {0, 0, h, h, 0}, "#777777", false, 1.2});
  const auto& pal = plot_palette();
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const auto& tr = tracks[i];
    require(tr.us.size() == tr.vs.size(), "image_trajectories_plot: track {} has {} u and {} v", i,
            tr.us.size(), tr.vs.size());
    // The palette without its red (index 2), which marks the desired positions.
    const std::size_t k = i % (pal.size() - 1);
    const std::string colour = pal[k < 2 ? k : k + 1];
    const std::string name = tr.name.empty() ? "feature " + std::to_string(i + 1) : tr.name;
    plot.add_line(name, tr.us, tr.vs, colour);
    // First and last finite samples mark start and end.
    std::size_t first = tr.us.size(), last = tr.us.size();
    for (std::size_t k = 0; k < tr.us.size(); ++k) {
      if (!std::isfinite(tr.us[k]) || !std::isfinite(tr.vs[k])) continue;
      if (first == tr.us.size()) first = k;
      last = k;
    }
    if (first == tr.us.size()) continue;
    MarkerSeries start{"",  {tr.us[first]}, {tr.vs[first]}, MarkerShape::kCircle, colour,
                       5.5, false};
    MarkerSeries end{"", {tr.us[last]}, {tr.vs[last]}, MarkerShape::kSquare, colour, 5.0, true};
    plot.add_markers(start);
    plot.add_markers(end);
  }
  // Legend entries for the symbol meanings (grey, shape only).
  if (!tracks.empty()) {
    plot.add_markers({"start", {}, {}, MarkerShape::kCircle, "#555555", 5.5, false});
    plot.add_markers({"end", {}, {}, MarkerShape::kSquare, "#555555", 5.0, true});
  }
  if (!desired.empty()) {
    MarkerSeries d{"desired", {}, {}, MarkerShape::kCross, "#e15759", 8.0, true};
    for (const auto& p : desired) {
      d.xs.push_back(p[0]);
      d.ys.push_back(p[1]);
    }
    plot.add_markers(d);
  }
  return plot;
}

SvgPlot time_series_plot(const std::vector<double>& t, const std::vector<TimeSeries>& series,
                         const std::vector<PhaseBand>& phases, const TimeSeriesOptions& options) {
  SvgPlot::Options o;
  o.title = options.title;
  o.x_label = options.x_label;
  o.y_label = options.y_label;
  o.width = options.width;
  o.height = options.height;
  o.robust_y = options.robust_y;
  SvgPlot plot(o);
  // Time axis tight on the data: bands and lines start at the left edge.
  double t0 = 0, t1 = 0;
  bool any = false;
  for (double v : t) {
    if (!std::isfinite(v)) continue;
    t0 = any ? std::min(t0, v) : v;
    t1 = any ? std::max(t1, v) : v;
    any = true;
  }
  if (any && t1 > t0) plot.options().x_range = {t0, t1};
  for (const auto& b : phases) plot.add_band(b);
  for (const auto& s : series) {
    require(s.values.size() == t.size(), "time_series_plot: series '{}' has {} values for {} times",
            s.name, s.values.size(), t.size());
    LineSeries line{s.name, t, s.values, s.color, s.dashed};
    line.reference = s.dashed;
    plot.add_line(std::move(line));
  }
  return plot;
}

std::vector<PhaseBand> phase_bands(const std::vector<double>& t,
                                   const std::vector<std::string>& phase_per_sample) {
  require(t.size() == phase_per_sample.size(), "phase_bands: {} times but {} phase names", t.size(),
          phase_per_sample.size());
  std::vector<PhaseBand> bands;
  std::size_t i = 0;
  while (i < t.size()) {
    std::size_t j = i;
    while (j + 1 < t.size() && phase_per_sample[j + 1] == phase_per_sample[i]) ++j;
    const double end = j + 1 < t.size() ? t[j + 1] : t[j];
    if (!phase_per_sample[i].empty()) bands.push_back({t[i], end, phase_per_sample[i], {}});
    i = j + 1;
  }
  return bands;
}

}  // namespace visnav::io
