#include "visnav/mapping/map_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/config.hpp"
#include "visnav/core/config_table.hpp"
#include "visnav/core/error.hpp"

namespace visnav::mapping {

namespace fs = std::filesystem;

namespace {

/// The YAML side of a map_server map.
struct RosMapFile {
  std::string image;
  double resolution = 0.0;
  std::vector<double> origin;
  int negate = 0;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

void read_resolution(const ConfigNode& n, const std::string& key, RosMapFile& m) {
  m.resolution = n.require<double>(key);
  require(m.resolution > 0.0, "{}: resolution must be > 0, got {}", n.where(key), m.resolution);
}

void read_origin(const ConfigNode& n, const std::string& key, RosMapFile& m) {
  m.origin = n.numbers(key, {}, 3);
  require(m.origin.size() == 3, "{}: missing required key 'origin' ([x, y, yaw])", n.where());
  require(std::abs(m.origin[2]) < 1e-9,
          "{}: origin yaw {} is not supported (visnav grids are axis-aligned; rotate the image)",
          n.where(key), m.origin[2]);
}

const ConfigTable<RosMapFile>& ros_map_keys() {
  using M = RosMapFile;
  static const nlohmann::ordered_json resolution_schema = {{"type", "number"},
                                                           {"exclusiveMinimum", 0.0}};
  static const nlohmann::ordered_json origin_schema = {
      {"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}};
  static const auto t =
      ConfigTable<M>()
          .custom("image", {{"type", "string"}}, "", "the map image, beside the YAML file",
                  [](const ConfigNode& n, const std::string& key, M& m) {
                    m.image = n.require<std::string>(key);
                  })
          .required()
          .custom("resolution", resolution_schema, "m", "cell side", read_resolution)
          .required()
          .custom("origin", origin_schema, "m",
                  "(required) [x, y, yaw] of the lower-left pixel's corner; yaw must be 0",
                  read_origin)
          .integer("negate", &M::negate, 0, 1, "", "1: p = v / 255 instead of (255 - v) / 255")
          .number("occupied_thresh", &M::occupied_thresh, 0.0, 1.0, "",
                  "occupancy probability above this: occupied")
          .number("free_thresh", &M::free_thresh, 0.0, 1.0, "",
                  "occupancy probability below this: free")
          .constant("mode", "trinary", "occupied, free or unknown cells")
          .check([](const ConfigNode& n, const M& m) {
            require(m.free_thresh < m.occupied_thresh,
                    "{}: free_thresh {} must be below occupied_thresh {}", n.where(), m.free_thresh,
                    m.occupied_thresh);
          });
  return t;
}

}  // namespace

Grid read_ros_map(const std::string& yaml_path) {
  const ConfigNode root = ConfigNode::load_file(yaml_path);
  // An empty file: the error it always gave (the table would name a missing section).
  if (!root.defined()) root.require<std::string>("image");
  RosMapFile m;
  ros_map_keys().read(root, m);
  const std::vector<double>& origin = m.origin;
  const double resolution = m.resolution, occupied = m.occupied_thresh, free = m.free_thresh;
  const int negate = m.negate;

  const fs::path image_path = fs::path(yaml_path).parent_path() / m.image;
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
