#pragma once
// `visnav reproduce`: a paper's experiments run as the paper ran them (its scenarios under
// scenarios/paper/<paper>/) and again with our method, and one self-contained HTML page per
// paper: each table with the paper's result in one column and ours beside it, each figure of
// the paper re-made from our runs, one line per deviation saying why.
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace visnav::runtime {

/// One run of an experiment: a value that the paper's figure varies.
struct PaperVariant {
  std::string label;                   ///< "sigma = 0.5 px"
  std::vector<std::string> overrides;  ///< key.path=value on the experiment's scenario
  bool quick = false;                  ///< also run by --quick
};

/// A fixed line drawn under a figure's runs (e.g. the boundaries of a partition of the plane).
struct PaperCurve {
  std::string name;
  std::vector<double> xs, ys;
  bool dashed = false;
};

/// A figure re-made from one experiment's runs, one plot per configuration with the variants
/// superposed: "path" (the true path from above, the paper's path figures), "series" (each of
/// `columns` against time: the loop's diagnostics, or the truth as true_x, true_y,
/// true_theta_deg), "image" (columns in pairs u, v: each a feature's trajectory in the image; the
/// single column "points": every observed point's), or, from an array of objects in metrics.json
/// (columns: its JSON pointer, the x field, the y fields), "curve" (log10 of each y field
/// against x: a training curve) and "scatter" (markers; y fields paired with x fields: x, y[, x2,
/// y2 ...]), of the first run only (the variants share what the array describes, e.g. a model);
/// "frames" (columns: the number of frames; the camera's frames of each configuration's first
/// run, evenly spaced in time from the first to the last: an image sequence figure), or "plot"
/// (one per run: the plot named columns[0] that the system draws for its report, e.g. a map).
struct PaperFigure {
  std::string title;
  std::string kind;  ///< "path", "series", "image", "curve", "scatter", "frames" or "plot"
  std::vector<std::string> columns;
  std::string y_label;
  /// Drawn first, under the runs: per configuration name ("" for every configuration).
  std::map<std::string, std::vector<PaperCurve>> background = {};
};

struct PaperExperiment {
  std::string id;        ///< "noise": the rows' and the figures' key
  std::string title;     ///< "Image noise (section VI-A, Figs. 6-7)"
  std::string scenario;  ///< built-in name (paper/<paper>/<name>) or file
  std::vector<PaperVariant> variants;
  std::string paper;  ///< what the paper reports for it
  std::vector<PaperFigure> figures;
  /// A configuration's overrides for this experiment in place of its own (by config name):
  /// for an experiment whose system lacks some of the configuration's keys.
  std::map<std::string, std::vector<std::string>> config_overrides = {};
};

/// A method to run every experiment with: the paper's (the scenarios as written) or ours.
struct PaperConfig {
  std::string name;                    ///< "paper", "ours"
  std::vector<std::string> overrides;  ///< applied before the variant's
  std::string what;                    ///< one line: what differs
};

/// A metrics.json value shown as a table column: label and JSON pointer ("/final/pose/x").
struct PaperColumn {
  std::string label;
  std::string pointer;
};

struct Paper {
  std::string id;     ///< "epipolar": the command's argument
  std::string title;  ///< the paper's title
  std::string doc;    ///< docs/<system>.md
  std::vector<PaperConfig> configs;
  std::vector<PaperColumn> columns;
  std::vector<PaperExperiment> experiments;
  std::vector<std::string> deviations;  ///< each: what differs from the paper, and why
  std::string demo;                     ///< which configuration `make demo` runs, and why
};

/// The papers `visnav reproduce` knows, in the order of ../shared/seeds/README.md.
const std::vector<Paper>& papers();
/// The paper with this id; visnav::Error naming the known ones otherwise.
const Paper& find_paper(const std::string& id);

/// The overrides of one run: the configuration's (or the experiment's own for it), then the
/// variant's.
std::vector<std::string> run_overrides(const PaperExperiment& experiment,
                                       const PaperVariant& variant, const PaperConfig& config);

struct ReproduceOptions {
  std::string out_dir = "reproduce";
  bool quick = false;  ///< only the variants marked quick (CI)
  int jobs = 0;        ///< runs in parallel; 0: all hardware threads
  /// Called after each run: (runs done, runs in all, "experiment / variant / config: verdict").
  std::function<void(int, int, const std::string&)> progress;
};

struct ReproduceResult {
  std::string page;    ///< OUT/<paper>.html
  nlohmann::json rows;  ///< one per experiment x variant x configuration (also OUT/<paper>.json)
};

/// Runs every experiment of `paper` with each configuration and writes its page.
ReproduceResult reproduce(const Paper& paper, const ReproduceOptions& options);

}  // namespace visnav::runtime
