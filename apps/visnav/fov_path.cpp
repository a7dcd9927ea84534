// `visnav fov-path --half-fov-deg D --goal X,Y --start X,Y [--landmark X,Y] [--json] [--out DIR]`:
// the shortest path keeping the landmark in a camera's field of view (docs/fov-optimal-paths.md).
// --out writes fov_path.svg (the partition of the plane with the path) and fov_path.json.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "command.hpp"
#include "visnav/core/error.hpp"
#include "visnav/io/svg_plot.hpp"
#include "visnav/planning/fov_path_report.hpp"

namespace visnav::cli {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

struct FovArgs {
  double half_fov_deg = std::nan("");
  std::string goal, start, landmark = "0,0", out;
  int map_cells = 36;
  bool json = false;
};

// The partition as the synthesis itself draws it: a grid of starts, one colour per region, the
// boundary curves of the chapter on top, then the path.
void write_svg(const std::string& file, const planning::FovPath& path, const Eigen::Vector2d& start,
               const Eigen::Vector2d& goal, const planning::FovPathOptions& o, int cells) {
  const double extent =
      1.25 * std::max({(start - o.landmark).norm(), 1.5 * (goal - o.landmark).norm()});
  io::SvgPlot::Options po;
  po.width = 760;
  po.equal_aspect = true;
  po.auto_height = true;
  po.title = fmt::format("half view {:.0f} deg: {} (region {}), {:.3f} m", o.half_fov_rad / kDeg,
                         path.word, path.region, path.length_m);
  po.x_label = "x (m)";
  po.y_label = "y (m)";
  po.x_range = {{o.landmark.x() - extent, o.landmark.x() + extent}};
  po.y_range = {{o.landmark.y() - extent, o.landmark.y() + extent}};
  io::SvgPlot plot(po);
  std::map<std::string, io::MarkerSeries> regions;
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      const Eigen::Vector2d q = o.landmark + extent * Eigen::Vector2d(-1.0 + (2.0 * i + 1) / cells,
                                                                      -1.0 + (2.0 * j + 1) / cells);
      if ((q - o.landmark).norm() < 1e-6 * extent || (q - goal).norm() < 1e-6 * extent) continue;
      const planning::FovPath p = planning::shortest_fov_path(q, goal, o);
      io::MarkerSeries& m = regions[p.region];
      if (m.name.empty()) {
        m.name = fmt::format("{}: {}", p.region, p.word);
        m.size = 3.0;
        m.shape = io::MarkerShape::kSquare;
      }
      m.xs.push_back(q.x());
      m.ys.push_back(q.y());
    }
  }
  // One colour pair per region (Tableau 20: the primed region is the light shade).
  static const std::map<std::string, std::string> kColours = {
      {"I", "#4e79a7"},   {"I'", "#a0cbe8"},   {"II", "#f28e2b"},   {"II'", "#ffbe7d"},
      {"III", "#59a14f"}, {"III'", "#8cd17d"}, {"V", "#b6992d"},    {"IV", "#f1ce63"},
      {"VII", "#499894"}, {"VI", "#86bcb6"},   {"VIII", "#e15759"}, {"VIII'", "#ff9d9a"}};
  for (auto& [name, m] : regions) {
    const auto it = kColours.find(name);
    m.color = it == kColours.end() ? "#bab0ac" : it->second;
    plot.add_markers(m);
  }
  for (const planning::FovPartitionCurve& c : planning::fov_partition_curves(goal, o, extent)) {
    io::LineSeries l;
    l.name = c.name;
    for (const Eigen::Vector2d& p : c.points) {
      l.xs.push_back(p.x());
      l.ys.push_back(p.y());
    }
    l.color = "#555555";
    l.dashed = c.name[0] != 'T';
    l.width = 1.0;
    l.name = {};  // labelled on the plot (far end; an arc's middle) instead
    plot.add_line(l);
    const Eigen::Vector2d& at = c.name[0] == 'C' ? c.points[c.points.size() / 2] : c.points.back();
    plot.add_annotation({at.x(), at.y(), c.name});
  }
  std::vector<double> xs, ys;
  for (const Eigen::Vector3d& s : path.samples) {
    xs.push_back(s.x());
    ys.push_back(s.y());
  }
  plot.add_line({"path", xs, ys, "#000000", false, 3.0});
  plot.add_marker("landmark", o.landmark.x(), o.landmark.y(), io::MarkerShape::kStar, "#d62728");
  plot.add_marker("start Q", start.x(), start.y(), io::MarkerShape::kCircle, "#000000");
  plot.add_marker("goal P", goal.x(), goal.y(), io::MarkerShape::kDiamond, "#000000");
  plot.save(file);
}

int run(const FovArgs& a) {
  planning::FovPathOptions o = planning::fov_path_options(a.half_fov_deg);
  require(a.map_cells >= 2 && a.map_cells <= 200, "--map-cells must be in [2, 200]");
  o.landmark = parse_point(a.landmark, "landmark");
  const Eigen::Vector2d goal = parse_point(a.goal, "goal");
  const Eigen::Vector2d start = parse_point(a.start, "start");
  const planning::FovPath path = planning::shortest_fov_path(start, goal, o);
  const nlohmann::json j = planning::fov_path_json(path, o);
  if (!a.out.empty()) {
    std::error_code ec;
    fs::create_directories(a.out, ec);
    require(!ec, "{}: cannot create directory", a.out);
    write_svg(a.out + "/fov_path.svg", path, start, goal, o, a.map_cells);
    std::ofstream f(a.out + "/fov_path.json");
    f << j.dump(1) << "\n";
    require(static_cast<bool>(f), "{}/fov_path.json: cannot be written", a.out);
  }
  if (a.json) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << fmt::format("word: {}\nregion: {}\nlength_m: {:.6f}\nmax_bearing_deg: {:.4f}\n",
                           path.word, path.region, path.length_m,
                           j["max_bearing_deg"].get<double>());
  std::cout << "samples (x_m y_m theta_rad): " << path.samples.size() << "\n";
  for (const Eigen::Vector3d& s : path.samples) {
    std::cout << fmt::format("{:.5f} {:.5f} {:.5f}\n", s.x(), s.y(), s.z());
  }
  return 0;
}

const bool registered = register_command(40, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<FovArgs>();
  auto* sub = app.add_subcommand("fov-path",
                                 "Shortest path keeping a landmark in the camera's field of view");
  sub->add_option("--half-fov-deg", a->half_fov_deg, "Half field of view Delta (degrees)")
      ->required();
  sub->add_option("--goal", a->goal, "Goal position X,Y (m)")->required();
  sub->add_option("--start", a->start, "Start position X,Y (m)")->required();
  sub->add_option("--landmark", a->landmark, "Landmark (feature) position X,Y (default 0,0)");
  sub->add_option("--map-cells", a->map_cells, "Region map resolution in the SVG (per side)");
  sub->add_option("--out", a->out, "Write fov_path.svg and fov_path.json here");
  sub->add_flag("--json", a->json, "Print JSON");
  return [a] { return run(*a); };
});

}  // namespace
}  // namespace visnav::cli
