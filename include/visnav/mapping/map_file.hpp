#pragma once
// Occupancy maps in the ROS map_server format (the format ROS 1 map_server and Nav2's
// nav2_map_server read and write): a YAML file with `image`, `resolution`, `origin` [x, y, yaw],
// `occupied_thresh`, `free_thresh`, `negate` and optionally `mode` (trinary), beside a PGM or PNG.
// A pixel's occupancy probability is p = (255 - v) / 255 (v / 255 with negate: 1); p above
// occupied_thresh is occupied, below free_thresh free, in between unknown. Image row 0 is the top
// of the map (largest y); `origin` is the pose of the lower-left pixel's corner.
#include <string>

#include "visnav/mapping/occupancy_grid.hpp"

namespace visnav::mapping {

/// Reads a map_server YAML and its image into a Grid. Unknown keys, a missing or unreadable
/// image, thresholds outside 0 <= free_thresh < occupied_thresh <= 1, a non-positive resolution
/// or a rotated origin (yaw != 0: our grids are axis-aligned) are a visnav::Error naming the file.
Grid read_ros_map(const std::string& yaml_path);

/// Writes `grid` as `<stem>.yaml` + `<stem>.pgm` the way map_saver does (occupied 0, free 254,
/// unknown 205; thresholds 0.65 / 0.196, trinary).
void write_ros_map(const Grid& grid, const std::string& yaml_path);

}  // namespace visnav::mapping
