// `visnav plan MAP.yaml --start X,Y --goal X,Y [--clearance M] [--clearance-weight W] [--json]
// [--out DIR]`: a safe shortest path on a ROS map_server map (docs/stereo-navigation.md,
// "Planning"). Prints the status (found, no-path, start-blocked, goal-blocked), the length of the
// grid path (cell centre to cell centre), its cost and the path; --out writes plan.png (the map
// with the forbidden band, the raw and the smoothed path) and plan.json. Exit 0 when a path was
// found, 1 when not, 2 on bad input.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.hpp"
#include "visnav/core/error.hpp"
#include "visnav/planning/map_plan.hpp"

namespace visnav::cli {
namespace {

namespace fs = std::filesystem;

struct PlanArgs {
  std::string map, start, goal, out;
  planning::MapPlanOptions plan;
  bool json = false;
};

// The map as map_server draws it (x right, y up): free white, occupied black, unknown grey, the
// cells the clearance forbids light red; raw path red, smoothed path blue.
cv::Mat plan_picture(const mapping::Grid& grid, const planning::Costmap& costmap,
                     const planning::GridPath& path, const planning::SmoothPath* smooth) {
  const int rows = grid.geometry.rows, cols = grid.geometry.cols;
  const int scale = std::clamp(1000 / std::max(rows, cols), 1, 8);
  cv::Mat img(rows, cols, CV_8UC3);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::uint8_t cell = grid.cells.at<std::uint8_t>(r, c);
      cv::Vec3b colour = cell == mapping::kOccupied ? cv::Vec3b(0, 0, 0)
                         : cell == mapping::kFree   ? cv::Vec3b(255, 255, 255)
                                                    : cv::Vec3b(160, 160, 160);
      if (cell != mapping::kOccupied && !costmap.allowed(r, c)) colour = cv::Vec3b(190, 190, 255);
      img.at<cv::Vec3b>(rows - 1 - r, c) = colour;
    }
  }
  cv::resize(img, img, {}, scale, scale, cv::INTER_NEAREST);
  const mapping::GridGeometry& g = grid.geometry;
  auto pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - g.origin.x()) / g.resolution_m * scale)),
                     static_cast<int>(std::lround(rows * scale - (y - g.origin.y()) / g.resolution_m * scale)));
  };
  std::vector<cv::Point> raw;
  for (const Eigen::Vector2d& p : path.points) raw.push_back(pixel(p.x(), p.y()));
  if (!raw.empty()) cv::polylines(img, raw, false, {0, 0, 220}, std::max(1, scale / 2), cv::LINE_AA);
  if (smooth) {
    std::vector<cv::Point> s;
    for (const geometry::Pose2& p : smooth->samples) s.push_back(pixel(p.x, p.y));
    cv::polylines(img, s, false, {220, 80, 0}, std::max(1, scale / 2), cv::LINE_AA);
  }
  return img;
}

int run(const PlanArgs& a) {
  const Eigen::Vector2d start = parse_point(a.start, "start");
  const Eigen::Vector2d goal = parse_point(a.goal, "goal");
  const planning::MapPlan r = planning::plan_on_map(a.map, start, goal, a.plan);
  const planning::GridPath& path = r.path;
  const bool found = r.found();
  const nlohmann::json j = planning::map_plan_json(r);
  if (!a.out.empty()) {
    std::error_code ec;
    fs::create_directories(a.out, ec);
    require(!ec, "{}: cannot create directory", a.out);
    const std::string png = a.out + "/plan.png";
    require(cv::imwrite(png, plan_picture(r.grid, r.costmap, path, found ? &r.smoothed : nullptr)),
            "{}: cannot be written", png);
    std::ofstream f(a.out + "/plan.json");
    f << j.dump(1) << "\n";
    require(static_cast<bool>(f), "{}/plan.json: cannot be written", a.out);
  }
  if (a.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << "status: " << j["status"].get<std::string>() << "\n";
    if (found) {
      std::cout << fmt::format(
          "length_m: {:.4f}\ncost: {:.4f}\nmin_clearance_m: {:.3f}\nsmoothed_length_m: {:.4f}\n"
          "path (x_m y_m): {}\n",
          path.length_m, path.cost, path.min_clearance_m, r.smoothed.length_m, path.points.size());
      for (const Eigen::Vector2d& p : path.points) std::cout << fmt::format("{:.3f} {:.3f}\n", p.x(), p.y());
    }
  }
  return found ? 0 : 1;
}

const bool registered = register_command(45, [](CLI::App& app) -> Runner {
  auto a = std::make_shared<PlanArgs>();
  auto* sub = app.add_subcommand("plan", "Safe shortest path (A* with clearance) on a ROS map_server map");
  sub->add_option("map", a->map, "Map YAML (ROS map_server format: image, resolution, origin, ...)")
      ->required();
  sub->add_option("--start", a->start, "Start position X,Y (m, map frame)")->required();
  sub->add_option("--goal", a->goal, "Goal position X,Y (m, map frame)")->required();
  sub->add_option("--clearance", a->plan.clearance,
                  "Hard clearance (m): cells nearer to an obstacle are forbidden (default 0.3)");
  sub->add_option("--clearance-weight", a->plan.clearance_weight,
                  "Weight of the soft inflation cost (0: shortest path; default 1)");
  sub->add_option("--cost-decay", a->plan.cost_decay, "Decay k of 252 exp(-k (d - clearance)) (1/m, default 3)");
  sub->add_option("--unknown", a->plan.unknown, "Unknown cells: allow (default) or forbid");
  sub->add_option("--unknown-cost", a->plan.unknown_cost, "Extra cost per metre through unknown cells");
  sub->add_option("--out", a->out, "Write plan.png and plan.json here");
  sub->add_flag("--json", a->json, "Print JSON");
  return [a] { return run(*a); };
});

}  // namespace
}  // namespace visnav::cli
