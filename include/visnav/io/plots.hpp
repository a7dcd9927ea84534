#pragma once
// Convenience plot builders for the visnav run reports, on plain vectors. Each returns an SvgPlot
// so the caller can add more before calling to_svg() / save().
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "visnav/io/svg_plot.hpp"

namespace visnav::io {

/// A named 2-D path (e.g. the robot's ground-truth or estimated x-y trajectory).
struct NamedPath {
  std::string name;
  std::vector<double> xs;
  std::vector<double> ys;
  std::string color;  ///< empty = palette
  bool dashed = false;
};

/// A single labelled point (start, goal, target, landmark ...).
struct PlotMarker {
  std::string name;  ///< legend entry; empty = not in the legend
  double x = 0.0;
  double y = 0.0;
  MarkerShape shape = MarkerShape::kCircle;
  std::string color;
  std::string label;  ///< optional text written next to the marker
};

struct TopViewOptions {
  std::string title = "Top view";
  std::string x_label = "x [m]";
  std::string y_label = "y [m]";
  int width = 640;
};

/// Top view of paths on the ground plane, equal aspect ratio (x right, y up).
SvgPlot top_view_plot(const std::vector<NamedPath>& paths,
                      const std::vector<PlotMarker>& markers = {},
                      const TopViewOptions& options = {});

/// One feature's image trajectory, pixels.
struct FeatureTrack {
  std::string name;  ///< e.g. "feature 1"; empty = "feature <i+1>"
  std::vector<double> us;
  std::vector<double> vs;
};

struct ImageTrajectoriesOptions {
  std::string title = "Image trajectories of the features";
  int width = 640;
};

/// Each feature's trajectory in the image from start (hollow circle) to end (filled square) with
/// the desired positions (red crosses), in an image-sized box with u right and v down. This is
/// the plot of the Set-Point paper's Fig. 4.4 ("Set-point control with real-time visual
/// servoing"). `desired` may be empty; a track's colour is shared by its start and end marks.
SvgPlot image_trajectories_plot(int image_width, int image_height,
                                const std::vector<FeatureTrack>& tracks,
                                const std::vector<std::array<double, 2>>& desired,
                                const ImageTrajectoriesOptions& options = {});

/// A named signal sampled at the plot's common times.
struct TimeSeries {
  std::string name;
  std::vector<double> values;  ///< same length as the time vector; NaN = gap
  std::string color;
  /// Dashed series are the references (desired values, the controller's output): the robust y
  /// range always covers them and never clips them.
  bool dashed = false;
};

struct TimeSeriesOptions {
  std::string title;
  std::string y_label;
  std::string x_label = "t [s]";
  int width = 640;
  int height = 340;
  /// The y axis follows the bulk of the measured signals, so one wild sample (an epipole at
  /// infinity) does not flatten the rest; unset: every finite sample is in range.
  std::optional<RobustRange> robust_y = RobustRange{};
};

/// Signals against time with optional phase bands: feature error vs time (Set-Point paper
/// Fig. 4.3), v and omega vs time (Fig. 4.5). visnav::Error if a series length differs from t.
SvgPlot time_series_plot(const std::vector<double>& t, const std::vector<TimeSeries>& series,
                         const std::vector<PhaseBand>& phases = {},
                         const TimeSeriesOptions& options = {});

/// Merges per-sample phase names into bands: consecutive equal names form one band, each band
/// extending to the next band's start (the last to the final time). Empty names make no band.
/// visnav::Error if the lengths differ.
std::vector<PhaseBand> phase_bands(const std::vector<double>& t,
                                   const std::vector<std::string>& phase_per_sample);

}  // namespace visnav::io
