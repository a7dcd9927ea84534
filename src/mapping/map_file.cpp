#include "visnav/mapping/map_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/config.hpp"
#include "visnav/core/error.hpp"

namespace visnav::mapping {

namespace fs = std::filesystem;

Grid read_ros_map(const std::string& yaml_path) {
  const ConfigNode root = ConfigNode::load_file(yaml_path);
  root.check_keys(
      {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"});
  const std::string image = root.require<std::string>("image");
  const double resolution = root.require<double>("resolution");
  require(resolution > 0.0, "{}: resolution must be > 0, got {}", root.where("resolution"),
          resolution);
  const std::vector<double> origin = root.numbers("origin", {}, 3);
  require(origin.size() == 3, "{}: missing required key 'origin' ([x, y, yaw])", root.where());
  require(std::abs(origin[2]) < 1e-9,
          "{}: origin yaw {} is not supported (visnav grids are axis-aligned; rotate the image)",
          root.where("origin"), origin[2]);
  const int negate = root.integer("negate", 0, 0, 1);
  const double occupied = root.number("occupied_thresh", 0.65, 0.0, 1.0);
  const double free = root.number("free_thresh", 0.196, 0.0, 1.0);
  require(free < occupied, "{}: free_thresh {} must be below occupied_thresh {}", root.where(),
          free, occupied);
  const std::string mode = root.choice("mode", "trinary", {"trinary"});

  const fs::path image_path = fs::path(yaml_path).parent_path() / image;
  require(fs::is_regular_file(image_path), "{}: map image '{}' not found", root.where("image"),
          image_path.string());
  cv::Mat pixels;
  try {
    pixels = cv::imread(image_path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    fail("{}: cannot decode map image ({})", image_path.string(), e.what());
  }
  require(!pixels.empty(), "{}: cannot decode map image", image_path.string());

  Grid grid;
  grid.geometry.resolution_m = resolution;
  grid.geometry.origin = {origin[0], origin[1]};
  grid.geometry.cols = pixels.cols;
  grid.geometry.rows = pixels.rows;
  grid.geometry.validate();
  grid.cells.create(pixels.rows, pixels.cols, CV_8U);
  for (int r = 0; r < pixels.rows; ++r) {
    // Image row 0 is the top of the map; our row 0 is its bottom (smallest y).
    const std::uint8_t* in = pixels.ptr<std::uint8_t>(pixels.rows - 1 - r);
    std::uint8_t* out = grid.cells.ptr<std::uint8_t>(r);
    for (int c = 0; c < pixels.cols; ++c) {
      const double p = negate ? in[c] / 255.0 : (255.0 - in[c]) / 255.0;
      out[c] = p > occupied ? kOccupied : p < free ? kFree : kUnknown;
    }
  }
  return grid;
}

void write_ros_map(const Grid& grid, const std::string& yaml_path) {
  grid.geometry.validate();
  require(grid.cells.type() == CV_8U && grid.cells.rows == grid.geometry.rows &&
              grid.cells.cols == grid.geometry.cols,
          "write_ros_map: cells do not match the grid geometry");
  const fs::path yaml(yaml_path);
  const fs::path pgm = fs::path(yaml).replace_extension(".pgm");
  cv::Mat pixels(grid.cells.rows, grid.cells.cols, CV_8U);
  for (int r = 0; r < grid.cells.rows; ++r) {
    const std::uint8_t* in = grid.cells.ptr<std::uint8_t>(r);
    std::uint8_t* out = pixels.ptr<std::uint8_t>(grid.cells.rows - 1 - r);
    for (int c = 0; c < grid.cells.cols; ++c) {
      out[c] = in[c] == kOccupied ? 0 : in[c] == kFree ? 254 : 205;
    }
  }
  require(cv::imwrite(pgm.string(), pixels), "{}: cannot be written", pgm.string());
  std::ofstream f(yaml);
  f << fmt::format(
      "image: {}\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
      "free_thresh: 0.196\nmode: trinary\n",
      pgm.filename().string(), grid.geometry.resolution_m, grid.geometry.origin.x(),
      grid.geometry.origin.y());
  require(static_cast<bool>(f), "{}: cannot be written", yaml_path);
}

}  // namespace visnav::mapping
