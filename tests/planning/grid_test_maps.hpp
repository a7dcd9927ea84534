#pragma once
// Random occupancy grids for the planner tests: rectangular and round obstacles on free ground.
#include <opencv2/imgproc.hpp>
#include <random>

#include "visnav/mapping/occupancy_grid.hpp"

namespace visnav::test {

inline mapping::Grid random_blob_grid(int rows, int cols, double resolution, int blobs,
                                      unsigned seed) {
  mapping::Grid g;
  g.geometry = {resolution, {0.0, 0.0}, cols, rows};
  g.cells = cv::Mat(rows, cols, CV_8U, cv::Scalar(mapping::kFree));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> rr(0, rows - 1), cc(0, cols - 1), size(1, std::max(2, rows / 12));
  for (int k = 0; k < blobs; ++k) {
    const cv::Point p(cc(rng), rr(rng));
    if (k % 2) {
      cv::circle(g.cells, p, size(rng), cv::Scalar(mapping::kOccupied), cv::FILLED);
    } else {
      cv::rectangle(g.cells, p, p + cv::Point(size(rng), size(rng)),
                    cv::Scalar(mapping::kOccupied), cv::FILLED);
    }
  }
  return g;
}

}  // namespace visnav::test
